"""The dask executor against schedulers that are not what they should be: an
HTTP server, a port that never answers, a scheduler without workers, one
that goes away mid-run; and a part queued behind an abandoned task."""

from __future__ import annotations

import json
import socket
import threading
import time
from pathlib import Path

import pytest

from fixturegen import limits
from fixturegen.batch import Job, Outcome, run_batch
from fixturegen.batch.jobs import failed
from fixturegen.cli import main
from fixturegen.config import parse_config
from fixturegen.errors import SetupError

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"
QUICK = "report: {summary_pdf: false}\n"

pytest.importorskip("distributed")


class Server:
    """A TCP server on localhost that answers every connection with ``reply``
    (None: accepts and says nothing)."""

    def __init__(self, reply: bytes | None) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen()
        self.port = self.sock.getsockname()[1]
        self.reply, self.conns = reply, []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.reply is not None:
                conn.sendall(self.reply)

    def close(self) -> None:
        self.sock.close()
        for c in self.conns:
            c.close()


def dask_config(tmp_path: Path, address: str, extra: str = "") -> Path:
    for name in ("a", "b"):
        (tmp_path / f"{name}.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    path = tmp_path / "production.yaml"
    path.write_text(f"inputs: ['*.dxf']\noutput: out\nexecutor: {{kind: dask, address: "
                    f"'{address}'}}\n" + QUICK + extra)
    return path


def cli(capsys, *args) -> tuple[int, str]:
    status = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return status, err


def test_an_http_server_is_not_a_dask_scheduler(tmp_path, capsys):
    """dask read 'HTTP' as a frame length of exabytes: 'out of memory'."""
    server = Server(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
    try:
        address = f"tcp://127.0.0.1:{server.port}"
        status, err = cli(capsys, "run", dask_config(tmp_path, address))
    finally:
        server.close()
    assert status == 2
    assert err.strip() == (f"{address} is not a dask scheduler (it answered "
                           "'HTTP/1.1 400 Bad Request'; give the scheduler's address, "
                           "tcp://host:8786)")


def test_a_port_that_never_answers_is_refused_in_time(tmp_path, capsys, monkeypatch):
    """limits.md promises 10 s; the run hung."""
    monkeypatch.setattr(limits, "SCHEDULER_SECONDS", 0.5)
    server = Server(None)
    try:
        address = f"127.0.0.1:{server.port}"
        t0 = time.monotonic()
        status, err = cli(capsys, "run", dask_config(tmp_path, address))
        waited = time.monotonic() - t0
    finally:
        server.close()
    assert status == 2 and waited < 60
    assert err.strip() == (f"scheduler {address} accepted the connection but did not answer "
                           "in 0.5 s (is it a dask scheduler?)")


@pytest.fixture
def cluster():
    from dask.distributed import LocalCluster

    made = []

    def make(workers: int):
        c = LocalCluster(n_workers=workers, threads_per_worker=1, processes=False,
                         dashboard_address=None)
        made.append(c)
        return c

    yield make
    for c in made:
        c.close()


@pytest.mark.slow
def test_a_scheduler_without_workers_says_so(tmp_path, capsys, monkeypatch, cluster):
    """Every part 'timed out' in turn, and with timeout: .inf the run hung."""
    monkeypatch.setattr(limits, "SCHEDULER_SECONDS", 0.5)
    address = cluster(0).scheduler_address
    status, err = cli(capsys, "run", dask_config(tmp_path, address, "timeout: .inf\n"))
    assert status == 2
    assert err.strip() == (f"scheduler {address} has no workers (waited 0.5 s; start some "
                           f"with 'dask worker {address}')")


def slow_then_quick(job: Job) -> Outcome:
    """a.dxf runs on past its timeout; b.dxf is quick (a stand-in outcome)."""
    if Path(job.path).stem == "a":
        time.sleep(8)
    return failed(job, "solve", "quick part", 0.01)


@pytest.mark.slow
def test_a_part_queued_behind_an_abandoned_task_is_not_charged_its_time(tmp_path, cluster):
    """A 0.17 s part was 'timed out after 20 s': it waited behind a slow one."""
    address = cluster(1).scheduler_address
    path = dask_config(tmp_path, address, "timeout: 3\n")
    cfg = parse_config(path.read_text(), base_dir=tmp_path, path=path)
    report = run_batch(cfg, quiet=True, work=slow_then_quick)
    by = {r.source: r for r in report.rows}
    assert by["a.dxf"].error_kind == "timeout"
    assert by["b.dxf"].error_kind == "solve" and by["b.dxf"].error == "quick part"


def stop_the_scheduler(job: Job) -> Outcome:
    time.sleep(1.0)
    return failed(job, "solve", "done", 0.01)


@pytest.mark.slow
def test_a_scheduler_that_goes_away_fails_the_rest_and_the_summary_is_written(tmp_path,
                                                                          cluster):
    c = cluster(1)
    path = dask_config(tmp_path, c.scheduler_address, "timeout: 30\n")
    for name in ("c", "d", "e"):
        (tmp_path / f"{name}.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    cfg = parse_config(path.read_text(), base_dir=tmp_path, path=path)
    threading.Timer(1.5, c.close).start()
    t0 = time.monotonic()
    report = run_batch(cfg, quiet=True, work=stop_the_scheduler)
    assert time.monotonic() - t0 < 120
    kinds = [r.error_kind for r in report.rows]
    assert "crash" in kinds, kinds
    assert all("went away" in r.error for r in report.rows if r.error_kind == "crash")
    doc = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(doc["parts"]) == 5


def test_probe_refuses_what_is_not_tcp_only_when_it_can_tell():
    from fixturegen.batch.executors.dask_cluster import probe_scheduler

    probe_scheduler("tls://127.0.0.1:1", 0.1)  # left to dask
    with pytest.raises(SetupError, match="cannot connect to scheduler"):
        probe_scheduler("tcp://127.0.0.1:1", 0.5)

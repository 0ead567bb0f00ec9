"""SIGKILL a run mid-way, resume it: the outputs equal an uninterrupted run's
(timing fields aside), no output is ever half-written, nothing temporary stays."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import ezdxf
from common import SAMPLES, run_config_text

from fixturegen.batch import strip_timing

NAMES = ["caliper_holes.dxf", "chain5.dxf", "laptop.dxf", "pliers.dxf", "scissors.dxf",
         "stapler.dxf", "truck.dxf"]


def copy_inputs(folder: Path) -> list[str]:
    """A private copy of the drawings, so both runs read the very same bytes."""
    folder.mkdir()
    paths = [SAMPLES / n for n in NAMES] + [SAMPLES / "bad" / "tree.dxf"]
    for p in paths:
        (folder / p.name).write_bytes(p.read_bytes())
    return [str(folder / p.name) for p in paths]


def write_config(folder: Path, inputs: list[str]) -> Path:
    folder.mkdir()
    path = folder / "production.yaml"
    path.write_text(run_config_text(inputs, "executor: {kind: process, workers: 2}\n"),
                    encoding="utf-8")
    return path


def fixturegen(*args: str, tmpdir: Path) -> subprocess.Popen:
    env = {**os.environ, "TMPDIR": str(tmpdir)}
    return subprocess.Popen([sys.executable, "-m", "fixturegen", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def check_complete(folder: Path) -> list[str]:
    """Names of the temporary files; every other file must parse completely."""
    temps = []
    for p in folder.iterdir() if folder.is_dir() else ():
        if p.name.startswith(".") or p.name.endswith(".tmp"):
            temps.append(p.name)
            continue
        try:
            if p.suffix == ".json":
                json.loads(p.read_bytes())
            elif p.suffix == ".pdf":
                data = p.read_bytes()
                assert data.startswith(b"%PDF") and b"%%EOF" in data[-1024:]
            elif p.suffix == ".dxf":
                assert p.read_bytes().rstrip().endswith(b"EOF")
            elif p.suffix == ".csv":
                list(csv.reader(p.open(encoding="utf-8")))
        except FileNotFoundError:
            continue  # replaced by a rename while we looked
        except Exception as exc:  # noqa: BLE001
            raise AssertionError(f"{p.name} is incomplete: {exc!r}") from None
    return temps


def outputs(folder: Path) -> dict[str, object]:
    """Every output, comparable: JSON without timing, CSV without its seconds
    column, DXF as parsed entities count, PDF by presence."""
    out: dict[str, object] = {}
    for p in sorted(folder.iterdir()):
        if p.suffix == ".json":
            out[p.name] = strip_timing(json.loads(p.read_text()))
        elif p.suffix == ".csv":
            out[p.name] = [{k: v for k, v in r.items() if k != "seconds"}
                           for r in csv.DictReader(p.open(encoding="utf-8"))]
        elif p.suffix == ".dxf":
            out[p.name] = len(ezdxf.readfile(p).modelspace())
        else:
            out[p.name] = p.stat().st_size > 0
    return out


def test_kill_then_resume_equals_uninterrupted(tmp_path):
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    inputs = copy_inputs(tmp_path / "drawings")
    # The reference: one uninterrupted run.
    ref_cfg = write_config(tmp_path / "ref", inputs)
    ref = fixturegen("run", str(ref_cfg), "-q", tmpdir=scratch)
    assert ref.wait(timeout=600) == 1, ref.stderr.read().decode()  # tree.dxf fails

    # The same run, killed after its first result.json appears.
    cfg = write_config(tmp_path / "run", inputs)
    out = cfg.parent / "out"
    proc = fixturegen("run", str(cfg), "-q", tmpdir=scratch)
    deadline = time.monotonic() + 600
    while not list(out.glob("*.result.json")):
        check_complete(out)
        assert proc.poll() is None, ("the run ended before it could be killed: "
                                     + proc.stderr.read().decode())
        assert time.monotonic() < deadline
        time.sleep(0.005)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert not (out / "summary.json").exists(), "killed too late to test anything"
    # Workers notice their parent died and stop; nothing is left half-written.
    time.sleep(1.0)
    for _ in range(20):
        assert check_complete(out) == []
        time.sleep(0.05)
    # the last worker out removes the run's scratch folder (it may be busy in a
    # solve when the parent dies, so give it time on a loaded machine)
    deadline = time.monotonic() + 300
    while [p for p in scratch.iterdir() if p.name.startswith("fixturegen-")]:
        assert time.monotonic() < deadline, "the killed run's scratch folder stayed"
        time.sleep(0.1)
    done_before = {p.name: p.stat().st_mtime_ns for p in out.glob("*.result.json")}
    assert done_before

    resumed = fixturegen("run", str(cfg), "--resume", tmpdir=scratch)
    _, err = resumed.communicate(timeout=60)
    assert resumed.returncode == 1, err.decode()
    assert "resumed" in err.decode()
    assert f", {len(done_before)} resumed in " in err.decode()
    for name, mtime in done_before.items():  # finished parts were skipped, not redone
        assert (out / name).stat().st_mtime_ns == mtime
    assert check_complete(out) == []
    assert outputs(out) == outputs(ref_cfg.parent / "out")


def _serial_config(folder: Path, extra: str = ""):
    from fixturegen.config import parse_config

    folder.mkdir(exist_ok=True)
    path = folder / "production.yaml"
    text = run_config_text([SAMPLES / "laptop.dxf", SAMPLES / "truck.dxf"],
                           "executor: serial\n" + extra)
    path.write_text(text, encoding="utf-8")
    return parse_config(text, name=str(path), base_dir=folder, path=path)


def test_a_resumed_part_is_counted_in_the_report_and_summary_pdf(tmp_path):
    from pypdf import PdfReader

    from fixturegen.batch import run_batch

    cfg = _serial_config(tmp_path)
    first = run_batch(cfg, quiet=True)
    assert (first.resumed, first.ran) == (0, 2)
    assert "resumed" not in first.final_line().split("summary:")[0]
    again = run_batch(cfg, quiet=True, resume=True)
    assert (again.resumed, again.ran) == (2, 0)
    assert [r.status for r in again.rows] == ["ok", "ok"] and all(r.resumed for r in again.rows)
    assert ", 2 resumed in " in again.final_line()
    text = " ".join(" ".join(p.extract_text() for p in PdfReader(cfg.output / "summary.pdf")
                             .pages).split())
    n_att = len(again.attention)
    assert f"2 parts: {2 - n_att} ok, {n_att} need attention, 0 failed, 2 resumed." in text
    assert text.count("resumed") == 3  # the header and each part's status
    for row in again.rows:  # the plate's clamp and preload, kept from the first run
        assert row.clamp and row.preload
        assert f"{row.clamp} {row.set_force:.1f}" in text  # the set force, else the preload
        assert row.warnings == next(r for r in first.rows if r.source == row.source).warnings
    doc = json.loads((cfg.output / "summary.json").read_text())
    assert [p["status"] for p in doc["parts"]] == ["ok", "ok"]


def test_resume_without_the_json_report_is_refused_before_any_part_runs(tmp_path):
    import pytest

    from fixturegen.batch import run_batch
    from fixturegen.errors import ConfigError

    no_json = "report: {formats: [dxf], summary_pdf: false}\n"
    cfg = _serial_config(tmp_path / "api", no_json + "resume: true\n")
    with pytest.raises(ConfigError, match="resume needs the json report"):
        run_batch(cfg, quiet=True)
    assert not cfg.output.exists()
    assert run_batch(cfg, quiet=True, resume=False).exit_status == 0  # fine without resume

    cli = _serial_config(tmp_path / "cli", no_json)
    r = subprocess.run([sys.executable, "-m", "fixturegen", "run", str(cli.path), "--resume"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.splitlines()) == 1, r.stderr
    assert r.stderr.startswith(f"{cli.path}: resume needs the json report")
    assert "['dxf']" in r.stderr and "Traceback" not in r.stderr
    assert not (cli.output / "laptop.fixture.dxf").exists()

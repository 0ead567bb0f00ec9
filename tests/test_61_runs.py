"""Runs that lose no work: a sheet's parts each on their own (timeout, outputs,
failure), an interrupted run's summary, outputs all or none on a full disk,
no outputs left over from formats a run no longer writes, odd result.json
files on resume."""

from __future__ import annotations

import errno
import json
import math
import os
import signal
import time
from pathlib import Path

import ezdxf
import pytest

import fixturegen.batch.run as batch_run
from fixturegen.batch import Job, Outcome, run_batch, run_part
from fixturegen.cli import main
from fixturegen.config import parse_config
from fixturegen.errors import OpenOutline

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"
FAST = "solver: {candidates: 300, restarts: 1, starts: 4, kicks: 0, tolerances: false}\n"
QUICK = "report: {summary_pdf: false}\n"


def cli(capsys, *args) -> tuple[int, str, str]:
    status = main([str(a) for a in args])
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err
    return status, cap.out, cap.err


def sheet(path: Path, groups: int = 3) -> Path:
    """``groups`` hinged pairs of bars side by side, 40 mm apart."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    for g in range(groups):
        o = 40.0 * g
        msp.add_lwpolyline([(o, 0), (o + 12, 0), (o + 12, 10), (o, 10)], close=True,
                           dxfattribs={"layer": f"LINK-{2 * g + 1}"})
        msp.add_lwpolyline([(o + 8, 0), (o + 30, 0), (o + 30, 10), (o + 8, 10)], close=True,
                           dxfattribs={"layer": f"LINK-{2 * g + 2}"})
        msp.add_circle((o + 20, 5), 2, dxfattribs={"layer": f"LINK-{2 * g + 2}"})
        msp.add_point((o + 10, 5), dxfattribs={"layer": "HINGE"})
    doc.saveas(path)
    return path


def sheet_config(tmp_path: Path, extra: str = "", inputs: str = "[sheet.dxf]"):
    text = f"inputs: {inputs}\nparts: each\n" + FAST + QUICK + extra
    return parse_config(text, base_dir=tmp_path, path=tmp_path / "production.yaml")


def slow_second_part(job: Job) -> Outcome:
    """Part 2 of a sheet never ends (a timeout must stop it alone)."""
    if job.part == 2:
        time.sleep(3600)
    return run_part(job)


# ---------------------------------------------------------------- sheets, part by part

@pytest.mark.parametrize("executor", ["serial", "process"])
def test_a_part_of_a_sheet_that_times_out_fails_alone(tmp_path, executor):
    """A sheet was one task: its timeout discarded every part already solved."""
    sheet(tmp_path / "sheet.dxf")
    cfg = sheet_config(tmp_path, f"timeout: 6\nexecutor: {{kind: {executor}, workers: 1}}\n")
    report = run_batch(cfg, quiet=True, work=slow_second_part)
    assert [(r.part, r.status) for r in report.rows] == [(1, "ok"), (2, "failed"), (3, "ok")]
    assert report.rows[1].error_kind == "timeout"
    out = cfg.output
    assert (out / "sheet-1.result.json").is_file() and (out / "sheet-3.result.json").is_file()
    assert not (out / "sheet-2.result.json").exists()
    doc = json.loads((out / "sheet-3.result.json").read_text())
    assert doc["sheet_parts"] == 3 and doc["part"] == 3


def dies_on_second_part(job: Job) -> Outcome:
    if job.part == 2:
        os._exit(9)  # as a worker killed for its memory would
    return run_part(job)


def test_a_part_of_a_sheet_whose_worker_dies_fails_alone(tmp_path):
    sheet(tmp_path / "sheet.dxf")
    cfg = sheet_config(tmp_path, "executor: {kind: process, workers: 2}\n")
    report = run_batch(cfg, quiet=True, work=dies_on_second_part)
    assert [(r.part, r.status, r.error_kind) for r in report.rows] == [
        (1, "ok", None), (2, "failed", "crash"), (3, "ok", None)]


def test_each_part_of_a_sheet_is_written_when_it_is_done(tmp_path, monkeypatch):
    """Outputs of part 1 are on disk before part 2 starts (a run stopped then
    keeps part 1)."""
    sheet(tmp_path / "sheet.dxf")
    cfg = sheet_config(tmp_path, "executor: serial\n")
    seen = []

    def work(job):
        seen.append((job.part, sorted(p.name for p in cfg.output.glob("*.result.json"))))
        return run_part(job)

    run_batch(cfg, quiet=True, work=work)
    assert seen[2] == (2, ["sheet-1.result.json"]), seen  # seen[0]: the sheet being read


def test_a_sheet_group_that_cannot_be_read_fails_alone(tmp_path, monkeypatch):
    """The seam for per-group import failures: an importer that lists the
    ImportFailure of one group fails that part only."""
    from fixturegen import importers

    sheet(tmp_path / "sheet.dxf")
    real = importers.load_parts

    def with_a_bad_group(path, settings=None):
        parts = real(path, settings)
        return [parts[0], OpenOutline("LINK-3: the outline is open at (40, 0)"), parts[2]]

    monkeypatch.setattr(importers, "load_parts", with_a_bad_group)
    cfg = sheet_config(tmp_path, "executor: serial\n")
    report = run_batch(cfg, quiet=True)
    assert [(r.part, r.status) for r in report.rows] == [(1, "ok"), (2, "failed"), (3, "ok")]
    assert report.rows[1].error_kind == "import"
    assert report.rows[1].error == "LINK-3: the outline is open at (40, 0)"


def test_solve_each_gives_each_part_its_own_timeout(tmp_path, capsys, monkeypatch):
    import fixturegen.batch as batch

    sheet(tmp_path / "sheet.dxf")
    monkeypatch.setattr(batch, "run_part", slow_second_part, raising=False)
    cfg = tmp_path / "fast.yaml"
    cfg.write_text("inputs: [sheet.dxf]\n" + FAST)
    status, out, err = cli(capsys, "solve", tmp_path / "sheet.dxf", "--each", "--timeout", "8",
                           "--config", cfg, "--out", tmp_path / "out")
    assert status == 1
    errors = [line for line in err.strip().splitlines()
              if "not buildable" not in line]  # FAST certifies no hole zones
    assert errors == [f"{tmp_path / 'sheet.dxf'} part 2: timed out after 8 s"]
    assert sorted(p.name for p in (tmp_path / "out").glob("*.result.json")) == [
        "sheet-1.result.json", "sheet-3.result.json"]
    assert "part 1: Q1" in out and "part 3: Q1" in out


def test_resume_keeps_the_finished_parts_of_a_sheet(tmp_path):
    sheet(tmp_path / "sheet.dxf")
    cfg = sheet_config(tmp_path, "timeout: 4\nexecutor: serial\n")
    run_batch(cfg, quiet=True, work=slow_second_part)
    ran = []

    def work(job):
        ran.append(job.part)
        return run_part(job)

    report = run_batch(cfg, quiet=True, resume=True, work=work)
    assert ran == [None, 2]  # the sheet read again, then only its unfinished part
    assert [(r.part, r.status, r.resumed) for r in report.rows] == [
        (1, "ok", True), (2, "ok", False), (3, "ok", True)]


# ---------------------------------------------------------------- interrupted runs

def _interrupt_on(stem: str):
    def work(job: Job) -> Outcome:
        if Path(job.path).stem == stem:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
        return run_part(job)
    return work


def test_an_interrupted_run_writes_the_summary_of_what_was_done(tmp_path, capsys,
                                                                  monkeypatch):
    """SIGTERM mid-run: exit 130 and the previous run's summary.json stayed."""
    for name in ("a", "b", "c"):
        (tmp_path / f"{name}.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text('{"stale": true}')
    cfg = tmp_path / "production.yaml"
    cfg.write_text("inputs: ['*.dxf']\noutput: out\nexecutor: serial\n" + FAST + QUICK)
    monkeypatch.setattr(batch_run, "run_part", _interrupt_on("b"))
    status, _, err = cli(capsys, "run", cfg)
    assert status == 130
    assert err.strip().splitlines()[-1] == "fixturegen: interrupted"
    doc = json.loads((out / "summary.json").read_text())
    assert [(p["source"], p["status"]) for p in doc["parts"]] == [
        ("a.dxf", "ok"), ("b.dxf", "not run"), ("c.dxf", "not run")]
    assert doc["counts"] == {"parts": 3, "ok": 1, "attention": 1, "failed": 0,
                             "not_run": 2}
    assert doc["parts"][1]["error_kind"] == "not_run"
    assert (out / "summary.csv").read_text().count(",not run,") == 2


# ---------------------------------------------------------------- disk full

def _full_disk_for(monkeypatch, suffix: str):
    """os.write fails with ENOSPC on the temporary file of ``*suffix``."""
    real = os.write

    def write(fd, data):
        name = os.readlink(f"/proc/self/fd/{fd}") if os.path.exists("/proc/self/fd") else ""
        if name.endswith(".tmp") and suffix in name:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(os, "write", write)


@pytest.mark.skipif(not os.path.exists("/proc/self/fd"), reason="needs /proc")
def test_solve_on_a_full_disk_leaves_nothing_half_done(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    _full_disk_for(monkeypatch, ".report.pdf")
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--out", out)
    assert status == 1
    assert err.strip() == f"{out / 'pliers.report.pdf'}: cannot write (No space left on device)"
    assert sorted(p.name for p in out.iterdir()) == []


@pytest.mark.skipif(not os.path.exists("/proc/self/fd"), reason="needs /proc")
def test_a_run_on_a_full_disk_still_writes_its_summary_and_final_line(tmp_path, capsys,
                                                                       monkeypatch):
    (tmp_path / "pliers.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    cfg = tmp_path / "production.yaml"
    cfg.write_text("inputs: [pliers.dxf]\noutput: out\nexecutor: serial\n" + FAST + QUICK)
    _full_disk_for(monkeypatch, ".fixture.dxf")
    status, _, err = cli(capsys, "run", cfg)
    assert status == 1
    assert "1 part: 0 ok, 0 need attention, 1 failed" in err.strip().splitlines()[-1]
    doc = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert doc["parts"][0]["error"] == "cannot write pliers.fixture.dxf: No space left on device"
    assert doc["parts"][0]["error_kind"] == "output"
    assert not list((tmp_path / "out").glob("pliers.*"))


# ---------------------------------------------------------------- formats that shrink

def test_outputs_of_formats_no_longer_written_are_removed(tmp_path):
    (tmp_path / "pliers.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())

    def run(formats):
        cfg = parse_config("inputs: [pliers.dxf]\nexecutor: serial\n" + FAST
                           + f"report: {{formats: {formats}, summary_pdf: false}}\n",
                           base_dir=tmp_path, path=tmp_path / "production.yaml")
        assert run_batch(cfg, quiet=True).exit_status == 0
        return cfg.output

    out = run("[json, dxf, pdf]")
    (out / "pliers.plate.dxf").write_text("a drawing of the user's own\n")
    out = run("[json]")
    assert not (out / "pliers.fixture.dxf").exists() and not (out / "pliers.report.pdf").exists()
    assert (out / "pliers.result.json").is_file()
    assert (out / "pliers.plate.dxf").read_text() == "a drawing of the user's own\n"


# ---------------------------------------------------------------- odd result.json on resume

def _edits():
    def q(value):
        return lambda d: {**d, "quality": {**d["quality"], "final": value}}

    return {"a list": lambda d: [], "a string": lambda d: "hello", "null": lambda d: None,
            "final as a string": q("0.2"), "final null": q(None), "final NaN": q(math.nan),
            "final 1e999": q(math.inf), "final 99": q(99.0),
            "plate as a list": lambda d: {**d, "plate": []},
            "no locators": lambda d: {**d, "locators": []},
            "a locator moved": lambda d: {**d, "locators": [
                {**d["locators"][0], "point": [d["locators"][0]["point"][0] + 3.0,
                                               d["locators"][0]["point"][1]]},
                *d["locators"][1:]]}}


def test_resume_solves_again_a_result_json_it_cannot_trust(tmp_path):
    """[] / "hello" / null aborted the run; NaN, 1e999, 99 or no locators were
    trusted (NaN written into summary.json)."""
    (tmp_path / "pliers.dxf").write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    cfg = parse_config("inputs: [pliers.dxf]\nexecutor: serial\n" + FAST + QUICK,
                       base_dir=tmp_path, path=tmp_path / "production.yaml")
    run_batch(cfg, quiet=True)
    result = cfg.output / "pliers.result.json"
    good = json.loads(result.read_text())
    again = run_batch(cfg, quiet=True, resume=True)
    assert again.rows[0].resumed, "an untouched result.json is trusted"
    for what, edit in _edits().items():
        result.write_text(json.dumps(edit(good)))
        report = run_batch(cfg, quiet=True, resume=True)
        row = report.rows[0]
        assert row.status == "ok" and not row.resumed, what
        assert row.quality == pytest.approx(good["quality"]["final"], abs=1e-9), what
        text = (cfg.output / "summary.json").read_text()
        assert "NaN" not in text and "Infinity" not in text, what
        assert json.loads(result.read_text())["quality"] == good["quality"], what


# ---------------------------------------------------------------- text that escapes

def test_control_characters_and_percent_codes_are_escaped(tmp_path, capsys):
    """An ANSI escape in a layer name reached the terminal raw; TAB/NUL went raw
    into DXF TEXT and %%c%%d in a BOM line turned into the diameter and degree
    signs."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (10, 0), (10, 5)], dxfattribs={"layer": "LINK-\x1b[31mRED"})
    doc.saveas(tmp_path / "ansi.dxf")
    status, out, err = cli(capsys, "check", tmp_path / "ansi.dxf")
    assert "\x1b" not in out + err and "\\x1b[31mRED" in out + err, (out, err)

    cfg = tmp_path / "p.yaml"
    cfg.write_text("inputs: [x.dxf]\nreport: {formats: [json, plate]}\n"
                   "plate: {material: \"steel %%c%%d\\tplate\\u0000\"}\n" + FAST)
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--config", cfg, "--out",
                         tmp_path, "-q")
    assert status == 0, err
    plate = ezdxf.readfile(tmp_path / "pliers.plate.dxf")
    texts = [e.dxf.text for e in plate.modelspace().query("TEXT")]
    mine = [t for t in texts if "steel" in t]
    assert mine and all("\t" not in t and "\x00" not in t for t in texts)
    shown = [e.plain_text() for e in plate.modelspace().query("TEXT") if "steel" in e.dxf.text]
    assert "steel %%c%%d plate\\x00" in shown  # the material's own text reads back as given
    assert all("steel %%c%%d plate\\x00" in t for t in shown)  # and in the stock line


# ---------------------------------------------------------------- kill -9

@pytest.mark.slow
@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs kill -9")
def test_a_run_killed_with_minus_9_leaves_no_pymp_folder(tmp_path):
    """multiprocessing's $TMPDIR/pymp-* (the forkserver's socket) stayed."""
    import subprocess
    import sys
    import tempfile

    # short: the forkserver's socket path must fit the 108 bytes of AF_UNIX
    tmp = Path(tempfile.mkdtemp(prefix="k9-", dir="/tmp"))
    for name in ("a", "b", "c"):
        (tmp_path / f"{name}.dxf").write_bytes((SAMPLES / "laptop.dxf").read_bytes())
    cfg = tmp_path / "production.yaml"
    cfg.write_text("inputs: ['*.dxf']\noutput: out\nexecutor: {kind: process, workers: 1}\n"
                   + QUICK)
    env = {**os.environ, "TMPDIR": str(tmp)}
    run = [sys.executable, "-m", "fixturegen", "run", str(cfg), "-q"]
    log = (tmp_path / "log").open("w")
    proc = subprocess.Popen(run, env=env, stdout=log, stderr=log)
    for _ in range(600):  # until the workers run (their folders exist)
        if list(tmp.glob("fixturegen-mp-*")) and list(tmp.glob("fixturegen-run-*/part-*")):
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(1.0)  # the workers and the forkserver follow their parent
    assert not list(tmp.glob("pymp-*"))
    left = sorted(p.name for p in tmp.iterdir())
    assert left and all(n.startswith("fixturegen-") and f"-{proc.pid}-" in n for n in left)
    cfg.write_text("inputs: [a.dxf]\noutput: out2\nexecutor: {kind: process, workers: 1}\n"
                   + FAST + QUICK)
    subprocess.run(run, env=env, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    assert not list(tmp.iterdir()), sorted(p.name for p in tmp.iterdir())
    tmp.rmdir()


def test_a_run_under_a_long_tmpdir_starts_its_workers(tmp_path):
    """A $TMPDIR too long for a socket path (AF_UNIX: 108 bytes) was 'internal
    error: OSError: AF_UNIX path too long': the forkserver's socket now goes
    to a short temporary folder, and nothing of it is left behind."""
    import subprocess
    import sys

    long_tmp = tmp_path / ("t" * 60) / ("m" * 60)
    long_tmp.mkdir(parents=True)
    (tmp_path / "a.dxf").write_bytes((SAMPLES / "laptop.dxf").read_bytes())
    cfg = tmp_path / "production.yaml"
    cfg.write_text("inputs: [a.dxf]\noutput: out\nexecutor: {kind: process, workers: 1}\n"
                   + FAST + QUICK + "plate: {position_zone_required: 0, fit_play: 0}\n")
    env = {**os.environ, "TMPDIR": str(long_tmp)}
    done = subprocess.run([sys.executable, "-m", "fixturegen", "run", str(cfg), "-q"], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode in (0, 1), done.stderr
    assert "internal error" not in done.stderr
    assert (tmp_path / "out" / "a.result.json").is_file()
    assert not list(long_tmp.glob("pymp-*")) and not list(long_tmp.glob("fixturegen-mp-*"))

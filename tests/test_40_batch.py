"""Production runs: statuses per part, complete outputs, isolation of crashing
and hanging parts, and the same result.json from every executor."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import time
from pathlib import Path

import ezdxf
import pytest
from common import BAD_FILES, SAMPLE_FILES, SAMPLES, run_config_text

from fixturegen.batch import TIMING_FIELDS, Job, Outcome, run_batch, run_part, strip_timing
from fixturegen.config import parse_config

GOOD = [p.name for p in SAMPLE_FILES]
BAD = [p.name for p in BAD_FILES]
QUICK = "report: {summary_pdf: false}\n"


def config(tmp_path: Path, inputs, extra: str = "", name: str = "production.yaml"):
    text = run_config_text(inputs, extra)
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return parse_config(text, name=str(path), base_dir=tmp_path, path=path)


def parse_output(path: Path) -> None:
    """Raise unless the file is a complete output of its kind."""
    if path.suffix == ".json":
        json.loads(path.read_text(encoding="utf-8"))
    elif path.suffix == ".dxf":
        ezdxf.readfile(path)
    elif path.suffix == ".pdf":
        data = path.read_bytes()
        assert data.startswith(b"%PDF") and b"%%EOF" in data[-1024:], path
    elif path.suffix == ".csv":
        list(csv.reader(path.open(encoding="utf-8")))


@pytest.fixture(scope="module")
def mixed_run(tmp_path_factory):
    """One process-executor run over samples/ and samples/bad/."""
    tmp = tmp_path_factory.mktemp("mixed")
    cfg = config(tmp, [SAMPLES / "*.dxf", SAMPLES / "bad" / "*.dxf"],
                 "executor: {kind: process, workers: 2}\n")
    report = run_batch(cfg, quiet=True)
    return cfg, report


def test_statuses_per_part(mixed_run):
    cfg, report = mixed_run
    status = {Path(r.source).name: r.status for r in report.rows}
    assert status == {**{n: "ok" for n in GOOD}, **{n: "failed" for n in BAD}}
    assert report.exit_status == 1
    for r in report.rows:
        if r.status == "failed":
            assert r.error and "\n" not in r.error and r.error_kind == "import", r
            assert r.result is None and r.quality is None
        else:
            assert r.error is None and r.quality > 0 and r.links >= 1


def test_good_parts_have_complete_outputs(mixed_run):
    cfg, report = mixed_run
    out = cfg.output
    for name in GOOD:
        stem = name[:-4]
        for suffix in (".result.json", ".fixture.dxf", ".report.pdf"):
            parse_output(out / f"{stem}{suffix}")
        doc = json.loads((out / f"{stem}.result.json").read_text())
        assert doc["schema"] == "fixturegen.result/1" and doc["force_closure"] is True
        assert len(doc["input_sha256"]) == 64 and len(doc["config_hash"]) == 64
    for name in BAD:
        assert not list(out.glob(f"{name[:-4]}.*"))
    assert not list(out.glob(".*.tmp"))


def test_summary_files(mixed_run):
    cfg, report = mixed_run
    out = cfg.output
    doc = json.loads((out / "summary.json").read_text())
    assert doc["schema"] == "fixturegen.summary/1"
    sources = [p["source"] for p in doc["parts"]]
    assert sources == sorted(sources, key=str.lower)  # deterministic order
    for p in doc["parts"]:
        assert {"source", "status", "result", "quality", "seconds", "error", "links",
                "quality_initial"} <= set(p)
        if p["status"] == "ok":
            assert (out / p["result"]).is_file()
    rows = list(csv.DictReader((out / "summary.csv").open(encoding="utf-8")))
    assert list(rows[0]) == ["source", "status", "links", "quality_initial", "quality",
                             "seconds", "error", "clamp", "preload", "part", "warnings",
                             "buildable", "hole_zone", "set_force", "grid_q1"]
    assert [r["source"] for r in rows] == sources
    assert [r["status"] for r in rows] == [p["status"] for p in doc["parts"]]
    parse_output(out / "summary.pdf")


def test_the_record_is_its_own_field_of_the_outcome(tmp_path):
    """The record (the json report's file, with the resume keys) travels apart
    from the other files and is written last; a run without it has none."""
    from fixturegen.batch.jobs import plan, read_drawing
    from fixturegen.plugins import BUILTIN_SUFFIXES, RECORD

    job = plan(config(tmp_path, [SAMPLES / "laptop.dxf"], QUICK))[0]
    out = run_part(dataclasses.replace(job, data=read_drawing(job.path)))
    name, content = out.record
    assert name == "laptop" + BUILTIN_SUFFIXES[RECORD] == "laptop.result.json"
    assert json.loads(content)["config_hash"] == job.config_hash
    assert name not in dict(out.files) and out.outputs == (*out.files, out.record)
    job = plan(config(tmp_path, [SAMPLES / "laptop.dxf"], "report: {formats: [holes]}\n",
                      name="holes.yaml"))[0]
    out = run_part(dataclasses.replace(job, data=read_drawing(job.path)))
    assert out.ok and out.record is None
    assert [n for n, _ in out.outputs] == ["laptop.holes.csv"]


# ---------------------------------------------------------------- isolation

def crashing_or_hanging(job: Job) -> Outcome:
    """A per-part function that misbehaves for some drawings (used in workers)."""
    stem = Path(job.path).stem
    if stem == "pliers":
        os._exit(3)
    if stem == "scissors":
        import ctypes

        ctypes.string_at(0)  # segfault
    if stem == "truck":
        time.sleep(600)
    return run_part(job)


def test_crash_and_hang_are_isolated(tmp_path):
    names = ["laptop.dxf", "pliers.dxf", "scissors.dxf", "stapler.dxf", "truck.dxf"]
    cfg = config(tmp_path, [SAMPLES / n for n in names],
                 QUICK + "executor: {kind: process, workers: 2}\ntimeout: 15\n")
    report = run_batch(cfg, quiet=True, work=crashing_or_hanging)  # 15 s: 10x a real part
    by = {Path(r.source).name: r for r in report.rows}
    assert by["laptop.dxf"].status == by["stapler.dxf"].status == "ok"
    assert by["pliers.dxf"].error_kind == "crash" and "exit code 3" in by["pliers.dxf"].error
    assert by["scissors.dxf"].error_kind == "crash" and "SIGSEGV" in by["scissors.dxf"].error
    assert by["truck.dxf"].error_kind == "timeout" and "timed out after 15 s" in \
        by["truck.dxf"].error
    assert report.exit_status == 1
    assert (cfg.output / "stapler.result.json").is_file()


def test_serial_timeout(tmp_path):
    cfg = config(tmp_path, [SAMPLES / "truck.dxf", SAMPLES / "laptop.dxf"],
                 QUICK + "executor: serial\ntimeout: 12\n")
    report = run_batch(cfg, quiet=True, work=lambda job: crashing_or_hanging(job))
    assert [r.status for r in report.rows] == ["ok", "failed"]
    assert report.rows[1].error_kind == "timeout"


# ---------------------------------------------------------------- executors agree

def result_docs(out: Path) -> dict[str, dict]:
    return {p.name: strip_timing(json.loads(p.read_text())) for p in out.glob("*.result.json")}


def test_executors_give_identical_results(tmp_path):
    from dask.distributed import LocalCluster

    names = ["caliper_holes.dxf", "chain5.dxf", "pliers.dxf", "laptop.dxf"]
    inputs = []
    (tmp_path / "in").mkdir()
    for src in [SAMPLES / n for n in names] + [SAMPLES / "bad" / "cycle.dxf"]:
        inputs.append(tmp_path / "in" / src.name)  # the same bytes for every executor
        inputs[-1].write_bytes(src.read_bytes())
    docs, summaries = {}, {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        executors = {"serial": "executor: serial\n",
                     "process": "executor: {kind: process, workers: 2}\n",
                     "dask": f"executor: {{kind: dask, address: '{cluster.scheduler_address}'}}\n"}
        for kind, extra in executors.items():
            d = tmp_path / kind
            d.mkdir()
            report = run_batch(config(d, inputs, QUICK + extra), quiet=True)
            assert report.exit_status == 1
            docs[kind] = result_docs(d / "out")
            summaries[kind] = strip_timing(json.loads((d / "out" / "summary.json").read_text()))
    assert len(docs["serial"]) == 4
    assert docs["process"] == docs["serial"]
    assert docs["dask"] == docs["serial"]
    assert summaries["process"] == summaries["serial"] == summaries["dask"]


def test_strip_timing_removes_only_timing():
    doc = {"search": {"seconds": 1.0, "seed": 0}, "part_seconds": 2.0, "seconds": 3.0,
           "parts": [{"seconds": 1, "source": "a"}], "quality": {"seconds": 5},
           "links": [{"seconds": 4}]}
    assert strip_timing(doc) == {"search": {"seed": 0}, "parts": [{"source": "a"}],
                                 "quality": {"seconds": 5}, "links": [{"seconds": 4}]}
    assert ("search", "seconds") in TIMING_FIELDS


# ---------------------------------------------------------------- the executor protocol

def test_every_executor_kind_of_the_config_is_a_registered_executor(tmp_path):
    """The kinds are written once (``KINDS``): the registry, the schema and the
    CLI's ``--executor`` all take them from there."""
    from typing import get_args

    from fixturegen.batch import EXECUTORS
    from fixturegen.batch.executors import KINDS
    from fixturegen.cli import _parser
    from fixturegen.config.schema import Executor

    assert tuple(EXECUTORS) == tuple(KINDS) == ("serial", "process", "dask")
    assert all(EXECUTORS[kind].__name__ == f"run_{kind}" for kind in KINDS)
    assert get_args(Executor.model_fields["kind"].annotation) == tuple(KINDS)
    run = _parser()._subparsers._group_actions[0].choices["run"]
    assert next(a for a in run._actions if a.dest == "executor").choices == tuple(KINDS)
    for kind in EXECUTORS:
        assert config(tmp_path, [SAMPLES / "laptop.dxf"], f"executor: {kind}\n"
                      ).executor.kind == kind


def test_the_driver_runs_any_registered_executor(tmp_path, monkeypatch):
    """An executor is one function in the registry: a new one (here: the parts in
    reverse order, in this process) gets the same jobs, resources and ``done``,
    and the rows still come out in input order with their outputs written."""
    from fixturegen.batch import EXECUTORS

    seen = {}

    def backwards(jobs, work, timeout, done, resources):
        seen.update(resources=resources, timeout=timeout, stems=[j.stem for j in jobs])
        for job in reversed(jobs):
            done(work(dataclasses.replace(job, data=Path(job.path).read_bytes())))

    monkeypatch.setitem(EXECUTORS, "backwards", backwards)
    names = ["laptop.dxf", "truck.dxf", "bad/cycle.dxf"]
    cfg = config(tmp_path, [SAMPLES / n for n in names],
                 QUICK + "timeout: 30\nexecutor: {kind: process, memory_mb: 512}\n")
    report = run_batch(cfg, quiet=True, executor="backwards", workers=3)
    assert seen["stems"] == ["cycle", "laptop", "truck"] and seen["timeout"] == 30
    assert seen["resources"].workers == 3 and seen["resources"].memory_mb == 512
    assert [Path(r.source).stem for r in report.rows] == seen["stems"]
    assert [r.status for r in report.rows] == ["failed", "ok", "ok"]
    assert (cfg.output / "truck.result.json").is_file()
    assert not (cfg.output / "cycle.result.json").exists()


def test_run_batch_reports_and_the_cli_prints_the_final_line(tmp_path):
    import io
    import subprocess
    import sys

    cfg = config(tmp_path, [SAMPLES / "laptop.dxf"], QUICK + "executor: serial\n")
    stream = io.StringIO()
    report = run_batch(cfg, stream=stream)
    assert stream.getvalue().startswith("[1/1] ok     ") and "laptop.dxf  Q1 " in stream.getvalue()
    assert "summary:" not in stream.getvalue()  # the caller prints the end of the run
    line = report.final_line()
    n_att = len(report.attention)  # laptop.dxf warns of a hole tolerance below the minimum
    assert line.startswith(f"1 part: {1 - n_att} ok, {n_att} need attention, 0 failed in ") \
        and line.endswith(f"summary: {cfg.output / 'summary.html'}")
    r = subprocess.run([sys.executable, "-m", "fixturegen", "run", str(cfg.path)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines()[-1].startswith(f"1 part: {1 - n_att} ok, {n_att} need "
                                                "attention, 0 failed in ")
    assert r.stderr.splitlines()[-1].endswith("summary.html")
    quiet = subprocess.run([sys.executable, "-m", "fixturegen", "run", "-q", str(cfg.path)],
                           capture_output=True, text=True, timeout=120)
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout == ""


def test_a_sheet_part_name_taken_by_another_input_is_a_config_error(tmp_path):
    # sheet.dxf read with parts: each writes sheet-1.*, sheet-2.*: a drawing
    # called sheet-1.dxf beside it would silently overwrite (or be overwritten)
    from fixturegen.batch import plan
    from fixturegen.errors import ConfigError

    (tmp_path / "in").mkdir()
    for name in ("sheet.dxf", "sheet-1.dxf", "other.dxf"):
        (tmp_path / "in" / name).write_bytes((SAMPLES / "pliers.dxf").read_bytes())
    def cfg(extra: str):
        text = 'inputs: ["in/*.dxf"]\noutput: out\n' + extra
        return parse_config(text, name="p.yaml", base_dir=tmp_path, path=tmp_path / "p.yaml")

    each = 'overrides:\n  - match: "sheet.dxf"\n    parts: each\n'
    with pytest.raises(ConfigError, match=r"sheet\.dxf \(parts: each\) and .*sheet-1\.dxf"):
        plan(cfg(each))
    # without the sheet, or with every input a sheet (sheet-1-1.*), nothing clashes
    assert len(plan(cfg(""))) == 3
    assert len(plan(cfg("parts: each\n"))) == 3

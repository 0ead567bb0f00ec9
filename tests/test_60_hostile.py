"""Hostile and careless input: bounded memory and time, nothing written outside
the output folder, a batch that always ends with its summary.

One test (or one parametrized family) per class of input; each asserts what the
user sees: the exit status, the one line, the files left behind.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from ezdxf.math import ConstructionEllipse

from fixturegen import limits
from fixturegen.batch import Outcome, run_batch, run_part
from fixturegen.cli import main
from fixturegen.config import parse_config
from fixturegen.errors import ConfigError, ImportFailure
from fixturegen.importers import ImportSettings, load_part
from fixturegen.importers._entities import MAX_TURN, _ellipse_pieces
from fixturegen.mechanics import fc_certificate

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"
FAST = "solver: {candidates: 300, restarts: 1, starts: 4, kicks: 0, tolerances: false}\n"
QUICK = "report: {summary_pdf: false}\n"


def cli(capsys, *args: str) -> tuple[int, str, str]:
    status = main([str(a) for a in args])
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err
    return status, cap.out, cap.err


def write_config(tmp_path: Path, text: str, name: str = "production.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------- 1 resources

@pytest.mark.parametrize("ratio", [0.5, 1e-3, 1e-5, 1e-6])
def test_thin_ellipse_costs_few_samples_and_stays_accurate(ratio):
    ce = ConstructionEllipse(center=(0, 0, 0), major_axis=(50, 0, 0), ratio=ratio)
    rel = 1e-5
    curve, full = _ellipse_pieces(ce, rel, 1.0)
    assert full and curve is not None
    pts, tan = curve.points, curve.tangents
    assert len(pts) < 5000  # was ~1/ratio
    # tangent turn between neighbours stays within the sampler's promise, except
    # across a tip narrower than the coordinates resolve (a corner in all but name)
    cos = np.clip(np.einsum("ij,ij->i", tan[:-1], tan[1:]), -1, 1)
    resolved = np.hypot(*np.diff(pts, axis=0).T) > 1e-9 * 50
    assert np.arccos(cos)[resolved].max() <= MAX_TURN * 1.01
    # every sample lies on the ellipse; mid-parameter chord error within rel * size
    a, b = 50.0, 50.0 * ratio
    assert np.allclose((pts[:, 0] / a) ** 2 + (pts[:, 1] / b) ** 2, 1.0, atol=1e-6)
    t = np.arctan2(pts[:, 1] / b, pts[:, 0] / a)
    t = np.unwrap(t)
    tm = 0.5 * (t[:-1] + t[1:])
    mid = np.column_stack([a * np.cos(tm), b * np.sin(tm)])
    chord = pts[1:] - pts[:-1]
    off = mid - pts[:-1]
    cl = np.hypot(*chord.T)
    dev = np.abs(chord[:, 0] * off[:, 1] - chord[:, 1] * off[:, 0]) / np.where(cl > 0, cl, 1)
    assert dev.max() <= rel * 2 * a * 1.01


def test_certificate_memory_follows_m_not_n():
    """A rank-deficient wrench set of 20,000 rows: the certificate needs no N x N matrix."""
    rng = np.random.default_rng(1)
    W = rng.normal(size=(20000, 5))
    W[:, 4] = 0.0  # never reached: rank 4 < 5
    tracemalloc.start()
    try:
        cert = fc_certificate(W)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert cert is not None and cert.rank == 4
    assert abs(abs(cert.direction[4]) - 1.0) < 1e-9  # the unreached coordinate
    assert peak < 50e6, f"{peak / 1e6:.0f} MB"  # a 20000^2 U would be 3.2 GB


def test_certificate_with_fewer_wrenches_than_dimensions():
    W = np.eye(5)[:3]
    cert = fc_certificate(W)
    assert cert is not None and cert.rank == 3
    assert np.allclose(W @ cert.direction, 0.0, atol=1e-12)


def _minsert_drawing(path: Path, rows: int, cols: int) -> Path:
    doc = ezdxf.new("R2010")
    blk = doc.blocks.new("CELL")
    blk.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    msp = doc.modelspace()
    doc.layers.add("LINK-1")
    ref = msp.add_blockref("CELL", (0, 0), dxfattribs={"layer": "LINK-1"})
    ref.grid(size=(rows, cols), spacing=(2, 2))
    doc.saveas(path)
    return path


def test_minsert_beyond_the_entity_limit_is_refused_at_once(tmp_path, capsys):
    dxf = _minsert_drawing(tmp_path / "grid.dxf", 3000, 3000)
    t0 = time.perf_counter()
    status, _, err = cli(capsys, "check", dxf)
    assert time.perf_counter() - t0 < 60  # 9 million entities expanded would take hours
    assert status == 1
    assert len(err.strip().splitlines()) == 1
    assert "grid.dxf" in err and "entities" in err and f"{limits.MAX_ENTITIES:,}" in err


def test_entity_limit_counts_expanded_blocks(tmp_path, monkeypatch):
    dxf = _minsert_drawing(tmp_path / "grid.dxf", 10, 10)
    monkeypatch.setattr(limits, "MAX_ENTITIES", 50)
    with pytest.raises(ImportFailure, match="more than 50 entities"):
        load_part(dxf, ImportSettings())


def test_spline_sample_limit(tmp_path, monkeypatch):
    doc = ezdxf.new("R2010")
    doc.layers.add("LINK-1")
    doc.modelspace().add_spline_control_frame(
        [(0, 0), (10, 5), (20, -5), (30, 5), (40, 0), (20, -30), (0, 0)],
        dxfattribs={"layer": "LINK-1"})
    doc.saveas(tmp_path / "s.dxf")
    monkeypatch.setattr(limits, "MAX_CURVE_SAMPLES", 20)
    with pytest.raises(ImportFailure, match="more than 20 samples"):
        load_part(tmp_path / "s.dxf", ImportSettings())


def test_solve_and_check_give_up_after_the_time_limit(tmp_path, capsys):
    status, _, err = cli(capsys, "solve", SAMPLES / "chain5.dxf", "--out", tmp_path,
                         "--timeout", "0.2")
    assert status == 1  # the limit's own message says it fired
    assert err.strip() == f"{SAMPLES / 'chain5.dxf'}: timed out after 0.2 s"
    assert not list(tmp_path.iterdir())
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--timeout", "0")
    assert status == 2 and "--timeout" in err


# ---------------------------------------------------------------- 2 memory

def _hog(job):
    if "pliers" in job.source:
        np.ones(2 ** 31 // 8)  # 2 GB
    return Outcome(index=job.index, ok=True, seconds=0.0, links=2, quality=0.1,
                   quality_initial=0.1)


def test_a_part_over_the_memory_limit_fails_and_the_run_goes_on(tmp_path):
    cfg = parse_config(
        f"inputs: [{SAMPLES}/pliers.dxf, {SAMPLES}/scissors.dxf]\noutput: out\n"
        "report: {formats: [json], summary_pdf: false}\n"
        "executor: {kind: process, workers: 1, memory_mb: 600}\n",
        name="p.yaml", base_dir=tmp_path)
    report = run_batch(cfg, quiet=True, work=_hog)
    rows = {Path(r.source).name: r for r in report.rows}
    assert rows["scissors.dxf"].status == "ok"
    assert rows["pliers.dxf"].status == "failed"
    assert rows["pliers.dxf"].error_kind == "memory"
    assert "600 MB" in rows["pliers.dxf"].error


def test_memory_limit_validation(tmp_path):
    with pytest.raises(ConfigError, match="executor.memory_mb"):
        parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\nexecutor: {{memory_mb: 10}}\n",
                     base_dir=tmp_path)


# ---------------------------------------------------------------- 3 YAML aliases

BOMB = """a: &a ["x","x","x","x","x","x","x","x","x"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
inputs: [*g]
"""


@pytest.mark.parametrize("text,what", [
    (BOMB, "aliases expand"),
    ("a: &a [*a]\ninputs: *a\n", "recursive alias"),
    ("a: &a {b: *a}\n", "recursive alias"),
])
def test_alias_bombs_are_refused_in_milliseconds(tmp_path, capsys, text, what):
    path = write_config(tmp_path, text)
    t0 = time.perf_counter()
    status, _, err = cli(capsys, "run", path)
    assert time.perf_counter() - t0 < 30  # an expanded bomb would not end at all
    assert status == 2 and what in err and len(err.strip().splitlines()) == 1
    assert err.startswith(f"{path}:")


def test_small_aliases_still_work(tmp_path):
    cfg = parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\n"
                       "solver: {reachable: [&pts [[0, 0], [500, 0], [500, 500]]]}\n"
                       "overrides: [{match: '*', solver: {keepouts: [*pts]}}]\n",
                       base_dir=tmp_path)
    assert cfg.settings_for(SAMPLES / "pliers.dxf").solve_options.keepouts


# ---------------------------------------------------------------- 15 YAML floats

@pytest.mark.parametrize("text,value", [
    ("1e-05", 1e-05), ("1E-5", 1e-5), ("2e-3", 2e-3), ("+1.5e-2", 1.5e-2), (".5e-2", 0.5e-2),
    ("0.001", 0.001), ("5.e-3", 5e-3), ("3E-2", 0.03), (".05", 0.05),
])
def test_every_float_form_is_a_number(tmp_path, text, value):
    cfg = parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\nflatten_rel: {text}\n"
                       f"solver: {{spacing: {text}}}\n", base_dir=tmp_path)
    s = cfg.settings_for(SAMPLES / "pliers.dxf")
    assert s.import_settings.flatten_rel == value and s.solve_options.spacing == value


def test_strings_and_ints_keep_their_types(tmp_path):
    with pytest.raises(ConfigError, match="expected a string"):
        parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\nlayers: {{links: 1e5}}\n",
                     base_dir=tmp_path)
    cfg = parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\nsolver: {{seed: 12}}\n"
                       "naming: 1e5x\n", base_dir=tmp_path)
    assert cfg.settings_for(SAMPLES / "pliers.dxf").solve_options.seed == 12
    assert cfg.naming == "1e5x"


# ---------------------------------------------------------------- 4, 5 inputs

@pytest.mark.skipif(os.geteuid() == 0, reason="root reads unreadable files")
def test_unreadable_input_is_one_failed_part(tmp_path):
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "a.dxf")
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "b.dxf")
    (tmp_path / "a.dxf").chmod(0)
    try:
        cfg = parse_config("inputs: ['*.dxf']\n" + FAST + QUICK, base_dir=tmp_path)
        report = run_batch(cfg, quiet=True, executor="serial")
    finally:
        (tmp_path / "a.dxf").chmod(0o644)
    rows = {r.source: r for r in report.rows}
    assert rows["b.dxf"].status == "ok"
    assert rows["a.dxf"].status == "failed" and rows["a.dxf"].error_kind == "input"
    assert "cannot read" in rows["a.dxf"].error
    assert (tmp_path / "out" / "summary.json").is_file()


def _vanish_then_fail(job):
    return run_part(job)


def test_vanished_input_is_one_failed_part(tmp_path):
    for n in ("a", "b"):
        shutil.copy(SAMPLES / "pliers.dxf", tmp_path / f"{n}.dxf")
    cfg = parse_config("inputs: ['*.dxf']\n" + FAST + QUICK, base_dir=tmp_path)
    (tmp_path / "a.dxf").unlink()  # gone between planning and running
    report = run_batch(cfg, quiet=True, executor="process", workers=1)
    rows = {r.source: r for r in report.rows}
    assert rows["a.dxf"].status == "failed" and rows["a.dxf"].error_kind == "input"
    assert rows["b.dxf"].status == "ok"
    doc = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    assert doc["counts"] == {"parts": 2, "ok": 1, "attention": doc["counts"]["attention"],
                             "failed": 1}


@pytest.mark.skipif(sys.platform != "linux", reason="needs a byte-named file system")
def test_non_utf8_file_names_work_everywhere(tmp_path):
    bad = os.fsdecode(b"caf\xe9")  # latin-1 'café': not UTF-8
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / f"{bad}.dxf")
    shutil.copy(SAMPLES / "bad" / "no_links.dxf", tmp_path / f"{bad}-broken.dxf")
    cfg = parse_config("inputs: ['*.dxf']\n" + FAST + "report: {thumbnails: false}\n",
                       base_dir=tmp_path)
    report = run_batch(cfg, quiet=True, executor="serial")
    assert [r.status for r in report.rows] == ["failed", "ok"]
    out = tmp_path / "out"
    doc = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert [p["source"] for p in doc["parts"]] == ["caf\\xe9-broken.dxf", "caf\\xe9.dxf"]
    assert "caf\\xe9" in (out / "summary.csv").read_text(encoding="utf-8")
    assert (out / "summary.pdf").read_bytes().startswith(b"%PDF")
    # the part's own outputs keep the real (byte) name
    assert (out / f"{bad}.result.json").is_file()
    result = json.loads((out / f"{bad}.result.json").read_bytes())
    assert "caf" in json.dumps(result)


# ---------------------------------------------------------------- 6 timeout

@pytest.mark.parametrize("text,expect", [(".inf", None), ("null", None), ("30", 30.0)])
def test_timeout_infinite_means_no_limit(tmp_path, text, expect):
    cfg = parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\ntimeout: {text}\n", base_dir=tmp_path)
    assert cfg.timeout == expect


@pytest.mark.parametrize("text", ["1e30", ".nan", "-.inf", "0"])
def test_timeout_out_of_range(tmp_path, text):
    with pytest.raises(ConfigError, match="timeout"):
        parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\ntimeout: {text}\n", base_dir=tmp_path)


@pytest.mark.parametrize("executor", ["serial", "process"])
def test_infinite_timeout_runs(tmp_path, executor):
    cfg = parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\ntimeout: .inf\n" + FAST + QUICK,
                       base_dir=tmp_path)
    report = run_batch(cfg, quiet=True, executor=executor, workers=1)
    assert [r.status for r in report.rows] == ["ok"]


# ---------------------------------------------------------------- 7 stale outputs

def test_a_part_that_now_fails_keeps_no_old_outputs(tmp_path):
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    cfg = parse_config("inputs: [p.dxf]\n" + FAST + QUICK, base_dir=tmp_path)
    assert run_batch(cfg, quiet=True, executor="serial").rows[0].status == "ok"
    out = tmp_path / "out"
    assert (out / "p.result.json").is_file() and (out / "p.fixture.dxf").is_file()
    shutil.copy(SAMPLES / "bad" / "no_links.dxf", tmp_path / "p.dxf")
    (out / "p.notes.txt").write_text("mine", encoding="utf-8")  # not ours: kept
    report = run_batch(cfg, quiet=True, executor="serial")
    assert report.rows[0].status == "failed"
    assert sorted(p.name for p in out.iterdir()) == [
        "p.notes.txt", "summary.csv", "summary.html", "summary.json"]


# ---------------------------------------------------------------- 8 scratch

def _scratch_and_hang(job):
    from fixturegen.batch import part_scratch

    with part_scratch(job) as scratch:
        (scratch / "copy.dxf").write_bytes(job.data or b"")
        (Path(job.path).parent / "scratch.txt").write_text(str(scratch), encoding="utf-8")
        time.sleep(600)
    raise AssertionError("not reached")


def test_scratch_of_a_killed_part_is_removed(tmp_path):
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    cfg = parse_config("inputs: [p.dxf]\ntimeout: 10\n" + QUICK, base_dir=tmp_path)
    report = run_batch(cfg, quiet=True, executor="process", workers=1, work=_scratch_and_hang)
    assert report.rows[0].error_kind == "timeout"
    scratch = Path((tmp_path / "scratch.txt").read_text(encoding="utf-8"))
    assert scratch.name and not scratch.exists()
    assert not scratch.parent.exists()  # the run's scratch root too


def test_run_part_uses_the_run_scratch(tmp_path, monkeypatch):
    """The real pipeline writes its copies under the scratch the parent owns."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    cfg = parse_config("inputs: [p.dxf]\n" + FAST + QUICK, base_dir=tmp_path)
    seen = []

    def spy(job):
        seen.append(job.scratch)
        return run_part(job)

    assert run_batch(cfg, quiet=True, executor="serial", work=spy).rows[0].status == "ok"
    assert seen[0] and Path(seen[0]).is_relative_to(tmp_path / "tmp")
    assert list((tmp_path / "tmp").iterdir()) == []


# ---------------------------------------------------------------- 9 lock

def test_second_run_on_one_output_is_refused(tmp_path, capsys):
    from fixturegen.batch import output_lock

    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    path = write_config(tmp_path, "inputs: [p.dxf]\n" + FAST + QUICK)
    (tmp_path / "out").mkdir()
    keep = tmp_path / "out" / ".p.result.json.abc.tmp"  # the first run's temporary file
    keep.write_text("{", encoding="utf-8")
    with output_lock(tmp_path / "out"):
        status, _, err = cli(capsys, "run", path)
    assert status == 2 and "in use by another run" in err and "out" in err
    assert keep.exists()  # the sweep did not touch the other run's files
    status, _, err = cli(capsys, "run", path, "--executor", "serial")
    assert status == 0 and not keep.exists()


# ---------------------------------------------------------------- 10 naming

@pytest.mark.parametrize("naming", [
    "../../x-{stem}", "/tmp/elsewhere-{stem}", "a/{stem}", "a\\\\{stem}", "..", ".", "",
    "{stem.__class__}", "{stem[0]}", "{parent}",
])
def test_naming_must_make_a_plain_file_name(tmp_path, capsys, naming):
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    # a drawing at the root of a folder named like the config: {parent} is a plain name,
    # so "{parent}" is refused only when the parent is empty (not the case here)
    path = write_config(tmp_path, f"inputs: [p.dxf]\nnaming: {json.dumps(naming)}\n"
                        + FAST + QUICK)
    status, _, err = cli(capsys, "run", path)
    if naming == "{parent}":
        assert status == 0
        return
    assert status == 2 and "naming" in err, err
    assert not (tmp_path / "out").exists() or not any(
        p.suffix == ".json" and p.name != "summary.json" for p in (tmp_path / "out").iterdir())
    assert not list(tmp_path.parent.glob("x-*")) and not list(Path("/tmp").glob("elsewhere-*"))


# ---------------------------------------------------------------- 11 output above inputs

@pytest.mark.parametrize("output", [".", ".."])
def test_output_above_the_inputs_drops_nothing(tmp_path, output):
    sub = tmp_path / "run"
    sub.mkdir()
    shutil.copy(SAMPLES / "pliers.dxf", sub / "pliers.dxf")
    (sub / "old.fixture.dxf").write_bytes(b"0\nEOF\n")  # an output of an earlier run
    cfg = parse_config(f"inputs: ['*.dxf']\noutput: '{output}'\n" + FAST + QUICK,
                       base_dir=sub)
    assert [p.name for p in cfg.inputs] == ["pliers.dxf"]
    report = run_batch(cfg, quiet=True, executor="serial")
    assert [r.status for r in report.rows] == ["ok"]


def test_an_input_that_is_an_output_is_an_error(tmp_path):
    (tmp_path / "out").mkdir()
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "out" / "p.fixture.dxf")
    with pytest.raises(ConfigError, match="output of this run"):
        parse_config("inputs: [out/p.fixture.dxf]\n", base_dir=tmp_path)


# ---------------------------------------------------------------- 12 environment

def test_output_is_a_file(tmp_path, capsys):
    (tmp_path / "out").write_text("x", encoding="utf-8")
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    path = write_config(tmp_path, "inputs: [p.dxf]\n" + FAST + QUICK)
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and "not a folder" in err and len(err.strip().splitlines()) == 1
    status, _, err = cli(capsys, "solve", tmp_path / "p.dxf", "--out", tmp_path / "out")
    assert status == 2 and "not a folder" in err
    status, _, err = cli(capsys, "init", tmp_path / "out")
    assert status == 2 and "not a folder" in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    path = write_config(tmp_path, "inputs: [p.dxf]\n" + FAST + QUICK)
    (tmp_path / "out").chmod(0o555)
    try:
        t0 = time.perf_counter()
        status, _, err = cli(capsys, "run", path)
        assert time.perf_counter() - t0 < 60  # a hang guard; that no part ran:
        assert status == 2 and "cannot write" in err and "[1/1]" not in err
        status, _, err = cli(capsys, "solve", tmp_path / "p.dxf", "--out", tmp_path / "out")
        assert status == 2 and "cannot write" in err
    finally:
        (tmp_path / "out").chmod(0o755)


@pytest.mark.parametrize("address", ["not an address", "tcp://", "tcp://host:port"])
def test_bad_dask_address_is_a_config_error(tmp_path, address):
    with pytest.raises(ConfigError, match="executor.address"):
        parse_config(f"inputs: [{SAMPLES}/pliers.dxf]\n"
                     f"executor: {{kind: dask, address: '{address}'}}\n", base_dir=tmp_path)


# ---------------------------------------------------------------- 13 numbers and shapes

@pytest.mark.parametrize("snippet,key", [
    ("solver: {reference_point: [.nan, 0]}", "solver.reference_point[0]"),
    ("solver: {reference_point: [0, .inf]}", "solver.reference_point[1]"),
    ("solver: {spacing: .inf}", "solver.spacing"),
    ("solver: {load: {force: [.nan, 1]}}", "solver.load.force[0]"),
    ("solver: {load: {moment: -.inf}}", "solver.load.moment"),
    ("solver: {keepouts: [[[0, 0], [1, 0], [.nan, 1]]]}", "solver.keepouts[0][2][0]"),
    ("solver: {reachable: [[[0, 0], [1, 1], [1, 0], [0, 1]]]}", "solver.reachable[0]"),
    ("solver: {reachable: [[[0, 0], [1, 1], [2, 2]]]}", "solver.reachable[0]"),
    ("solver: {keepouts: [[[0, 0], [1, 1], [1, 0], [0, 1]]]}", "solver.keepouts[0]"),
    ("solver: {allowed_links: []}", "solver.allowed_links"),
    ("join_tol: .inf", "join_tol"),
])
def test_non_finite_and_degenerate_values(tmp_path, capsys, snippet, key):
    path = write_config(tmp_path, f"inputs: [{SAMPLES}/pliers.dxf]\n{snippet}\n")
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and f": {key}: " in err, err


def test_allowed_links_beyond_the_part_is_a_clear_part_failure(tmp_path, capsys):
    path = write_config(tmp_path, f"inputs: [{SAMPLES}/pliers.dxf, {SAMPLES}/chain3.dxf]\n"
                        + FAST + QUICK +
                        "overrides: [{match: '*', solver: {allowed_links: [1, 3]}}]\n")
    status, _, err = cli(capsys, "run", path, "--executor", "serial")
    assert status == 1
    doc = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    rows = {Path(p["source"]).name: p for p in doc["parts"]}
    assert rows["pliers.dxf"]["status"] == "failed"
    assert rows["pliers.dxf"]["error_kind"] == "config"
    assert rows["pliers.dxf"]["error"] == ("solver.allowed_links: no link 3 (the part has "
                                           "2 links)")
    assert rows["chain3.dxf"]["status"] == "ok"


# ---------------------------------------------------------------- 16 DXF determinism

def test_annotated_dxf_is_byte_identical(tmp_path, capsys):
    for d in ("a", "b"):
        status, _, _ = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--out", tmp_path / d,
                           "--config", _fast(tmp_path))
        assert status == 0
        time.sleep(1.1 if d == "a" else 0)
    for suffix in (".fixture.dxf", ".plate.dxf"):
        a = (tmp_path / "a" / f"pliers{suffix}").read_bytes()
        b = (tmp_path / "b" / f"pliers{suffix}").read_bytes()
        assert a == b, suffix
    doc = ezdxf.readfile(tmp_path / "a" / "pliers.fixture.dxf")
    assert doc.header["$FINGERPRINTGUID"] == doc.header["$FINGERPRINTGUID"].upper()


def test_drawings_do_not_depend_on_the_hash_seed(tmp_path):
    """Set iteration order changes with PYTHONHASHSEED; the bytes must not."""
    import subprocess

    cfg = _fast(tmp_path)
    digests = []
    for seed in ("1", "4"):
        out = tmp_path / f"seed{seed}"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-m", "fixturegen", "solve", str(SAMPLES / "truck.dxf"),
                        "--out", str(out), "--config", str(cfg), "-q"], env=env, check=True)
        digests.append([(out / f"truck{s}").read_bytes() for s in (".fixture.dxf", ".plate.dxf")])
    assert digests[0] == digests[1]


def _fast(tmp_path: Path) -> Path:
    return write_config(tmp_path, "inputs: []\n" + FAST, name="fast.yaml")


# ---------------------------------------------------------------- 17 docs

def test_limits_page_lists_every_limit():
    text = (ROOT / "docs" / "limits.md").read_text(encoding="utf-8")
    for name in limits.__all__:
        value = getattr(limits, name)
        assert f"`{name}`" in text, name
        shown = f"{value:,}" if isinstance(value, int) else f"{value:g}"
        assert shown in text, (name, shown)
    for what in ("error_kind: memory", "timed out", "exit 2", "exit 1", "memory_mb"):
        assert what in text, what


def test_limits_are_finite_numbers():
    for name in limits.__all__:
        value = getattr(limits, name)
        assert isinstance(value, int | float) and math.isfinite(value) and value > 0


@pytest.mark.skipif(not Path("/sys/kernel").is_dir(), reason="needs Linux sysfs")
def test_unwritable_output_even_for_root(tmp_path, capsys):
    """sysfs refuses new files to everyone: the run stops before any part."""
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    path = write_config(tmp_path, "inputs: [p.dxf]\noutput: /sys/kernel\n" + FAST + QUICK)
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and err.startswith("/sys/kernel: cannot write into it")
    status, _, err = cli(capsys, "solve", tmp_path / "p.dxf", "--out", "/sys/kernel")
    assert status == 2 and "cannot write" in err


def _unwritable_output(job):
    name = "x" * 300 + ".result.json" if "pliers" in job.source else job.stem + ".result.json"
    return Outcome(index=job.index, ok=True, seconds=0.0, links=2, quality=0.1,
                   quality_initial=0.1, files=((name, b"{}"),))


def test_an_output_that_cannot_be_written_fails_its_part_only(tmp_path):
    cfg = parse_config(f"inputs: [{SAMPLES}/pliers.dxf, {SAMPLES}/scissors.dxf]\n"
                       "report: {formats: [json], summary_pdf: false}\n", base_dir=tmp_path)
    report = run_batch(cfg, quiet=True, executor="serial", work=_unwritable_output)
    rows = {Path(r.source).name: r for r in report.rows}
    assert rows["pliers.dxf"].error_kind == "output"
    assert rows["pliers.dxf"].error.startswith("cannot write xxx")
    assert rows["scissors.dxf"].status == "ok"
    assert (tmp_path / "out" / "summary.json").is_file()


def test_naming_too_long_for_the_file_system(tmp_path, capsys):
    path = write_config(tmp_path, f"inputs: [{SAMPLES}/pliers.dxf]\nnaming: '{{stem:>240}}'\n")
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and "naming" in err and "bytes" in err


def test_a_drawing_past_the_size_limit_is_refused_unread(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "MAX_DRAWING_BYTES", 10_000)
    shutil.copy(SAMPLES / "pliers.dxf", tmp_path / "p.dxf")
    assert (tmp_path / "p.dxf").stat().st_size > 10_000
    for cmd in ("check", "solve"):
        status, _, err = cli(capsys, cmd, tmp_path / "p.dxf")
        assert status == 1 and "more than 0.01 MB (limit MAX_DRAWING_BYTES)" in err, err
    cfg = parse_config("inputs: [p.dxf]\n" + QUICK, base_dir=tmp_path)
    report = run_batch(cfg, quiet=True, executor="serial")
    assert report.rows[0].error_kind == "import"
    assert "MAX_DRAWING_BYTES" in report.rows[0].error


def test_a_budget_longer_than_the_time_limit_is_refused_before_the_part_runs(tmp_path, capsys):
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--out", tmp_path,
                         "--budget", "1e9")
    assert status == 2 and "does not fit the time limit of 300 s" in err
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--out", tmp_path,
                         "--budget", "inf")
    assert status == 2 and "--budget" in err and len(err.strip().splitlines()) == 1
    cfg = write_config(tmp_path, f'inputs: ["{(SAMPLES / "pliers.dxf").as_posix()}"]\n'
                                 "output: out\ntimeout: 10\nsolver: {budget_s: 20}\n")
    status, _, err = cli(capsys, "run", cfg)
    assert status == 2 and "budget_s of 20 s" in err and "timeout of 10 s" in err
    assert not list(tmp_path.glob("*.json"))  # refused before the part ran


def test_a_tiny_spacing_is_refused_before_sampling(tmp_path, capsys):
    """A spacing of a micrometre would sample 630,798 candidates and run for a
    minute in compiled code a timeout cannot stop: refused in about a second."""
    path = write_config(tmp_path, "inputs: []\nsolver: {spacing: 0.001}\n", name="tiny.yaml")
    status, _, err = cli(capsys, "solve", SAMPLES / "chain3.dxf", "--config", path,
                         "--out", tmp_path)
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "candidate contacts" in err and "limit MAX_CANDIDATES" in err
    assert "chain3.dxf" in err
    assert not list(tmp_path.glob("chain3.*"))
    # the default sits far below the limit, and a part just over it is refused
    part = load_part(SAMPLES / "chain3.dxf")
    from fixturegen import SolveOptions, solve
    from fixturegen.errors import SolverError

    assert solve(part, SolveOptions(tolerances=False, restarts=2, starts=2, kicks=0,
                                    refine=False)).candidates < limits.MAX_CANDIDATES / 50
    with pytest.raises(SolverError, match="MAX_CANDIDATES"):
        solve(part, SolveOptions(candidates=2 * limits.MAX_CANDIDATES))


# ---------------------------------------------------------------- 18 coordinates

def _hinged_pair(path: Path, offset: float = 0.0, extra=None) -> Path:
    """Two overlapping bars joined by a hinge POINT, shifted by ``offset`` mm;
    ``extra(msp)`` adds entities."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    o = offset
    msp.add_lwpolyline([(o, o), (o + 12, o), (o + 12, o + 10), (o, o + 10)], close=True,
                       dxfattribs={"layer": "LINK-1"})
    msp.add_lwpolyline([(o + 8, o), (o + 30, o), (o + 30, o + 10), (o + 8, o + 10)],
                       close=True, dxfattribs={"layer": "LINK-2"})
    msp.add_circle((o + 20, o + 5), 2, dxfattribs={"layer": "LINK-2"})
    msp.add_point((o + 10, o + 5), dxfattribs={"layer": "HINGE"})
    if extra is not None:
        extra(msp)
    doc.saveas(path)
    return path


@pytest.mark.parametrize("offset", [1e9, 1e11])
def test_a_drawing_far_from_the_origin_imports_as_it_does_at_the_origin(tmp_path, offset):
    """Survey coordinates (1e9 mm): the shoelace on raw coordinates cancelled to
    noise and a plain rectangle 'crossed itself'."""
    near = load_part(_hinged_pair(tmp_path / "near.dxf"), ImportSettings())
    far = load_part(_hinged_pair(tmp_path / "far.dxf", offset), ImportSettings())
    for a, b in zip(near.links, far.links, strict=True):
        assert b.area == pytest.approx(a.area, rel=1e-6)
        assert np.allclose(b.centroid - offset, a.centroid, atol=1e-3)
        assert b.outer.signed_area() > 0 and all(h.signed_area() < 0 for h in b.holes)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_non_finite_entity_is_skipped_with_a_warning(tmp_path, bad):
    """A NaN LINE vanished without a word (NaN fails every length test); a NaN
    hinge POINT stopped the import with 'cannot import (ValueError: ...)'."""
    def extra(msp):
        msp.add_line((bad, 0), (1, 1), dxfattribs={"layer": "LINK-1"})
        msp.add_point((bad, 3), dxfattribs={"layer": "HINGE"})

    part = load_part(_hinged_pair(tmp_path / "nan.dxf", extra=extra), ImportSettings())
    assert len(part.links) == 2 and len(part.hinges) == 1
    text = " ".join(part.warnings)
    assert "LINE #" in text and "POINT #" in text and "not a finite number" in text


def test_an_import_that_fails_names_the_entity_it_could_not_read(tmp_path, capsys):
    def extra(msp):  # LINK-1 again, a bulge of inf: unreadable, so the hinge is in one link
        msp.add_lwpolyline([(500, 0, 0, 0, math.inf), (512, 0, 0, 0, 0), (512, 10, 0, 0, 0)],
                           format="xyseb", close=True, dxfattribs={"layer": "LINK-3"})
        msp.add_point((505, 5), dxfattribs={"layer": "HINGE"})
        msp.add_lwpolyline([(503, 0), (530, 0), (530, 10), (503, 10)], close=True,
                           dxfattribs={"layer": "LINK-4"})

    dxf = _hinged_pair(tmp_path / "bulge.dxf", extra=extra)
    status, _, err = cli(capsys, "check", dxf)
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "lies only in link LINK-4" in err
    assert "1 entity could not be read, first: LWPOLYLINE #" in err
    assert "on layer LINK-3" in err and "not a finite number" in err


def test_coordinates_past_the_limit_are_refused_by_name(tmp_path, capsys):
    """1e300 overflowed ('cannot import (OverflowError: ...)'); 1e17 lost every
    digit of the part and gave wrong areas and a false 'no force-closure'."""
    for offset in (1e17, 1e300):
        dxf = _hinged_pair(tmp_path / "huge.dxf", offset)
        status, _, err = cli(capsys, "check", dxf)
        assert status == 1 and len(err.strip().splitlines()) == 1
        assert "no closed outline" in err and "limit MAX_COORDINATE" in err, err


# ---------------------------------------------------------------- 19 config files

def test_a_config_that_never_ends_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "MAX_CONFIG_BYTES", 1000)
    path = write_config(tmp_path, "inputs: [a.dxf]\n" + "# padding\n" * 200)
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and "larger than 0.001 MB (limit MAX_CONFIG_BYTES)" in err
    if Path("/dev/zero").exists():  # read forever, growing, before the limit
        t0 = time.perf_counter()
        status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--config", "/dev/zero",
                             "--out", tmp_path)
        assert status == 2 and "MAX_CONFIG_BYTES" in err
        assert time.perf_counter() - t0 < 60  # a hang guard: /dev/zero never ends


@pytest.mark.parametrize("value", ["[" * 5000 + "]" * 5000, "{a: " * 3000 + "1" + "}" * 3000])
def test_deeply_nested_yaml_is_a_config_error(tmp_path, capsys, value):
    """It was 'internal error: RecursionError', exit 1."""
    path = write_config(tmp_path, f"inputs: [a.dxf]\nsolver: {value}\n")
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith(f"{path}:2: YAML: values nested more than "
                          f"{limits.MAX_YAML_DEPTH} levels deep")


@pytest.mark.parametrize("digits", ["9" * 5000, "0x" + "f" * 5000])
def test_an_integer_too_long_to_read_is_a_config_error(tmp_path, capsys, digits):
    """It was 'internal error: ValueError: Exceeds the limit (4300 digits)', exit 1
    (a hex one only when the settings were hashed)."""
    path = write_config(tmp_path, f"inputs: [{SAMPLES}/pliers.dxf]\n"
                                  f"solver: {{seed: {digits}}}\n")
    status, _, err = cli(capsys, "run", path)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith(f"{path}:2: YAML: an integer of ") and "is too long" in err
    # 5,002 hex characters are more than 4,300 decimal digits, not more characters
    assert f"(more than {sys.get_int_max_str_digits():,} decimal digits)" in err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes")
def test_a_named_pipe_or_a_folder_as_config_is_refused_at_once(tmp_path, capsys):
    """A named pipe nothing writes to blocked the run forever in open(); a
    folder was 'cannot read config ([Errno 21] ...)'."""
    import threading

    pipe = tmp_path / "run.yaml"
    os.mkfifo(pipe)
    got = []
    reader = threading.Thread(target=lambda: got.append(cli(capsys, "run", pipe)), daemon=True)
    reader.start()
    reader.join(10)
    blocked = reader.is_alive()
    if blocked:  # let the blocked open return (end of file), so the test ends
        os.close(os.open(pipe, os.O_WRONLY | os.O_NONBLOCK))
        reader.join(10)
    assert not blocked
    status, _, err = got[0]
    assert status == 2 and err.strip() == (f"{pipe}: a named pipe that nothing writes to, "
                                           "not a config file")
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--config", tmp_path)
    assert status == 2 and err.strip() == f"{tmp_path}: is a folder, not a config file"


def _solve_with_piped_config(drawing: str, config: bytes, out: Path):
    """``fixturegen solve`` with ``--config /dev/fd/N``, N a pipe holding ``config``."""
    r_fd, w_fd = os.pipe()
    os.write(w_fd, config)
    os.close(w_fd)
    try:
        return subprocess.run([sys.executable, "-m", "fixturegen", "solve",
                               str(SAMPLES / drawing), "--out", str(out),
                               "--config", f"/dev/fd/{r_fd}"],
                              pass_fds=(r_fd,), capture_output=True, text=True, timeout=120)
    finally:
        os.close(r_fd)


def test_a_config_from_a_pipe_is_read_once_and_wholly_applied(tmp_path):
    """``solve --config <(...)``: the config came through a pipe, which can be
    read only once; a second read for the timeout found it empty and refused
    it as a pipe nothing writes to."""
    r = _solve_with_piped_config("pliers.dxf", b"solver: {seed: 7, tolerances: false}\n",
                                 tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "pliers.result.json").read_text())
    assert doc["search"]["seed"] == 7
    # the config's timeout applies too
    r = _solve_with_piped_config("chain5.dxf", b"timeout: 1.0e-6\n", tmp_path)
    assert r.returncode == 1 and "timed out after 1e-06 s" in r.stderr, r.stderr


@pytest.mark.parametrize("where", ["reader", "entity"])
def test_a_timeout_inside_the_importer_is_not_taken_for_a_bad_drawing(monkeypatch, where):
    """The alarm of --timeout (or of a serial run's timeout) can ring anywhere:
    inside the DXF reader it was taken for a damaged file and the drawing read
    again with ezdxf.recover; inside an entity it was a skipped entity; either
    way the import went on past its time, or failed as an import error."""
    import fixturegen.importers._entities as entities
    import fixturegen.importers._read as read
    from fixturegen.errors import PartTimeout
    from fixturegen.importers import load_part

    def ring(*args, **kwargs):
        raise PartTimeout("timed out after 1 s")

    if where == "reader":
        monkeypatch.setattr(read.ezdxf, "readfile", ring)
    else:
        monkeypatch.setattr(entities.Reader, "_line", ring)
        monkeypatch.setattr(entities.Reader, "_lwpolyline", ring)
    with pytest.raises(PartTimeout, match="timed out after 1 s"):
        load_part(SAMPLES / "pliers.dxf")


# ---------------------------------------------------------------- 20 command line

@pytest.mark.parametrize("cmd", ["solve", "check"])
def test_a_timeout_past_the_clock_is_bad_usage(tmp_path, capsys, cmd):
    """--timeout 1e300 was 'internal error: OverflowError' (setitimer)."""
    status, _, err = cli(capsys, cmd, SAMPLES / "pliers.dxf", "--timeout", "1e300")
    assert status == 2 and err.strip() == (f"--timeout: must be at most {limits.MAX_TIMEOUT:g} s,"
                                           " or .inf or null for no limit (got 1e+300)")


@pytest.mark.parametrize("cmd,flag,value,key", [
    ("solve", "--timeout", "-1.5", "timeout"), ("check", "--timeout", "nan", "timeout"),
    ("run", "--workers", "0", "workers")])
def test_run_flags_are_refused_in_the_words_of_the_config(tmp_path, capsys, cmd, flag, value,
                                                          key):
    """One check for --timeout / --workers and the run keys of a config."""
    from fixturegen.config import parse_config
    from fixturegen.errors import ConfigError

    where = SAMPLES / ("production.yaml" if cmd == "run" else "pliers.dxf")
    status, _, err = cli(capsys, cmd, where, flag, value, "--out", tmp_path) if cmd == "solve" \
        else cli(capsys, cmd, where, flag, value)
    body = f"{key}: {value}" if key == "timeout" else f"executor:\n  workers: {value}"
    text = f"inputs: ['*.dxf']\n{body}\n".replace("nan", ".nan")
    with pytest.raises(ConfigError) as exc:
        parse_config(text, name="c.yaml", require_inputs=False)
    words = str(exc.value).split(f"{key}: ", 1)[1]
    assert status == 2 and err.strip() == f"{flag}: {words}"


def test_a_timeout_that_rings_at_once_still_names_the_drawing(tmp_path, capsys):
    status, _, err = cli(capsys, "solve", SAMPLES / "pliers.dxf", "--out", tmp_path,
                         "--timeout", "1e-300")
    assert status == 1 and err.strip() == f"{SAMPLES / 'pliers.dxf'}: timed out after 1e-300 s"


@pytest.mark.parametrize("cmd", ["solve", "check"])
def test_a_folder_or_a_device_is_not_a_drawing(tmp_path, capsys, cmd):
    (tmp_path / "part.dxf").mkdir()
    status, _, err = cli(capsys, cmd, tmp_path / "part.dxf")
    assert status == 2 and err.strip() == f"{tmp_path / 'part.dxf'}: is a folder, not a drawing"
    if Path("/dev/zero").exists():
        status, _, err = cli(capsys, cmd, "/dev/zero")
        assert status == 2 and "/dev/zero: not a regular file" in err


def test_progress_counts_drawings_and_names_the_parts_of_a_sheet(tmp_path):
    import io

    def extra(msp):
        msp.add_lwpolyline([(100, 0), (112, 0), (112, 10), (100, 10)], close=True,
                           dxfattribs={"layer": "LINK-3"})
        msp.add_lwpolyline([(108, 0), (130, 0), (130, 10), (108, 10)], close=True,
                           dxfattribs={"layer": "LINK-4"})
        msp.add_point((110, 5), dxfattribs={"layer": "HINGE"})

    _hinged_pair(tmp_path / "sheet.dxf", extra=extra)
    cfg = parse_config("inputs: [sheet.dxf]\nparts: each\n" + FAST + QUICK, base_dir=tmp_path)
    stream = io.StringIO()
    report = run_batch(cfg, executor="serial", stream=stream)
    assert [r.status for r in report.rows] == ["ok", "ok"]
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("[1/1] ok     sheet.dxf part 1  Q1 "), lines  # was [1/1], [2/1]
    assert lines[1].startswith("[1/1] ok     sheet.dxf part 2  Q1 "), lines

"""Drawings as engineers have them: sheets of several parts, drafting slop,
annotation and construction lines, sheet borders, fine tessellations."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import ezdxf
import numpy as np
import pytest

from fixturegen.errors import ChainError, NoLinks, OpenOutline
from fixturegen.importers import ImportSettings
from fixturegen.importers._chain import reading_order
from fixturegen.importers.dxf import DxfImporter

SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")


def _bar(msp, a, b, half=8.0, hole=3.0, layer="0", gap=0.0):
    """A straight bar from a to b drawn as LINEs and ARCs with a pin hole at
    each end; ``gap`` opens one joint by that much (drafting slop)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = (b - a) / np.linalg.norm(b - a)
    n = np.array([-d[1], d[0]])
    ang = math.degrees(math.atan2(d[1], d[0]))
    p1, p2 = a + n * half, b + n * half
    q1, q2 = b - n * half, a - n * half
    msp.add_line(tuple(p1 + d * gap), tuple(p2), dxfattribs={"layer": layer})
    msp.add_arc(tuple(b), half, ang - 90, ang + 90, dxfattribs={"layer": layer})
    msp.add_line(tuple(q1), tuple(q2), dxfattribs={"layer": layer})
    msp.add_arc(tuple(a), half, ang + 90, ang + 270, dxfattribs={"layer": layer})
    for c in (a, b):
        msp.add_circle(tuple(c), hole, dxfattribs={"layer": layer})


def make_sheet(path, slop=0.02, border=True, leftover=True):
    doc = ezdxf.new("R2000", setup=True)
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    # top row: a 2-link pair (joined at (100, 300)) left, a 1-link bar right
    _bar(msp, (0, 300), (100, 300), gap=slop)
    _bar(msp, (100, 300), (180, 340))
    _bar(msp, (300, 310), (400, 310))
    # bottom row: a 3-link chain
    _bar(msp, (0, 100), (80, 100))
    _bar(msp, (80, 100), (160, 60))
    _bar(msp, (160, 60), (240, 100))
    msp.add_line((300, 60), (350, 60))  # an edge drawn twice ...
    msp.add_line((300, 60), (350, 60))
    msp.add_line((320, 60), (380, 60))  # ... and overlapping collinear pieces
    msp.add_line((380, 60), (380, 110))
    msp.add_line((380, 110), (300, 110))
    msp.add_line((300, 110), (300, 60))
    # noise: annotation, construction lines, a frozen layer, paper space
    msp.add_text("PART 1", dxfattribs={"insert": (0, 330)})
    msp.add_linear_dim(base=(0, 360), p1=(0, 300), p2=(100, 300)).render()
    hatch = msp.add_hatch()
    hatch.paths.add_polyline_path([(300, 60), (380, 60), (380, 110)], is_closed=True)
    msp.add_line((-20, 300), (200, 300), dxfattribs={"linetype": "CENTER"})
    doc.layers.add("CENTRE", linetype="DASHED")
    msp.add_line((50, 0), (50, 400), dxfattribs={"layer": "CENTRE"})
    doc.layers.add("OLD").freeze()
    msp.add_lwpolyline([(500, 0), (560, 0), (560, 40), (500, 40)], close=True,
                       dxfattribs={"layer": "OLD"})
    msp.add_point((450, 200))
    if leftover:
        msp.add_line((450, 0), (470, 0))  # a construction leftover
    doc.paperspace().add_text("title block")
    if border:
        msp.add_lwpolyline([(-50, -50), (700, -50), (700, 450), (-50, 450)], close=True)
    doc.saveas(path)
    return path


@pytest.fixture(scope="module")
def sheet(tmp_path_factory):
    return make_sheet(tmp_path_factory.mktemp("sheet") / "sheet.dxf")


def test_each_group_of_a_sheet_is_a_part_in_reading_order(sheet):
    found = DxfImporter().load_parts_with_report(sheet, SHEET)
    parts = [p for p, _ in found]
    # top row left to right, then the bottom row
    assert [p.n for p in parts] == [2, 1, 3, 1]
    assert [p.index for p in parts] == [1, 2, 3, 4]
    assert [p.name for p in parts] == [f"sheet-{k}" for k in (1, 2, 3, 4)]
    assert all(p.source == "sheet.dxf" for p in parts)
    assert parts[0].hinge_points == pytest.approx(np.array([[100.0, 300.0]]), abs=1e-6)
    chain3 = parts[2].hinge_points
    assert sorted(map(tuple, np.round(chain3, 6))) == [(80.0, 100.0), (160.0, 60.0)]
    # the rectangle of overlapping pieces is one link with its full area
    assert parts[3].links[0].area == pytest.approx(80 * 50, rel=1e-9)
    # a bar: two stadium halves minus two pin holes
    bar = parts[1].links[0]
    assert bar.area == pytest.approx(100 * 16 + math.pi * 64 - 2 * math.pi * 9, rel=1e-5)


def test_sheet_warns_of_what_it_repaired_and_ignored(sheet):
    part, report = DxfImporter().load_parts_with_report(sheet, SHEET)[0]
    text = "\n".join(part.warnings)
    assert "closed 1 gap" in text and "0.02 mm" in text
    assert "duplicate or overlapping" in text
    assert "sheet border" in text
    assert "open ends of linework ignored" in text
    ign = report.ignored
    assert ign["TEXT (annotation)"] == 1
    assert ign["DIMENSION (annotation)"] == 1
    assert ign["HATCH (annotation)"] == 1
    assert ign["linetype CENTER (construction line, not continuous)"] == 1
    assert ign["linetype DASHED (construction line, not continuous)"] == 1
    assert ign["on a frozen or switched-off layer"] == 1
    assert ign["POINT not on a hinge layer"] == 1
    assert ign["in paper space (layouts are not read)"] >= 1
    assert any(it.startswith("TEXT #") for it in report.ignored_items["TEXT (annotation)"])


def test_hidden_layers_on_request(sheet):
    parts = DxfImporter().load_parts(sheet, ImportSettings(
        links="*", hinge_source="holes", parts="each", include_hidden=True))
    assert len(parts) == 5 and parts[-1].links[0].area == pytest.approx(60 * 40)


def test_parts_one_names_the_groups_and_the_way_out(sheet):
    with pytest.raises(ChainError) as info:
        DxfImporter().load(sheet, ImportSettings(links="*", hinge_source="holes"))
    msg = str(info.value)
    assert msg.startswith("sheet.dxf: ") and "4 separate groups" in msg
    assert "parts: each" in msg


def test_gap_above_the_tolerance_names_the_join_tol_that_closes_it(tmp_path):
    path = make_sheet(tmp_path / "gappy.dxf", slop=0.3, border=False,
                      leftover=False)
    strict = ImportSettings(links="0", hinge_source="holes", parts="each")
    sheet = DxfImporter().load_sheet(path, strict)  # the open outline fails alone
    assert len(sheet.failures) == 1 and isinstance(sheet.failures[0], OpenOutline)
    msg = str(sheet.failures[0])
    assert "gap of 0.30 mm" in msg and "join_tol: 0.32 would close it" in msg
    # the pair lost a link; the pin hole at its free end is left as a disc
    assert sorted(p.n for p, _ in sheet.parts) == [1, 1, 1, 1, 3]
    with pytest.raises(OpenOutline):  # one part: the drawing fails
        DxfImporter().load_parts(path, strict.with_changes(parts="one"))
    parts = DxfImporter().load_parts(path, ImportSettings(
        links="0", hinge_source="holes", parts="each", join_tol=0.32))
    assert [p.n for p in parts] == [2, 1, 3, 1]


def test_default_join_tol_scales_with_the_drawing(tmp_path):
    """0.02 mm slop: closed in a 750 mm sheet (tolerance 0.09 mm), an error in
    the same sheet with the tolerance pinned at 0.01 mm."""
    path = make_sheet(tmp_path / "s.dxf", slop=0.02, leftover=False)
    sheet = DxfImporter().load_sheet(path, ImportSettings(links="0", hinge_source="holes",
                                                          parts="each", join_tol=0.01))
    assert [type(f) for f in sheet.failures] == [OpenOutline]
    assert "gap of 0.02 mm" in str(sheet.failures[0])


def test_fine_tessellation_is_an_outline(tmp_path):
    """A closed outline of 0.005 mm segments (finer than the join tolerance)."""
    doc = ezdxf.new("R2000")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    r, n = 5.0, 6284
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    pts = np.c_[r * np.cos(t), r * np.sin(t)]
    for i in range(n):
        msp.add_line(tuple(pts[i]), tuple(pts[(i + 1) % n]), dxfattribs={"layer": "LINK-1"})
    doc.saveas(tmp_path / "fine.dxf")
    part = DxfImporter().load(tmp_path / "fine.dxf")
    seg = np.hypot(*(pts[1] - pts[0]))
    assert seg < 0.01
    exact = 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert part.links[0].area == pytest.approx(exact, rel=1e-9)


def test_fine_tessellation_with_slop_keeps_its_shape(tmp_path):
    """0.004 mm segments with 0.001 mm gaps between some of them: the gaps are
    closed, no segment collapses (the area is the polygon's, not less)."""
    doc = ezdxf.new("R2000")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    r, n = 2.0, 3142
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    pts = np.c_[r * np.cos(t), r * np.sin(t)]
    for i in range(n):
        a, b = pts[i], pts[(i + 1) % n]
        if i % 7 == 0:  # shorten this one by 0.001 mm: a gap finer than a segment
            b = b - 0.001 * (b - a) / np.hypot(*(b - a))
        msp.add_line(tuple(a), tuple(b), dxfattribs={"layer": "LINK-1"})
    doc.saveas(tmp_path / "fine_slop.dxf")
    part = DxfImporter().load(tmp_path / "fine_slop.dxf")
    exact = 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert part.links[0].area == pytest.approx(exact, rel=1e-6)
    assert any("closed 449 gaps" in w for w in part.warnings), part.warnings


def test_no_closed_outline_is_said_plainly(tmp_path):
    doc = ezdxf.new("R2000")
    doc.modelspace().add_line((0, 0), (10, 0), dxfattribs={"layer": "LINK-1"})
    doc.saveas(tmp_path / "open.dxf")
    with pytest.raises(OpenOutline, match="open end"):
        DxfImporter().load(tmp_path / "open.dxf")
    doc = ezdxf.new("R2000")
    doc.modelspace().add_text("x", dxfattribs={"layer": "LINK-1"})
    doc.saveas(tmp_path / "text.dxf")
    with pytest.raises(NoLinks) as info:
        DxfImporter().load(tmp_path / "text.dxf")
    assert "no closed outline on layers LINK-1" in str(info.value)
    assert "matching" not in str(info.value)


def test_reading_order_rows_then_left_to_right():
    boxes = [(200, 0, 300, 50), (0, 100, 50, 190), (100, 120, 150, 200), (0, 0, 60, 40)]
    assert reading_order(boxes) == [1, 2, 3, 0]


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "fixturegen", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def test_cli_check_and_solve_each(sheet, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text('layers: {links: "*"}\nhinge_source: holes\n'
                   "solver: {restarts: 1, starts: 4, kicks: 0, candidates: 60, "
                   "tolerances: false}\n")
    r = _cli("check", "--each", "--config", str(cfg), str(sheet), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "4 parts (parts: each)" in r.stdout and "part 4: sheet-4" in r.stdout
    assert "TEXT (annotation)" in r.stdout and "TEXT #" not in r.stdout
    r = _cli("check", "-v", "--each", "--config", str(cfg), str(sheet), cwd=tmp_path)
    assert "TEXT #" in r.stdout
    r = _cli("check", "--config", str(cfg), str(sheet), cwd=tmp_path)
    assert r.returncode == 1 and "parts: each" in r.stderr and len(r.stderr.splitlines()) == 1
    out = tmp_path / "out"
    r = _cli("solve", "--each", "--config", str(cfg), "--out", str(out), str(sheet),
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for k, n in enumerate([2, 1, 3, 1], start=1):
        doc = json.loads((out / f"sheet-{k}.result.json").read_text())
        assert doc["source"] == "sheet.dxf" and doc["part"] == k
        assert len(doc["links"]) == n and doc["force_closure"] is True
        assert any("closed 1 gap" in w for w in doc["import"]["warnings"])
        assert (out / f"sheet-{k}.report.pdf").stat().st_size > 0


_QUICK_SHEET = ('layers: {links: "*"}\nhinge_source: holes\n'
                "solver: {restarts: 1, starts: 4, kicks: 0, candidates: 60, tolerances: false}\n")


def _sheet_config(sheet, folder, extra: str, inputs: str = '["sheet.dxf"]', copy: bool = True):
    """A quick run config over ``inputs`` in ``folder`` (the sheet copied there
    unless ``copy`` is false, when the config reads it where it is), outputs in
    ``out/``, plus ``extra`` lines."""
    import shutil

    from fixturegen.config import parse_config

    if copy:
        shutil.copy(sheet, folder / "sheet.dxf")
    text = f"inputs: {inputs}\noutput: out\n" + _QUICK_SHEET + extra
    return parse_config(text, base_dir=folder if copy else sheet.parent,
                        path=folder / "run.yaml")


def test_batch_sheet_override_gives_one_row_and_outputs_per_part(sheet, tmp_path):
    """``parts: each`` as a per-input override: the sheet gives one summary row
    per part (``part`` k, outputs ``sheet-k.*``), the other input one row."""
    import csv

    from fixturegen.batch import run_batch

    one = tmp_path / "single.dxf"
    doc = ezdxf.new("R2000")
    doc.header["$INSUNITS"] = 4
    _bar(doc.modelspace(), (0, 0), (60, 20), layer="LINK-A")
    doc.saveas(one)
    cfg = _sheet_config(sheet, tmp_path, "report: {summary_pdf: false}\nexecutor: {kind: serial}\n"
                        'overrides:\n  - {match: "sheet.dxf", parts: each}\n', inputs='["*.dxf"]')
    report = run_batch(cfg, quiet=True)
    rows = [(r.source, r.part, r.status, r.links) for r in report.rows]
    assert rows == [("sheet.dxf", 1, "ok", 2), ("sheet.dxf", 2, "ok", 1),
                    ("sheet.dxf", 3, "ok", 3), ("sheet.dxf", 4, "ok", 1),
                    ("single.dxf", None, "ok", 1)]
    out = tmp_path / "out"
    for k in range(1, 5):
        doc = json.loads((out / f"sheet-{k}.result.json").read_text())
        assert doc["part"] == k and doc["source"] == "sheet.dxf"
        assert (out / f"sheet-{k}.fixture.dxf").is_file()
    assert "part" not in json.loads((out / "single.result.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"] == {"parts": 5, "ok": 5, "attention": summary["counts"]["attention"],
                                 "failed": 0}
    assert [p.get("part") for p in summary["parts"]] == [1, 2, 3, 4, None]
    assert [p["result"] for p in summary["parts"]][:2] == ["sheet-1.result.json",
                                                         "sheet-2.result.json"]
    csv_rows = list(csv.DictReader((out / "summary.csv").open(encoding="utf-8")))
    assert [r["part"] for r in csv_rows] == ["1", "2", "3", "4", ""]


def test_corpus_tests_fail_in_ci_and_skip_elsewhere_without_the_corpus(tmp_path):
    """A clone without the corpus folder: the corpus tests skip and say why; with
    CI=true they fail instead (a CI run must not pass by skipping them)."""
    import os
    import shutil
    from pathlib import Path

    here = tmp_path / "clone" / "tests"
    here.mkdir(parents=True)
    shutil.copy(Path(__file__).with_name("test_10_importer_corpus.py"), here)
    assert not (tmp_path / "shared").exists()
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    cmd = [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider",
           str(here / "test_10_importer_corpus.py")]
    r = subprocess.run(cmd, cwd=here, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "skipped" in r.stdout and "failed" not in r.stdout
    assert "corpus tests skipped: no DXF corpus at" in r.stdout
    r = subprocess.run(cmd, cwd=here, env={**env, "CI": "true"}, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 1 and "failed" in r.stdout and "skipped" not in r.stdout


def test_a_sheet_resumes_only_when_all_its_parts_are_done(sheet, tmp_path):
    """``--resume`` keeps a sheet (``parts: each``) whose parts all exist with the
    same drawing and settings; with one part missing, the sheet is read again
    and only that part runs (the finished ones are kept)."""
    from fixturegen.batch import run_batch

    cfg = _sheet_config(sheet, tmp_path, "parts: each\nreport: {summary_pdf: false}\n"
                        "executor: {kind: serial}\n")
    first = run_batch(cfg, quiet=True)
    out = tmp_path / "out"
    assert [json.loads((out / f"sheet-{k}.result.json").read_text())["sheet_parts"]
            for k in range(1, 5)] == [4, 4, 4, 4]
    again = run_batch(cfg, quiet=True, resume=True)
    assert (again.resumed, again.ran) == (1, 0)
    assert [(r.part, r.status, r.resumed) for r in again.rows] == [
        (k, "ok", True) for k in range(1, 5)]
    assert [r.quality for r in again.rows] == [r.quality for r in first.rows]
    # the last line counts parts, resumed ones too (not 1 resumed drawing of 4 parts)
    assert re.match(r"4 parts: \d ok, \d need attention, 0 failed, 4 resumed in .* "
                    r"\(0\.0 parts/s\)", again.final_line()), again.final_line()
    (out / "sheet-3.fixture.dxf").unlink()
    third = run_batch(cfg, quiet=True, resume=True)
    assert (third.resumed, third.ran) == (0, 1)
    assert [r.resumed for r in third.rows] == [True, True, False, True]
    assert (out / "sheet-3.fixture.dxf").is_file()


def test_a_sheet_that_loses_parts_or_fails_keeps_no_stale_part_outputs(sheet, tmp_path):
    """A sheet drawn again with fewer parts leaves no outputs of the parts it
    lost, and a sheet that no longer reads none of its parts: nothing stale
    looks finished (another input's files are left alone)."""
    from fixturegen.batch import run_batch

    cfg = _sheet_config(sheet, tmp_path, "parts: each\n"
                        "report: {formats: [json, dxf], summary_pdf: false}\n"
                        "executor: {kind: serial}\n")
    run_batch(cfg, quiet=True)
    out = tmp_path / "out"
    (out / "sheet-9.result.json").write_text('{"source": "other.dxf"}')  # not a sheet part
    doc = ezdxf.new("R2000", setup=True)
    doc.header["$INSUNITS"] = 4
    _bar(doc.modelspace(), (0, 300), (100, 300))
    _bar(doc.modelspace(), (300, 310), (400, 310))
    doc.saveas(tmp_path / "sheet.dxf")
    two = run_batch(cfg, quiet=True, resume=True)
    assert [(r.part, r.status) for r in two.rows] == [(1, "ok"), (2, "ok")]
    assert sorted(p.name for p in out.glob("sheet-*")) == [
        "sheet-1.fixture.dxf", "sheet-1.result.json", "sheet-2.fixture.dxf",
        "sheet-2.result.json", "sheet-9.result.json"]
    (tmp_path / "sheet.dxf").write_text("not a drawing")
    broken = run_batch(cfg, quiet=True, resume=True)
    assert [r.status for r in broken.rows] == ["failed"]
    assert sorted(p.name for p in out.glob("sheet-*")) == ["sheet-9.result.json"]


def test_a_sheet_without_the_json_report_leaves_other_json_files_alone(sheet, tmp_path,
                                                                      monkeypatch):
    """Only the json report carries ``sheet_parts``: another reporter's ``.json``
    file came last without it and was rewritten (a JSON list failed the sheet)."""
    import fixturegen.plugins as plugins
    from fixturegen.batch import run_part
    from fixturegen.batch.jobs import pieces_of, plan

    class GeoJson:
        name, suffix = "geo", ".geo.json"

        def write(self, result, path, ctx):
            path.write_text('[1, 2]')

    real = plugins.reporters
    monkeypatch.setattr(plugins, "reporters", lambda names=None: real(names) + [GeoJson()])
    cfg = _sheet_config(sheet, tmp_path,
                        "parts: each\nreport: {formats: [dxf], summary_pdf: false}\n", copy=False)
    job = plan(cfg)[0]
    split = run_part(job)  # a sheet is read first, then each part runs as a job
    assert split.ok and len(split.pieces) == 4
    parts = [run_part(piece) for piece in pieces_of(job, split)]
    assert all(p.ok for p in parts)
    assert [p.files[-1] for p in parts] == [(f"sheet-{k}.geo.json", b"[1, 2]")
                                            for k in range(1, 5)]

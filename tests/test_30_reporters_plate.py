"""The plate outputs: PART.plate.dxf as a CAD program reads it, the 1:1
template measured on the page, the plate page of the report, the summary
columns."""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from pypdf import PdfReader

from fixturegen import SolveOptions, solve
from fixturegen.plate import PlateOptions, with_plate
from fixturegen.reporters import ReportContext
from fixturegen.reporters.pdf import PdfReporter
from fixturegen.reporters.plate import LAYERS, PlateReporter
from fixturegen.reporters.template import CHECK_LINE_MM, TemplateReporter
from fixturegen.testing import bar_chain

FAST = SolveOptions(candidates=500, restarts=4, kicks=4)
PT_PER_MM = 72.0 / 25.4
CTX = ReportContext(version="9.8.7")


@pytest.fixture(scope="module")
def result():
    return with_plate(solve(bar_chain(3), FAST), PlateOptions(rotation="auto"))


@pytest.fixture(scope="module")
def plate_dxf(result, tmp_path_factory):
    out = tmp_path_factory.mktemp("plate") / "chain3.plate.dxf"
    PlateReporter().write(result, out, CTX)
    return out


def test_plate_dxf_layers_units_and_audit(plate_dxf, result):
    doc = ezdxf.readfile(plate_dxf)
    assert doc.header["$INSUNITS"] == 4
    for name in LAYERS:
        assert name in doc.layers
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.fixes
    msp = doc.modelspace()
    plate = result.to_json()["plate"]
    circles = msp.query('CIRCLE[layer=="PLATE-HOLES"]')
    assert len(circles) == len(plate["holes"])
    for h in plate["holes"]:
        match = [c for c in circles if np.hypot(*(np.array(c.dxf.center)[:2] - h["center"]))
                 < 1e-6]
        assert len(match) == 1 and match[0].dxf.radius == pytest.approx(h["diameter"] / 2)
    outline = msp.query('LWPOLYLINE[layer=="PLATE-OUTLINE"]')[0]
    pts = np.array(outline.get_points("xy"))
    assert np.allclose(pts.min(axis=0), 0) and np.allclose(pts.max(axis=0), plate["size"])
    assert len(msp.query('LWPOLYLINE[layer=="PLATE-PART"]')) == sum(
        len(lk.loops) for lk in result.part.links)
    assert msp.query('LWPOLYLINE[layer=="PLATE-CLAMP"]')
    env = np.array(msp.query('LWPOLYLINE[layer=="PLATE-CLAMP"]')[0].get_points("xy"))
    assert np.allclose(env, plate["clamp"]["envelope"], atol=1e-9)
    # reference geometry holds no circle a CAM program could take for a hole
    for layer in ("PLATE-CLAMP", "PLATE-PAD", "PLATE-PART"):
        assert not msp.query(f'CIRCLE[layer=="{layer}"]'), layer
        assert doc.layers.get(layer).dxf.linetype == "PHANTOM"
    pad = msp.query('LWPOLYLINE[layer=="PLATE-PAD"]')
    assert len(pad) == 1 and pad[0].closed
    taps = msp.query('CIRCLE[layer=="PLATE-TAP"]')
    threads = msp.query('ARC[layer=="PLATE-THREAD"]')
    assert len(taps) == len(threads) == len(plate["clamp"]["mounting_holes"])
    for q, t, a in zip(plate["clamp"]["mounting_holes"], taps, threads, strict=True):
        assert np.allclose(np.array(t.dxf.center)[:2], q["center"], atol=1e-6)
        assert t.dxf.radius == pytest.approx(2.5)  # M6 tap drill 5 (ISO 2306)
        assert a.dxf.radius == pytest.approx(3.0)  # the major diameter, a 3/4 arc (ISO 6410)
        assert (a.dxf.end_angle - a.dxf.start_angle) % 360 == pytest.approx(250.0)
    assert len(msp.query('CIRCLE[layer=="PLATE-CBORE"]')) == 2 * 4  # corner holes
    # the header: the dimensions' own style, and the drawing's real extents
    assert doc.header["$DIMSTYLE"] == "PLATE"
    lo, hi = np.array(doc.header["$EXTMIN"])[:2], np.array(doc.header["$EXTMAX"])[:2]
    assert np.all(lo < 0) and np.all(hi > plate["size"]) and np.all(np.abs([*lo, *hi]) < 1e4)


def test_plate_dxf_dimensions_measure_the_hole_coordinates(plate_dxf, result):
    doc = ezdxf.readfile(plate_dxf)
    plate = result.to_json()["plate"]
    dims = doc.modelspace().query("DIMENSION")
    xs = {round(h["center"][0], 3) for h in plate["holes"]}
    ys = {round(h["center"][1], 3) for h in plate["holes"]}
    assert len(dims) == len(xs) + len(ys) + 2  # and the plate size, both ways
    got_x = sorted(round(d.get_measurement(), 3) for d in dims if d.dxf.angle == 0)
    got_y = sorted(round(d.get_measurement(), 3) for d in dims if d.dxf.angle == 90)
    assert got_x == sorted(xs | {plate["size"][0]}) and got_y == sorted(ys | {plate["size"][1]})
    for d in dims:
        if round(d.get_measurement(), 3) not in plate["size"]:
            assert np.allclose(np.array(d.dxf.defpoint2)[:2], (0, 0))  # from the datum
        # programs that recompute the text (LibreCAD) read the style and header: 3
        # decimals kept, trailing zeros too, so "23.000" reads as in the hole table
        assert d.dxf.dimstyle == "PLATE"
    style = doc.dimstyles.get("PLATE")
    assert style.dxf.dimdec == 3 and style.dxf.dimzin == 0
    assert doc.header["$DIMDEC"] == 3 and doc.header["$DIMZIN"] == 0


def test_plate_dxf_hole_table_and_title(plate_dxf, result):
    doc = ezdxf.readfile(plate_dxf)
    texts = [t.dxf.text for t in doc.modelspace().query('TEXT[layer=="PLATE-TEXT"]')]
    plate = result.to_json()["plate"]
    for h in plate["holes"]:
        zone = 2 * h["position_tolerance"]  # the table gives the zone DIAMETER
        for cell in (h["id"], f"{h['center'][0]:.3f}", f"{h['center'][1]:.3f}",
                     f"\u2300{zone:.3f}", f"pin {h['locator']}", "\u23006 H7 THRU"):
            assert cell in texts, cell
        # its callout frame beside the hole: the zone as inspectors read it, A B C
        assert f"\u2300{zone:.3f}".rstrip("0") in texts
    joined = "\n".join(texts)
    assert "HOLE TABLE" in joined and "BILL OF MATERIALS" in joined
    for letter in "ABC":
        assert texts.count(letter) >= 1 + len(plate["holes"])  # datum symbol + frames
    # ISO wording: general notes, the title block, the BOM with lengths
    for phrase in ("ISO 2768-mK", "ISO 13715", "FLATNESS 0.02", "ISO 8734 - 6 x 20 - A - St",
                   "ISO 4762 - M6 x 20", "ISO 4762 - M8 x 20", "DRAWING NUMBER", "FG-chain3",
                   "REVISION", "SCALE", "1:1", "PROJECTION", "first angle", "MATERIAL",
                   "STOCK", "DRAWN BY", "DATE", "fixturegen 9.8.7",
                   f"{plate['size'][0]:g} x {plate['size'][1]:g} x 15 mm"):
        assert phrase in joined, phrase
    set_force = plate["clamp"]["set_force"]
    assert f"SET THE CLAMP TO {math.ceil(set_force)} N" in joined
    assert " 0 N" not in joined and "0.0 N" not in joined
    assert "N/N" in joined  # a per-newton figure says so
    tap = next(t for t in texts if t.startswith("C1, C2: 2x M6 - 6H"))
    assert "DEPTH" in tap or "THRU" in tap


@pytest.mark.slow
def test_librecad_renders_the_plate(plate_dxf, tmp_path):
    if shutil.which("librecad") is None or shutil.which("pdftoppm") is None:
        pytest.skip("librecad (dxf2pdf) or pdftoppm not installed")
    local = tmp_path / plate_dxf.name
    shutil.copy(plate_dxf, local)
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    subprocess.run(["librecad", "dxf2pdf", "-a", "-t", str(tmp_path), str(local)], check=True,
                   env=env, capture_output=True, timeout=120)
    subprocess.run(["pdftoppm", "-png", "-r", "30", "-singlefile", str(local.with_suffix(".pdf")),
                    str(tmp_path / "page")], check=True, timeout=60)
    from PIL import Image

    img = np.asarray(Image.open(tmp_path / "page.png").convert("L"))
    assert 0.002 < (img < 200).mean() < 0.5


# -- the 1:1 template: lines measured in PDF points ---------------------------

def _segments(page) -> list[tuple[np.ndarray, np.ndarray]]:
    """Straight segments (m ... l) of a page in page points, through cm/q/Q."""
    ctm = np.eye(3)
    stack = []
    segs = []
    cur = None
    for operands, op in page.get_contents().operations:
        op = op.decode() if isinstance(op, bytes) else op
        if op == "q":
            stack.append(ctm.copy())
        elif op == "Q":
            ctm = stack.pop()
        elif op == "cm":
            a, b, c, d, e, f = map(float, operands)
            ctm = np.array([[a, b, 0], [c, d, 0], [e, f, 1]]) @ ctm
        elif op == "m":
            cur = np.array([float(operands[0]), float(operands[1]), 1.0]) @ ctm
        elif op == "l" and cur is not None:
            nxt = np.array([float(operands[0]), float(operands[1]), 1.0]) @ ctm
            segs.append((cur[:2], nxt[:2]))
            cur = nxt
    return segs


def _template(result, tmp_path) -> PdfReader:
    out = tmp_path / "t.template.pdf"
    TemplateReporter().write(result, out, CTX)
    return PdfReader(out)


def test_template_check_line_is_100_mm_on_every_page(result, tmp_path):
    reader = _template(result, tmp_path)
    for page in reader.pages:
        lengths = [np.linalg.norm(b - a) for a, b in _segments(page)
                   if abs(a[1] - b[1]) < 1e-6]
        assert any(abs(n - CHECK_LINE_MM * PT_PER_MM) < 0.01 for n in lengths)
        assert abs(CHECK_LINE_MM * PT_PER_MM - 283.465) < 0.001
        w, h = float(page.mediabox.width), float(page.mediabox.height)
        assert {round(w), round(h)} == {595, 842}  # A4


def test_template_holes_are_at_full_scale(tmp_path):
    # a small part: one page, every hole cross on it
    small = with_plate(solve(bar_chain(2, length=35.0), FAST), PlateOptions(margin=10.0))
    reader = _template(small, tmp_path)
    assert len(reader.pages) == 1
    holes = small.plate.holes
    arm = holes[0].diameter / 2 + 2.0
    mids = [(a + b) / 2 for a, b in _segments(reader.pages[0])
            if abs(a[1] - b[1]) < 1e-6 and abs(np.linalg.norm(b - a) - 2 * arm * PT_PER_MM) < 1e-3]
    assert len(mids) == len(holes)
    mids = np.array(sorted(mids, key=lambda p: (p[0], p[1])))
    want = np.array(sorted((np.array(h.center) for h in holes), key=lambda p: (p[0], p[1])))
    # page distances between holes = plate distances: the template is 1:1
    dp = np.linalg.norm(mids[:, None] - mids[None], axis=2)
    dm = np.linalg.norm(want[:, None] - want[None], axis=2) * PT_PER_MM
    assert np.allclose(dp, dm, atol=1e-3)


def test_large_plate_is_tiled_with_overlap(result, tmp_path):
    big = with_plate(result, PlateOptions(margin=120.0))
    reader = _template(big, tmp_path)
    assert len(reader.pages) > 1
    for page in reader.pages:
        text = page.extract_text()
        assert "lay the A-crosses" in text and "must measure 100 mm" in text


def test_a_plate_past_the_page_limit_gets_a_note_not_a_stack(result, tmp_path, monkeypatch):
    from fixturegen import limits

    big = with_plate(result, PlateOptions(margin=120.0))
    monkeypatch.setattr(limits, "MAX_TEMPLATE_PAGES", 1)
    reader = _template(big, tmp_path)
    assert len(reader.pages) == 1
    text = reader.pages[0].extract_text()
    assert "No 1:1 template" in text and "MAX_TEMPLATE_PAGES" in text


# -- the PDF report's plate page, the summary --------------------------------

def test_report_has_the_plate_page_and_bill_of_materials(result, tmp_path):
    out = tmp_path / "r.report.pdf"
    PdfReporter().write(result, out, CTX)
    reader = PdfReader(out)
    assert len(reader.pages) >= 3
    text = "\n".join(p.extract_text() for p in reader.pages[2:])
    plate = result.plate
    assert f"Fixture plate: {plate.size[0]:g} x {plate.size[1]:g} x 15 mm" in text
    assert "Bill of materials" in text and "ISO 8734 - 6 x 20 - A - St" in text
    assert f"Preload {plate.clamp.preload:.3f} N/N" in text  # worst case: per newton
    assert f"Set the clamp to {math.ceil(plate.clamp.set_force)} N" in text
    assert "ISO 4762 - M6 x 20" in text and plate.clamp.entry.id in text
    for _k, v in plate.clamp.reactions:
        assert f"{v:.3f}" in text if v > 0 else "none (the pin that lifts first)" in text
    assert " 0 N" not in text and "0.000 N" not in text
    for h in plate.holes:
        assert f"{h.center[0]:.3f}" in text and f"{h.center[1]:.3f}" in text


def test_summary_has_clamp_and_preload(tmp_path):
    from fixturegen.batch import run_batch
    from fixturegen.config import load_config

    samples = Path(__file__).resolve().parents[1] / "samples"
    (tmp_path / "pliers.dxf").write_bytes((samples / "pliers.dxf").read_bytes())
    (tmp_path / "run.yaml").write_text(
        "inputs: [pliers.dxf]\nexecutor: serial\nreport: {formats: [json, plate], "
        "summary_pdf: false}\nsolver: {candidates: 500, restarts: 2, kicks: 2, "
        "tolerances: false}\n", encoding="utf-8")
    report = run_batch(load_config(tmp_path / "run.yaml"), quiet=True)
    assert report.exit_status == 0
    doc = json.loads((tmp_path / "out" / "pliers.result.json").read_text())
    clamp = doc["plate"]["clamp"]
    rows = list(csv.DictReader((tmp_path / "out" / "summary.csv").open()))
    assert rows[0]["clamp"] == clamp["locator"]
    assert float(rows[0]["preload"]) == pytest.approx(clamp["preload"])
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["parts"][0]["clamp"] == clamp["locator"]
    assert (tmp_path / "out" / "pliers.plate.dxf").is_file()


def test_no_plate_without_force_closure_is_said_not_failed(result, tmp_path):
    import dataclasses

    bad = dataclasses.replace(result, force_closure=False, plate=None)
    assert with_plate(bad).plate is None
    PlateReporter().write(bad, tmp_path / "x.plate.dxf", CTX)
    texts = [t.dxf.text for t in ezdxf.readfile(tmp_path / "x.plate.dxf").modelspace()
             .query("TEXT")]
    assert any("NO PLATE" in t for t in texts)
    TemplateReporter().write(bad, tmp_path / "x.template.pdf", CTX)
    assert "No plate" in PdfReader(tmp_path / "x.template.pdf").pages[0].extract_text()

"""A corpus of our own: sheets drawn with ezdxf the way other CAD programs
write them (header, entity forms, layers), each with its pinned number of
parts, read with the settings of the shipped ``sheet`` template."""

from __future__ import annotations

import math

import ezdxf
import numpy as np
import pytest

from fixturegen.importers import ImportSettings
from fixturegen.importers.dxf import DxfImporter

SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")


def _rect(msp, x, y, w, h, layer, lines=False):
    pts = [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]
    if lines:
        for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
            msp.add_line(a, b, dxfattribs={"layer": layer})
    else:
        msp.add_lwpolyline(pts, close=True, dxfattribs={"layer": layer})


def _bracket(msp, x, y, layer="0", s=1.0, lines=False):
    """An L bracket with two bolt holes: a part with holes of its own."""
    pts = [(0, 0), (60, 0), (60, 15), (15, 15), (15, 40), (0, 40)]
    pts = [(x + s * a, y + s * b) for a, b in pts]
    if lines:
        for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
            msp.add_line(a, b, dxfattribs={"layer": layer})
    else:
        msp.add_lwpolyline(pts, close=True, dxfattribs={"layer": layer})
    for cx, cy in ((50, 7.5), (7.5, 30)):
        msp.add_circle((x + s * cx, y + s * cy), s * 3, dxfattribs={"layer": layer})


def _glyphs(msp, x, y, text_rows=3, per_row=24, h=4.0, layer="0"):
    """Vector text as a font-to-outline export gives it: one closed outline
    per glyph (some with a counter), glyphs of varied widths in rows."""
    rng = np.random.default_rng(7)
    n = 0
    for r in range(text_rows):
        cx = x
        for _ in range(per_row):
            w = float(rng.choice([1.6, 2.2, 2.6, 3.0, 3.4]))
            top = h * float(rng.choice([0.72, 1.0]))
            msp.add_lwpolyline([(cx, y - r * 1.6 * h), (cx + w, y - r * 1.6 * h),
                                (cx + w * 0.8, y - r * 1.6 * h + top),
                                (cx + w * 0.2, y - r * 1.6 * h + top)], close=True,
                               dxfattribs={"layer": layer})
            if rng.random() < 0.4:  # a counter, as in "o", "a", "e"
                msp.add_lwpolyline([(cx + 0.35 * w, y - r * 1.6 * h + 0.3 * top),
                                    (cx + 0.65 * w, y - r * 1.6 * h + 0.3 * top),
                                    (cx + 0.6 * w, y - r * 1.6 * h + 0.6 * top),
                                    (cx + 0.4 * w, y - r * 1.6 * h + 0.6 * top)],
                                   close=True, dxfattribs={"layer": layer})
            cx += w + 0.5
            n += 1
    return n


def autocad_nested_layout(path):
    """AutoCAD-style nested laser layout: R2013, mm, parts on CUT, a sheet
    border on layer 0 round them, parts packed in rows, one part nested in
    another's cut-out, one pair cut with a common line."""
    doc = ezdxf.new("R2013")
    doc.header["$INSUNITS"] = 4
    doc.layers.add("CUT", color=1)
    msp = doc.modelspace()
    _rect(msp, 0, 0, 600, 400, "0")  # the sheet border
    for i in range(4):
        for j in range(3):
            _bracket(msp, 20 + 80 * i, 20 + 60 * j, "CUT")
    _rect(msp, 360, 20, 200, 150, "CUT")  # a frame ...
    _rect(msp, 380, 40, 160, 110, "CUT")  # ... its window ...
    _bracket(msp, 400, 60, "CUT")  # ... holding a bracket
    for a, b in [((360, 200), (460, 200)), ((460, 200), (460, 260)), ((460, 260), (360, 260)),
                 ((360, 260), (360, 200)), ((410, 200), (410, 260))]:  # common-line pair
        msp.add_line(a, b, dxfattribs={"layer": "CUT"})
    doc.saveas(path)
    return 12 + 1 + 1 + 2


def inventor_sheet_plate(path):
    """Inventor-style sheet: R2010, a title frame on its own layer, a build
    plate with counterbores (bolt circle inside a counterbore circle) and a
    slot, and a second plate drawn beside it."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    _rect(msp, -20, -20, 420, 297, "Border (ANSI)")
    _rect(msp, 250, -20, 150, 40, "Title (ANSI)")  # title block
    _rect(msp, 0, 40, 200, 200, "Visible (ANSI)")
    for cx, cy in ((20, 60), (180, 60), (20, 220), (180, 220)):
        msp.add_circle((cx, cy), 5, dxfattribs={"layer": "Visible (ANSI)"})
        msp.add_circle((cx, cy), 3, dxfattribs={"layer": "Visible (ANSI)"})
    msp.add_lwpolyline([(80, 135, 0), (120, 135, 1), (120, 145, 0), (80, 145, 1)],
                       format="xyb", close=True, dxfattribs={"layer": "Visible (ANSI)"})
    _bracket(msp, 260, 100, "Visible (ANSI)")
    doc.saveas(path)
    return 2


def printer_frame_window(path):
    """A printer frame plate (Fusion-style R2018, mm, layer 0) with bolt holes
    and a window, a second plate drawn inside the window."""
    doc = ezdxf.new("R2018")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    _rect(msp, 0, 0, 370, 300, "0")
    _rect(msp, 40, 40, 290, 220, "0")
    for cx, cy in ((15, 15), (355, 15), (15, 285), (355, 285)):
        msp.add_circle((cx, cy), 2.6)
    _rect(msp, 60, 60, 120, 80, "0")
    for cx, cy in ((70, 70), (170, 70), (70, 130), (170, 130)):
        msp.add_circle((cx, cy), 1.6)
    doc.saveas(path)
    return 2


def text_beside_parts(path):
    """A QCAD-style sheet (R2000, mm): three parts and a licence text
    exported as outlines on the same layer."""
    doc = ezdxf.new("R2000")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    for i in range(3):
        _bracket(msp, 10 + 90 * i, 10, "0")
    _glyphs(msp, 10, 120)
    doc.saveas(path)
    return 3


def inkscape_export(path):
    """Inkscape's DXF export: R14-era header without $INSUNITS, a layer per
    SVG layer, straight pieces as 2-vertex LWPOLYLINEs flagged closed meeting
    SPLINE curves; a plate and a round-ended link with holes."""
    doc = ezdxf.new("R2000")
    msp = doc.modelspace()
    lay = "Layer 1"
    msp.add_lwpolyline([(0, 0), (100, 0)], close=True, dxfattribs={"layer": lay})
    msp.add_spline([(100, 0), (115, 25), (100, 50)], dxfattribs={"layer": lay})
    msp.add_lwpolyline([(100, 50), (0, 50)], close=True, dxfattribs={"layer": lay})
    msp.add_lwpolyline([(0, 50), (0, 0)], close=True, dxfattribs={"layer": lay})
    msp.add_circle((20, 25), 4, dxfattribs={"layer": lay})
    msp.add_lwpolyline([(150, 0), (230, 0)], close=True, dxfattribs={"layer": lay})
    msp.add_spline([(230, 0), (245, 15), (230, 30)], dxfattribs={"layer": lay})
    msp.add_lwpolyline([(230, 30), (150, 30)], close=True, dxfattribs={"layer": lay})
    msp.add_spline([(150, 30), (135, 15), (150, 0)], dxfattribs={"layer": lay})
    msp.add_circle((160, 15), 3, dxfattribs={"layer": lay})
    doc.saveas(path)
    raw = path.read_text().replace("AC1015", "AC1014", 1)
    path.write_text(raw)
    return 2


def spline_only(path):
    """An OpenSCAD/ODA-style nested layout where every contour is one closed
    SPLINE (fit points through a circle's or an ellipse's outline)."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    t = np.linspace(0, 2 * math.pi, 17)[:-1]
    for k in range(5):
        cx = 60 * k
        outer = [(cx + 25 * math.cos(a), 15 * math.sin(a)) for a in t]
        msp.add_spline(outer + outer[:1], dxfattribs={"layer": "0"}).closed = False
        hole = [(cx + 10 + 4 * math.cos(a), 4 * math.sin(a)) for a in t]
        msp.add_spline(hole + hole[:1], dxfattribs={"layer": "0"})
    doc.saveas(path)
    return 5


def inch_sheet(path):
    """A SolidWorks-style sheet in inches ($INSUNITS 1) drawn with LINEs and
    ARCs: four brackets of 2.4 x 1.6 in."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 1
    msp = doc.modelspace()
    for i in range(4):
        _bracket(msp, 3 * i, 0, "0", s=0.04, lines=True)
    doc.saveas(path)
    return 4


WRITERS = [autocad_nested_layout, inventor_sheet_plate, printer_frame_window,
           text_beside_parts, inkscape_export, spline_only, inch_sheet]


@pytest.mark.parametrize("draw", WRITERS, ids=lambda f: f.__name__)
def test_each_drawing_yields_its_real_parts(tmp_path, draw):
    path = tmp_path / f"{draw.__name__}.dxf"
    want = draw(path)
    parts = DxfImporter().load_parts(path, SHEET)
    assert len(parts) == want, [round(lk.area) for p in parts for lk in p.links]


def test_the_border_is_left_out_and_says_why(tmp_path):
    autocad_nested_layout(tmp_path / "n.dxf")
    parts = DxfImporter().load_parts(tmp_path / "n.dxf", SHEET)
    said = [w for w in parts[0].warnings if "sheet border" in w]
    assert len(said) == 1 and "(0.0, 0.0) to (600.0, 400.0)" in said[0]
    assert "borders: none" in said[0]
    every = DxfImporter().load_parts(tmp_path / "n.dxf", SHEET.with_changes(borders="none"))
    # the border is then a part holding the others as holes
    assert len(every) < len(parts)
    assert max(lk.area for p in every for lk in p.links) > 0.5 * 600 * 400


def test_text_is_listed_not_fixtured(tmp_path):
    text_beside_parts(tmp_path / "t.dxf")
    parts = DxfImporter().load_parts(tmp_path / "t.dxf", SHEET)
    assert all(p.links[0].area > 1000 for p in parts)
    assert any("read as text" in w for w in parts[0].warnings)
    off = DxfImporter().load_parts(tmp_path / "t.dxf", SHEET.with_changes(text_rule=False))
    assert len(off) > 50


def test_inch_sheet_is_in_mm(tmp_path):
    inch_sheet(tmp_path / "i.dxf")
    parts = DxfImporter().load_parts(tmp_path / "i.dxf", SHEET)
    area_in = 60 * 15 + 15 * 25 - 2 * math.pi * 9  # in drawing units * (1/0.04)^2
    assert parts[0].links[0].area == pytest.approx(area_in * (0.04 * 25.4) ** 2, rel=1e-4)

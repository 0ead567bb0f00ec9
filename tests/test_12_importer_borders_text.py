"""Sheets whose frame, text or logo could be taken for parts, and parts that
could be taken for a frame or text: one part in a drawing frame, a rectangle
round holeless parts, vertical text, short labels, a logo, a row of small
plates with bolt holes. Read with the settings of the shipped ``sheet`` template."""

from __future__ import annotations

import math

import ezdxf
import numpy as np
import pytest
from ezdxf.math import Matrix44

from fixturegen.errors import ConfigError
from fixturegen.importers import ImportSettings
from fixturegen.importers.dxf import DxfImporter

SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")


def _new():
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    return doc, doc.modelspace()


def _rect(msp, x, y, w, h, layer="0"):
    msp.add_lwpolyline([(x, y), (x + w, y), (x + w, y + h), (x, y + h)], close=True,
                       dxfattribs={"layer": layer})


def _bracket(msp, x, y, layer="0", holes=True):
    """An L bracket of 1218 mm2 (with its two bolt holes)."""
    msp.add_lwpolyline([(x, y), (x + 60, y), (x + 60, y + 15), (x + 15, y + 15),
                        (x + 15, y + 40), (x, y + 40)], close=True, dxfattribs={"layer": layer})
    if holes:
        for cx, cy in ((50, 7.5), (7.5, 30)):
            msp.add_circle((x + cx, y + cy), 3, dxfattribs={"layer": layer})


def _read(doc, tmp_path, name, **changes):
    path = tmp_path / f"{name}.dxf"
    doc.saveas(path)
    return DxfImporter().load_parts(path, SHEET.with_changes(**changes))


def _areas(parts):
    return sorted(round(lk.area) for p in parts for lk in p.links)


# --- one part in a drawing frame ------------------------------------------------

def _framed(layers=("0", "0", "0"), title=True):
    doc, msp = _new()
    _rect(msp, -20, -20, 420, 297, layers[0])
    if title:
        _rect(msp, 250, -20, 150, 40, layers[1])  # a title block against the frame
    _bracket(msp, 60, 80, layers[2])
    return doc


@pytest.mark.parametrize("layers,title", [
    (("0", "0", "0"), True),
    (("Border (ANSI)", "Title (ANSI)", "Visible (ANSI)"), True),
    (("0", "0", "0"), False),
    (("BORDER", "", "CUT"), False),
], ids=["same-layer", "inventor", "no-title-block", "own-layer"])
def test_one_part_in_a_frame_is_that_part(tmp_path, layers, title):
    parts = _read(_framed(layers, title), tmp_path, "framed")
    assert _areas(parts) == [1218]
    assert len(parts[0].links[0].holes) == 2
    said = [w for w in parts[0].warnings if "sheet border" in w]
    assert len(said) == 1 and "(-20.0, -20.0) to (400.0, 277.0)" in said[0]


def test_the_border_warning_says_which_rule_decided(tmp_path):
    said = {}
    for name, doc in [("holes", _framed(title=False)), ("title", _framed()),
                      ("layer", _framed(("BORDER", "", "CUT"), False))]:
        said[name] = next(w for w in _read(doc, tmp_path, name)[0].warnings
                          if "sheet border" in w)
    assert "holds has 2 holes of its own" in said["holes"]
    assert "title block" in said["title"]
    doc, msp = _new()  # a frame alone on its layer, holding a part with only a slot
    _rect(msp, 0, 0, 300, 200, "BORDER")
    _rect(msp, 40, 40, 100, 60, "CUT")
    _rect(msp, 60, 60, 40, 10, "CUT")
    parts = _read(doc, tmp_path, "slot")
    assert _areas(parts) == [6000 - 400]
    assert any("alone on layer BORDER" in w for w in parts[0].warnings)


def test_a_plate_with_a_window_holding_a_plate_is_still_two_parts(tmp_path):
    doc, msp = _new()  # a frame without bolt holes, its window holding a plate
    _rect(msp, 0, 0, 300, 200)
    _rect(msp, 10, 10, 280, 180)
    _rect(msp, 40, 40, 200, 100)
    msp.add_circle((60, 60), 4)
    msp.add_circle((220, 120), 4)
    assert len(_read(doc, tmp_path, "window")) == 2


def test_a_frame_with_a_bolt_hole_is_a_part(tmp_path):
    doc, msp = _new()  # a plate with one bolt hole round a part: the plate is cut
    _rect(msp, 0, 0, 200, 150)
    msp.add_circle((10, 10), 3)
    _bracket(msp, 40, 40)
    parts = _read(doc, tmp_path, "cut")
    assert not any("read as a sheet border" in w for w in parts[0].warnings)
    assert max(_areas(parts)) > 20000


def test_a_panel_with_cut_outs_holding_one_part_is_a_part(tmp_path):
    doc, msp = _new()  # empty cut-outs besides the one that holds a part
    _rect(msp, 0, 0, 300, 200, "PANEL")
    _rect(msp, 200, 50, 40, 40, "CUT")
    _rect(msp, 250, 50, 40, 40, "CUT")
    _bracket(msp, 40, 40, "CUT")
    parts = _read(doc, tmp_path, "panel")
    assert not any("read as a sheet border" in w for w in parts[0].warnings)
    assert max(_areas(parts)) > 50000


def test_borders_can_name_the_frame_layer(tmp_path):
    doc, msp = _new()  # a frame and its title block cells on layers of their own
    _rect(msp, 0, 0, 400, 200, "FRAME")
    _rect(msp, 300, 0, 100, 30, "FRAME")
    _rect(msp, 310, 5, 30, 10, "FRAME")  # a cell inside the title block
    for i in range(5):
        _bracket(msp, 20 + 55 * i, 60, "CUT", holes=False)
    parts = _read(doc, tmp_path, "named", borders="FR*")
    assert _areas(parts) == [1275] * 5
    said = [w for w in parts[0].warnings if "sheet border" in w]
    assert len(said) == 1 and "matches borders: 'FR*'" in said[0]
    assert "with it go 2 outlines" in said[0]


def test_borders_takes_a_pattern_but_no_blank():
    assert ImportSettings(borders="Border (ANSI)").borders == "Border (ANSI)"
    with pytest.raises(ConfigError, match="outer or a layer-name pattern"):
        ImportSettings(borders=" ")


# --- a rectangle round holeless parts -------------------------------------------

def _round_holeless(layer="0"):
    doc, msp = _new()
    _rect(msp, 0, 0, 400, 200, layer)
    for i in range(5):
        _bracket(msp, 20 + 75 * i, 20, "0", holes=False)
    return doc


def test_a_rectangle_round_holeless_parts_says_how_to_read_it_as_a_border(tmp_path):
    parts = _read(_round_holeless(), tmp_path, "panel")
    assert len(parts) == 1 and len(parts[0].links[0].holes) == 5  # kept: truly ambiguous
    said = [w for w in parts[0].warnings if "rectangle round every other outline" in w]
    assert len(said) == 1
    assert "(0.0, 0.0) to (400.0, 200.0)" in said[0] and "5 cut-outs" in said[0]
    assert "borders: outer" in said[0]
    outer = _read(_round_holeless(), tmp_path, "outer", borders="outer")
    assert _areas(outer) == [1275] * 5
    named = _read(_round_holeless("BORDER"), tmp_path, "named", borders="border")
    assert _areas(named) == [1275] * 5


def test_a_single_panel_drawing_gets_no_border_doubt(tmp_path):
    doc, msp = _new()  # parts: one, a panel with cut-outs on its link layer
    _rect(msp, 0, 0, 400, 200, "LINK")
    for i in range(5):
        _rect(msp, 20 + 75 * i, 20, 40, 40, "LINK")
    doc.saveas(tmp_path / "p.dxf")
    part = DxfImporter().load(tmp_path / "p.dxf", ImportSettings())
    assert not any("sheet border" in w for w in part.warnings)


# --- text, labels and logos -------------------------------------------------------

def _text(msp, x, y, n, h, rot=0.0, seed=3, rings=False):
    """A row of ``n`` glyph outlines of height ``h`` (varied widths and tops),
    turned ``rot`` degrees about (x, y); with ``rings`` every other glyph is an
    o (a ring with a round counter)."""
    rng = np.random.default_rng(seed)
    m = Matrix44.z_rotate(math.radians(rot))
    cx = x
    for k in range(n):
        w = float(rng.choice([0.4, 0.55, 0.65, 0.75, 0.85])) * h
        top = h * float(rng.choice([0.72, 1.0]))
        if rings and k % 2:
            w = 0.8 * h
            c = m.transform((cx + w / 2 - x, h * 0.4, 0))
            msp.add_circle((x + c[0], y + c[1]), 0.4 * h)
            msp.add_circle((x + c[0], y + c[1]), 0.28 * h)
        else:
            pts = [(cx, y), (cx + w, y), (cx + w * 0.8, y + top), (cx + w * 0.2, y + top)]
            pts = [m.transform((px - x, py - y, 0)) for px, py in pts]
            msp.add_lwpolyline([(x + p[0], y + p[1]) for p in pts], close=True)
        cx += w + 0.15 * h


def _plate(msp, x, y, w, h, holes):
    _rect(msp, x, y, w, h)
    for a, b in holes:
        msp.add_circle((x + a, y + b), 2)


def _small_plates(doc_holes=True):
    doc, msp = _new()
    _plate(msp, 0, 100, 400, 250, ((20, 20), (380, 20), (20, 230), (380, 230)))
    x = 0
    for w in (22, 30, 26, 34, 24, 28):  # packed 4 mm apart, each with two bolt holes
        _plate(msp, x, 0, w, 40, ((w / 2, 8), (w / 2, 32)) if doc_holes else ())
        x += w + 4
    return doc


def test_a_row_of_small_plates_with_bolt_holes_is_parts(tmp_path):
    parts = _read(_small_plates(), tmp_path, "plates")
    assert len(parts) == 7
    assert not any("read as text" in w for w in parts[0].warnings)


def test_glyphs_with_round_counters_are_still_text(tmp_path):
    doc, msp = _new()
    for i in range(3):
        _bracket(msp, 10 + 90 * i, 10)
    _text(msp, 20, 100, 16, 5, rings=True)
    parts = _read(doc, tmp_path, "rings")
    assert _areas(parts) == [1218] * 3
    assert any("16 outlines read as text" in w for w in parts[0].warnings)


def _brackets_and(draw):
    doc, msp = _new()
    for i in range(3):
        _bracket(msp, 10 + 90 * i, 10)
    draw(msp)
    return doc


@pytest.mark.parametrize("rot", [90, -90, 60])
def test_text_that_runs_up_the_sheet_is_text(tmp_path, rot):
    doc = _brackets_and(lambda msp: _text(msp, 300, 10, 20, 5, rot=rot))
    parts = _read(doc, tmp_path, "vertical")
    assert _areas(parts) == [1218] * 3
    assert any("20 outlines read as text" in w for w in parts[0].warnings)


def test_a_three_letter_label_is_text(tmp_path):
    doc = _brackets_and(lambda msp: _text(msp, 20, 80, 3, 8))
    parts = _read(doc, tmp_path, "label")
    assert _areas(parts) == [1218] * 3
    assert any("3 outlines read as text" in w for w in parts[0].warnings)
    turned = _brackets_and(lambda msp: _text(msp, 300, 10, 3, 8, rot=90))
    assert _areas(_read(turned, tmp_path, "turned")) == [1218] * 3


def test_three_small_parts_that_are_not_tiny_stay_parts(tmp_path):
    def three(msp):  # three holeless plates of 180-300 mm2 (15-25 % of a bracket)
        x = 20
        for w in (12, 16, 20):
            _rect(msp, x, 80, w, 15)
            x += w + 3
    parts = _read(_brackets_and(three), tmp_path, "three")
    assert len(parts) == 6
    assert not any("read as text" in w for w in parts[0].warnings)


def test_three_copies_of_a_tiny_part_stay_parts(tmp_path):
    def copies(msp):
        for k in range(3):
            _rect(msp, 20 + 8 * k, 80, 5, 8)
    assert len(_read(_brackets_and(copies), tmp_path, "copies")) == 6


def test_a_logo_is_listed_as_a_possible_logo(tmp_path):
    def star(msp):
        t = np.linspace(0, 2 * math.pi, 11)[:-1]
        r = np.where(np.arange(10) % 2 == 0, 12.5, 5.0)
        msp.add_lwpolyline([(150 + rr * math.cos(a), 100 + rr * math.sin(a))
                            for a, rr in zip(t, r, strict=True)], close=True)
    parts = _read(_brackets_and(star), tmp_path, "logo")
    assert len(parts) == 4  # listed, not dropped: a small bare part is a part too
    said = [w for w in parts[0].warnings if "may be a logo" in w]
    assert len(said) == 1 and "(150.0, 100.0)" in said[0] and "min_part_area" in said[0]
    gone = _read(_brackets_and(star), tmp_path, "gone", min_part_area=200)
    assert _areas(gone) == [1218] * 3


def test_parts_with_holes_are_no_logos(tmp_path):
    parts = _read(_small_plates(), tmp_path, "plates")
    assert not any("may be a logo" in w for w in parts[0].warnings)

"""Drawings that gave a wrong fixture without a word: keep-outs lost with the
block reference or hatch that holds them or beside a sheet's part, and
common-line cuts read as one part."""

from __future__ import annotations

import ezdxf
import pytest
from shapely.geometry import Point

from fixturegen.importers import ImportSettings, load_part
from fixturegen.importers.dxf import DxfImporter

SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")


def _doc():
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    doc.linetypes.add("DASHED2", pattern=[0.6, 0.5, -0.1], description="- -")
    doc.layers.add("KEEPOUT")
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (100, 0), (100, 20), (40, 60), (0, 60)], close=True,
                       dxfattribs={"layer": "LINK"})
    return doc, msp


def _keepout_said(part) -> list[str]:
    return [w for w in part.warnings if "keep-out" in w]


# -- G1: keep-outs in a block reference that is itself left out ---------------
def test_keepout_in_a_dashed_insert_counts(tmp_path):
    """An INSERT's linetype reaches only its BYBLOCK children: the continuous
    keep-out circles in a dashed INSERT are drawn solid, so they count."""
    doc, msp = _doc()
    blk = doc.blocks.new("KO")
    for c in [(0, 0), (0, 60), (-72, 60), (28, 0.7)]:
        blk.add_circle(c, 12, dxfattribs={"layer": "KEEPOUT"})
    msp.add_blockref("KO", (72.5, 0), dxfattribs={"layer": "LINK", "linetype": "DASHED2"})
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert len(part.keepouts) == 4
    assert any(k.contains(Point(72.5, 0)) for k in part.keepouts)


def test_byblock_child_of_a_dashed_insert_is_still_a_construction_line(tmp_path):
    doc, msp = _doc()
    blk = doc.blocks.new("C")
    blk.add_lwpolyline([(0, 0), (10, 0), (10, 10), (0, 10)], close=True,
                       dxfattribs={"layer": "LINK-2", "linetype": "BYBLOCK"})
    msp.add_blockref("C", (200, 0), dxfattribs={"layer": "LINK", "linetype": "DASHED2"})
    doc.saveas(tmp_path / "c.dxf")
    part = load_part(tmp_path / "c.dxf")
    assert [lk.name for lk in part.links] == ["LINK"]


@pytest.mark.parametrize("state", ["frozen", "off", "defpoints"])
def test_keepout_in_a_hidden_insert_is_said(tmp_path, state):
    doc, msp = _doc()
    layer = "DEFPOINTS" if state == "defpoints" else "BLOCKS"
    lay = doc.layers.get(layer) if layer in doc.layers else doc.layers.add(layer)
    if state == "frozen":
        lay.freeze()
    elif state == "off":
        lay.off()
    doc.blocks.new("KO").add_circle((0, 0), 8, dxfattribs={"layer": "KEEPOUT"})
    msp.add_blockref("KO", (50, 10), dxfattribs={"layer": layer})
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert not part.keepouts
    said = _keepout_said(part)
    assert said and layer in said[0] and "block reference" in said[0]
    if state != "defpoints":
        assert "include_hidden" in said[0]
        again = load_part(tmp_path / "k.dxf", ImportSettings(include_hidden=True))
        assert len(again.keepouts) == 1


# -- G7: a keep-out drawn as a HATCH -------------------------------------------
def test_hatch_on_a_keepout_layer_is_a_keepout(tmp_path):
    doc, msp = _doc()
    h = msp.add_hatch(color=1, dxfattribs={"layer": "KEEPOUT"})
    h.paths.add_polyline_path([(40, 5), (60, 5), (60, 15), (40, 15)], is_closed=True)
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert [round(k.area, 6) for k in part.keepouts] == [200.0]


def test_hatch_edge_path_with_an_island_keeps_its_hole(tmp_path):
    """Edge paths (lines, arcs) are read like polyline paths; an island path
    is a hole of the keep-out, as the fill shows it."""
    doc, msp = _doc()
    h = msp.add_hatch(color=1, dxfattribs={"layer": "KEEPOUT"})
    edges = h.paths.add_edge_path()
    edges.add_arc((50, 10), 8, 0, 360)
    h.paths.add_polyline_path([(48, 8), (52, 8), (52, 12), (48, 12)], is_closed=True)
    doc.saveas(tmp_path / "k.dxf")
    (ko,) = load_part(tmp_path / "k.dxf").keepouts
    assert ko.area == pytest.approx(3.14159265 * 64 - 16, rel=1e-3)
    assert not ko.contains(Point(50, 10)) and ko.contains(Point(50, 16))


def test_hatch_drawn_over_its_boundary_is_one_keepout(tmp_path):
    doc, msp = _doc()
    msp.add_circle((50, 10), 8, dxfattribs={"layer": "KEEPOUT"})
    h = msp.add_hatch(color=1, dxfattribs={"layer": "KEEPOUT"})
    h.paths.add_edge_path().add_arc((50, 10), 8, 0, 360)
    doc.saveas(tmp_path / "k.dxf")
    assert len(load_part(tmp_path / "k.dxf").keepouts) == 1


def test_hatch_on_a_frozen_keepout_layer_is_said(tmp_path):
    doc, msp = _doc()
    doc.layers.get("KEEPOUT").freeze()
    h = msp.add_hatch(color=1, dxfattribs={"layer": "KEEPOUT"})
    h.paths.add_polyline_path([(40, 5), (60, 5), (60, 15), (40, 15)], is_closed=True)
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert not part.keepouts and _keepout_said(part)


def test_hatch_on_a_link_layer_is_still_annotation(tmp_path):
    doc, msp = _doc()
    h = msp.add_hatch(color=1, dxfattribs={"layer": "LINK"})
    h.paths.add_polyline_path([(10, 5), (30, 5), (30, 15), (10, 15)], is_closed=True)
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert len(part.links) == 1 and not part.links[0].holes


# -- G5: on a sheet, a keep-out beside a part ----------------------------------
def _sheet(tmp_path, zones, xs=(0, 150)):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    doc.layers.add("KEEPOUT")
    msp = doc.modelspace()
    for x in xs:
        msp.add_lwpolyline([(x, 0), (x + 100, 0), (x + 100, 20), (x + 40, 60), (x, 60)],
                           close=True, dxfattribs={"layer": "CUT"})
        msp.add_circle((x + 20, 20), 3, dxfattribs={"layer": "CUT"})
    for z in zones:
        msp.add_lwpolyline(z, close=True, dxfattribs={"layer": "KEEPOUT"})
    doc.saveas(tmp_path / "s.dxf")
    return DxfImporter().load_parts(tmp_path / "s.dxf", SHEET)


def test_sheet_keepout_beside_a_part_is_its_own(tmp_path):
    """A zone 1 mm below part 1's edge, where its pins go, is part 1's."""
    parts = _sheet(tmp_path, [[(10, -1), (90, -1), (90, -15), (10, -15)]])
    assert [len(p.keepouts) for p in parts] == [1, 0]
    assert not any("keep-out" in w for w in parts[0].warnings)


def test_sheet_keepout_between_two_parts_is_both_parts(tmp_path):
    parts = _sheet(tmp_path, [[(102, 2), (112, 2), (112, 12), (102, 12)]], xs=(0, 115))
    assert [len(p.keepouts) for p in parts] == [1, 1]


def test_sheet_keepout_far_from_every_part_is_said(tmp_path):
    parts = _sheet(tmp_path, [[(10, -100), (90, -100), (90, -115), (10, -115)]])
    assert [len(p.keepouts) for p in parts] == [0, 0]
    said = [w for w in parts[0].warnings if "keep-out" in w]
    assert len(said) == 1 and "every part" in said[0] and "first at (" in said[0]


# -- G3 / G4: common-line cuts ------------------------------------------------
def _rect_lines(x0, y0, x1, y1):
    return [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)),
            ((x0, y1), (x0, y0))]


def _cut(tmp_path, lines=(), polys=(), arcs=()):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    for a, b in lines:
        msp.add_line(a, b, dxfattribs={"layer": "CUT"})
    for pts in polys:
        msp.add_lwpolyline(pts, close=True, dxfattribs={"layer": "CUT"})
    for c, r, a0, a1 in arcs:
        msp.add_arc(c, r, a0, a1, dxfattribs={"layer": "CUT"})
    doc.saveas(tmp_path / "c.dxf")
    parts = DxfImporter().load_parts(tmp_path / "c.dxf", SHEET)
    return sorted(round(lk.area) for p in parts for lk in p.links), parts


@pytest.mark.parametrize("grid, want", [
    ([((30, 0), (30, 40)), ((0, 20), (60, 20))], [600] * 4),
    ([((30, 0), (30, 40)), ((60, 0), (60, 40)), ((0, 20), (90, 20))], [600] * 6),
])
def test_crossing_common_cut_lines_are_a_grid_of_parts(tmp_path, grid, want):
    width = 30 * len([g for g in grid if g[0][0] == g[1][0]]) + 30
    got, parts = _cut(tmp_path, lines=_rect_lines(0, 0, width, 40) + grid)
    assert got == want
    assert any("straight lines cross at (30.0, 20.0)" in w for w in parts[0].warnings)


@pytest.mark.parametrize("cuts, want", [
    ([((50, 0), (50, 30))], [1200, 1500]),
    ([((30, 0), (30, 30)), ((60, 0), (60, 30))], [900, 900, 900]),
    ([((30, 0), (30, 30)), ((0, 15), (90, 15))], [450, 450, 900, 900]),
])
def test_cut_lines_across_a_closed_polyline_outer_divide_it(tmp_path, cuts, want):
    got, _ = _cut(tmp_path, lines=cuts, polys=[[(0, 0), (90, 0), (90, 30), (0, 30)]])
    assert got == want


def test_cut_line_overshooting_the_edge_is_trimmed_and_said(tmp_path):
    got, parts = _cut(tmp_path, lines=_rect_lines(0, 0, 90, 30) + [((50, -0.5),
                                                                     (50, 30.5))])
    assert got == [1200, 1500]
    assert any("trimmed" in w and "0.5 mm" in w for w in parts[0].warnings)


def test_stray_line_touching_a_polyline_part_leaves_it_whole(tmp_path):
    """A line that ends on a part's edge at one end only does not cut it."""
    got, parts = _cut(tmp_path, lines=[((50, 0), (50, -20))],
                      polys=[[(0, 0), (90, 0), (90, 30), (0, 30)]])
    assert got == [2700]
    assert any("open ends" in w for w in parts[0].warnings)


def test_arc_across_a_line_is_one_outline_and_said(tmp_path):
    """A curve crossing a cut cannot be told from artwork: one outline (the
    union), and a warning names the crossing."""
    lines = _rect_lines(0, 0, 90, 30) + [((50, 0), (50, 30))]
    got, parts = _cut(tmp_path, lines=lines, arcs=[((50, 30), 10, 180, 360)])
    assert got == [2700]
    said = [w for w in parts[0].warnings if "cross" in w]
    assert said and "(50.0, 20.0)" in said[0]

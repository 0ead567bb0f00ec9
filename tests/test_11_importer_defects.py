"""Drawings that used to give a wrong part without a word: keep-outs that
vanished, sheared blocks, merged or invented parts, units read as mm, a
mirrored drawing with another link 1, XCLIP'd blocks read whole."""

from __future__ import annotations

import math

import ezdxf
import numpy as np
import pytest
from common import SAMPLE_FILES
from shapely.geometry import Polygon

from fixturegen.errors import ImportFailure, NoForceClosure, NoLinks
from fixturegen.importers import ImportSettings, load_part
from fixturegen.importers.dxf import DxfImporter, read_outlines

SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")


def _doc(units=4):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = units
    return doc


def _plate(msp, x0=0.0, y0=0.0, w=100.0, h=60.0, layer="LINK"):
    msp.add_lwpolyline([(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)], close=True,
                       dxfattribs={"layer": layer})


# -- keep-outs -------------------------------------------------------------
@pytest.mark.parametrize("how", ["entity", "layer", "arc0", "arc90"])
def test_keepout_counts_whatever_its_linetype(tmp_path, how):
    doc = _doc()
    doc.linetypes.add("DASHED", pattern=[0.6, 0.5, -0.1], description="- -")
    lay = doc.layers.add("KEEPOUT")
    if how == "layer":
        lay.dxf.linetype = "DASHED"
    msp = doc.modelspace()
    _plate(msp)
    attrs = {"layer": "KEEPOUT"}
    if how == "entity":
        attrs["linetype"] = "DASHED"
    if how.startswith("arc"):
        start = 0.0 if how == "arc0" else 90.0
        msp.add_arc((50, 30), 8, start, start + 360, dxfattribs=attrs)
    else:
        msp.add_lwpolyline([(40, 20), (60, 20), (60, 40), (40, 40)], close=True,
                           dxfattribs=attrs)
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert len(part.keepouts) == 1
    assert part.keepouts[0].contains(Polygon([(49, 29), (51, 29), (51, 31)]))


@pytest.mark.parametrize("state", ["frozen", "off"])
def test_keepout_on_a_hidden_layer_is_said(tmp_path, state):
    doc = _doc()
    lay = doc.layers.add("KEEPOUT")
    lay.freeze() if state == "frozen" else lay.off()
    msp = doc.modelspace()
    _plate(msp)
    msp.add_circle((50, 30), 8, dxfattribs={"layer": "KEEPOUT"})
    doc.saveas(tmp_path / "k.dxf")
    part = load_part(tmp_path / "k.dxf")
    assert not part.keepouts
    said = [w for w in part.warnings if "keep-out" in w]
    assert said and "KEEPOUT" in said[0] and "include_hidden" in said[0]
    again = load_part(tmp_path / "k.dxf", ImportSettings(include_hidden=True))
    assert len(again.keepouts) == 1


def test_result_json_lists_the_hidden_keepout(tmp_path):
    """The warning reaches result.json's top-level ``warnings``."""
    from fixturegen.options import SolveOptions
    from fixturegen.solver import solve

    doc = _doc()
    doc.layers.add("KEEPOUT").freeze()
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (100, 0), (100, 20), (40, 60), (0, 60)], close=True,
                       dxfattribs={"layer": "LINK"})
    msp.add_circle((50, 10), 8, dxfattribs={"layer": "KEEPOUT"})
    doc.saveas(tmp_path / "k.dxf")
    result = solve(load_part(tmp_path / "k.dxf"),
                   SolveOptions(candidates=300, restarts=2, kicks=2, tolerances=False))
    doc_json = result.to_json()
    assert any("keep-out" in w for w in doc_json["warnings"])


# -- geometry ----------------------------------------------------------------
def test_rotated_block_in_a_non_uniformly_scaled_block_is_exact(tmp_path):
    doc = _doc()
    inner = doc.blocks.new("INNER")
    inner.add_lwpolyline([(0, 0), (40, 0), (40, 10), (0, 10)], close=True)
    inner.add_circle((20, 5), 2)
    outer = doc.blocks.new("OUTER")
    outer.add_blockref("INNER", (0, 0), dxfattribs={"rotation": 30})
    doc.modelspace().add_blockref("OUTER", (100, 0), dxfattribs={"xscale": 2, "yscale": 1,
                                                                   "layer": "LINK"})
    doc.saveas(tmp_path / "n.dxf")
    link = load_part(tmp_path / "n.dxf").links[0]
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    want = np.array([(0, 0), (40, 0), (40, 10), (0, 10)], float) @ np.array([[c, s], [-s, c]])
    want[:, 0] = want[:, 0] * 2 + 100
    got = link.outer.flatten(0.01)
    for p in want:
        assert np.hypot(*(got - p).T).min() < 1e-6
    # the circle is a sheared circle: an ellipse of area 2 * pi * 2^2
    assert link.area == pytest.approx(2 * 400 - 2 * math.pi * 4, rel=1e-4)


def test_common_line_cut_is_two_parts(tmp_path):
    doc = _doc()
    msp = doc.modelspace()
    for a, b in [((0, 0), (90, 0)), ((90, 0), (90, 20)), ((90, 20), (50, 20)),
                 ((50, 20), (50, 30)), ((50, 30), (0, 30)), ((0, 30), (0, 0)),
                 ((50, 0), (50, 20))]:  # the common line ends on the bottom edge
        msp.add_line(a, b, dxfattribs={"layer": "CUT"})
    doc.saveas(tmp_path / "c.dxf")
    parts = DxfImporter().load_parts(tmp_path / "c.dxf", SHEET)
    assert sorted(round(p.links[0].area) for p in parts) == [800, 1500]


def test_part_in_a_cut_out_is_a_part_of_its_own(tmp_path):
    doc = _doc()
    msp = doc.modelspace()
    _plate(msp, w=200, h=120, layer="0")
    msp.add_lwpolyline([(20, 20), (120, 20), (120, 100), (20, 100)], close=True)  # window
    _plate(msp, 40, 40, 50, 30, layer="0")  # a plate nested in the window ...
    msp.add_circle((65, 55), 4)  # ... with a hole of its own
    msp.add_circle((160, 60), 5)
    doc.saveas(tmp_path / "w.dxf")
    parts = DxfImporter().load_parts(tmp_path / "w.dxf", SHEET)
    assert sorted(len(p.links[0].holes) for p in parts) == [1, 2]
    assert not any("border" in w for w in parts[0].warnings)


def test_concentric_holes_of_other_sizes_are_no_hinge(tmp_path):
    """A washer (10 mm bore) in a plate's 40 mm round cut-out: two parts."""
    doc = _doc()
    msp = doc.modelspace()
    _plate(msp, w=120, h=80, layer="0")
    msp.add_circle((40, 40), 20)
    msp.add_circle((40, 40), 15)  # the washer ...
    msp.add_circle((40, 40), 5)  # ... and its bore
    msp.add_circle((100, 40), 4)
    doc.saveas(tmp_path / "h.dxf")
    parts = DxfImporter().load_parts(tmp_path / "h.dxf", SHEET)
    assert len(parts) == 2 and all(p.n == 1 for p in parts)


@pytest.mark.parametrize("start", [0.0, 90.0])
def test_full_circle_arc_hole_counts(tmp_path, start):
    doc = _doc()
    msp = doc.modelspace()
    _plate(msp)
    msp.add_arc((30, 30), 5, start, start + 360, dxfattribs={"layer": "LINK"})
    doc.saveas(tmp_path / "a.dxf")
    link = load_part(tmp_path / "a.dxf").links[0]
    assert len(link.holes) == 1
    assert link.area == pytest.approx(6000 - math.pi * 25, rel=1e-5)


# -- units -------------------------------------------------------------------
@pytest.mark.parametrize("code,mm", [(8, 25.4e-6), (9, 0.0254), (10, 914.4),
                                     (21, 1200 / 3.937), (14, 100.0)])
def test_every_known_unit_converts(tmp_path, code, mm):
    doc = _doc(code)
    _plate(doc.modelspace())
    doc.saveas(tmp_path / "u.dxf")
    part = load_part(tmp_path / "u.dxf")
    assert part.unit_scale == pytest.approx(mm, rel=1e-12)
    assert part.links[0].area == pytest.approx(6000 * mm * mm, rel=1e-9)


def test_unknown_units_are_refused_unless_set(tmp_path):
    doc = _doc(4)
    _plate(doc.modelspace())
    doc.saveas(tmp_path / "u.dxf")
    raw = (tmp_path / "u.dxf").read_text()
    i = raw.index("$INSUNITS")
    head, tail = raw[:i], raw[i:]
    tail = tail.replace("\n 70\n4\n", "\n 70\n99\n", 1)
    (tmp_path / "u.dxf").write_text(head + tail)
    with pytest.raises(ImportFailure) as info:
        load_part(tmp_path / "u.dxf")
    assert "$INSUNITS=99" in str(info.value) and "units:" in str(info.value)
    assert load_part(tmp_path / "u.dxf", ImportSettings(units="mil")).unit_scale == 0.0254


# -- a mirrored drawing ------------------------------------------------------
def _assert_mirrored(part, mirror):
    """Link k of the mirrored part is the mirror image of link k, or the chain
    reads the same from both ends (then either end gives a congruent part)."""
    def image(a, b):
        return all(np.allclose(y.centroid, (-x.centroid[0], x.centroid[1]), atol=1e-6)
                   for x, y in zip(a, b, strict=True))

    if image(part.links, mirror.links):
        return
    areas = [lk.area for lk in part.links]
    arms = [np.hypot(*(h.point - part.links[h.links[0]].centroid)) for h in part.hinges]
    back = [np.hypot(*(h.point - part.links[h.links[1]].centroid)) for h in part.hinges]
    assert areas == pytest.approx(areas[::-1], rel=1e-9)
    assert arms == pytest.approx(back[::-1], rel=1e-6)
    assert image(part.links[::-1], mirror.links)


def _mirrored(src, dst):
    """The drawing mirrored about the y axis, as one mirrored INSERT of it."""
    doc = ezdxf.readfile(src)
    blk = doc.blocks.new("MIRROR_ALL")
    msp = doc.modelspace()
    for e in list(msp):
        msp.move_to_layout(e, blk)
    msp.add_blockref("MIRROR_ALL", (0, 0), dxfattribs={"xscale": -1})
    doc.saveas(dst)


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=lambda p: p.stem)
def test_mirrored_sample_keeps_its_link_order(tmp_path, path):
    settings = ImportSettings(hinge_source="holes") if "holes" in path.stem else None
    part = load_part(path, settings)
    _mirrored(path, tmp_path / path.name)
    mirror = load_part(tmp_path / path.name, settings)
    # link k of the mirrored drawing is the mirror image of link k (names go
    # left to right, so they may swap; centroids mirror)
    assert [lk.area for lk in mirror.links] == pytest.approx([lk.area for lk in part.links],
                                                             rel=1e-9)
    _assert_mirrored(part, mirror)


def test_equal_area_end_links_mirror(tmp_path):
    """Two end links of one area: link 1 is picked by the chain's shape, so the
    mirrored drawing gets the mirror image of link 1, not the other end."""
    doc = _doc()
    msp = doc.modelspace()
    # L-A (short arm with hinge at its tip) - L-B - L-C (long arm, same area)
    msp.add_lwpolyline([(0, 0), (40, 0), (40, 10), (0, 10)], close=True,
                       dxfattribs={"layer": "LINK-A"})
    msp.add_lwpolyline([(35, -5), (95, -5), (95, 15), (35, 15)], close=True,
                       dxfattribs={"layer": "LINK-B"})
    msp.add_lwpolyline([(90, 0), (110, 0), (110, 20), (90, 20)], close=True,
                       dxfattribs={"layer": "LINK-C"})
    msp.add_point((37.5, 5), dxfattribs={"layer": "HINGE"})
    msp.add_point((92.5, 5), dxfattribs={"layer": "HINGE"})
    doc.saveas(tmp_path / "m.dxf")
    part = load_part(tmp_path / "m.dxf")
    assert part.links[0].area == pytest.approx(part.links[-1].area)
    _mirrored(tmp_path / "m.dxf", tmp_path / "mm.dxf")
    mirror = load_part(tmp_path / "mm.dxf")
    for a, b in zip(part.links, mirror.links, strict=True):
        assert b.centroid == pytest.approx((-a.centroid[0], a.centroid[1]), abs=1e-6)
    # the same base link: the mirrored fixture, the same Q1
    from fixturegen.options import SolveOptions
    from fixturegen.solver import solve

    quick = SolveOptions(candidates=400, restarts=2, kicks=2, tolerances=False)
    q = [solve(p, quick).to_json()["quality"]["final"] for p in (part, mirror)]
    assert q[0] == pytest.approx(q[1], rel=1e-6)


# -- XCLIP -------------------------------------------------------------------
def test_xclipped_block_is_said(tmp_path):
    from ezdxf.xclip import XClip

    doc = _doc()
    blk = doc.blocks.new("PLATE")
    _plate(blk, layer="0")
    ref = doc.modelspace().add_blockref("PLATE", (0, 0), dxfattribs={"layer": "LINK"})
    XClip(ref).set_block_clipping_path([(0, 0), (50, 0), (50, 60), (0, 60)])
    doc.saveas(tmp_path / "x.dxf")
    part = load_part(tmp_path / "x.dxf")
    assert any("XCLIP" in w for w in part.warnings)


# -- Inkscape, hints, version -------------------------------------------------
def test_closed_two_vertex_polylines_are_open_pieces(tmp_path):
    """Inkscape flags the straight pieces of an outline closed: they join the
    SPLINEs into one outline."""
    doc = ezdxf.new("R2000")
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (100, 0)], close=True, dxfattribs={"layer": "Layer 1"})
    msp.add_spline([(100, 0), (120, 30), (100, 60)], dxfattribs={"layer": "Layer 1"})
    msp.add_lwpolyline([(100, 60), (0, 60)], close=True, dxfattribs={"layer": "Layer 1"})
    msp.add_lwpolyline([(0, 60), (0, 0)], close=True, dxfattribs={"layer": "Layer 1"})
    doc.saveas(tmp_path / "i.dxf")
    parts = DxfImporter().load_parts(tmp_path / "i.dxf", SHEET)
    assert len(parts) == 1 and parts[0].links[0].area > 6000


def test_no_link_layer_hint_names_links_star(tmp_path):
    doc = _doc()
    _plate(doc.modelspace(), layer="0")
    doc.saveas(tmp_path / "p.dxf")
    with pytest.raises(NoLinks) as info:
        DxfImporter().load_parts(tmp_path / "p.dxf", ImportSettings(parts="each"))
    assert 'links: "*"' in str(info.value) and "sheet" in str(info.value)


def test_check_names_the_version_the_file_says(tmp_path):
    doc = ezdxf.new("R2000")
    _plate(doc.modelspace())
    doc.saveas(tmp_path / "v.dxf")
    raw = (tmp_path / "v.dxf").read_text().replace("AC1015", "AC1014", 1)
    (tmp_path / "v.dxf").write_text(raw)
    _, report = DxfImporter().load_with_report(tmp_path / "v.dxf")
    assert report.dxf_version == "AC1014"


@pytest.mark.parametrize("hole,word", [(None, "flat"), ((0, 0, 5), "centred"),
                                       ((12, 0, 5), "use_holes")])
def test_disc_without_force_closure_says_why(tmp_path, hole, word):
    from fixturegen.options import SolveOptions
    from fixturegen.solver import solve

    doc = _doc()
    msp = doc.modelspace()
    msp.add_circle((0, 0), 30, dxfattribs={"layer": "LINK"})
    if hole:
        msp.add_circle(hole[:2], hole[2], dxfattribs={"layer": "LINK"})
    doc.saveas(tmp_path / "d.dxf")
    with pytest.raises(NoForceClosure) as info:
        solve(load_part(tmp_path / "d.dxf"), SolveOptions(candidates=200))
    assert "disc" in str(info.value) and word in str(info.value)


def test_a_disc_holds_on_holes_only_where_a_pin_fits_them(tmp_path):
    """use_holes helps a disc only when its off-centre holes are wider than the
    pin (docs/mechanics.md, round parts): bolt holes narrower than the pin do not."""
    from fixturegen.options import SolveOptions
    from fixturegen.solver import solve

    def disc(hole_d: float):
        doc = _doc()
        msp = doc.modelspace()
        msp.add_circle((0, 0), 40, dxfattribs={"layer": "LINK"})
        for a in (0.0, 2.1, 4.2):
            msp.add_circle((20 * math.cos(a), 20 * math.sin(a)), hole_d / 2,
                           dxfattribs={"layer": "LINK"})
        doc.saveas(tmp_path / f"d{hole_d:g}.dxf")
        return tmp_path / f"d{hole_d:g}.dxf"

    opts = SolveOptions(candidates=400, use_holes=True, tolerances=False)
    with pytest.raises(NoForceClosure, match="no wider than the pin"):
        solve(load_part(disc(5.5)), opts)
    assert solve(load_part(disc(8.0)), opts).force_closure
    with pytest.raises(NoForceClosure, match="use_holes: true"):
        solve(load_part(disc(8.0)), opts.with_changes(use_holes=False))


# -- a sheet: one bad outline fails alone -------------------------------------
def test_one_open_outline_fails_alone(tmp_path):
    doc = _doc()
    msp = doc.modelspace()
    _plate(msp, 0, 0, 50, 30)
    _plate(msp, 100, 0, 50, 30)
    for a, b in [((200, 0), (250, 0)), ((250, 0), (250, 30)), ((250, 30), (200, 30))]:
        msp.add_line(a, b, dxfattribs={"layer": "LINK"})  # open: one side missing
    doc.saveas(tmp_path / "s.dxf")
    sheet = DxfImporter().load_sheet(tmp_path / "s.dxf", ImportSettings(parts="each"))
    assert len(sheet.parts) == 2
    assert sheet.failures and all("open" in str(f) for f in sheet.failures)
    assert str(sheet.failures[0]).startswith("s.dxf")
    with pytest.raises(ImportFailure):
        DxfImporter().load(tmp_path / "s.dxf")  # one part: the drawing fails


def test_outlines_api_unchanged_for_a_plain_drawing(tmp_path):
    doc = _doc()
    _plate(doc.modelspace())
    doc.saveas(tmp_path / "p.dxf")
    out = read_outlines(tmp_path / "p.dxf")
    assert len(out.outlines) == 1 and not out.warnings[1:]

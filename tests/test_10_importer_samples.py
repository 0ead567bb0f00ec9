"""Every sample imports as designed; every bad sample fails with its own error."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
import shapely
from common import SAMPLES
from ezdxf import path as dxfpath
from shapely.geometry import LineString

from fixturegen import errors
from fixturegen.importers import ImportSettings
from fixturegen.importers.describe import describe
from fixturegen.importers.dxf import DxfImporter, read_outlines
from fixturegen.model import Arc, Curve, Segment

_spec = importlib.util.spec_from_file_location("importer_samples_generate",
                                               SAMPLES / "generate.py")
GEN = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(GEN)
HOLES = ImportSettings(hinge_source="holes")


def independent_area(file: Path, layer: str, scale: float = 1.0) -> float:
    """Material area of the one link on ``layer`` from ezdxf's own path
    flattening, pieces merged by shapely: the largest ring minus the others."""
    doc = ezdxf.readfile(file)
    lines = []
    for e in doc.modelspace().query(f'*[layer=="{layer}"]'):
        v = np.array([(p.x, p.y) for p in dxfpath.make_path(e).flattening(1e-4)])
        if len(v) > 1 and np.ptp(v, axis=0).max() > 0:
            lines.append(LineString(v * scale))
    merged = shapely.line_merge(shapely.set_precision(shapely.union_all(lines), 1e-6))
    areas = sorted((shapely.Polygon(g.coords).area for g in shapely.get_parts(merged)
                    if g.is_ring), reverse=True)
    return areas[0] - sum(areas[1:])


def stadium(w: float, length: float, a: float, holes: int, r: float) -> float:
    return 2 * w * length + math.pi * a * w - holes * math.pi * r * r


# name -> (links in chain order, holes per link, hinge points, units, settings)
EXPECTED = {
    "pliers": (["LINK-1", "LINK-2"], [1, 1], [(60, 0)], "mm", None),
    "scissors": (["LINK-UPPER", "LINK-LOWER"], [2, 2], [(0, 0)], "mm", None),
    "stapler": (["LINK-BASE", "LINK-ARM"], [1, 1], [(6, 24)], "mm", None),
    "laptop": (["LINK-BASE", "LINK-LID"], [1, 1], [(6, 6)], "mm", None),
    "truck": (["LINK-BODY", "LINK-TIPPER"], [1, 1], [(7.62, 41.91)], "in", None),
    "chain3": (["LINK-1", "LINK-2", "LINK-3"], [1, 2, 1],
               GEN._chain_centres(3, 80.0, [10.0, -35.0, 40.0])[1:-1], "mm", None),
    "chain5": ([f"LINK-{k}" for k in range(1, 6)], [1, 2, 2, 2, 1],
               np.array(GEN._chain_centres(5, 6.0, [0.0, 30.0, -50.0, 45.0, -30.0])[1:-1]) * 10,
               "cm", None),
    "bracket": (["LINK-BRACKET"], [3], [], "mm", None),
    "caliper_holes": (["LINK-LEG-R", "LINK-LEG-L"], [1, 1], [(0, 120)], "mm", HOLES),
}


@pytest.fixture(scope="module")
def importer_parts():
    out = {}
    for name, exp in EXPECTED.items():
        out[name] = DxfImporter().load_with_report(SAMPLES / f"{name}.dxf", exp[4])
    return out


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_sample_links_hinges_order(name, importer_parts):
    names, holes, hinges, units, _ = EXPECTED[name]
    part, report = importer_parts[name]
    assert [lk.name for lk in part.links] == names
    assert [len(lk.holes) for lk in part.links] == holes
    assert part.hinge_points == pytest.approx(np.array(hinges).reshape(-1, 2), abs=1e-6)
    assert [h.links for h in part.hinges] == [(j, j + 1) for j in range(len(hinges))]
    assert part.source_units == units and part.source == f"{name}.dxf" and part.name == name
    assert len(report.link_entities) == part.n and min(report.link_entities) >= 2 - (
        part.n == 1)
    text = describe(part, report)
    assert all(lk.name in text for lk in part.links) and "chain:" in text


@pytest.mark.parametrize("name", ["pliers", "scissors", "stapler", "truck", "bracket",
                                  "caliper_holes"])
def test_sample_areas_match_independent_flattening(name, importer_parts):
    part, _ = importer_parts[name]
    scale = part.unit_scale
    for link in part.links:
        expected = independent_area(SAMPLES / f"{name}.dxf", link.name, scale)
        assert link.area == pytest.approx(expected, rel=1e-4)


def test_sample_areas_analytic(importer_parts):
    chain5, _ = importer_parts["chain5"]
    holes = [1, 2, 2, 2, 1]
    for link, k in zip(chain5.links, holes, strict=True):
        assert link.area == pytest.approx(stadium(8, 60, 10, k, 3), rel=1e-4)
    laptop, _ = importer_parts["laptop"]
    panel = 150 * 12 - 3 * (4 - math.pi)
    assert laptop.links[0].area == pytest.approx(panel - math.pi * 2.5**2, rel=1e-4)
    assert laptop.links[1].area == pytest.approx(0.768 * (panel - math.pi * 2.5**2), rel=1e-4)


def test_pieces_keep_exact_curves(importer_parts):
    kinds = lambda name: {type(p) for lk in importer_parts[name][0].links  # noqa: E731
                          for lp in lk.loops for p in lp.pieces}
    assert kinds("pliers") == {Segment, Arc}
    assert kinds("scissors") == {Segment, Arc}
    assert Curve in kinds("stapler") and Curve in kinds("chain5")
    assert Curve in kinds("laptop")  # non-uniformly scaled bulge arcs become ellipses
    ring = importer_parts["scissors"][0].links[0].outer.pieces
    arcs = [p for p in ring if isinstance(p, Arc)]
    assert arcs and arcs[0].radius == pytest.approx(16.0)


def test_curve_tangents_are_exact(importer_parts):
    """Sampled curves carry their own derivative: at any arclength the tangent
    is within 0.5 degree of the chord direction through close neighbours."""
    part, _ = importer_parts["stapler"]
    curves = [p for lk in part.links for p in lk.outer.pieces if isinstance(p, Curve)]
    for c in curves:
        s = np.linspace(0, c.length, 400)[1:-1]
        pts, tan = c.evaluate(s)
        ahead, _ = c.evaluate(s + 1e-3)
        behind, _ = c.evaluate(s - 1e-3)
        chord = ahead - behind
        chord /= np.linalg.norm(chord, axis=1, keepdims=True)
        ang = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", chord, tan), -1, 1)))
        assert np.median(ang) < 0.1 and np.percentile(ang, 95) < 0.5


def test_units_and_warnings(importer_parts):
    assert importer_parts["truck"][0].unit_scale == pytest.approx(25.4)
    assert importer_parts["chain5"][0].unit_scale == pytest.approx(10.0)
    bracket = importer_parts["bracket"][0]
    assert any("no units" in w for w in bracket.warnings)
    assert any("duplicate" in w for w in bracket.warnings)
    over = DxfImporter().load(SAMPLES / "bracket.dxf", ImportSettings(units="inch"))
    assert over.unit_scale == pytest.approx(25.4) and not any("no units" in w
                                                              for w in over.warnings)
    assert over.links[0].area == pytest.approx(bracket.links[0].area * 25.4**2, rel=1e-9)


def test_keepouts_in_mm(importer_parts):
    truck, _ = importer_parts["truck"]
    assert len(truck.keepouts) == 1
    assert truck.keepouts[0].area == pytest.approx(0.7 * 0.6 * 25.4**2, rel=1e-6)


def test_base_link_overrides_chain_end():
    part = DxfImporter().load(SAMPLES / "chain3.dxf", ImportSettings(base_link="LINK-3"))
    assert [lk.name for lk in part.links] == ["LINK-3", "LINK-2", "LINK-1"]
    with pytest.raises(errors.ChainError, match="not a chain end"):
        DxfImporter().load(SAMPLES / "chain3.dxf", ImportSettings(base_link="LINK-2"))


def test_caliper_needs_holes_mode():
    with pytest.raises(errors.ChainError, match="disconnected"):
        DxfImporter().load(SAMPLES / "caliper_holes.dxf")


def test_read_outlines_without_chain_validation():
    out = read_outlines(SAMPLES / "bad" / "tree.dxf")
    assert out.count == 4 and len(out.of_role("link")) == 4


def test_plugin_entry_point():
    from fixturegen.importers import load_part

    assert load_part(SAMPLES / "pliers.dxf").n == 2


# file -> (error class, text the message must contain: the file and the place)
BAD = {
    "not_a_dxf.dxf": (errors.NotADrawing, "not a DXF"),
    "dwg_renamed.dxf": (errors.NotADrawing, "DWG"),
    "empty.dxf": (errors.NotADrawing, "empty"),
    "truncated.dxf": (errors.NotADrawing, "truncated"),
    "no_links.dxf": (errors.NoLinks, "layers: OUTLINE"),
    "open_outline.dxf": (errors.OpenOutline,
                         "open outline on layer LINK-2: gap of 0.50 mm at (12.0, 40.5)"),
    "self_intersecting.dxf": (errors.SelfIntersection, "LINK-1 crosses itself at (40.0, 20.0)"),
    "hinge_in_one_link.dxf": (errors.HingeError, "(40.0, 0.0) lies only in link LINK-1"),
    "hinge_in_no_link.dxf": (errors.HingeError, "(80.0, 40.0) lies in no link"),
    "hinge_in_three_links.dxf": (errors.HingeError, "(0.0, 0.0) lies in 3 links"),
    "tree.dxf": (errors.ChainError, "tree): link LINK-HUB is joined to 3 links"),
    "cycle.dxf": (errors.ChainError, "cycle"),
    "disconnected.dxf": (errors.ChainError, "links LINK-3 are not joined to LINK-1, LINK-2"),
    "duplicate_hinge.dxf": (errors.DuplicateHinge, "(65.0, 0.0) and (95.0, 0.0) both join"),
    "zero_area.dxf": (errors.ZeroArea, "LINK-1 at (50.0, 0.0) encloses no area"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_sample_fails_with_its_error(name):
    cls, text = BAD[name]
    with pytest.raises(errors.ImportFailure) as info:
        DxfImporter().load(SAMPLES / "bad" / name)
    assert type(info.value) is cls
    assert str(info.value).startswith(f"{name}: ") and info.value.source == name
    assert text in str(info.value)


def test_every_bad_file_is_covered():
    assert {p.name for p in (SAMPLES / "bad").glob("*.dxf")} == set(BAD)


def test_missing_file_is_an_import_failure(tmp_path):
    with pytest.raises(errors.NotADrawing, match="cannot read"):
        DxfImporter().load(tmp_path / "nope.dxf")


def test_ten_thousand_entities_import(tmp_path):
    """Correct on 10,000 entities (its time is measured in benchmarks/bench_import.py;
    the bound here only catches a quadratic blow-up, 30x the idle 2 s)."""
    import time

    spec = importlib.util.spec_from_file_location(
        "importer_bench", Path(__file__).resolve().parents[1] / "benchmarks" / "bench_import.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    n = bench.big_drawing(tmp_path / "big.dxf")
    t0 = time.perf_counter()
    part = DxfImporter().load(tmp_path / "big.dxf")
    assert n >= 9_999 and part.n == 5 and len(part.hinges) == 4
    assert time.perf_counter() - t0 < 60

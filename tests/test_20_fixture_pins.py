"""Finite pins, keep-outs, allowed links, reach and spacing, checked on the
solver's output with shapely alone (not with the rules' own code)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from common import SAMPLES, SEARCH, load_sample
from shapely.geometry import Point, Polygon

from fixturegen import solve
from fixturegen.candidates import sample_candidates
from fixturegen.testing import bar_chain, plate_with_hole, random_chain

CODE_PARTS = {"bar_chain3": lambda: bar_chain(3), "plate": plate_with_hole,
              "random4": lambda: random_chain(4, np.random.default_rng(3))}


def pin_problems(result, clearance: float = 0.0) -> list[str]:
    """Every way a pin of the result cuts the part, by shapely on the output."""
    part = result.part
    out = []
    for lc in result.locators:
        r = 0.5 * lc.pin_diameter
        disc = Point(lc.pin_center).buffer(r, quad_segs=64)
        p, n = np.array(lc.point), np.array(lc.normal)
        # the pin is tangent at the contact, on the side away from the material
        if np.linalg.norm(np.array(lc.pin_center) - (p - r * n)) > 1e-5:
            out.append(f"{lc.id}: centre not tangent at the contact")
        for j, lk in enumerate(part.links):
            poly = lk.polygon
            tol = 2.0 * lk.flatten_tol + 1e-6 * part.size + 1e-6
            depth = r - shapely.distance(Point(lc.pin_center), poly)
            if j == lc.link - 1:
                area = disc.intersection(poly).area
                if depth > tol and area > 1e-6 * disc.area:
                    out.append(f"{lc.id}: overlaps its link by {area:.3g} mm^2")
            elif depth + clearance > tol:
                out.append(f"{lc.id}: {clearance - depth:.4f} mm from link {j + 1}, "
                           f"needs {clearance}")
    return out


def test_pins_never_overlap_any_sample(sample_result):
    assert sample_result.force_closure
    assert pin_problems(sample_result) == []


def _moved_centres(result, rng, count):
    """Pin centres ``(count, k, 2)`` for random placements inside the intervals."""
    out = []
    for lc in result.locators:
        loop = result.part.links[lc.link - 1].loops[lc.loop]
        minus, plus = lc.tolerance_mm
        s = lc.s + rng.uniform(-minus, plus, count)
        s[:2] = (lc.s - minus, lc.s + plus)  # both ends too
        pts, nrm = loop.normals(s)
        out.append(pts - 0.5 * lc.pin_diameter * nrm)
    return np.stack(out, axis=1)


def test_pins_stay_apart_anywhere_in_their_intervals(sample_result):
    res = sample_result
    need = res.options.pin_diameter + res.options.min_pin_gap
    centres = _moved_centres(res, np.random.default_rng(0), 2000)
    k = centres.shape[1]
    for i in range(k):
        for j in range(i + 1, k):
            # every placement of i against every placement of j
            d = np.linalg.norm(centres[:, i, None, :] - centres[None, :, j, :], axis=2)
            assert d.min() >= need - 1e-6, (res.locators[i].id, res.locators[j].id, d.min())


@pytest.mark.parametrize("name", CODE_PARTS)
def test_pins_keep_clearance_from_other_links(name):
    res = solve(CODE_PARTS[name](), SEARCH.with_changes(pin_clearance=1.5))
    assert pin_problems(res, clearance=1.5) == []


def test_pin_rule_rejects_a_pocket_the_pin_cannot_reach():
    """A 4 mm slot: a 6 mm pin cannot touch its floor or walls; an ideal point could."""
    from fixturegen.model import Link, Part
    from fixturegen.testing import polygon_loop

    outer = polygon_loop([(0, 0), (60, 0), (60, 40), (32, 40), (32, 15), (28, 15), (28, 40),
                          (0, 40)])
    part = Part((Link("LINK-U", outer),))
    res = solve(part, SEARCH)
    slot = Polygon([(28, 15), (32, 15), (32, 40), (28, 40)])
    walls = slot.buffer(1e-6)  # the slot's walls and floor, not its open mouth
    for lc in res.locators:
        assert not walls.covers(Point(lc.point)), lc
    assert pin_problems(res) == []
    # the rule, not the search, keeps pins out: ideal points may sit in the slot
    points, _ = sample_candidates(part, SEARCH.with_changes(check_pins=False))
    pins, _ = sample_candidates(part, SEARCH)
    assert shapely.covers(walls, shapely.points(points.points)).sum() > 50
    assert not shapely.covers(walls, shapely.points(pins.points)).any()


def test_min_pin_gap_is_kept():
    part = bar_chain(2)
    gap = 8.0
    res = solve(part, SEARCH.with_changes(min_pin_gap=gap))
    c = np.array([lc.pin_center for lc in res.locators])
    dist = np.linalg.norm(c[:, None] - c[None], axis=2)[np.triu_indices(len(c), 1)]
    assert dist.min() >= res.options.pin_diameter + gap - 1e-9


def test_keepouts_from_config_and_drawing_are_kept():
    part = plate_with_hole()
    free = solve(part, SEARCH)
    # a keep-out around the first locator of the free solution must push it away
    p = np.array(free.locators[0].point)
    box = tuple(map(tuple, p + np.array([[-6, -6], [6, -6], [6, 6], [-6, 6]])))
    res = solve(part, SEARCH.with_changes(keepouts=(box,)))
    ko = Polygon(box)
    for lc in res.locators:
        assert Point(lc.pin_center).buffer(0.5 * lc.pin_diameter).distance(ko) > 0, lc
    truck = SAMPLES / "truck.dxf"
    if truck.exists():
        t = solve(load_sample(truck), SEARCH)
        assert t.part.keepouts, "truck.dxf draws a keep-out"
        zone = shapely.union_all(list(t.part.keepouts))
        for lc in t.locators:
            assert Point(lc.pin_center).buffer(0.5 * lc.pin_diameter).distance(zone) > 0, lc


def test_allowed_links_and_reachable_region():
    part = bar_chain(3)
    free = solve(part, SEARCH)
    assert 2 in {lc.link for lc in free.locators}
    res = solve(part, SEARCH.with_changes(allowed_links=(1, 3)))
    assert {lc.link for lc in res.locators} <= {1, 3}
    # reachable: everything but the far end of the last link
    b = shapely.bounds(shapely.union_all([lk.polygon for lk in part.links]))
    x_cut = b[0] + 0.85 * (b[2] - b[0])
    assert max(lc.point[0] for lc in free.locators) > x_cut
    region = ((b[0] - 5, b[1] - 5), (x_cut, b[1] - 5), (x_cut, b[3] + 5), (b[0] - 5, b[3] + 5))
    res = solve(part, SEARCH.with_changes(reachable=(region,)))
    for lc in res.locators:
        assert Polygon(region).covers(Point(lc.point)), lc

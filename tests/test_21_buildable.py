"""Buildable to tolerance: the claims, checked on the physics rather than the code.

- Holes drilled anywhere in their position zones (plus the fit's play): the
  part settles on the displaced pins (solved here from the geometry alone,
  shapely distances on finely flattened outlines), every contact stays inside
  its certified interval and Q1 (by Qhull) stays at least alpha * Q1.
- The part grown by its profile tolerance is cut by no pin but at its own
  contact; pins keep the web between their holes.
- The tradeoff never rises with the zone, its required row is quality.final,
  and the alternatives differ from the design in at least two contacts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from common import SAMPLES, SEARCH
from scipy.optimize import brentq, least_squares
from scipy.spatial import ConvexHull
from shapely.geometry import LineString, Point

from fixturegen import solve
from fixturegen.importers import load_part
from fixturegen.mechanics import wrenches
from fixturegen.options import PartSpec, PlateOptions
from fixturegen.testing import bar_chain

_FINE = 1e-5  # mm: flattening of the outlines the settling works on


def _parts():
    return {"bracket": load_part(SAMPLES / "bracket.dxf"),
            "pliers": load_part(SAMPLES / "pliers.dxf"),
            "chain3": bar_chain(3)}


@pytest.fixture(scope="module")
def solved():
    return {name: solve(part, SEARCH) for name, part in _parts().items()}


def _rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _poses(part, c, q):
    """Per link (R, t): drawing point p of the link goes to R p + t, for the
    configuration q = (x, y, theta, phi_1..) of docs/mechanics.md."""
    R, t = _rot(q[2]), np.asarray(c) - _rot(q[2]) @ np.asarray(c) + q[:2]
    out = [(R, t)]
    for j, h in enumerate(part.hinge_points):
        Rj = _rot(q[3 + j])
        tj = np.asarray(h) - Rj @ np.asarray(h)
        R, t = R @ Rj, R @ tj + t  # the chain beyond hinge j turns about it first
        out.append((R, t))
    return out


class _Outline:
    """A loop flattened finely, with arclength by projection."""

    def __init__(self, loop):
        pts = loop.flatten(_FINE)
        self.line = LineString(np.vstack([pts, pts[:1]]))
        self.length = self.line.length

    def dist(self, p) -> float:
        return float(self.line.distance(Point(p)))

    def s(self, p) -> float:
        return float(self.line.project(self.line.interpolate(self.line.project(Point(p)))))

    def point_normal(self, s):
        a = np.array(self.line.interpolate(s - 1e-3).coords[0])
        b = np.array(self.line.interpolate(s + 1e-3).coords[0])
        t = (b - a) / np.linalg.norm(b - a)
        return np.array(self.line.interpolate(s).coords[0]), np.array([-t[1], t[0]])


def _settle(result, moved, rng_dir=None):
    """The configuration q in which every fixed pin (moved centres) touches its
    link, and the contacts then (link, arclength on the fine outline, point,
    normal in drawing coordinates), the clamp's included."""
    part, plate = result.part, result.plate
    locs = result.locators
    ids = [lc.id for lc in locs]
    clamp = ids.index(plate.clamp.locator)
    fixed = [i for i in range(len(locs)) if i != clamp]
    outlines = [_Outline(part.links[lc.link - 1].loops[lc.loop]) for lc in locs]
    r = [0.5 * lc.pin_diameter for lc in locs]
    c = result.reference_point

    def body(q, i, p):
        R, t = _poses(part, c, q)[locs[i].link - 1]
        return R.T @ (np.asarray(p) - t)

    def residual(q):
        return [outlines[i].dist(body(q, i, moved[i])) - r[i] for i in fixed]

    sol = least_squares(residual, np.zeros(part.dof), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    assert max(abs(x) for x in sol.fun) < 1e-6, "the part does not settle on the pins"
    q = sol.x
    # the clamp's pad slides along its push direction until it touches the part
    n_c = np.asarray(locs[clamp].normal)
    p_c = np.asarray(locs[clamp].pin_center)

    def gap(t):
        return outlines[clamp].dist(body(q, clamp, p_c + t * n_c)) - r[clamp]

    t = brentq(gap, -2.0, 2.0, xtol=1e-12)
    centres = {i: body(q, i, moved[i]) for i in fixed}
    centres[clamp] = body(q, clamp, p_c + t * n_c)
    return centres, outlines


def _q1_qhull(W: np.ndarray) -> float:
    hull = ConvexHull(W)
    return float(np.min(-hull.equations[:, -1]))


@pytest.mark.parametrize("name", ["bracket", "pliers", "chain3"])
def test_holes_anywhere_in_their_zones_keep_the_certified_grasp(solved, name):
    result = solved[name]
    plate = result.plate
    assert result.buildable.ok, result.buildable.reasons
    locs = result.locators
    ids = [lc.id for lc in locs]
    clamp = ids.index(plate.clamp.locator)
    zone_of = {h.locator: h.position_zone for h in plate.holes}
    play = plate.options.fit_play
    alpha = result.tolerance_alpha
    rng = np.random.default_rng(7)
    outlines0 = [_Outline(result.part.links[lc.link - 1].loops[lc.loop]) for lc in locs]
    s0 = [o.s(lc.point) for o, lc in zip(outlines0, locs, strict=True)]
    for _trial in range(12):
        moved = {}
        for i, lc in enumerate(locs):
            if i == clamp:
                continue
            a = rng.uniform(0, 2 * math.pi)
            e = 0.5 * zone_of[lc.id] + play  # the zone is a diameter; the play on top
            moved[i] = np.asarray(lc.pin_center) + e * np.array([math.cos(a), math.sin(a)])
        centres, outlines = _settle(result, moved)
        pts, nrm = [], []
        for i, lc in enumerate(locs):
            o = outlines[i]
            s = o.s(centres[i])
            ds = (s - s0[i] + 0.5 * o.length) % o.length - 0.5 * o.length
            minus, plus = lc.tolerance_mm
            assert -minus - 1e-3 <= ds <= plus + 1e-3, (lc.id, ds, lc.tolerance_mm)
            p, n = o.point_normal(s)
            # the fine outline runs as the loop does: its left normal is into the
            # material for outer loops; keep the one that agrees with the locator
            n = n if n @ np.asarray(lc.normal) > 0 else -n
            pts.append(p)
            nrm.append(n)
        W = wrenches(np.array(pts), np.array(nrm), np.array([lc.link - 1 for lc in locs]),
                     result.part.hinge_points, np.array(result.reference_point),
                     result.torque_scale)
        assert _q1_qhull(W) >= alpha * result.quality_final * (1 - 1e-6)


@pytest.mark.parametrize("name", ["bracket", "pliers", "chain3"])
def test_the_part_grown_by_its_profile_tolerance_meets_pins_only_at_their_contacts(
        solved, name):
    result = solved[name]
    p = PartSpec().profile_tolerance
    grown = [lk.polygon.buffer(p, quad_segs=32) for lk in result.part.links]
    for lc in result.locators:
        pin = Point(lc.pin_center).buffer(0.5 * lc.pin_diameter - 1e-6, quad_segs=64)
        for i, g in enumerate(grown):
            cut = g.intersection(pin)
            if i != lc.link - 1:
                assert cut.is_empty or cut.area < 1e-9, (lc.id, "cuts link", i + 1)
            elif not cut.is_empty:
                # only the cap at its own contact: within sqrt(2 r p) of it, and then some
                reach = math.sqrt(2 * 0.5 * lc.pin_diameter * p) + 2 * p
                assert shapely.hausdorff_distance(cut, Point(lc.point)) <= reach + 1e-6


@pytest.mark.parametrize("name", ["bracket", "pliers", "chain3"])
def test_webs_between_holes_and_every_zone_meet_the_process(solved, name):
    result = solved[name]
    plate = result.plate
    opts = PlateOptions()
    for h in plate.holes:
        assert h.position_zone >= opts.position_zone_required - 1e-9
        assert h.position_tolerance == pytest.approx(h.position_zone / 2, abs=1e-3)
    holes = [(np.asarray(h.center), h.diameter) for h in plate.holes]
    for a in range(len(holes)):
        for b in range(a + 1, len(holes)):
            (ca, da), (cb, db) = holes[a], holes[b]
            web = np.linalg.norm(ca - cb) - (da + db) / 2
            assert web >= opts.min_web + opts.position_zone_required - 1e-6


@pytest.mark.parametrize("name", ["pliers", "chain3"])
def test_tradeoff_falls_with_the_zone_and_its_required_row_is_the_result(solved, name):
    result = solved[name]
    doc = result.to_json()
    rows = doc["tradeoff"]
    zones = [r["zone"] for r in rows]
    assert zones == sorted(zones) and 0.0 in zones and 0.05 in zones
    qs = [r["q1"] for r in rows]
    known = [q for q in qs if q is not None]
    assert qs[:len(known)] == known  # unknown (null) rows only above every known one
    assert all(a >= b for a, b in zip(known, known[1:], strict=False))
    assert all(q != 0 for q in qs)  # never a 0 that reads as "no force closure"
    req = doc["plate"]["position_zone_required"]
    assert [r["q1"] for r in rows if r["zone"] == req] == [doc["quality"]["final"]]
    assert doc["buildable"] == {"ok": True, "reasons": []}


@pytest.mark.parametrize("name", ["pliers", "chain3"])
def test_alternatives_are_distinct_certified_designs(solved, name):
    result = solved[name]
    doc = result.to_json()
    alts = doc["alternatives"]
    assert alts, "no alternative design"
    designs = [doc["locators"]] + [a["locators"] for a in alts]
    for a in range(len(designs)):
        for b in range(a + 1, len(designs)):
            same = sum(1 for x in designs[a] for y in designs[b]
                       if x["link"] == y["link"] and math.dist(x["point"], y["point"]) < 1e-6)
            assert same <= len(designs[a]) - 2
    for a in alts:
        assert set(a) >= {"locators", "q1", "min_zone", "clamp", "preload"}
        assert a["q1"] <= doc["quality"]["final"] * (1 + 1e-9) or not a["buildable"]
        W = wrenches(np.array([lc["point"] for lc in a["locators"]]),
                     np.array([lc["normal"] for lc in a["locators"]]),
                     np.array([lc["link"] - 1 for lc in a["locators"]]),
                     result.part.hinge_points, np.array(result.reference_point),
                     result.torque_scale)
        assert _q1_qhull(W) == pytest.approx(a["q1"], rel=1e-5)


def test_a_requirement_no_design_meets_still_gives_the_best_grasp_and_says_why():
    part = load_part(SAMPLES / "pliers.dxf")
    result = solve(part, SEARCH, PlateOptions(position_zone_required=5.0))
    assert result.force_closure and result.plate is not None
    assert not result.buildable.ok
    text = " ".join(result.buildable.reasons)
    assert "required 5 mm" in text and "limited by L" in text
    assert any("limited by" in w for w in result.plate.warnings)
    # the required row does not claim the chosen design leaves the zone it misses
    rows = {r["zone"]: r["q1"] for r in result.to_json()["tradeoff"]}
    assert rows[5.0] is None and rows[0.0] is not None


def test_no_zone_required_still_needs_the_play_for_the_alternatives_too():
    # with no zone required the holes must still take the fit's play: a play
    # no interval can take leaves neither the design nor any alternative buildable
    part = load_part(SAMPLES / "pliers.dxf")
    result = solve(part, SEARCH, PlateOptions(position_zone_required=0.0, fit_play=3.0))
    assert result.force_closure and not result.buildable.ok
    assert any("fit's play" in r for r in result.buildable.reasons)
    alts = result.to_json()["alternatives"]
    assert alts and not any(a["buildable"] for a in alts)


def test_solve_refuses_options_of_the_wrong_kind():
    with pytest.raises(TypeError, match="SolveOptions"):
        solve(bar_chain(1), {"seed": 1})  # type: ignore[arg-type]


def test_the_room_filter_is_the_rules_eroded_along_the_outline():
    from fixturegen.buildable import Process
    from fixturegen.candidates import sample_candidates, shifted
    from fixturegen.options import SolveOptions

    part = load_part(SAMPLES / "pliers.dxf")
    rules = Process().rules(SolveOptions())
    base, filt = sample_candidates(part, rules)
    roomy, rfilt = sample_candidates(part, rules, room=0.6)
    assert 0 < len(roomy) < len(base)
    keys = {(int(a), int(b), round(float(c), 9)) for a, b, c in
            zip(base.link, base.loop, base.s, strict=True)}
    assert all((int(a), int(b), round(float(c), 9)) in keys
               for a, b, c in zip(roomy.link, roomy.loop, roomy.s, strict=True))
    # every admitted contact can slide the whole room either way under every rule
    # (checked on a grid finer than the filter's own probes)
    for off in np.linspace(-0.6, 0.6, 49):
        assert filt.base_mask(shifted(part, roomy, float(off))).all(), off
    # and the ones the room refuses fail a rule somewhere within it
    out = base.take(~rfilt.mask(base))
    fails = np.zeros(len(out), bool)
    for off in np.linspace(-0.6, 0.6, 49):
        fails |= ~filt.base_mask(shifted(part, out, float(off)))
    assert fails.all()


def _zero_room_grasp(part, options):
    from fixturegen.buildable import Process
    from fixturegen.problem import Problem
    from fixturegen.solver import certify, search

    problem = Problem.of(part, Process().rules(options))
    chosen, found = search(problem, certify(problem), 0.0)
    return problem, chosen, found


def test_a_push_leaves_each_contact_its_own_room_and_the_pins_theirs():
    from fixturegen.candidates import shifted
    from fixturegen.mechanics import simplex_quality
    from fixturegen.room import make_room
    from fixturegen.testing import random_chain

    part = random_chain(4, np.random.default_rng(7), scale=60.0)
    problem, chosen, found = _zero_room_grasp(part, SEARCH)
    need = np.linspace(0.15, 0.6, len(chosen))  # a room of its own for each contact
    out = make_room(problem, chosen, need)
    assert out is not None
    moved, q = out
    assert q == pytest.approx(simplex_quality(problem.wrench_of(moved)), rel=1e-12)
    assert q > 0.8 * found.quality  # a fraction of a millimetre costs little Q1
    # every contact slides its own room either way under every rule (a grid
    # finer than the push's samples), one contact at a time
    rules = problem.rules
    for i in range(len(moved)):
        one = moved.take(np.array([i]))
        for off in np.linspace(-need[i], need[i], 41):
            assert rules.base_mask(shifted(part, one, float(off))).all(), (i, off)
    # and every two pins spare both rooms beyond the spacing
    c = moved.pin_centers(problem.options.pin_diameter)
    for a in range(len(c)):
        for b in range(a + 1, len(c)):
            assert np.linalg.norm(c[a] - c[b]) >= problem.rule_pin_dist + need[a] + need[b] - 1e-9
    # the same contacts (none jumps to another stretch)
    assert np.all(np.abs(moved.s - chosen.s) <= 4 * problem.filt.spacing + need.max() + 1e-9)


def test_the_zero_room_optimum_is_pushed_to_a_buildable_plate_at_little_cost():
    from fixturegen.options import SolveOptions
    from fixturegen.testing import random_chain

    part = random_chain(5, np.random.default_rng(12), scale=160.0)
    result = solve(part, SolveOptions())
    rows = dict(result.tradeoff)
    assert result.buildable.ok and result.plate.min_zone >= 0.05
    assert result.quality_final >= 0.95 * rows[0.0]
    # the design without room left a hole short: the zone-0 row is its own, above
    assert rows[0.0] > result.quality_final

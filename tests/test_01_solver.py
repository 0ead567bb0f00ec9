"""The search: force closure, independent re-computation, invariance, strategies."""

from __future__ import annotations

import math

import numpy as np
import pytest
from common import SEARCH_ONLY, shop
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from fixturegen import NoForceClosure, SolveOptions, solve
from fixturegen.candidates import sample_candidates
from fixturegen.options import PartSpec, PlateOptions
from fixturegen.testing import bar_chain, disc_on_hinge, plate_with_hole, random_chain

PARTS = {
    "plate": plate_with_hole,
    "chain2": lambda: bar_chain(2),
    "chain3": lambda: bar_chain(3),
    "random4": lambda: random_chain(4, np.random.default_rng(2)),
}


def recompute_q1(doc: dict) -> float:
    """Q1 from result.json alone, with docs/mechanics.md's formula written out again
    and Qhull instead of the closed form."""
    c = np.array(doc["reference_point"])
    rho = doc["torque_scale"]
    hinges = [np.array(h["point"]) for h in doc["hinges"]]
    rows = []
    for loc in doc["locators"]:
        p, n, i = np.array(loc["point"]), np.array(loc["normal"]), loc["link"]
        cross = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
        row = [n[0], n[1], cross(p - c, n) / rho]
        row += [cross(p - h, n) / rho if i > j + 1 else 0.0 for j, h in enumerate(hinges)]
        rows.append(row)
    hull = ConvexHull(np.array(rows))
    return float((-hull.equations[:, -1]).min())


@pytest.mark.parametrize("name", PARTS)
def test_result_is_force_closure_and_recomputable(name):
    part = PARTS[name]()
    result = solve(part, SEARCH_ONLY)
    doc = result.to_json()
    assert doc["force_closure"] is True
    assert len(doc["locators"]) == part.n + 3
    assert recompute_q1(doc) == pytest.approx(doc["quality"]["final"], rel=1e-6)
    assert doc["quality"]["final"] >= doc["quality"]["initial"] > 0
    # every locator sits on its link's outline with the outline's normal
    for loc in doc["locators"]:
        link = part.links[loc["link"] - 1]
        d = link.polygon.exterior.distance(__import__("shapely").Point(loc["point"]))
        assert d < 1e-3 * part.size
        assert math.hypot(*loc["normal"]) == pytest.approx(1.0, abs=1e-9)


def test_no_force_closure_certificate_for_disc_on_hinge():
    with pytest.raises(NoForceClosure) as err:
        solve(disc_on_hinge(), SEARCH_ONLY)
    assert "torque at hinge 1" in str(err.value)
    assert err.value.direction is not None
    # the certificate: no candidate wrench has a component along it
    part = disc_on_hinge()
    opts = SEARCH_ONLY
    cand, _ = sample_candidates(part, opts)
    from fixturegen.mechanics import wrenches

    W = wrenches(cand.points, cand.normals, cand.link, part.hinge_points,
                 part.reference_point, part.torque_scale())
    assert np.all(W @ err.value.direction <= 1e-9)


def test_generic_parts_have_no_certificate():
    from fixturegen.mechanics import fc_certificate, wrenches

    for name in PARTS:
        part = PARTS[name]()
        cand, _ = sample_candidates(part, SEARCH_ONLY)
        W = wrenches(cand.points, cand.normals, cand.link, part.hinge_points,
                     part.reference_point, part.torque_scale())
        assert fc_certificate(W) is None, name


def test_same_seed_same_result_other_seed_other_search():
    part = bar_chain(3)
    a = solve(part, SEARCH_ONLY.with_changes(seed=4)).to_json()
    b = solve(part, SEARCH_ONLY.with_changes(seed=4)).to_json()
    c = solve(part, SEARCH_ONLY.with_changes(seed=5)).to_json()
    for d in (a, b, c):
        d["search"].pop("seconds")
    assert a == b
    assert a["locators"] != c["locators"]


@pytest.mark.parametrize("name", PARTS)
def test_default_strategy_beats_paper(name):
    part = PARTS[name]()
    paper = solve(part, SEARCH_ONLY.with_changes(strategy="paper"))
    best = solve(part, SEARCH_ONLY)
    assert best.quality_initial == pytest.approx(paper.quality_initial)  # same start
    assert best.quality_final >= paper.quality_final * (1 - 1e-9)


@pytest.mark.parametrize("n", [6, 10, 11, 12, 16, 20])
def test_long_chains_solve(n):
    part = bar_chain(n, length=40.0, width=14.0)
    # 20 overlapping bars leave few contacts clear of the neighbouring links by
    # twice the default profile tolerance; the initial grasp then finds none
    # (docs/solver.md), so that chain is solved as drawn, without it
    plate = PlateOptions(part=PartSpec(profile_tolerance=0.0)) if n >= 20 else None
    result = solve(part, SEARCH_ONLY.with_changes(candidates=1200), plate)
    assert result.force_closure
    assert len(result.locators) == n + 3
    assert recompute_q1(result.to_json()) == pytest.approx(result.quality_final, rel=1e-6)


def test_overrides_are_reported():
    part = bar_chain(2)
    r = solve(part, SEARCH_ONLY.with_changes(torque_scale=50.0, reference_point=(1.0, 2.0)))
    doc = r.to_json()
    assert doc["torque_scale"] == 50.0 and doc["reference_point"] == [1.0, 2.0]
    assert set(doc["overrides"]) == {"torque_scale", "reference_point"}
    assert recompute_q1(doc) == pytest.approx(doc["quality"]["final"], rel=1e-6)


def _similarity(angle: float, scale: float, mirror: bool, dx: float, dy: float):
    c, s = math.cos(angle), math.sin(angle)
    m = scale * np.array([[c, -s], [s, c]])
    if mirror:
        m = m @ np.diag([1.0, -1.0])
    return m, np.array([dx, dy])


INVARIANT_PARTS = {
    "random3": random_chain(3, np.random.default_rng(7)),
    "random5": random_chain(5, np.random.default_rng(1)),
    "chain4": bar_chain(4),
    "plate": plate_with_hole(),
}
_BASE = {}


@settings(max_examples=12, deadline=None)
@given(name=st.sampled_from(sorted(INVARIANT_PARTS)),
       angle=st.floats(-math.pi, math.pi), scale=st.floats(0.2, 5.0), mirror=st.booleans(),
       dx=st.floats(-500, 500), dy=st.floats(-500, 500))
def test_quality_invariant_under_similarity(name, angle, scale, mirror, dx, dy):
    part = INVARIANT_PARTS[name]
    # pins scale with the part, so feasibility is the same after scaling
    # and so do the shop's rules (clearance, web and zone between pins)
    opts = SEARCH_ONLY.with_changes(pin_diameter=2.0)
    if name not in _BASE:
        _BASE[name] = solve(part, opts, *shop(1.0)).quality_final
    m, off = _similarity(angle, scale, mirror, dx, dy)
    moved = solve(part.transformed(m, off), opts.with_changes(pin_diameter=2.0 * scale),
                  *shop(scale))
    # the continuous refinement is an iterative solver stopped at a tolerance:
    # a moved copy agrees to its convergence, not to the last bit
    assert moved.quality_final == pytest.approx(_BASE[name], rel=1e-4, abs=1e-12)


_KEEPOUT = (((-5.0, -5.0), (15.0, -5.0), (15.0, 15.0), (-5.0, 15.0)),)


@pytest.mark.parametrize("part, options", [
    # an LP-vertex start and a degenerate-simplex redraw once put two pins in
    # one place, and no climb moves a contact it did not move in
    (random_chain(7, np.random.default_rng(102)),
     SolveOptions(candidates=600, tolerances=False, refine=False, pin_diameter=12.0,
                  min_pin_gap=3.0, pin_clearance=0.5, seed=2)),
    (random_chain(8, np.random.default_rng(6)),
     SolveOptions(candidates=2000, tolerances=False, keepouts=_KEEPOUT, pin_diameter=12.0,
                  pin_clearance=2.0, seed=6)),
], ids=["wide-gap", "big-pins-keepout"])
def test_pins_keep_their_spacing_whatever_the_start(part, options):
    from fixturegen.errors import SolverError

    try:
        result = solve(part, options)
    except SolverError as exc:  # big pins: perhaps no spaced grasp is force closure
        assert "pin spacing" in str(exc)
        assert options.keepouts  # the wide-gap case does solve
        return
    pc = np.array([lc.pin_center for lc in result.locators])
    d = np.linalg.norm(pc[:, None] - pc[None], axis=2)[np.triu_indices(len(pc), 1)]
    assert result.force_closure
    assert d.min() >= options.pin_diameter + options.min_pin_gap - 1e-9


def test_the_optima_handed_to_the_refinement_are_distinct(monkeypatch):
    import fixturegen.solver as solver_module

    seen = []
    real = solver_module.refine

    def spy(problem, found, top=8, **kw):
        seen.extend(frozenset(map(int, idx)) for idx, _, _ in found.optima[:top])
        return real(problem, found, top=top, **kw)

    monkeypatch.setattr(solver_module, "refine", spy)
    solve(random_chain(8, np.random.default_rng(6)), SolveOptions(tolerances=False, candidates=800))
    assert seen and len(seen) == len(set(seen))


def _pool_of(part):
    from fixturegen.problem import Problem

    problem = Problem.of(part, SolveOptions(tolerances=False, candidates=800))
    return problem, problem.pool(problem.candidates)


def test_random_starts_touch_every_link_and_keep_the_spacing():
    from fixturegen.search import _random_grasp

    problem, pool = _pool_of(bar_chain(8))
    k = problem.k
    covered = uniform = 0
    for r in range(40):
        g = _random_grasp(pool, k, np.random.default_rng([0, r]), cover=True)
        assert g is not None and len(set(g.tolist())) == k and pool.spaced(g)
        covered += len(set(pool.link[g].tolist())) == 8
        u = _random_grasp(pool, k, np.random.default_rng([0, r]))
        uniform += len(set(pool.link[u].tolist())) == 8
    # 11 uniform draws over 8 similar links leave one untouched most of the
    # time; a covering draw misses a link only when the pin spacing refuses
    # that link's first draw (next to a hinge)
    assert covered >= 36 and uniform < 20


def test_the_wide_climb_only_raises_the_ends_and_logs_their_path(monkeypatch):
    import fixturegen.climb as climb_module
    import fixturegen.search as search_module

    problem, pool = _pool_of(random_chain(6, np.random.default_rng(2)))
    calls = []
    real = search_module._batched_ascent

    def spy(pool_, idx, max_iter, width, **kw):
        ends, qs = real(pool_, idx, max_iter, width, **kw)
        if width == 256:
            before = np.array([search_module._quality_of(pool_, g) for g in idx])
            calls.append((before, qs, kw.get("log")))
        return ends, qs

    monkeypatch.setattr(climb_module, "_batched_ascent", spy)
    found = climb_module.default_search(pool, problem.k, climb_module.Effort(0, 32, 500, 32, 256))
    assert len(calls) == 1
    before, after, log = calls[0]
    assert len(before) == 48 and np.all(after >= before - 1e-12) and np.any(after > before)
    # every optimum's history rises and ends at its Q1
    for _, q, hist in found.optima:
        assert np.all(np.diff(hist) >= 0) and hist[-1] == pytest.approx(q, rel=1e-9)
    assert found.optima[0][1] == pytest.approx(search_module._quality_of(pool, found.indices))


def test_six_links_and_searches_with_room_refine_the_optima_of_two_searches(monkeypatch):
    """A round of 6 to 10 links runs two discrete searches of their own seeds and
    refines the best optima of both: the merged best is the better of the two,
    every merged optimum is one of theirs, best first, each grasp once, and
    none left out is better than one kept."""
    import fixturegen.climb as climb_module
    import fixturegen.solver as solver_module

    problem, pool = _pool_of(random_chain(6, np.random.default_rng(2)))
    searches: list = []
    real = climb_module.default_search

    def spy(pool_, k, effort):
        searches.append((effort.seed, real(pool_, k, effort)))
        return searches[-1][1]

    monkeypatch.setattr(solver_module, "default_search", spy)
    merged_in: list = []
    real_merged = climb_module.merged

    def spy_merged(results, polish):
        merged_in.append(real_merged(results, polish))
        return merged_in[-1]

    monkeypatch.setattr(solver_module, "merged", spy_merged)
    solver_module._default_round(problem, pool, 5)
    assert [s for s, _ in searches] == [5, 5 + solver_module._TWIN]
    out = merged_in[0]
    one, two = searches[0][1], searches[1][1]
    assert out.quality == max(one.quality, two.quality)
    assert out.quality_initial == one.quality_initial  # the first seed's paper start
    theirs = {frozenset(o[0].tolist()): o[1] for o in one.optima + two.optima}
    qs = [q for _, q, _ in out.optima]
    assert qs == sorted(qs, reverse=True) and 1 < len(qs) <= 8
    keys = [frozenset(o[0].tolist()) for o in out.optima]
    assert all(theirs[key] == q for key, q in zip(keys, qs, strict=True))
    assert len(set(keys)) == len(keys)
    assert len(keys) == 8 or len(keys) == len(theirs)
    assert all(q <= qs[-1] for key, q in theirs.items() if key not in keys)
    # a second search that finds no spaced grasp leaves the round to the first
    from fixturegen.errors import SolverError

    def second_fails(pool_, k, effort):
        if effort.seed != 5:
            raise SolverError("no force-closure grasp found whose pins keep the spacing")
        return real(pool_, k, effort)

    monkeypatch.setattr(solver_module, "default_search", second_fails)
    merged_in.clear()
    solver_module._default_round(problem, pool, 5)
    assert merged_in[0].quality == one.quality
    def both_fail(pool_, k, effort):
        raise SolverError("none spaced")

    monkeypatch.setattr(solver_module, "default_search", both_fail)
    with pytest.raises(SolverError, match="none spaced"):
        solver_module._default_round(problem, pool, 5)
    monkeypatch.setattr(solver_module, "default_search", spy)
    # fewer links: one search, two with room
    from fixturegen.problem import Problem

    part3 = random_chain(3, np.random.default_rng(2))
    for room, count in ((0.0, 1), (0.1, 2)):
        searches.clear()
        problem3 = Problem.of(part3, SolveOptions(tolerances=False, candidates=800), room)
        solver_module._default_round(problem3, problem3.pool(problem3.candidates), 5)
        assert len(searches) == count

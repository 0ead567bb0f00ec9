"""Joint continuous refinement, the anytime budget, LP starts and the search's
bookkeeping."""

from __future__ import annotations

import numpy as np
import pytest
from common import shop
from scipy.spatial import ConvexHull

from fixturegen import SolveOptions, solve
from fixturegen.climb import Effort, default_search
from fixturegen.mechanics import simplex_quality
from fixturegen.problem import Problem
from fixturegen.refine import epigraph_refine, grid_refine
from fixturegen.search import lp_grasp
from fixturegen.testing import bar_chain, random_chain

FAST = SolveOptions(candidates=600, restarts=8, kicks=8, tolerances=False)


def _setup(part, opts):
    problem = Problem.of(part, opts)
    return problem, problem.pool(problem.candidates)


@pytest.mark.parametrize("part", [bar_chain(3), random_chain(4, np.random.default_rng(3),
                                                            scale=200.0)],
                         ids=["chain3", "random4"])
def test_epigraph_refinement_raises_q1_and_stays_feasible(part):
    problem, pool = _setup(part, FAST)
    filt, wrench_of, pin_dist = problem.filt, problem.wrench_of, problem.pin_dist
    k = part.dof + 1
    found = default_search(pool, k, Effort(0, 8, 200, 8, 64))
    raised = 0
    for idx, q, _ in found.optima[:3]:
        start = problem.candidates.take(idx)
        out, q_new, _ = epigraph_refine(problem, start)
        assert q_new >= q * (1 - 1e-12)  # never lower
        raised += q_new > q * (1 + 1e-6)
        # the refined contacts obey every candidate rule and the pin spacing
        assert filt.mask(out).all()
        c = out.pin_centers(FAST.pin_diameter)
        d = np.linalg.norm(c[:, None] - c[None], axis=2)[np.triu_indices(k, 1)]
        assert d.min() >= pin_dist - 1e-9
        # they lie on their outlines, and Qhull agrees with the reported Q1
        for i in range(k):
            lp = part.links[int(out.link[i])].loops[int(out.loop[i])]
            p, n = lp.normals(np.array([out.s[i]]))
            assert np.allclose(p[0], out.points[i]) and np.allclose(n[0], out.normals[i])
        W = wrench_of(out)
        hull = ConvexHull(W)
        assert (-hull.equations[:, -1]).min() == pytest.approx(q_new, rel=1e-7)
        assert simplex_quality(W) == pytest.approx(q_new, rel=1e-12)
    assert raised >= 1  # a discrete optimum is never the continuous one


def test_lp_grasp_is_force_closure_on_a_long_chain():
    part = bar_chain(16)
    _, pool = _setup(part, SolveOptions(tolerances=False))
    k = part.dof + 1
    idx = lp_grasp(pool, k, np.random.default_rng(0))
    assert idx is not None and len(set(idx.tolist())) == k
    W = pool.aug[idx, :-1]
    q = simplex_quality(W)
    assert q > 1e-9
    assert (-ConvexHull(W).equations[:, -1]).min() == pytest.approx(q, rel=1e-7)


def test_history_and_iterations_agree():
    for part in (bar_chain(2), random_chain(3, np.random.default_rng(5), scale=160.0)):
        for opts in (FAST, FAST.with_changes(strategy="paper")):
            doc = solve(part, opts).to_json()
            hist = doc["search"]["history"]
            assert doc["search"]["iterations"] == len(hist) - 1
            # only improvements
            assert all(b >= a - 1e-12 for a, b in zip(hist, hist[1:], strict=False))
            assert hist[-1] == pytest.approx(doc["quality"]["final"], rel=1e-9)


def test_budget_is_loosely_kept_and_more_never_worse():
    part = bar_chain(3)
    opts = SolveOptions(tolerances=False, candidates=800)
    small = solve(part, opts.with_changes(budget_s=0.05))  # one round, whatever the budget
    large = solve(part, opts.with_changes(budget_s=3.0))
    assert large.quality_final >= small.quality_final * (1 - 1e-12)
    assert large.quality_initial == small.quality_initial  # round 0 is the same
    plain = solve(part, opts)  # ... and it is the search without a budget
    assert small.quality_final == plain.quality_final
    assert [lc.point for lc in small.locators] == [lc.point for lc in plain.locators]
    assert large.seconds < 3.0 * 10  # the budget ends the search (10x: a loaded machine)
    assert small.force_closure and large.force_closure


def test_budget_must_be_positive():
    from fixturegen.errors import ConfigError

    with pytest.raises(ConfigError, match="budget_s"):
        SolveOptions(budget_s=0.0)


@pytest.mark.parametrize("factor", [1e-3, 1e3])
def test_scaled_copies_get_the_same_locators(factor):
    """Scores are rounded in the canonical frame (lengths over rho), i.e.
    relative to the part's own scale, so a part drawn 1000x smaller or larger
    gets the same locators, scaled."""
    part = random_chain(3, np.random.default_rng(7))
    opts = FAST.with_changes(pin_diameter=2.0)
    base = solve(part, opts, *shop(1.0))
    moved = solve(part.transformed(np.eye(2) * factor, np.zeros(2)),
                  opts.with_changes(pin_diameter=2.0 * factor), *shop(factor))
    a = np.array([lc.point for lc in base.locators])
    b = np.array([lc.point for lc in moved.locators]) / factor
    assert np.allclose(a, b, atol=1e-6 * part.size)
    assert moved.quality_final == pytest.approx(base.quality_final, rel=1e-6)


def _touching_optimum():
    """A discrete optimum of a 4-link bar chain after the pattern search whose
    pins touch (two centres exactly the spacing apart): the best such one of
    the first seeds."""
    problem, pool = _setup(bar_chain(4), SolveOptions(tolerances=False))
    opts = problem.options
    for seed in range(4):
        found = default_search(pool, problem.k, Effort(seed, opts.restarts, opts.max_iterations,
                                                       opts.kicks, opts.starts))
        for idx, q, _ in found.optima:
            start = grid_refine(problem, problem.candidates.take(idx), q, [])[0]
            c = start.pin_centers(opts.pin_diameter)
            d = np.linalg.norm(c[:, None] - c[None], axis=2)[np.triu_indices(len(c), 1)]
            if d.min() < problem.pin_dist * 1.001:
                return problem, start
    raise AssertionError("no optimum with touching pins")


def test_spacing_rows_are_the_first_order_pin_distance():
    from fixturegen.refine import _contacts, _spacing_rows

    problem, start = _touching_optimum()
    filt, diameter = problem.filt, problem.options.pin_diameter
    k, h = len(start), 1e-2
    c = start.pin_centers(diameter)
    moved = _contacts(filt, start, np.full(k, h)).pin_centers(diameter)
    A, b = _spacing_rows(c, moved, h, problem.pin_dist, filt.spacing)
    assert len(A) >= 1
    i, j = np.triu_indices(k, 1)
    spare = np.linalg.norm(c[i] - c[j], axis=1) - problem.pin_dist
    near = spare < 16.0 * filt.spacing
    rng = np.random.default_rng(1)
    for _ in range(5):
        du = rng.uniform(-1e-3, 1e-3, k)
        cd = _contacts(filt, start, du).pin_centers(diameter)
        new_spare = np.linalg.norm(cd[i] - cd[j], axis=1) - problem.pin_dist
        # A du (in spacings) is how much of its spare a pair loses, to first order
        lost = (spare - new_spare)[near] / filt.spacing
        assert np.allclose(A @ du, lost, atol=1e-6, rtol=1e-3)
    assert np.all(b >= 0.0)


def test_touching_pins_do_not_stop_the_refinement():
    problem, start = _touching_optimum()
    c = start.pin_centers(problem.options.pin_diameter)
    d = np.linalg.norm(c[:, None] - c[None], axis=2)[np.triu_indices(len(c), 1)]
    assert d.min() < problem.pin_dist * 1.001  # the case this is about: pins that touch
    q = simplex_quality(problem.wrench_of(start))
    out, q_new, rounds = epigraph_refine(problem, start)
    assert rounds >= 1 and q_new > q * 1.001
    c = out.pin_centers(problem.options.pin_diameter)
    d = np.linalg.norm(c[:, None] - c[None], axis=2)[np.triu_indices(len(c), 1)]
    assert d.min() >= problem.pin_dist - 1e-9


def test_swaps_after_the_refinement_only_ever_raise_q1(monkeypatch):
    import fixturegen.refine as refine_module
    from fixturegen.candidates import Candidates

    part = random_chain(4, np.random.default_rng(8), scale=200.0)
    seen: list[tuple[float, tuple[Candidates, float] | None]] = []
    original = refine_module._relocate

    def spy(problem, chosen, q, history):
        out = original(problem, chosen, q, history)
        seen.append((q, out))
        if out is not None:
            moved, q_new = out
            assert q_new > q
            assert problem.filt.mask(moved).all()
            c = moved.pin_centers(FAST.pin_diameter)
            d = np.linalg.norm(c[:, None] - c[None], axis=2)[np.triu_indices(len(c), 1)]
            assert d.min() >= problem.pin_dist - 1e-9
            assert simplex_quality(problem.wrench_of(moved)) == pytest.approx(q_new, rel=1e-12)
        return out

    monkeypatch.setattr(refine_module, "_relocate", spy)
    result = solve(part, FAST, *shop(0.0))  # the part as drawn: a swap pays there
    assert any(out is not None for _, out in seen)  # this part is one where a swap pays
    assert seen[-1][1] is None or len(seen) == refine_module._RELOCATE
    assert result.quality_final == pytest.approx(max(
        [q for q, _ in seen] + [out[1] for _, out in seen if out is not None]), rel=1e-9)

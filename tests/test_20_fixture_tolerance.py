"""Locator tolerances: every combination of placements inside the reported
intervals keeps force closure with Q1 >= alpha * Q1_opt.

Placements are recomputed from the real outline (point and normal at the
moved arclength) and judged by the closed-form Q1 and by Qhull, never by the
certificate that produced the intervals.
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from common import SEARCH

from fixturegen import solve
from fixturegen.fixture import keep_pins_apart, ldp_direction, tolerance_intervals
from fixturegen.mechanics import hull_quality, simplex_quality, wrenches
from fixturegen.problem import Problem
from fixturegen.testing import bar_chain, plate_with_hole, random_chain

CODE_PARTS = {"bar_chain3": lambda: bar_chain(3), "plate": plate_with_hole,
              "random3": lambda: random_chain(3, np.random.default_rng(5)),
              "random5": lambda: random_chain(5, np.random.default_rng(2))}
DRAWS = 2000


def moved_wrenches(result, s: np.ndarray) -> np.ndarray:
    """Wrenches ``(N, k, m)`` with locator i at arclength ``s[:, i]`` of its loop."""
    doc = result.to_json()
    c, rho = np.array(doc["reference_point"]), doc["torque_scale"]
    part = result.part
    cols = []
    for i, lc in enumerate(result.locators):
        pts, nrm = part.links[lc.link - 1].loops[lc.loop].normals(s[:, i])
        cols.append(wrenches(pts, nrm, np.full(len(s), lc.link - 1), part.hinge_points, c, rho))
    return np.stack(cols, axis=1)


def placements(result, rng: np.random.Generator) -> np.ndarray:
    """Uniform random arclengths inside each interval, plus every corner of
    the box of intervals (each locator at one of its two ends)."""
    doc = result.to_json()["locators"]
    lo = np.array([lc.s - d["tolerance_mm"][0] for lc, d in zip(result.locators, doc, strict=True)])
    hi = np.array([lc.s + d["tolerance_mm"][1] for lc, d in zip(result.locators, doc, strict=True)])
    rand = rng.uniform(lo, hi, size=(DRAWS, len(lo)))
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    return np.vstack([rand, corners])


def check_intervals(result, seed: int = 0) -> None:
    alpha = result.to_json()["tolerance_alpha"]
    target = alpha * result.to_json()["quality"]["final"]
    Ws = moved_wrenches(result, placements(result, np.random.default_rng(seed)))
    q = np.array([simplex_quality(W) for W in Ws])
    worst = int(np.argmin(q))
    assert q[worst] >= target * (1 - 1e-9), f"placement {worst}: Q1 {q[worst]} < {target}"
    assert hull_quality(Ws[worst])[0] >= target * (1 - 1e-7)


def test_random_placements_inside_intervals_never_fail_samples(sample_result):
    check_intervals(sample_result)
    widths = [sum(lc.tolerance_mm) for lc in sample_result.locators]
    assert np.median(widths) > 0


@pytest.mark.parametrize("name", CODE_PARTS)
@pytest.mark.parametrize("alpha", [0.5, 0.8])
def test_random_placements_inside_intervals_never_fail_code_parts(name, alpha):
    res = solve(CODE_PARTS[name](), SEARCH.with_changes(tolerance_alpha=alpha))
    check_intervals(res, seed=1)


def test_check_detects_intervals_that_are_too_wide():
    """The placement check is able to fail: doubling the intervals breaks it."""
    from dataclasses import replace

    res = solve(bar_chain(3), SEARCH)
    wide = replace(res, locators=tuple(
        replace(lc, tolerance_mm=(3 * lc.tolerance_mm[0] + 5, 3 * lc.tolerance_mm[1] + 5))
        for lc in res.locators))
    with pytest.raises(AssertionError):
        check_intervals(wide)


def problem_of(result):
    """The problem the result was solved from (the same sampling and filter)."""
    return Problem.of(result.part, result.options)


@pytest.mark.parametrize("name", ["bar_chain3", "random5"])
def test_widened_intervals_contain_the_facet_normal_ones_at_the_minimum(name):
    res = solve(CODE_PARTS[name](), SEARCH)
    problem = problem_of(res)
    facets = np.array(tolerance_intervals(res, problem, 0.5, method="facets"))
    wide = np.array(tolerance_intervals(res, problem, 0.5))
    assert np.sort(wide.ravel())[0] >= np.sort(facets.ravel())[0] - 1e-3
    # the reported intervals are these, shortened where two pins could meet
    apart = np.array(keep_pins_apart(res, [tuple(w) for w in wide]))
    assert np.all(apart <= wide + 1e-12)
    assert np.allclose(apart, np.array([lc.tolerance_mm for lc in res.locators]))
    with pytest.raises(ValueError):
        tolerance_intervals(res, problem, 0.5, method="nope")


def test_intervals_stop_where_the_pin_stops_fitting():
    """Every sampled placement inside the intervals is a usable candidate."""
    res = solve(plate_with_hole(), SEARCH)
    filt = problem_of(res).filt
    for lc in res.locators:
        s = lc.s + np.linspace(-lc.tolerance_mm[0], lc.tolerance_mm[1], 400)
        assert len(filt.at(lc.link - 1, lc.loop, s)) == 400, lc


def test_ldp_direction_is_the_distance_to_the_hull():
    rng = np.random.default_rng(4)
    from scipy.optimize import minimize

    for _ in range(5):
        G = rng.normal(size=(30, 4)) + np.array([2.0, 0.5, 0.0, 0.0])
        margin, u, _ = ldp_direction(G)
        # independent: minimum-norm point of CH(G) by SLSQP over the simplex
        x0 = np.full(len(G), 1 / len(G))
        sol = minimize(lambda lam, G=G: float(np.sum((lam @ G) ** 2)), x0, method="SLSQP",
                       bounds=[(0, 1)] * len(G),
                       constraints=[{"type": "eq", "fun": lambda lam: lam.sum() - 1}],
                       options={"ftol": 1e-14, "maxiter": 500})
        assert margin == pytest.approx(np.linalg.norm(sol.x @ G), rel=1e-5)
        assert np.linalg.norm(u) == pytest.approx(1.0)
    assert ldp_direction(rng.normal(size=(40, 3)))[1] is None  # origin inside


def test_result_json_carries_pins_and_tolerances(tmp_path):
    res = solve(bar_chain(2), SEARCH)
    doc = json.loads(json.dumps(res.to_json()))
    assert doc["tolerance_alpha"] == 0.5
    for d in doc["locators"]:
        minus, plus = d["tolerance_mm"]
        assert minus >= 0 and plus >= 0
        assert len(d["pin_center"]) == 2 and d["pin_diameter"] == 6.0
        p, n = np.array(d["point"]), np.array(d["normal"])
        assert np.allclose(d["pin_center"], p - 3.0 * n, atol=1e-5)
    assert "tolerance_mm" not in solve(bar_chain(2), SEARCH.with_changes(
        tolerances=False)).to_json()["locators"][0]

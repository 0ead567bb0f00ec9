"""The search kernels against recomputation from scratch: rank-one swap
scores, the facet pruning, the pin-spacing test, one batched ascent step and
the canonical frame."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fixturegen.canonical import CanonicalFrame
from fixturegen.kernels import (
    beyond_nearest_facet,
    inverse,
    pins_close,
    signed_quality,
    swap_qualities,
    swap_scores,
)
from fixturegen.mechanics import simplex_quality
from fixturegen.numerics import FC_EPS
from fixturegen.options import SolveOptions
from fixturegen.problem import Problem
from fixturegen.search import _ascent_step
from fixturegen.testing import bar_chain, random_chain

OPTS = SolveOptions(candidates=300, tolerances=False)


def _aug(W):
    return np.column_stack([W, np.ones(len(W))])


def _signed_from_scratch(W):
    """Signed Q1 of a simplex from its own inverse (no rank-one update)."""
    B = np.linalg.inv(np.vstack([W.T, np.ones(len(W))]))
    m = W.shape[1]
    return float(np.min(B[:, m] / np.linalg.norm(B[:, :m], axis=1)))


def _fc_simplex(rng, m):
    """A force-closure simplex of m + 1 wrenches in R^m and some candidates."""
    while True:
        W = rng.normal(size=(m + 1, m))
        if simplex_quality(W) > 0.05:
            return W, rng.normal(size=(40, m))


@pytest.mark.parametrize("m", [3, 4, 6])
def test_swap_scores_equal_the_quality_of_the_swapped_simplex(m):
    rng = np.random.default_rng(m)
    W, C = _fc_simplex(rng, m)
    B = inverse(_aug(W))
    assert B is not None
    unsigned = swap_qualities(B, _aug(C))
    signed = swap_qualities(B, _aug(C), signed=True)
    batched = swap_scores(B[None], (_aug(C) @ B.T)[None])[0]
    for c, j in itertools.product(range(len(C)), range(m + 1)):
        swapped = W.copy()
        swapped[j] = C[c]
        assert unsigned[c, j] == pytest.approx(simplex_quality(swapped), abs=1e-9)
        assert signed[c, j] == pytest.approx(_signed_from_scratch(swapped), rel=1e-8, abs=1e-9)
        assert batched[c, j] == pytest.approx(signed[c, j], rel=1e-9, abs=1e-11)
    # the slots argument picks columns of the full table
    assert np.array_equal(swap_qualities(B, _aug(C), slots=np.array([2, 0])), unsigned[:, [2, 0]])


def test_a_degenerate_swap_scores_minus_infinity():
    rng = np.random.default_rng(1)
    W, _ = _fc_simplex(rng, 3)
    B = inverse(_aug(W))
    # a candidate on the affine span of the facet opposite vertex 0 flattens
    # the simplex when it replaces vertex 0
    flat = 0.2 * W[1] + 0.3 * W[2] + 0.5 * W[3]
    q = swap_qualities(B, _aug(flat[None]))
    assert q[0, 0] == -np.inf
    assert np.isfinite(q[0, 1:]).all()


def test_facet_pruning_keeps_every_improving_swap():
    """Only candidates beyond the nearest facet can raise Q1 (the rule the
    search prunes with): no candidate it drops improves in any slot."""
    rng = np.random.default_rng(5)
    W, C = _fc_simplex(rng, 4)
    C = np.vstack([C, rng.normal(size=(400, 4)) * 3])
    B = inverse(_aug(W))
    q0 = simplex_quality(W)
    f, beyond = beyond_nearest_facet(B, _aug(C))
    assert signed_quality(B) == pytest.approx(q0, rel=1e-9)
    dropped = np.setdiff1d(np.arange(len(C)), beyond)
    assert len(beyond) and len(dropped)
    for c in dropped:
        for j in range(len(W)):
            swapped = W.copy()
            swapped[j] = C[c]
            assert simplex_quality(swapped) <= q0 + 1e-12
    # and the nearest facet is the one opposite vertex f
    U = np.linalg.inv(np.vstack([W.T, np.ones(len(W))]))
    dist = U[:, -1] / np.linalg.norm(U[:, :-1], axis=1)
    assert f == int(np.argmin(dist)) and q0 == pytest.approx(dist.min())


def test_pin_spacing_is_the_euclidean_distance():
    rng = np.random.default_rng(2)
    a, b = rng.uniform(0, 10, size=(30, 2)), rng.uniform(0, 10, size=(20, 2))
    close = pins_close(a, b, 2.5)
    dist = np.hypot(*(a[:, None] - b[None]).transpose(2, 0, 1))
    assert np.array_equal(close, dist < 2.5)
    # batched over a leading axis, as the ascent step uses it
    stacked = pins_close(np.stack([a, a[::-1]]), np.stack([b, b]), 2.5)
    assert np.array_equal(stacked[1], close[::-1])
    # a spacing of zero still keeps two pins off the same spot
    assert pins_close(a[:1], a[:1], 0.0).all()


@pytest.mark.parametrize("part", [bar_chain(3), random_chain(3, np.random.default_rng(9))],
                         ids=["chain3", "random3"])
def test_ascent_step_takes_the_best_allowed_swap(part):
    """With the screen as wide as the pool, the step's swap is the best of
    every allowed (candidate, slot) pair beyond the nearest facet, recomputed
    from scratch, and its score is that simplex's signed quality."""
    problem = Problem.of(part, OPTS)
    pool = problem.pool(problem.candidates)
    k = problem.k
    rng = np.random.default_rng(0)
    grasps = []
    while len(grasps) < 3:
        idx = rng.choice(len(pool), size=k, replace=False)
        B = inverse(pool.aug[idx])
        if B is not None and not pins_close(pool.centres[idx], pool.centres[idx],
                                            pool.min_dist)[np.triu_indices(k, 1)].any():
            grasps.append(idx)
    idx = np.array(grasps)
    q, swap = _ascent_step(pool, idx, width=len(pool))
    for r in range(len(idx)):
        W = pool.aug[idx[r], :-1]
        assert q[r] == pytest.approx(_signed_from_scratch(W), rel=1e-9, abs=1e-12)
        B = inverse(pool.aug[idx[r]])
        f, beyond = beyond_nearest_facet(B, pool.aug)
        best = -np.inf
        for c in beyond:
            for j in range(k):
                if j == f or not pool.allowed_in(idx[r], j)[c]:
                    continue
                trial = W.copy()
                trial[j] = pool.aug[c, :-1]
                try:
                    best = max(best, _signed_from_scratch(trial))
                except np.linalg.LinAlgError:
                    pass
        c, j, value = swap[r]
        if best == -np.inf:
            assert c == -1
            continue
        assert value == pytest.approx(best, rel=1e-8, abs=1e-10)
        trial = W.copy()
        trial[int(j)] = pool.aug[int(c), :-1]
        assert _signed_from_scratch(trial) == pytest.approx(value, rel=1e-8, abs=1e-10)


def _moved(points, normals, angle, shift, mirror):
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    if mirror:
        R = R @ np.diag([1.0, -1.0])
    return points @ R.T + shift, normals @ R.T, R


@pytest.mark.parametrize("mirror", [False, True])
def test_canonical_frame_gives_a_moved_copy_the_same_wrenches(mirror):
    part = random_chain(3, np.random.default_rng(4))
    problem = Problem.of(part, OPTS)
    cand = problem.candidates
    hinges = part.hinge_points
    W = problem.canon.wrenches(cand.points, cand.normals, cand.link, hinges)
    order = problem.canon.order(cand.points, cand.link)
    shift = np.array([123.4, -56.7])
    pts, nrm, R = _moved(cand.points, cand.normals, 0.7, shift, mirror)
    c2 = R @ problem.c + shift
    frame2 = CanonicalFrame.of(pts, cand.link, c2, problem.rho)
    W2 = frame2.wrenches(pts, nrm, cand.link, hinges @ R.T + shift)
    # the same canonical values (to the frame's rounding), in the same order
    assert np.allclose(W2, W, atol=1e-9)
    assert np.array_equal(frame2.order(pts, cand.link), order)
    assert np.sign(np.linalg.det(frame2.R)) == (-1 if mirror else 1) * problem.sense
    # and Q1 does not depend on the frame
    sel = np.arange(0, len(cand), max(1, len(cand) // problem.k))[:problem.k]
    assert simplex_quality(W[sel]) == pytest.approx(simplex_quality(W2[sel]), abs=1e-9)


def test_unsigned_scores_are_zero_below_the_fc_threshold():
    rng = np.random.default_rng(8)
    W, C = _fc_simplex(rng, 3)
    B = inverse(_aug(W))
    signed = swap_qualities(B, _aug(C), signed=True)
    unsigned = swap_qualities(B, _aug(C))
    low = np.isfinite(signed) & (signed <= FC_EPS)
    assert low.any() and (unsigned[low] == 0).all()
    assert np.array_equal(unsigned[signed > FC_EPS], signed[signed > FC_EPS])


@pytest.mark.parametrize("module", ["solver", "problem", "kernels", "refine", "fixture"])
def test_the_pipeline_modules_import_no_file_formats(module):
    import subprocess
    import sys

    code = (f"import sys, fixturegen.{module}; bad = [m for m in ('ezdxf', 'reportlab', "
            "'yaml', 'fixturegen.cli', 'fixturegen.config', 'fixturegen.batch') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr

"""Wrenches, force closure and quality against independent computations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from fixturegen.mechanics import (
    FC_EPS,
    fc_certificate,
    hull_quality,
    min_peak_forces,
    qinf,
    simplex_facets,
    simplex_quality,
    wrenches,
    zonotope_facet,
)
from fixturegen.testing import bar_chain


def _rot(p, centre, angle):
    c, s = np.cos(angle), np.sin(angle)
    d = p - centre
    return centre + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])


def forward(p, link, q, c, hinges):
    """Position of body point ``p`` of 0-based ``link`` at configuration
    ``q = (x, y, theta, phi_1..)`` (docs/mechanics.md), by composing rotations."""
    x = np.asarray(p, float)
    # innermost first: the last hinge turns only the links beyond it
    for j in reversed(range(len(hinges))):
        if link > j:
            x = _rot(x, hinges[j], q[3 + j])
    x = _rot(x, c, q[2])
    return x + q[:2]


def test_wrench_is_jacobian_transpose_times_normal():
    part = bar_chain(4)
    rng = np.random.default_rng(3)
    hinges = part.hinge_points
    c = part.reference_point
    rho = part.torque_scale()
    m = part.dof
    for link in range(part.n):
        loop = part.links[link].outer
        s = rng.uniform(0, loop.length, 5)
        pts, nrm = loop.normals(s)
        W = wrenches(pts, nrm, np.full(5, link), hinges, c, rho)
        for p, n, w in zip(pts, nrm, W, strict=True):
            J = np.zeros((2, m))
            h = 1e-6
            for a in range(m):
                dq = np.zeros(m)
                # coordinates are (x, y, rho*theta, rho*phi..): scale the angles
                dq[a] = h if a < 2 else h / rho
                J[:, a] = (forward(p, link, dq, c, hinges) - forward(p, link, -dq, c, hinges)
                           ) / (2 * h)
            np.testing.assert_allclose(J.T @ n, w, atol=1e-7)


def _lp_in_hull(W, x):
    """Is x a convex combination of the rows of W? (LP feasibility)"""
    k = len(W)
    res = linprog(np.zeros(k), A_eq=np.vstack([W.T, np.ones(k)]), b_eq=np.append(x, 1.0),
                  bounds=[(0, None)] * k, method="highs")
    return res.status == 0


def _random_fc_set(rng, k, m):
    while True:
        W = rng.normal(size=(k, m))
        if hull_quality(W)[0] > 1e-3:
            return W


@pytest.mark.parametrize("m", [3, 4, 6])
def test_q1_agrees_with_lp_and_qhull(m):
    rng = np.random.default_rng(m)
    for _ in range(10):
        k = m + 1 + int(rng.integers(0, 5))
        W = _random_fc_set(rng, k, m)
        q, u = hull_quality(W)
        # the point at distance q along the nearest facet's normal is on the
        # boundary: just inside at (1 - eps) q, outside at (1 + eps) q
        assert _lp_in_hull(W, 0.999 * q * u)
        assert not _lp_in_hull(W, 1.001 * q * u)
        # every direction: the ball of radius q fits
        for v in rng.normal(size=(5, m)):
            assert _lp_in_hull(W, 0.999 * q * v / np.linalg.norm(v))
        assert fc_certificate(W) is None


@pytest.mark.parametrize("m", [3, 5, 7])
def test_closed_form_agrees_with_qhull(m):
    rng = np.random.default_rng(10 + m)
    agreed = 0
    for i in range(40):
        W = rng.normal(size=(m + 1, m))
        if i % 2:  # move a random interior point to the origin
            lam = rng.uniform(0.05, 1.0, m + 1)
            W -= (lam / lam.sum()) @ W
        hull = ConvexHull(W)
        offsets = -hull.equations[:, -1]
        expect = offsets.min() if offsets.min() > FC_EPS else 0.0
        assert simplex_quality(W) == pytest.approx(expect, abs=1e-12, rel=1e-9)
        agreed += expect > 0
    assert agreed > 0  # some of the random simplices were force closure


def test_facets_match_barycentric_definition():
    rng = np.random.default_rng(5)
    W = _random_fc_set(rng, 5, 4)
    U, d = simplex_facets(W)
    for j in range(5):
        others = np.delete(W, j, axis=0)
        np.testing.assert_allclose(others @ U[j], d[j], atol=1e-12)
        assert W[j] @ U[j] < d[j]
    assert d.min() == pytest.approx(simplex_quality(W))


def test_not_force_closure_when_origin_outside():
    rng = np.random.default_rng(8)
    W = np.abs(rng.normal(size=(6, 4)))  # all in the positive orthant
    assert simplex_quality(W[:5]) == 0.0
    assert hull_quality(W)[0] == 0.0
    cert = fc_certificate(W)
    assert cert is not None
    assert np.all(W @ cert.direction <= 1e-9)


def test_qinf_is_zonotope_inradius():
    rng = np.random.default_rng(4)
    W = _random_fc_set(rng, 5, 3)
    corners = np.array([[(i >> b) & 1 for b in range(5)] for i in range(32)], float) @ W
    hull = ConvexHull(corners)
    expect = (-hull.equations[:, -1]).min()
    assert qinf(W) == pytest.approx(expect, rel=1e-9)
    r, u = zonotope_facet(W)
    assert np.linalg.norm(u) == pytest.approx(1.0)


def test_peak_forces_balance_the_load():
    rng = np.random.default_rng(6)
    W = _random_fc_set(rng, 5, 4)
    load = rng.normal(size=4)
    f, peak = min_peak_forces(W, load)
    np.testing.assert_allclose(W.T @ f + load, 0.0, atol=1e-8)
    assert np.all(f >= -1e-12) and f.max() == pytest.approx(peak, rel=1e-7)
    # worst unit load needs exactly 1 / Qinf
    r, u = zonotope_facet(W)
    _, worst = min_peak_forces(W, -u)
    assert worst == pytest.approx(1.0 / r, rel=1e-6)

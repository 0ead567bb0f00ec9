"""Generalized wrenches, force closure and grasp quality (docs/mechanics.md).

Everything here is vectorized over contacts; shapes are in the docstrings.
m = n + 2 is the dimension of the generalized wrench space, k the number of
contacts of a grasp.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from .numerics import CERT_TOL, FC_EPS, RANK_TOL

__all__ = [
    "FC_EPS", "wrenches", "simplex_quality", "hull_quality",
    "qinf", "zonotope_facet", "simplex_facets", "fc_certificate", "Certificate", "min_peak_forces",
]


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Planar cross product ``a_x b_y - a_y b_x`` over the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def wrenches(points: np.ndarray, normals: np.ndarray, link: np.ndarray, hinges: np.ndarray,
             c: np.ndarray, rho: float) -> np.ndarray:
    """Generalized wrenches ``(N, m)`` of unit frictionless contacts.

    points, normals : (N, 2) contact points and unit normals into the material
    link : (N,) int, 0-based chain index of the touched link
    hinges : (n-1, 2) hinge points in chain order
    c : (2,) reference point; rho : torque scale

    ``w = (n_x, n_y, (p-c) x n / rho, s_1 .. s_(n-1))`` with
    ``s_j = (p - h_j) x n / rho`` when the link lies beyond hinge j (0-based:
    ``link > j``), else 0.
    """
    points = np.asarray(points, float)
    normals = np.asarray(normals, float)
    link = np.asarray(link)
    hinges = np.asarray(hinges, float).reshape(-1, 2)
    torque = cross2(points - c, normals) / rho
    hinge_t = cross2(points[:, None, :] - hinges[None, :, :], normals[:, None, :]) / rho
    beyond = link[:, None] > np.arange(len(hinges))[None, :]
    return np.column_stack([normals, torque, np.where(beyond, hinge_t, 0.0)])


def simplex_quality(W: np.ndarray) -> float:
    """Q1 of ``k = m + 1`` wrenches ``W (k, m)`` by the closed form.

    With ``A = [W^T; 1]`` and ``B = A^-1``, the barycentric coordinates of the
    origin are ``B[:, m]`` and their gradients ``B[:, :m]``; Q1 is the smallest
    ``lambda_i(0) / |grad lambda_i|`` when all are positive, else 0.
    """
    k, m = W.shape
    if k != m + 1:
        raise ValueError(f"closed form needs k = m + 1 wrenches, got k={k}, m={m}")
    A = np.vstack([W.T, np.ones(k)])
    try:
        B = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        return 0.0
    lam = B[:, m]
    g = np.linalg.norm(B[:, :m], axis=1)
    if np.any(lam <= 0) or not np.all(np.isfinite(B)):
        return 0.0
    q = float(np.min(lam / g))
    return q if q > FC_EPS else 0.0


def hull_quality(W: np.ndarray) -> tuple[float, np.ndarray | None]:
    """Q1 of any number of wrenches ``W (k, m)`` via Qhull, and the outward unit
    normal of the nearest facet (None when not force closure)."""
    W = np.asarray(W, float)
    k, m = W.shape
    if k < m + 1 or np.linalg.matrix_rank(W - W.mean(0)) < m:
        return 0.0, None
    try:
        hull = ConvexHull(W)
    except QhullError:
        return 0.0, None
    normals, offsets = hull.equations[:, :-1], hull.equations[:, -1]
    dist = -offsets  # distance from the origin to each facet plane (inside: > 0)
    i = int(np.argmin(dist))
    q = float(dist[i])
    if q <= FC_EPS:
        return 0.0, None
    return q, normals[i]


def simplex_facets(W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit facet normals ``U (k, m)`` and distances ``d (k,)`` of the
    simplex of ``k = m + 1`` wrenches; row j is the facet opposite ``w_j``."""
    k, m = W.shape
    B = np.linalg.inv(np.vstack([W.T, np.ones(k)]))
    g = B[:, :m]
    norm = np.linalg.norm(g, axis=1)
    return -g / norm[:, None], B[:, m] / norm


def zonotope_facet(W: np.ndarray) -> tuple[float, np.ndarray]:
    """Qinf and the outward unit normal of the nearest facet of ``sum [0, w_i]``.

    The zonotope's facets are normal to the hyperplanes spanned by m-1
    generators; its support function is ``h(u) = sum max(0, u . w_i)``, and
    the inradius is the smallest ``h`` over those facet normals (both signs).
    """
    W = np.asarray(W, float)
    k, m = W.shape
    best, best_u = np.inf, np.zeros(m)
    for sub in combinations(range(k), m - 1):
        _, sv, vt = np.linalg.svd(W[list(sub)], full_matrices=True)
        if sv[-1] < 1e-12 * max(sv[0], 1e-300):
            continue
        u = vt[-1]
        proj = W @ u
        for sgn in (1.0, -1.0):
            h = float(np.maximum(sgn * proj, 0).sum())
            if h < best:
                best, best_u = h, sgn * u
    return (best, best_u) if np.isfinite(best) else (0.0, best_u)


def qinf(W: np.ndarray) -> float:
    """Radius of the largest origin-centred ball in the zonotope ``sum [0, w_i]``
    (each locator force at most 1)."""
    return zonotope_facet(W)[0]


@dataclass(frozen=True)
class Certificate:
    """Why no force-closure grasp exists among a set of wrenches.

    direction: a unit vector ``v`` with ``v . w <= margin`` for every candidate
        wrench (no contact can push against ``-v``); margin <= ~0.
    rank: rank of the wrench set (< m means some coordinate is never reached).
    """

    direction: np.ndarray
    margin: float
    rank: int


def fc_certificate(W: np.ndarray, tol: float = CERT_TOL) -> Certificate | None:
    """None when the origin is strictly inside CH(W), else a certificate.

    LP (HiGHS): maximise ``t`` subject to ``W^T lam = 0``, ``sum lam = 1``,
    ``lam_i >= t``. The origin is strictly inside exactly when W has full rank
    and ``t* > 0`` (a strictly positive combination of all wrenches); the dual
    of the equality rows gives a separating direction otherwise.
    """
    W = np.asarray(W, float)
    N, m = W.shape
    scale = np.abs(W).max() or 1.0
    Ws = W / scale
    # Only the right singular vectors are needed: full_matrices=False keeps the
    # SVD at O(N m) memory (an N x N U would follow the candidate count); with
    # fewer rows than dimensions, zero rows complete V^T to m x m.
    rows = Ws if N >= m else np.vstack([Ws, np.zeros((m - N, m))])
    _, sv, vt = np.linalg.svd(rows, full_matrices=False)
    rank = int(np.sum(sv > RANK_TOL * np.sqrt(N)))  # as matrix_rank(Ws, tol=...)
    if rank < m:
        v = vt[-1]
        return Certificate(v / np.linalg.norm(v), float(np.max(Ws @ v)) * scale, rank)
    # lam_i = t + mu_i with mu >= 0: maximise t subject to
    # t * sum(w) + W^T mu = 0 and N t + sum(mu) = 1 (no inequality rows)
    cost = np.zeros(N + 1)
    cost[-1] = -1.0
    A_eq = np.empty((m + 1, N + 1))
    A_eq[:m, :N] = Ws.T
    A_eq[:m, N] = Ws.sum(axis=0)
    A_eq[m, :N] = 1.0
    A_eq[m, N] = N
    b_eq = np.zeros(m + 1)
    b_eq[m] = 1.0
    res = linprog(cost, A_eq=A_eq, b_eq=b_eq, bounds=[(0, None)] * N + [(None, None)],
                  method="highs")
    if res.status == 0 and -res.fun * N > tol:
        return None
    # separating direction: maximise nothing, find v with W v <= 0, sum(W v) <= -1 ...
    # simplest robust route: the direction minimising max_i v.w_i over |v|_inf <= 1
    cost = np.zeros(m + 1)
    cost[-1] = 1.0  # minimise s subject to Ws v <= s
    A_ub = np.hstack([Ws, -np.ones((N, 1))])
    res2 = linprog(cost, A_ub=A_ub, b_ub=np.zeros(N), bounds=[(-1, 1)] * m + [(None, None)],
                   method="highs")
    v = res2.x[:m] if res2.status == 0 else np.eye(m)[0]
    nv = np.linalg.norm(v) or 1.0
    return Certificate(v / nv, float(np.max(Ws @ (v / nv))) * scale, rank)


def min_peak_forces(W: np.ndarray, load: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Locator forces ``f >= 0`` with ``W^T f + load = 0`` and the smallest peak
    force (LP, HiGHS); None when the load cannot be balanced.

    W : (k, m) wrenches per unit force; load : (m,) external generalized wrench
    in the same scaled coordinates.
    """
    W = np.asarray(W, float)
    k, m = W.shape
    cost = np.zeros(k + 1)
    cost[-1] = 1.0
    A_ub = np.hstack([np.eye(k), -np.ones((k, 1))])  # f_i - s <= 0
    A_eq = np.hstack([W.T, np.zeros((m, 1))])
    res = linprog(cost, A_ub=A_ub, b_ub=np.zeros(k), A_eq=A_eq, b_eq=-np.asarray(load, float),
                  bounds=[(0, None)] * (k + 1), method="highs")
    if res.status != 0:
        return None
    return res.x[:k], float(res.x[-1])

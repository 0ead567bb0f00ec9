"""The numerical kernels of the search, written once.

Every search step works on a simplex of k = m + 1 wrenches through the
inverse ``B = [W^T; 1]^-1`` of its augmented matrix: row i of B gives the
barycentric coordinate ``lambda_i(0) = B[i, m]`` of the origin and its
gradient ``B[i, :m]``, so the distance of the origin to facet i is
``lambda_i / |grad lambda_i|`` and Q1 is the smallest one. Replacing contact
j by a candidate with augmented wrench ``a`` is a rank-one change: with
``y = B a`` the new inverse has

    row j:      B_j / y_j
    row i != j: B_i - (y_i / y_j) B_j

so one matrix product scores every candidate in every slot
(:func:`swap_scores`). The search (``search.py``), the refinement and the
tolerance walk (``fixture``) all use these functions.
"""

from __future__ import annotations

import numpy as np

from .numerics import (
    DET_MIN,
    FC_EPS,
    GAIN_ABS,
    GAIN_REL,
    INVERSE_CONDITION,
    PIN_DIST_MIN,
    PIVOT_MIN,
    SCORE_DECIMALS,
    TINY,
)

_CHUNK = 4096  # candidates per block of swap_qualities

__all__ = ["snap", "gain", "inverse", "batched_inverse", "signed_quality", "nearest_facet",
           "beyond_nearest_facet", "pins_close", "swap_scores", "swap_qualities"]


def snap(x: np.ndarray) -> np.ndarray:
    """Round scores to ``SCORE_DECIMALS`` before they decide anything, so
    rounding noise of a moved, rotated or mirrored copy of the part cannot
    change a choice; ties then go to the lowest index of the canonical
    candidate order."""
    with np.errstate(over="ignore", invalid="ignore"):  # huge scores of degenerate swaps
        return np.round(x, SCORE_DECIMALS)


def gain(new, old):
    """Does ``new`` improve on ``old`` by more than rounding noise? A tie never
    counts, whatever the noise of a moved copy of the part says."""
    return new > old + np.maximum(GAIN_ABS, GAIN_REL * np.abs(old))


def inverse(aug: np.ndarray) -> np.ndarray | None:
    """Inverse of the augmented matrix ``[W^T; 1]`` of a simplex given by its
    augmented wrenches ``aug (k, k)`` (rows ``[w, 1]``), or None."""
    A = aug.T
    try:
        B = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        return None
    # a nearly singular simplex (e.g. no contact beyond some hinge) has an
    # inverse made of rounding noise: treat it as degenerate
    if not np.all(np.isfinite(B)) or np.abs(B).max() * np.abs(A).max() > INVERSE_CONDITION:
        return None
    return B


def batched_inverse(aug: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses ``(R, k, k)`` of R simplices ``aug (R, k, k)`` and which exist
    (``(R,)``; the others are zero)."""
    A = np.transpose(aug, (0, 2, 1))
    ok = np.abs(np.linalg.det(A)) > DET_MIN
    B = np.zeros_like(A)
    B[ok] = np.linalg.inv(A[ok])
    return B, ok


def signed_quality(B: np.ndarray) -> float:
    """min_i lambda_i(0) / |grad lambda_i|: Q1 inside, negative outside."""
    m = B.shape[0] - 1
    return float(np.min(snap(B[:, m]) / np.linalg.norm(B[:, :m], axis=1)))


def nearest_facet(B: np.ndarray) -> tuple[int, np.ndarray, float]:
    """Index f of the vertex opposite the facet nearest the origin, that facet's
    outward unit normal u and its distance d."""
    m = B.shape[0] - 1
    g = B[:, :m]
    gn = np.linalg.norm(g, axis=1)
    dist = snap(B[:, m]) / gn
    f = int(np.argmin(snap(dist)))
    return f, -g[f] / gn[f], float(dist[f])


def beyond_nearest_facet(B: np.ndarray, aug: np.ndarray) -> tuple[int, np.ndarray]:
    """The facet pruning: vertex f opposite the nearest facet, and the indices
    of the candidates ``aug (N, k)`` strictly beyond that facet's hyperplane.

    Only such a candidate, put in a vertex of that facet, can raise Q1: every
    other simplex stays inside the half-space ``u . x <= d``.
    """
    f, u, d = nearest_facet(B)
    return f, np.nonzero(snap(aug[:, :-1] @ u - d) > 0)[0]


def pins_close(a: np.ndarray, b: np.ndarray, min_dist: float) -> np.ndarray:
    """The pin-spacing test: ``(..., N, M)`` True where pin centre ``a[..., n]``
    is closer than ``min_dist`` (floored at ``PIN_DIST_MIN``) to ``b[..., m]``.

    a : (..., N, 2), b : (..., M, 2) with the same leading shape.
    """
    d = a[..., :, None, :] - b[..., None, :, :]
    return np.einsum("...nkd,...nkd->...nk", d, d) < max(min_dist, PIN_DIST_MIN) ** 2


def swap_scores(B: np.ndarray, Y: np.ndarray, slots: np.ndarray | None = None) -> np.ndarray:
    """Signed quality ``(R, P, S)`` after putting candidate p into slot j.

    B : (R, k, k) inverses of R simplices; Y : (R, P, k) with
    ``Y[r, p] = B[r] @ a_p`` for the augmented candidate wrenches ``a_p``;
    slots : (S,) the slots tried (default all k). Degenerate swaps
    (``|y_j| < PIVOT_MIN``) and non-finite results score -inf.
    """
    R, k, _ = B.shape
    m = k - 1
    slots = np.arange(k) if slots is None else np.asarray(slots)
    col = np.arange(len(slots))
    lam, G = snap(B[:, :, m]), B[:, :, :m]
    gram = np.einsum("rim,rjm->rij", G, G)
    g2d = np.einsum("rii->ri", gram)
    Yj = Y[:, :, slots]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # the (R, P, j, i) tensors dominate the cost: build them in place
        Rt = Y[:, :, None, :] / Yj[:, :, :, None]  # y_i / y_j
        lam_n = Rt * -lam[:, None, slots, None]
        lam_n += lam[:, None, None, :]  # lam_i - (y_i / y_j) lam_j
        g2 = Rt * gram[:, None, slots, :]
        g2 *= -2.0
        Rt *= Rt
        Rt *= g2d[:, None, slots, None]
        g2 += Rt
        g2 += g2d[:, None, None, :]  # |g_i|^2 - 2 (y_i/y_j) g_i.g_j + (y_i/y_j)^2 |g_j|^2
        lam_n[:, :, col, slots] = lam[:, None, slots] / Yj
        g2[:, :, col, slots] = g2d[:, None, slots] / (Yj * Yj)
        np.maximum(g2, TINY, out=g2)
        np.sqrt(g2, out=g2)
        np.round(lam_n, SCORE_DECIMALS, out=lam_n)  # snap, in place
        lam_n /= g2
        score = lam_n.min(axis=3)  # (R, P, S)
    score[~np.isfinite(score) | (np.abs(Yj) < PIVOT_MIN)] = -np.inf
    return score


def swap_qualities(B: np.ndarray, aug: np.ndarray, signed: bool = False,
                   slots: np.ndarray | None = None) -> np.ndarray:
    """Quality ``(N, len(slots))`` of the grasp after putting candidate c in slot j.

    B : (k, k) inverse augmented matrix of the current grasp
    aug : (N, k) augmented candidate wrenches ``[w, 1]``
    slots : which slots to try (default all k)
    One grasp, blocks of candidates: the same formula as :func:`swap_scores`
    with another association of the sums, kept because the search's choices
    (ties at the last bit) depend on it. Non-FC results score 0 (or, with
    ``signed``, their negative facet distance, which guides the search toward
    force closure). Degenerate swaps score -inf.
    """
    k = B.shape[0]
    m = k - 1
    slots = np.arange(k) if slots is None else np.asarray(slots)
    lam0 = B[:, m]
    G = B[:, :m]
    gram = G @ G.T
    gn2 = np.diag(gram).copy()
    out = np.empty((len(aug), len(slots)))
    col = np.arange(len(slots))
    for lo in range(0, len(aug), _CHUNK):
        Y = aug[lo:lo + _CHUNK] @ B.T  # (n, k): Y[c, i] = B_i . a_c
        Yj = Y[:, slots]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            R = Y[:, None, :] / Yj[:, :, None]  # R[c, j, i] = y_i / y_j
            lam = lam0[None, None, :] - R * lam0[slots][None, :, None]
            g2 = gn2[None, None, :] - 2.0 * R * gram[slots][None, :, :] \
                + R * R * gn2[slots][None, :, None]
            lam[:, col, slots] = lam0[slots][None, :] / Yj
            g2[:, col, slots] = gn2[slots][None, :] / (Yj * Yj)
            q = (snap(lam) / np.sqrt(np.maximum(g2, TINY))).min(axis=2)
        bad = ~np.isfinite(q) | (np.abs(Yj) < PIVOT_MIN)
        if not signed:
            q = np.where(q > FC_EPS, q, 0.0)
        out[lo:lo + _CHUNK] = np.where(bad, -np.inf, q)
    return out

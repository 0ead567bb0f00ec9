"""Hole position zones: how far each pin hole may sit from its nominal place
while every contact stays inside its certified tolerance interval.

A pin displaced by d moves its contact along the outline, and through the
clamp, which pushes the part onto the others, every other contact too: to
first order the contacts' slides are A |d| (``sensitivity``), so a zone of
radius e_j per hole keeps contact i inside when ``sum_j A_ij e_j`` stays
within its interval. The zones are the largest even radii that fit (an LP,
``zone_radii``), and the limiting locator is named.

The first-order slides may use at most 90 % of each interval; what the
linear model leaves out is measured, not assumed: the part is settled
exactly (:func:`fixturegen.settle.settle`) on pins moved the worst way for
each contact, and twice the largest difference from the linear slides must
fit in the rest of the interval on its side, or the budget shrinks until it does. Where
the part cannot be settled (or the fixture is rigid) half of each interval
is kept for the higher-order terms, as docs/plate.md argues.

Core module: geometry and linear algebra only.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog

from .mechanics import wrenches
from .result import Result
from .settle import settle

__all__ = ["position_tolerances", "hole_zones", "zone_radii", "sensitivity", "sensitivity_of",
           "slide_map", "FIRST_ORDER"]

#: share of each interval the first-order slides may use at most; the rest
#: takes twice the measured higher-order slides
FIRST_ORDER = 0.9
_UNMEASURED = 0.5    # the share where the higher-order slides are not measured
_SAFETY = 2.0        # the measured higher-order slide counts this many times
_ROUNDS = 3          # budgets shrunk at most this often to fit the measured slides
_H = 1e-3            # mm: finite-difference step along the outline at a contact


def _contact_frames(result: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per locator: unit tangent (direction of growing s), tangential wrench
    at the pin centre,
    and the stretch factor ``1 + kappa r`` of the pin-centre path.

    The stretch is measured on each side of the contact separately, a step
    away from it, so a contact at a piece joint (a polyline vertex) never
    differences across the joint's tangent jump; the smaller side is kept
    (the contact moves fastest there).
    """
    part = result.part
    T, ratio = [], []
    for lc in result.locators:
        loop = part.links[lc.link - 1].loops[lc.loop]
        r = 0.5 * result.pin_diameter(lc)
        pts, tan = loop.evaluate(lc.s + _H * np.array([-2.0, -1.0, 0.0, 1.0, 2.0]))
        nrm = np.column_stack([-tan[:, 1], tan[:, 0]])
        centres = pts - r * nrm
        left = float((centres[1] - centres[0]) @ tan[1]) / _H
        right = float((centres[4] - centres[3]) @ tan[3]) / _H
        ratio.append(min(left, right))
        T.append(tan[2])
    Tm = np.array(T)
    # the contact slides with the link's point at the pin centre, not at the
    # contact: a turn of the link by w moves the contact by r w along it
    # (measured on the rounded ends of a bar chain: the contact point alone
    # gave 1 / (1 + r / R) of the slide)
    centres = np.array([np.asarray(lc.point) - 0.5 * result.pin_diameter(lc)
                        * np.asarray(lc.normal) for lc in result.locators])
    link = np.array([lc.link - 1 for lc in result.locators])
    Wt = wrenches(centres, Tm, link, part.hinge_points, np.array(result.reference_point),
                  result.torque_scale)
    return Tm, Wt, np.array(ratio)


def position_tolerances(result: Result, clamp: int | None, fit_play: float = 0.0
                        ) -> list[float] | None:
    """Radius (mm) per fixed locator within which its hole centre may lie
    (see :func:`hole_zones`); None without certified intervals."""
    zones = hole_zones(result, clamp, fit_play)
    return None if zones is None else zones[0]


def hole_zones(result: Result, clamp: int | None, fit_play: float = 0.0, measure: bool = True
               ) -> tuple[list[float], list[int]] | None:
    """Per fixed locator: the radius (mm) within which its hole centre may lie,
    and the locator (index) whose interval bounds it.

    Moving fixed pin j by ``d_j`` moves the part (it stays on all fixed pins:
    ``W_F dq = (n_j . d_j)``) and so slides every contact i along its outline
    by ``ds_i = (t_i . d_i - wt_i . dq) / (1 + kappa_i r)`` (first order; wt
    the tangential wrench at the pin centre, 1 + kappa r the stretch of the
    pin-centre path).
    With |d_j| <= e_j this is at most ``sum_j A_ij e_j``; the e_j are the
    largest (max-min, then max-sum, an LP) with that sum within
    ``FIRST_ORDER`` of ``min(minus_i, plus_i)`` for every locator, the
    clamp's included, less twice the higher-order slide the exact settling
    measures (``measure``; without it, a ranking of clamps, the first-order
    share alone). The fit's play is then taken off. None without certified
    intervals.
    """
    if any(lc.tolerance_mm is None for lc in result.locators):
        return None
    W = result.wrenches()
    N = np.array([lc.normal for lc in result.locators])
    T, Wt, ratio = _contact_frames(result)
    sides = np.array([lc.tolerance_mm for lc in result.locators], float)  # (k, 2): minus, plus
    room = sides.min(axis=1)
    if clamp is None or (G := slide_map(W, N, T, Wt, ratio, clamp)) is None:
        # no clamp, or singular fixed wrenches: zone_radii's own answer
        return zone_radii(W, N, T, Wt, ratio, _UNMEASURED * room, clamp, fit_play)
    A = np.linalg.norm(G, axis=2)
    if not measure:
        return _radii(A, FIRST_ORDER * room, clamp, fit_play)[:2]
    budget = FIRST_ORDER * room
    for _ in range(_ROUNDS):
        radii, limits, e = _radii(A, budget, clamp, fit_play)
        extra = _higher_order(result, clamp, G, e)
        if extra is None:  # the part does not settle: the argued share
            return _radii(A, _UNMEASURED * room, clamp, fit_play)[:2]
        # each side takes the first-order slide and twice what was measured
        # beyond it that way (a jump across a kink burdens one side only)
        left = (sides - _SAFETY * extra).min(axis=1)
        if np.all(A @ e <= left + 1e-12):
            return radii, limits
        budget = np.minimum(budget, np.maximum(left, 0.0))
    # the higher-order slides do not fall as fast as the radii (a contact at
    # a slight concave kink jumps across it): the last budget, at most the
    # argued share
    return _radii(A, np.minimum(budget, _UNMEASURED * room), clamp, fit_play)[:2]


def _higher_order(result: Result, clamp: int, G: np.ndarray, e: np.ndarray) -> np.ndarray | None:
    """``(k, 2)``: per contact, how far (mm) its exact slide went beyond the
    first-order one backwards and forwards (0 when never), over the pin moves
    that slide each contact the farthest either way to first order (every
    hole by its radius e, in the direction of its slide coefficient); None
    when the part does not settle."""
    k = len(G)
    fixed = [i for i in range(k) if i != clamp]
    unit = G / np.maximum(np.linalg.norm(G, axis=2, keepdims=True), 1e-300)  # (k, nf, 2)
    moves = np.zeros((2 * k, k, 2))
    moves[:k, fixed] = unit * e[None, :, None]
    moves[k:] = -moves[:k]
    exact = settle(result, clamp, moves)
    if exact is None:
        return None
    diff = exact - np.einsum("ijd,cjd->ci", G, moves[:, fixed])
    return np.column_stack([np.maximum(-diff, 0.0).max(axis=0), np.maximum(diff, 0.0).max(axis=0)])


def slide_map(W: np.ndarray, N: np.ndarray, T: np.ndarray, Wt: np.ndarray,
              ratio: np.ndarray, clamp: int) -> np.ndarray | None:
    """``(k, m, 2)``: the slide (mm along the outline) of contact i per mm that
    fixed pin j moves, as a 2-vector (first order; see :func:`hole_zones`),
    None when the fixed wrenches are singular."""
    k = len(W)
    fixed = [i for i in range(k) if i != clamp]
    try:
        Winv = np.linalg.inv(W[fixed])  # dq = Winv @ (n_j . d_j)
    except np.linalg.LinAlgError:
        return None
    # G[i, col] = -(wt_i . Winv[:, col]) n_j  (+ t_i when i is pin j)
    coef = -(Wt @ Winv)  # (k, m)
    G = coef[:, :, None] * N[fixed][None, :, :]
    for col, j in enumerate(fixed):
        G[j, col] += T[j]
    return G / np.maximum(ratio, 1e-9)[:, None, None]


def sensitivity(W: np.ndarray, N: np.ndarray, T: np.ndarray, Wt: np.ndarray,
                ratio: np.ndarray, clamp: int) -> np.ndarray | None:
    """``(k, m)``: how far (mm) contact i slides per mm that fixed pin j moves
    (first order, worst direction; see :func:`hole_zones`), None when the
    fixed wrenches are singular."""
    G = slide_map(W, N, T, Wt, ratio, clamp)
    return None if G is None else np.linalg.norm(G, axis=2)


def sensitivity_of(result: Result, clamp: int) -> np.ndarray | None:
    """:func:`sensitivity` of a result's contacts with locator ``clamp`` the clamp."""
    T, Wt, ratio = _contact_frames(result)
    N = np.array([lc.normal for lc in result.locators])
    return sensitivity(result.wrenches(), N, T, Wt, ratio, clamp)


def zone_radii(W: np.ndarray, N: np.ndarray, T: np.ndarray, Wt: np.ndarray,
               ratio: np.ndarray, budget: np.ndarray, clamp: int | None, fit_play: float
               ) -> tuple[list[float], list[int]]:
    """The LP of :func:`hole_zones` on arrays: radii (rounded down to 0.001 mm,
    the play taken off) and, per hole, the contact that bounds it."""
    k = len(W)
    if clamp is None:
        # all pins fixed: the part is held by any m of them; the motion of the
        # rigid fixture is not defined by a pin error, so each contact is bounded
        # by its own pin alone (a pin moving tangentially slides its contact)
        return _rounded(budget * np.maximum(ratio, 1e-9), fit_play), list(range(k))
    A = sensitivity(W, N, T, Wt, ratio, clamp)
    if A is None:
        return [0.0] * (k - 1), [i for i in range(k) if i != clamp]
    return _radii(A, budget, clamp, fit_play)[:2]


def _rounded(e: np.ndarray, fit_play: float) -> list[float]:
    """Radii with the fit's play taken off, rounded down to 0.001 mm."""
    return [max(0.0, math.floor((float(x) - fit_play) * 1000.0) / 1000.0) for x in e]


def _radii(A: np.ndarray, budget: np.ndarray, clamp: int, fit_play: float
           ) -> tuple[list[float], list[int], np.ndarray]:
    """The LP of :func:`zone_radii` for slides ``A (k, m)``: radii (rounded
    down to 0.001 mm, the play taken off), the contact that bounds each hole,
    and the radii e themselves (the play included, not rounded)."""
    k, nf = A.shape
    # variables e_1..e_nf, tau: maximise tau (+ a little of sum e) s.t. A e <= budget, e >= tau
    cost = np.concatenate([-1e-3 * np.ones(nf), [-1.0]])
    A_ub = np.vstack([np.hstack([A, np.zeros((k, 1))]),
                      np.hstack([-np.eye(nf), np.ones((nf, 1))])])
    b_ub = np.concatenate([budget, np.zeros(nf)])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, bounds=[(0, None)] * (nf + 1), method="highs")
    e = res.x[:nf] if res.status == 0 else np.zeros(nf)
    # the contact that bounds hole col: among the rows the LP fills, the one
    # this hole's motion takes the largest share of
    used = A * e[None, :]
    tight = (used.sum(axis=1) >= budget - 1e-9 - 1e-6 * np.abs(budget)) | (budget <= 0)
    share = np.where(tight[:, None], used / np.maximum(budget, 1e-12)[:, None], -1.0)
    share = np.where(tight[:, None] & (budget[:, None] <= 0), A, share)
    limits = [int(np.argmax(share[:, col])) if tight.any() else int(np.argmax(A[:, col]))
              for col in range(nf)]
    return _rounded(e, fit_play), limits, e

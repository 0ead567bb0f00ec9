"""Refinement of the discrete optima off the candidate grid.

:func:`refine` takes the best few distinct optima of the search, moves each
contact on a shrinking grid of its own outline stretch (a pattern search in
arclength, :func:`grid_refine`), then all contacts at once
(:func:`epigraph_refine`), and keeps the best.

Joint continuous refinement of a grasp on the epigraph of Q1:

Q1 of a simplex is a max-min: ``min_j d_j`` over its facet distances. At a
discrete optimum several facets are usually (nearly) as close as the nearest,
so moving one contact at a time stalls: whatever raises one facet lowers
another. Each contact's wrench is a smooth function of its arclength along its
own outline, so all k arclengths are moved at once on

    maximise t  subject to  d_j(s) >= t  (every facet j),  lo_i <= s_i <= hi_i

where ``[lo_i, hi_i]`` is the stretch around contact i on which every rule of
the candidate filter holds (pins fit, keep-outs, corner clearance, reach), so
the normal stays continuous. Each step solves the linearised problem as an
LP (HiGHS) inside a trust region (sequential linear programming): exact for
a max-min of linear pieces, and deterministic whatever the BLAS thread
count, which a quasi-Newton SQP (SLSQP) is not. The gradient of every facet distance follows
from the inverse augmented matrix by a rank-one identity; only the derivative
of a wrench along the outline is a finite difference (1/100 spacing) of the
geometry. The result is checked with the same filter and pin spacing and kept
only when it is feasible and better; otherwise a shorter step toward it is
tried, and at worst the grasp comes back unchanged.

Variables are in units of the candidate spacing and the objective in units of
the starting Q1, so a scaled, moved or mirrored copy of a part follows the same
iterates.
"""

from __future__ import annotations

import os
import sys
import threading
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from .candidates import CandidateFilter, Candidates
from .kernels import pins_close
from .mechanics import simplex_quality
from .model import loop_normals
from .numerics import (
    BETTER_REL,
    FC_EPS,
    REFINE_FINISH_STALL_REL,
    REFINE_RADIUS_MIN,
    REFINE_RISE_MIN,
    REFINE_STALL_REL,
)
from .search import SearchResult, best_improvement

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["refine", "grid_refine", "epigraph_refine"]

_REACH = 4.0  # how far (in candidate spacings) a contact may move per round
_SAMPLES = 161  # feasibility samples across that reach
#: Spacings a moved contact keeps from the end of its feasible stretch. An LP
#: step runs to a bound when Q1 still rises there, and a contact right at the
#: end of where its pin fits has a tolerance interval of zero on that side,
#: and so a plate hole with no position tolerance at all.
_EDGE = 1.0
#: Spacings a contact with room keeps beyond it (and beyond a sample) from a
#: rule's end
_ROOM_EDGE = 0.05
_SCREEN_ROUNDS = 1  # epigraph rounds for every optimum refined (2 measured no better, slower)
_FINISH = 2  # the best few refined on ...
_FINISH_ROUNDS = 16  # ... for at most this many more rounds
_RELOCATE = 3  # at most this many rounds of swaps after the refinement


def _feasible_intervals(filt: CandidateFilter, cur: Candidates, room=None,
                        edge: float = _EDGE, clamp: bool = True) -> np.ndarray:
    """Offsets (in spacings) ``(k, 2)`` of the contiguous feasible stretch
    around each contact, sampled for all contacts in one filter pass.

    A stretch that ends at a rule (not at the reach) keeps ``edge`` plus the
    room off that end: ``room`` in spacings, one for all contacts (the
    filter's own by default) or one per contact, and then the stretch is
    sampled out to the reach plus the largest room. With ``clamp`` the stretch
    always holds the contact itself (offset 0); without it, a contact closer
    to a rule's end than its room gets a stretch that lies beside it, or
    none (low end above the high end)."""
    k = len(cur)
    rooms = np.broadcast_to(np.asarray(filt.room / filt.spacing if room is None else room,
                                       float), (k,))
    reach = _REACH
    if room is not None:  # look past the room, so a rule end beyond the reach is seen
        reach += float(rooms.max(initial=0.0))
        edge += 2.0 * reach / (_SAMPLES - 1)  # the true end lies within a sample
    u = np.linspace(-reach, reach, _SAMPLES)
    rules = filt.without_room()  # the room is taken off the stretch below, in one pass
    ok = rules.mask(_contacts(filt, cur, np.repeat(u[:, None], k, axis=1))).reshape(_SAMPLES, k)
    mid = _SAMPLES // 2
    ok[mid] = True  # the contacts themselves were admitted by the same filter
    out = np.empty((k, 2))
    for i in range(k):  # one short scan per contact, outward from its sample
        bad = np.nonzero(~ok[:, i])[0]
        below, above = bad[bad < mid], bad[bad > mid]
        lo = below[-1] + 1 if len(below) else 0
        hi = above[0] - 1 if len(above) else _SAMPLES - 1
        # a stretch that ends before the reach ends at a rule: keep off that end
        keep = edge + float(rooms[i])
        a = float(u[lo]) + (keep if lo > 0 else 0.0)
        b = float(u[hi]) - (keep if hi < _SAMPLES - 1 else 0.0)
        out[i] = (min(a, 0.0), max(b, 0.0)) if clamp else (a, b)
    return out


def _contacts(filt: CandidateFilter, base: Candidates, u: np.ndarray) -> Candidates:
    """The contacts of ``base`` moved by ``u`` spacings along their loops;
    ``u (r, k)`` gives r moved copies, concatenated copy by copy."""
    u = np.atleast_2d(u)
    r, k = u.shape
    s = base.s[None, :] + filt.spacing * u
    loops = [filt.part.links[int(i)].loops[int(j)] for i, j in zip(base.link, base.loop,
                                                                   strict=True)]
    fast = loop_normals(loops, s)
    if fast is not None:  # every piece in closed form: one pass over all contacts
        s = np.mod(s, np.array([lp.length for lp in loops]))
        return Candidates(fast[0].reshape(-1, 2), fast[1].reshape(-1, 2), np.tile(base.link, r),
                          np.tile(base.loop, r), s.ravel())
    pts = np.empty((r, k, 2))
    nrm = np.empty((r, k, 2))
    keys = base.link.astype(np.int64) * 100003 + base.loop
    for key in np.unique(keys):  # one call per loop touched, vectorized over contacts
        sel = np.nonzero(keys == key)[0]
        lp = filt.part.links[int(base.link[sel[0]])].loops[int(base.loop[sel[0]])]
        ss = np.mod(s[:, sel], lp.length)
        p, n = lp.normals(ss.ravel())
        pts[:, sel] = p.reshape(r, len(sel), 2)
        nrm[:, sel] = n.reshape(r, len(sel), 2)
        s[:, sel] = ss
    return Candidates(pts.reshape(-1, 2), nrm.reshape(-1, 2), np.tile(base.link, r),
                      np.tile(base.loop, r), s.ravel())


def _facets(W: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Facet distances ``d (k,)`` and inverse augmented matrix of a simplex."""
    k = len(W)
    try:
        B = np.linalg.inv(np.vstack([W.T, np.ones(k)]))
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(B)):
        return None
    return B[:, -1] / np.linalg.norm(B[:, :-1], axis=1), B


_BANNER = threading.Lock()
_quiet = False


def _highs():
    """A new silent HiGHS instance. The first one of a process prints a banner
    on the C-level stdout before any option can be set; it goes to /dev/null,
    so a report written to stdout stays clean."""
    global _quiet
    import highspy

    with _BANNER:
        if not _quiet:
            sys.stdout.flush()
            try:
                saved = os.dup(1)
            except OSError:  # no stdout at all: nothing to keep clean
                saved = -1
            try:
                if saved >= 0:
                    with open(os.devnull, "wb") as null:
                        os.dup2(null.fileno(), 1)
                h = highspy.Highs()
            finally:
                if saved >= 0:
                    os.dup2(saved, 1)
                    os.close(saved)
            _quiet = True
        else:
            h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    return h


def _epigraph_lp(k: int):
    """A solver of the step LP ``max t : t - J du <= d, A du <= b, lo <= du <= hi``
    (``A du <= b``: the linearised pin spacing, possibly no rows).

    One HiGHS instance per refinement (never shared between solves, so the
    result of a solve cannot depend on what ran before it in the process);
    each step passes its whole model and solves it cold, so the step depends
    on its own data only. Through highspy this costs a fraction of
    scipy's ``linprog``, whose option checking and validation dominate on LPs
    this small."""
    import highspy

    h = _highs()
    h.setOptionValue("presolve", "off")  # a k x (k+1) dense LP: nothing to presolve
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_ = k + 1
    cost = np.zeros(k + 1)
    cost[k] = -1.0
    lp.col_cost_ = cost
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise

    def solve(J: np.ndarray, d: np.ndarray, lo: np.ndarray, hi: np.ndarray,
              A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        M = np.vstack([np.hstack([-J, np.ones((k, 1))]),
                       np.hstack([A, np.zeros((len(A), 1))])])
        nz = M.T != 0.0  # column-wise, zeros left out
        lp.num_row_ = len(M)
        lp.a_matrix_.start_ = np.concatenate([[0], np.cumsum(nz.sum(axis=1))]).astype(np.int32)
        lp.a_matrix_.index_ = np.nonzero(nz)[1].astype(np.int32)
        lp.a_matrix_.value_ = M.T[nz]
        lp.col_lower_ = np.append(lo, -inf)
        lp.col_upper_ = np.append(hi, inf)
        lp.row_lower_ = np.full(len(M), -inf)
        lp.row_upper_ = np.concatenate([np.asarray(d, float), np.asarray(b, float)])
        h.clearSolver()
        h.passModel(lp)
        h.run()
        if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        return np.array(h.getSolution().col_value)

    return solve


def _slp(evaluate, gradient, bounds: np.ndarray, maxiter: int) -> np.ndarray:
    """Sequential linear programming with a trust region on the epigraph:
    maximise t subject to ``d + J du >= t``, ``A du <= b``, ``|du| <= r`` and
    the bounds; a
    step is kept when the true min distance rises by at least a quarter of
    the predicted rise, else r shrinks; it stops once the LP predicts a
    rise below ``REFINE_RISE_MIN`` (a millionth of the starting Q1). ``evaluate(u)``
    gives the distances and a state, ``gradient(state)`` their Jacobian J and
    the linear constraints ``(A, b)`` that hold there.
    (An LP step is exact for a max-min of linearised distances; HiGHS is
    deterministic, unlike a quasi-Newton SQP whose BLAS reductions change
    with the thread count.)"""
    k = len(bounds)
    u = np.zeros(k)
    r = 1.0
    first = evaluate(u)
    if first is None:
        return u
    cur = first[0], gradient(first[1])
    lp = _epigraph_lp(k)
    for _ in range(maxiter):
        d, (J, A, b) = cur
        t0 = float(d.min())
        lo = np.maximum(bounds[:, 0] - u, -r)
        hi = np.minimum(bounds[:, 1] - u, r)
        x = lp(J, d, lo, hi, A, b)
        if x is None:
            break
        du = np.round(x[:k], 12)
        predicted = float(x[k]) - t0
        if predicted <= REFINE_RISE_MIN:
            break
        nxt = evaluate(u + du)
        actual = -np.inf if nxt is None else float(nxt[0].min()) - t0
        if nxt is not None and actual >= 0.25 * predicted:
            u, cur = u + du, (nxt[0], gradient(nxt[1]))
            if actual >= 0.75 * predicted:
                r = min(2.0 * r, 8.0)
        else:
            r /= 4.0
            if r < REFINE_RADIUS_MIN:
                break
    return u


def _spacing_rows(c: np.ndarray, c_moved: np.ndarray, h: float, pin_dist,
                  spacing: float, apart: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The pin spacing as LP rows ``A du <= b``: every pair of pins that a step
    could bring closer than ``pin_dist`` may not approach, to first order,
    beyond what it has to spare. Without them the LP's best step often pushes
    two touching pins into each other and the refinement stalls where it
    starts (measured: a 4-link chain held at 0.945 of the best known).
    Rows are in spacings, so a scaled copy of the part gets the same LP.
    ``pin_dist``: one distance, or a ``(k, k)`` table per pair; with
    ``apart``, pins closer than it must move apart (rows with negative
    right-hand sides), as a push to room does."""
    k = len(c)
    i, j = np.triu_indices(k, 1)
    diff = c[i] - c[j]
    dist = np.sqrt(np.einsum("pd,pd->p", diff, diff))
    spare = dist - (pin_dist if np.ndim(pin_dist) == 0 else pin_dist[i, j])
    near = spare < 4.0 * _REACH * spacing  # two contacts each moving a whole reach
    i, j, diff, dist, spare = i[near], j[near], diff[near], dist[near], spare[near]
    A = np.zeros((len(i), k))
    if len(i):
        unit = diff / np.where(dist > 0, dist, 1.0)[:, None]
        dc = (c_moved - c) / h  # d centre / du, per contact (each moves alone)
        A[np.arange(len(i)), i] = -np.einsum("pd,pd->p", unit, dc[i])
        A[np.arange(len(i)), j] = np.einsum("pd,pd->p", unit, dc[j])
    keep = 0.5 * np.clip(spare, 0.0, 1e-3 * spacing)  # a margin against curvature
    if apart:
        return np.round(A / spacing, 8), np.round((spare - 1e-3 * spacing) / spacing, 8)
    return np.round(A / spacing, 8), np.round((np.maximum(spare, 0.0) - keep) / spacing, 8)


def refine(problem: Problem, found: SearchResult, top: int = 8,
           finish: int = _FINISH) -> tuple[Candidates, SearchResult]:
    """Refine the best few distinct discrete optima off the candidate grid by
    a coordinate pattern search, then the joint LP refinement on the epigraph, and
    keep the best. Refining several optima pays: optima
    whose discrete Q1 is close often swap places once refined (measured).
    Returns the contacts and the search result updated with their history."""
    cand = problem.candidates
    screened: list[tuple[float, Candidates, list[float]]] = []
    for idx, q, hist in found.optima[:top] or ((found.indices, found.quality, found.history),):
        if screened and q < 0.90 * found.quality:
            continue  # far below the best discrete optimum: refinement rarely closes it
        history = list(hist)
        chosen, q, _ = grid_refine(problem, cand.take(idx), q, history)
        chosen, q = _climb(problem, chosen, q, history, rounds=_SCREEN_ROUNDS)
        screened.append((q, chosen, history))
    # the best few climb on: a round re-centres every contact's reach, and
    # the optimum of a basin is often many reaches away (measured: truck
    # 0.92 -> 1.00 of the best known)
    order = sorted(range(len(screened)), key=lambda i: (-float(f"{screened[i][0]:.10g}"), i))
    best = None
    for i in order[:finish]:
        q, chosen, history = screened[i]
        chosen, q = _climb(problem, chosen, q, history, rounds=_FINISH_ROUNDS,
                           stall=REFINE_FINISH_STALL_REL)
        if best is None or q > best[0] * (1.0 + BETTER_REL):
            best = (q, chosen, history)
    assert best is not None
    q, chosen, history = best
    for _ in range(_RELOCATE):
        moved = _relocate(problem, chosen, q, history)
        if moved is None:
            break
        chosen, q = moved
    return chosen, replace(found, quality=q, history=tuple(history),
                           iterations=len(history) - 1)


def _relocate(problem: Problem, chosen: Candidates, q: float,
              history: list[float]) -> tuple[Candidates, float] | None:
    """Swaps of the refined contacts for candidates of the grid, then the
    refinement again; None when no swap raises Q1.

    Refined contacts sit off the grid where the facets differ from those of
    the discrete optimum, so a swap that did not pay before may pay now
    (measured: a contact of an 8-link part 37 mm from where the best known
    grasp has it, one swap away)."""
    k = len(chosen)
    both = Candidates.concat([chosen, problem.candidates])
    mark = len(history)
    sel, q_new, _ = best_improvement(problem.pool(both), np.arange(k),
                                     problem.options.max_iterations, history)
    if not q_new > q * (1.0 + BETTER_REL):
        del history[mark:]
        return None
    current, q, _ = grid_refine(problem, both.take(np.sort(sel)), q_new, history)
    return _climb(problem, current, q, history, rounds=_FINISH_ROUNDS,
                  stall=REFINE_FINISH_STALL_REL)


def _climb(problem: Problem, chosen: Candidates, q: float, history: list[float],
           **how) -> tuple[Candidates, float]:
    """:func:`epigraph_refine` from ``chosen`` (of Q1 ``q``), its gain appended
    to ``history``."""
    chosen, q2, _ = epigraph_refine(problem, chosen, **how)
    if q2 > q:
        history.append(q2)
        return chosen, q2
    return chosen, q


def grid_refine(problem: Problem, chosen: Candidates, q: float,
                history: list[float]) -> tuple[Candidates, float, int]:
    """Re-search each contact on a fine grid of its own outline stretch,
    shrinking the grid each round (a pattern search in arclength that keeps
    every feasibility rule). Appends accepted steps to ``history``; returns
    the refined contacts, their quality and the improvement steps taken."""
    filt = problem.filt
    current = chosen
    iterations = 0
    step = filt.spacing
    offsets = np.linspace(-1.0, 1.0, 17)
    k = len(current)
    for _ in range(4):
        # every contact's fine grid in one filter pass, then contact by contact
        grid = _contacts(filt, current, np.repeat(offsets[:, None] * step / filt.spacing, k,
                                                  axis=1))
        ok = filt.mask(grid).reshape(len(offsets), k)
        order = np.concatenate([np.nonzero(ok[:, i])[0] * k + i for i in range(k)])
        # the current contacts first, the local ones in the canonical order
        # (a mirrored outline runs the other way)
        tail = grid.take(order)
        pool_c = Candidates.concat([current, tail.take(problem.order(tail))])
        sel, q_new, it = best_improvement(problem.pool(pool_c), np.arange(len(current)),
                                          problem.options.max_iterations, history)
        iterations += it
        if q_new > q:
            current, q = pool_c.take(sel), q_new
        step /= 4.0
    return current, q, iterations


def epigraph_refine(problem: Problem, chosen: Candidates, rounds: int = 2,
                    maxiter: int = 30, stall: float = REFINE_STALL_REL,
                    room: np.ndarray | None = None) -> tuple[Candidates, float, int]:
    """Move all contacts at once to raise Q1 (see the module docstring).

    Returns the refined contacts, their Q1 (closed form) and the number of
    accepted rounds; it stops after a round that gains less than ``stall``
    (relative). Never returns a lower Q1 than the input's. Every
    variable is oriented by the problem's ``sense`` (the sign of the
    canonical frame's determinant) so that a mirrored copy of the part, whose
    outlines run the other way, follows the same iterates.

    ``room`` (mm, one per contact) replaces the filter's one room: contact i
    keeps ``room[i]`` from the rule ends of its stretch, and pins i and j
    spare ``room[i] + room[j]`` beyond the pin spacing (see :mod:`fixturegen.room`).
    """
    filt, sense = problem.filt, problem.sense
    pin_dist = problem.pin_dist if room is None else _pair_dist(problem, room)
    rooms = None if room is None else np.asarray(room, float) / filt.spacing
    edge = _EDGE if room is None else _ROOM_EDGE
    current = chosen
    q = simplex_quality(problem.wrench_of(current))
    accepted = 0
    if q <= FC_EPS:
        return current, q, 0
    for _ in range(rounds):
        base = current
        q0 = float(f"{q:.10g}")  # a scale only; rounded against last-bit noise
        bounds = np.sort(sense * _feasible_intervals(filt, base, rooms, edge), axis=1)
        evaluate, gradient = _linearised(problem, base, q0, pin_dist)
        target = _slp(evaluate, gradient, bounds, maxiter)
        improved = False
        for alpha in (1.0, 0.5, 0.25, 0.125):
            trial = _contacts(filt, base, sense * alpha * target)
            if not _admitted(problem, trial, pin_dist):
                continue
            q_new = simplex_quality(problem.wrench_of(trial))
            if q_new > q * (1.0 + BETTER_REL):
                current, q, improved = trial, q_new, True
                break
        if not improved:
            break
        accepted += 1
        if q < q0 * (1.0 + stall):
            break
    return current, q, accepted


def _admitted(problem: Problem, trial: Candidates, pin_dist) -> bool:
    """Do the rules admit every contact, and are the pins ``pin_dist`` apart?

    One distance: the problem's own rules, its filter's room included. A
    ``(k, k)`` table per pair comes with a room per contact
    (:func:`_pair_dist`), which replaces the filter's one room: the rules
    without it, as the contacts' stretches already keep their own rooms (a
    design of a search with room, pushed, may need less room for a contact
    than that search kept)."""
    filt = problem.filt if np.ndim(pin_dist) == 0 else problem.filt.without_room()
    if not filt.mask(trial).all():
        return False
    c = trial.pin_centers(problem.options.pin_diameter)
    k = len(c)
    if np.ndim(pin_dist) == 0:
        return not np.any(pins_close(c, c, pin_dist)[np.triu_indices(k, 1)])
    i, j = np.triu_indices(k, 1)
    return bool(np.all(np.linalg.norm(c[i] - c[j], axis=1) >= pin_dist[i, j]))


def _pair_dist(problem: Problem, room: np.ndarray) -> np.ndarray:
    """``(k, k)``: the pin spacing plus the room of both pins, per pair."""
    room = np.asarray(room, float)
    return problem.rule_pin_dist + room[:, None] + room[None, :]


def _linearised(problem: Problem, base: Candidates, q0: float, pin_dist, apart: bool = False):
    """``evaluate(u)`` and ``gradient(state)`` of the SLP around ``base``:
    facet distances over ``q0`` at offsets u (spacings, oriented by the
    problem's sense) and their Jacobian with the linearised pin spacing."""
    filt, wrench_of, sense = problem.filt, problem.wrench_of, problem.sense
    diameter = problem.options.pin_diameter
    h = 1e-2  # finite-difference step of the geometry, in spacings: coarse, so the
    # derivative taken from rounded canonical wrenches is the same for a moved copy

    def evaluate(u):
        """Facet distances (over q0) at u, and what their gradient needs."""
        here = _contacts(filt, base, sense * u)
        W = wrench_of(here)
        fb = _facets(W)
        if fb is None:
            return None
        d, B = fb
        # rounded, so that last-bit noise (BLAS threads, a moved copy) cannot
        # steer the iterates elsewhere
        return np.round(d / q0, 10), (u, here, W, B)

    def gradient(state):
        """Gradients in u of the facet distances (over q0), and the pin
        spacing linearised there: only for a point the SLP moves to, a
        rejected trial never needs them."""
        u, here, W, B = state
        moved = _contacts(filt, base, sense * (u + h))
        dW = (wrench_of(moved) - W) / h
        # column i of [W^T; 1] moves by [dw_i; 0]: dB = -B e_i-col B
        Y = B[:, :-1] @ dW.T  # Y[j, i] = (B [dw_i; 0])_j
        G = B[:, :-1]
        gn = np.linalg.norm(G, axis=1)
        dlam = -Y * B[None, :, -1]  # (j, i)
        dg = -Y[:, :, None] * G[None, :, :]  # (j, i, m)
        dd = dlam / gn[:, None] - (B[:, -1] / gn ** 3)[:, None] * np.einsum(
            "jm,jim->ji", G, dg)
        A, b = _spacing_rows(here.pin_centers(diameter), moved.pin_centers(diameter), h,
                             pin_dist, filt.spacing, apart)
        return np.round(dd / q0, 8), A, b

    return evaluate, gradient

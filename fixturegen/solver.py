"""``solve(part, options) -> Result``: candidates, certificate, search, checks."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .candidates import CandidateFilter, Candidates, sample_candidates
from .canonical import CanonicalFrame
from .errors import NoForceClosure
from .mechanics import FC_EPS, fc_certificate, hull_quality, qinf, simplex_quality
from .model import Part
from .options import SolveOptions
from .result import Locator, Result
from .search import Pool, best_improvement, default_search, initial_grasp, paper_search

__all__ = ["solve", "frame"]


def frame(part: Part, options: SolveOptions) -> tuple[np.ndarray, float, tuple[str, ...]]:
    """Reference point c, torque scale rho and which of them were overridden."""
    overrides = []
    if options.reference_point is not None:
        c = np.asarray(options.reference_point, float)
        overrides.append("reference_point")
    else:
        c = part.reference_point
    if options.torque_scale is not None:
        rho = float(options.torque_scale)
        overrides.append("torque_scale")
    else:
        rho = part.torque_scale(c)
    return c, rho, tuple(overrides)


def _describe_certificate(part: Part, cert, n_cand: int) -> str:
    """Say in words which generalized direction no candidate can push against."""
    v = cert.direction
    names = ["force x", "force y", "moment about c"] + [
        f"torque at hinge {j + 1}" for j in range(part.n - 1)]
    main = int(np.argmax(np.abs(v)))
    what = names[main] if abs(v[main]) > 0.99 else "a combined direction"
    return (f"no force-closure grasp exists: the origin is not strictly inside the hull of all "
            f"{n_cand} candidate wrenches (rank {cert.rank} of {part.dof}; no contact resists "
            f"{what}, max v.w = {cert.margin:.3g})")


def _refine(chosen: Candidates, q: float, history: list[float], filt: CandidateFilter,
            wrench_of, order, pin_dist: float, diameter: float,
            max_iter: int) -> tuple[Candidates, float, int]:
    """Continuous refinement: re-search each contact on a fine grid of its own
    outline stretch, shrinking the grid each round (a pattern search in
    arclength that keeps every feasibility rule). Returns the refined
    contacts, their quality and the improvement steps taken."""
    current = chosen
    iterations = 0
    step = filt.spacing
    offsets = np.linspace(-1.0, 1.0, 17)
    for _ in range(4):
        local = [filt.at(int(current.link[i]), int(current.loop[i]),
                         current.s[i] + step * offsets) for i in range(len(current))]
        # the current contacts first, the local ones in the canonical order
        # (a mirrored outline runs the other way)
        tail = Candidates.concat(local)
        pool_c = Candidates.concat([current, tail.take(order(tail))])
        pool = Pool(_augment(wrench_of(pool_c)), pool_c.pin_centers(diameter), pin_dist)
        sel, q_new, it = best_improvement(pool, np.arange(len(current)), max_iter, history)
        iterations += it
        if q_new > q:
            current, q = pool_c.take(sel), q_new
        step /= 4.0
    return current, q, iterations


# one round of the anytime search: a quarter of the default effort
_ROUND = {"starts": 64, "restarts": 8, "kicks": 8, "polish": 4}


def _search_refined(pool, k, cand, filt, wrench_of, order, sense, pin_dist, options, seed, starts,
                    restarts, kicks, polish):
    """The default search and, with ``refine``, the continuous refinement."""
    found = default_search(pool, k, seed, restarts, options.max_iterations, kicks, starts,
                           polish=polish)
    chosen = cand.take(found.indices)
    if options.refine:
        chosen, found = _refine_optima(cand, found, filt, wrench_of, order, sense, pin_dist,
                                       options, top=polish)
    return chosen, found


def _anytime(pool, k, cand, filt, wrench_of, order, sense, pin_dist, options, t0):
    """Rounds r = 0, 1, ... of a small refined search (round 0 with the
    options' seed, round r with its own seed stream) until the next round
    would end after ``budget_s``; the best grasp wins, ties to the earlier
    round. Round 0 always runs. Every round is complete, so a larger budget
    runs a longer prefix of the same rounds and never loses quality."""
    best = None
    spent: list[float] = []
    r = 0
    while True:
        t = time.perf_counter()
        seed = options.seed if r == 0 else options.seed + 1_000_003 * r
        chosen, found = _search_refined(pool, k, cand, filt, wrench_of, order, sense,
                                        pin_dist, options, seed, **_ROUND)
        spent.append(time.perf_counter() - t)
        if r == 0:
            q_init = found.quality_initial  # the paper's initial grasp, as without a budget
        if best is None or found.quality > best[1].quality * (1.0 + 1e-9):
            best = (chosen, found)
        r += 1
        if time.perf_counter() - t0 + max(spent) > options.budget_s:
            break
    chosen, found = best
    return chosen, replace(found, quality_initial=q_init)


def _refine_optima(cand: Candidates, found, filt: CandidateFilter, wrench_of, order,
                   sense: float, pin_dist: float, options: SolveOptions, top: int = 8):
    """Refine the best few distinct discrete optima off the candidate grid by
    a coordinate pattern search, then the joint LP refinement on the epigraph, and
    keep the best. Refining several optima pays: optima
    whose discrete Q1 is close often swap places once refined (measured).
    Returns the contacts and the search result updated with their history."""
    from .refine import epigraph_refine

    best = None
    for idx, q, hist in found.optima[:top] or ((found.indices, found.quality, found.history),):
        if best is not None and q < 0.90 * found.quality:
            # far below the best discrete optimum: refinement does not close it (on the
            # benchmark parts none below 0.96 won, none below 0.90 came within 5 %)
            continue
        history = list(hist)
        chosen, q, _ = _refine(cand.take(idx), q, history, filt, wrench_of, order, pin_dist,
                               options.pin_diameter, options.max_iterations)
        chosen, q2, _ = epigraph_refine(chosen, filt, wrench_of, pin_dist, options.pin_diameter,
                                     sense)
        if q2 > q:
            q = q2
            history.append(q)
        if best is None or q > best[0] * (1.0 + 1e-9):
            best = (q, chosen, history)
    assert best is not None
    q, chosen, history = best
    return chosen, replace(found, quality=q, history=tuple(history),
                           iterations=len(history) - 1)


def _augment(W: np.ndarray) -> np.ndarray:
    return np.column_stack([W, np.ones(len(W))])


def solve(part: Part, options: SolveOptions | None = None) -> Result:
    """Find k = n + 3 frictionless locators with the largest Ferrari-Canny Q1.

    Raises :class:`NoForceClosure` with an LP certificate when no grasp of the
    candidates can be force closure.
    """
    options = options or SolveOptions()
    t0 = time.perf_counter()
    c, rho, overrides = frame(part, options)
    k = part.dof + 1
    cand, filt = sample_candidates(part, options)
    if len(cand) < k:
        raise NoForceClosure(f"no force-closure grasp exists: only {len(cand)} usable candidate "
                             f"contacts for {k} locators (pins, keep-outs or reach exclude the "
                             f"rest)")
    hinges = part.hinge_points
    canon = CanonicalFrame.of(cand.points, cand.link, c, rho)
    cand = cand.take(canon.order(cand.points, cand.link))

    def wrench_of(cs: Candidates) -> np.ndarray:
        return canon.wrenches(cs.points, cs.normals, cs.link, hinges)

    W = wrench_of(cand)
    cert = fc_certificate(W)
    if cert is not None:
        raise NoForceClosure(_describe_certificate(part, cert, len(cand)),
                             direction=cert.direction, margin=cert.margin)
    pin_dist = options.pin_diameter + options.min_pin_gap
    pool = Pool(_augment(W), cand.pin_centers(options.pin_diameter), pin_dist, cand.link)
    if options.strategy == "paper":
        idx0, init_steps = initial_grasp(pool, k, np.random.default_rng([options.seed, 0]))
        found = replace(paper_search(pool, idx0, options.max_iterations),
                        init_iterations=init_steps)
        chosen = cand.take(found.indices)
    else:
        order = lambda cs: canon.order(cs.points, cs.link)  # noqa: E731
        sense = float(np.sign(np.linalg.det(canon.R)))
        if options.budget_s is None:
            chosen, found = _search_refined(pool, k, cand, filt, wrench_of, order, sense,
                                            pin_dist, options, options.seed, options.starts,
                                            options.restarts, options.kicks,
                                            8 if k <= 13 else 2)
        else:
            chosen, found = _anytime(pool, k, cand, filt, wrench_of, order, sense, pin_dist,
                                     options, t0)
    return _assemble(part, options, c, rho, overrides, chosen, wrench_of, found, len(cand),
                     time.perf_counter() - t0, filt)


def _assemble(part, options, c, rho, overrides, chosen: Candidates, wrench_of, found,
              n_cand, seconds, filt) -> Result:
    """Order the locators, verify force closure independently, add the extras."""
    order = np.lexsort((chosen.s, chosen.loop, chosen.link))
    chosen = chosen.take(order)
    Wk = wrench_of(chosen)
    q_closed = simplex_quality(Wk)
    q_hull, u = hull_quality(Wk)  # independent check with Qhull
    fc = q_hull > FC_EPS and q_closed > FC_EPS
    if fc and abs(q_hull - q_closed) > 1e-7 * max(q_closed, 1e-12):
        raise NoForceClosure(f"internal check failed: closed-form Q1 {q_closed} != Qhull {q_hull}")
    q_inf = qinf(Wk)
    centres = chosen.pin_centers(options.pin_diameter)
    locators = tuple(
        Locator(id=f"L{i + 1}", link=int(chosen.link[i]) + 1,
                point=(float(chosen.points[i, 0]), float(chosen.points[i, 1])),
                normal=(float(chosen.normals[i, 0]), float(chosen.normals[i, 1])),
                loop=int(chosen.loop[i]), s=float(chosen.s[i]),
                pin_diameter=options.pin_diameter,
                pin_center=(float(centres[i, 0]), float(centres[i, 1])))
        for i in range(len(chosen)))
    result = Result(
        part=part, options=options, reference_point=(float(c[0]), float(c[1])),
        torque_scale=float(rho), overrides=overrides, locators=locators, force_closure=fc,
        quality_initial=float(found.quality_initial), quality_final=float(q_closed),
        qinf=float(q_inf), worst_direction=tuple(map(float, u)) if u is not None else (),
        max_force_unit_load=1.0 / q_inf if q_inf > 0 else float("inf"),
        history=tuple(found.history), iterations=int(found.iterations), seconds=seconds,
        candidates=int(n_cand), init_iterations=int(found.init_iterations))
    from .fixture import finish  # tolerances and the load check

    return finish(result, filt)

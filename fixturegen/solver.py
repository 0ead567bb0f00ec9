"""``solve(part, options) -> Result``: the pipeline from a part to a grasp.

frame and sample (:meth:`Problem.of`), certify, search (with the refinement),
assemble, finish: each a function of one :class:`Problem`.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .buildable import (
    REPAIR_TRIES,
    ROOM_TRIES,
    Process,
    check,
    first_room,
    meets,
    next_room,
    room_needed,
    tradeoff_rows,
)
from .candidates import Candidates
from .climb import Effort, default_search, merged
from .errors import NoForceClosure, SolverError
from .fixture import finish
from .hints import no_closure_hint
from .kernels import pins_close
from .mechanics import fc_certificate, hull_quality, qinf, simplex_quality
from .model import Part
from .numerics import BETTER_REL, FC_EPS, QHULL_AGREE_REL
from .options import PlateOptions, SolveOptions, Strategy
from .plate import with_plate
from .problem import Problem, frame
from .refine import refine
from .result import Alternative, Locator, Result
from .room import make_room
from .search import Pool, SearchResult, initial_grasp, paper_search, stream

__all__ = ["solve", "frame", "certify", "search", "assemble"]


def solve(part: Part, options: SolveOptions | None = None, plate: PlateOptions | None = None
          ) -> Result:
    """Find k = n + 3 frictionless locators with the largest Ferrari-Canny Q1
    among the grasps that can be built to the process (``plate``, its
    ``part`` included), and the plate that holds them.

    The search runs first on the rules alone; when its plate leaves a hole
    below ``plate.position_zone_required`` it runs again with slide room
    (:mod:`fixturegen.buildable`) until the certified zones meet it. The
    result says whether they do (``buildable``), what other zones would
    cost (``tradeoff``) and the next best designs (``alternatives``).

    Raises :class:`NoForceClosure` with an LP certificate when no grasp of the
    candidates can be force closure.
    """
    options = _checked(options, SolveOptions, "options") or SolveOptions()
    plate = _checked(plate, PlateOptions, "plate") or PlateOptions()
    t0 = time.perf_counter()
    process = Process.of(plate)
    rules = process.rules(options)
    problem = Problem.of(part, rules)  # frame, sample, canonical order
    pool = certify(problem)
    first = _design(problem, pool, t0, plate)
    designs = [first]
    if options.strategy != Strategy.PAPER and first[0].plate is not None \
            and first[0].plate.min_zone is not None and not meets(first[0], process):
        designs += _roomy(first, process, plate)
        designs += _room_searches(part, rules, designs, process, plate, t0)
    result, found, chosen_problem = _pick(designs, process)
    alts = _alternatives(chosen_problem, found, result, plate, options.alternatives)
    certified = [(d[0].plate.min_zone if d[0].plate else None, d[0].quality_final)
                 for d in designs] + [(a.min_zone, a.q1) for a in alts]
    verdict = check(result, process, rules)
    rows = tradeoff_rows(certified, list(plate.tradeoff_zones),
                         (process.zone, result.quality_final, meets(result, process)))
    return replace(result, buildable=verdict, tradeoff=rows,
                   alternatives=alts, seconds=time.perf_counter() - t0)


def _checked(value, kind: type, name: str):
    """``value`` when it is a ``kind`` or None; a TypeError naming it otherwise
    (a plain dict, a YAML mapping, would fail later on a missing attribute)."""
    if value is not None and not isinstance(value, kind):
        raise TypeError(f"solve(): {name} must be a {kind.__name__} or None, not "
                        f"{type(value).__name__} (build them with {kind.__name__}(**{{...}}) "
                        f"or {kind.__name__}().with_changes(...))")
    return value


def _design(problem: Problem, pool: Pool, t0: float, plate: PlateOptions
            ) -> tuple[Result, SearchResult, Problem]:
    """Search, assemble, finish (tolerances, load check) and plate one problem."""
    chosen, found = search(problem, pool, t0)  # refinement included
    result = finish(assemble(problem, chosen, found, time.perf_counter() - t0), problem)
    return with_plate(result, plate), found, problem


def _room_searches(part: Part, rules: SolveOptions,
                   designs: list[tuple[Result, SearchResult, Problem]], process: Process,
                   plate: PlateOptions, t0: float) -> list[tuple[Result, SearchResult, Problem]]:
    """Searches of their own with one slide room for all contacts, their
    designs pushed like the first: a second search, so a first one caught in
    a poorer basin is not the last word (once a design meets the zone, one
    search to compare). The room grows (at most ``ROOM_TRIES`` searches)
    until a design meets the zone at no more than a small price in Q1
    (``_GOOD_ENOUGH``); once one room meets the zone and a smaller one did
    not, the next room lies between them (a room that meets at a high price
    mostly leaves far more than the zone)."""
    out: list[tuple[Result, SearchResult, Problem]] = []
    room = first_room(designs[0][0], process)
    bar = _GOOD_ENOUGH * designs[0][0].quality_final
    short, enough = 0.0, math.inf  # the largest room that missed the zone, the smallest that met

    def met(found: list[tuple[Result, SearchResult, Problem]]) -> bool:
        return any(meets(d[0], process) and d[0].quality_final >= bar for d in found)

    for attempt in range(1 if met(designs) else ROOM_TRIES):
        try:  # each search its own seed: a room near the last one then finds another basin
            roomy = Problem.of(part, rules.with_changes(seed=rules.seed + _ROUND_SEED * attempt),
                               room)
            out.append(_design(roomy, certify(roomy), t0, plate))
        except SolverError:
            break  # the room leaves no force-closure grasp found: it only grows from here
        these = [out[-1]]
        if not meets(out[-1][0], process):
            these += _roomy(out[-1], process, plate)
            out.extend(these[1:])
        if met(out):
            break
        if any(meets(d[0], process) for d in these):
            enough = min(enough, room)
        else:
            short = max(short, room)
        room = _between(short, enough) or next_room(room, out[-1][0], process)
    return out


def _between(short: float, enough: float) -> float | None:
    """The next room once one has met the zone (``enough``, the smallest):
    the geometric mean with the largest that missed it (``short``), or half
    of it when none missed; None while none has met."""
    if enough == math.inf:
        return None
    return math.sqrt(short * enough) if short > 0 else 0.5 * enough


#: a design that meets the zone with at least this share of the first
#: design's Q1 ends the room searches; below it they go on growing the room
#: (a push that meets the zone can cost a quarter of Q1 where a search with
#: room finds a basin that costs a tenth)
_GOOD_ENOUGH = 0.95


def _roomy(design: tuple[Result, SearchResult, Problem], process: Process,
           plate: PlateOptions) -> list[tuple[Result, SearchResult, Problem]]:
    """The design moved to leave each contact the room its hole zones need
    (:func:`fixturegen.room.make_room`), a few times as the sensitivity of
    the moved design differs: it keeps the optimum's contacts and moves only
    those too close to a rule's end, so it costs far less Q1 than one room
    for every contact."""
    out: list[tuple[Result, SearchResult, Problem]] = []
    result, found, problem = design
    for attempt in range(REPAIR_TRIES):
        need = room_needed(result, process, attempt)
        if need is None:
            break
        moved = make_room(problem, Candidates.of_locators(result.locators), need)
        if moved is None:
            break
        grasp, q = moved
        sr = replace(found, quality=q, history=(q,), iterations=0)
        pushed = _certified(problem, grasp, sr, plate)
        if pushed is None:
            break
        gained = _zone(pushed) > _zone(result) + 1e-9
        result = pushed
        out.append((result, sr, problem))
        if meets(result, process) or not gained:
            break  # met, or a larger margin no longer buys zone (another rule limits it)
    return out


def _zone(result: Result) -> float:
    """The smallest certified hole zone of a design (-1 without one)."""
    z = result.plate.min_zone if result.plate is not None else None
    return -1.0 if z is None else z


def _pick(designs: list[tuple[Result, SearchResult, Problem]], process: Process
          ) -> tuple[Result, SearchResult, Problem]:
    """The best Q1 among the designs that meet the zone; when none does, the
    one that comes closest (the largest smallest zone), best Q1 on a tie."""
    good = [d for d in designs if meets(d[0], process)]
    if good:
        return max(good, key=lambda d: d[0].quality_final)
    return max(designs, key=lambda d: (_zone(d[0]), d[0].quality_final))


def _alternatives(problem: Problem, found: SearchResult, result: Result, plate: PlateOptions,
                  count: int) -> tuple[Alternative, ...]:
    """The next best distinct designs of the chosen search (each differs from
    the chosen one and from each other in at least two contacts), certified
    like the chosen one: tolerances, plate, zones."""
    if count <= 0 or not result.force_closure:
        return ()
    cand = problem.candidates
    process = Process.of(plate)  # an alternative is buildable as the chosen one is: meets()
    near = _NEAR_SPACINGS * problem.filt.spacing
    taken = [_contact_keys(result.locators)]
    out: list[Alternative] = []
    for idx, _q, hist in found.optima:
        if len(out) >= count:
            break
        chosen = cand.take(np.asarray(idx))
        keys = np.column_stack([chosen.link, chosen.loop, chosen.s])
        if any(_shared(keys, t, near) > len(keys) - 2 for t in taken):
            continue
        sr = SearchResult(np.asarray(idx), found.quality_initial, float(_q), tuple(hist),
                          len(hist) - 1, 0)
        alt = _certified(problem, chosen, sr, plate)
        if alt is None:
            continue
        taken.append(_contact_keys(alt.locators))
        p = alt.plate
        out.append(Alternative(
            locators=alt.locators, q1=alt.quality_final,
            min_zone=None if p is None else p.min_zone,
            clamp=None if p is None or p.clamp is None else p.clamp.locator,
            preload=None if p is None or p.clamp is None else p.clamp.preload,
            buildable=meets(alt, process)))
    return tuple(out)


def _certified(problem: Problem, chosen: Candidates, sr: SearchResult, plate: PlateOptions
               ) -> Result | None:
    """A grasp of ``problem`` assembled, finished and plated like the chosen
    design; None when it is not force closure after all."""
    try:
        out = with_plate(finish(assemble(problem, chosen, sr, 0.0), problem), plate)
    except (NoForceClosure, SolverError):
        return None
    return out if out.force_closure else None


_NEAR_SPACINGS = 8.0  # contacts this many candidate spacings apart count as the same


def _contact_keys(locators) -> np.ndarray:
    return np.array([(lc.link - 1, lc.loop, lc.s) for lc in locators], float)


def _shared(a: np.ndarray, b: np.ndarray, near: float) -> int:
    """How many contacts of ``a`` have a contact of ``b`` on the same loop
    within ``near`` mm (arclength, not wrapped: a seam only makes two
    designs count as more distinct)."""
    same = (a[:, None, 0] == b[None, :, 0]) & (a[:, None, 1] == b[None, :, 1]) \
        & (np.abs(a[:, None, 2] - b[None, :, 2]) <= near)
    return int(same.any(axis=1).sum())


def certify(problem: Problem) -> Pool:
    """The search pool, once an LP has shown that some grasp of the candidates
    can be force closure; otherwise :class:`NoForceClosure` says why not."""
    cand, k = problem.candidates, problem.k
    if len(cand) < k:
        raise NoForceClosure(f"no force-closure grasp exists among the candidates: only "
                             f"{len(cand)} usable candidate contacts for {k} locators (the "
                             f"candidate spacing, pins, keep-outs or reach exclude the rest)")
    pool = problem.pool(cand)
    cert = fc_certificate(pool.aug[:, :-1])
    if cert is not None:
        hint = no_closure_hint(problem.part, problem.options.use_holes,
                               problem.options.pin_diameter)
        raise NoForceClosure(_describe_certificate(problem.part, cert, len(cand)) + hint,
                             direction=cert.direction, margin=cert.margin)
    return pool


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


def search(problem: Problem, pool: Pool, t0: float) -> tuple[Candidates, SearchResult]:
    """The chosen contacts and how the search went, by the options' strategy:
    the paper's Algorithm 1, the default search (refined), or rounds of it
    within ``budget_s``."""
    options, k = problem.options, problem.k
    if options.strategy == Strategy.PAPER:
        idx0, init_steps = initial_grasp(pool, k, stream(options.seed, "initial"))
        found = replace(paper_search(pool, idx0, options.max_iterations),
                        init_iterations=init_steps)
        return problem.candidates.take(found.indices), found
    if options.budget_s is None:
        return _default_round(problem, pool, options.seed)
    return _anytime(problem, pool, t0)


def _default_round(problem: Problem, pool: Pool, seed: int) -> tuple[Candidates, SearchResult]:
    """The default search with ``seed`` and, with ``refine``, the continuous
    refinement: what a solve without a budget runs."""
    options, k = problem.options, problem.k
    polish = 8 if k <= 13 else 2
    rounds, kicks = _ils(k, options.kicks)
    results: list[SearchResult] = []
    failed: SolverError | None = None
    for i in range(_searches(k, problem.room > 0)):
        try:  # a search that finds no spaced force-closure grasp leaves it to the other
            results.append(default_search(pool, k, Effort(
                seed + _TWIN * i, options.restarts, options.max_iterations, kicks,
                options.starts, polish=polish, rounds=rounds)))
        except SolverError as err:
            failed = failed or err
    if not results:
        assert failed is not None
        raise failed
    found = merged(results, polish)
    if options.refine:
        return refine(problem, found, top=polish)
    return problem.candidates.take(found.indices), found


#: seed offset of each further round of the anytime search and of each
#: further search with room
_ROUND_SEED = 1_000_003
#: seed offset of a round's second discrete search (not a multiple of
#: ``_ROUND_SEED``, so no two searches of a solve share a seed)
_TWIN = 7_777_777


def _searches(k: int, roomy: bool) -> int:
    """Independent discrete searches per round, their optima refined together.

    6 to 10 links get two: there one search lands in a poor basin on some
    seeds however long it climbs, and two seeds rarely both do (measured over
    6 seeds on five 6- to 8-link parts: 0.95 -> 0.97 of the best known on
    average, for 0.4-0.9 s more; twice the starts and restarts, or more
    kicks, measured no better). A search with room gets two on fewer links
    too: the room narrows the basins, and one room search in a poor basin
    sends the next room the wrong way (over seeds 0-2 on both benchmark
    sets: Q1 at the zone 0.976 -> 0.978 of the best known on average, the
    worst part 0.85 -> 0.89). One elsewhere: fewer links without room are
    found reliably (a second search measured under 0.1 % better), and 11 or more
    links would be too slow for two."""
    return 2 if k <= 13 and (k >= 9 or roomy) else 1


def _ils(k: int, kicks: int) -> tuple[int, int]:
    """Rounds of iterated local search and kicks per round for k contacts.

    7 to 10 links get four rounds of three times the kicks: there the climbs
    from random starts end far below the optimum and the kicked copies do most
    of the climbing (measured over 16 seeds on an 8-link part: 0.75 of the
    best known on average with four rounds of 32 kicks, 0.84 with four of 96,
    for about 0.15 s more). Elsewhere two rounds of ``kicks``: more rounds or
    kicks measured no better on fewer links, and too slow on longer chains.
    """
    if 10 <= k <= 13:
        return 4, 3 * kicks
    return 2, kicks


def _anytime(problem: Problem, pool: Pool, t0: float) -> tuple[Candidates, SearchResult]:
    """Rounds r = 0, 1, ... of the default search (round 0 with the options'
    seed, so exactly the search without a budget; round r with its own seed
    stream) until the next round would end after ``budget_s``; the best grasp
    wins, ties to the earlier round. Round 0 always runs, so a budget never
    gives less than no budget, and a larger budget runs a longer prefix of
    the same rounds and never loses quality. (Quarter-size rounds were
    tried: faster under a small budget, but below the default on 6- and
    8-link parts even at 5 s.)"""
    options = problem.options
    budget = options.budget_s
    assert budget is not None
    best = None
    spent: list[float] = []
    r = 0
    while True:
        t = time.perf_counter()
        seed = options.seed if r == 0 else options.seed + _ROUND_SEED * r
        chosen, found = _default_round(problem, pool, seed)
        spent.append(time.perf_counter() - t)
        if r == 0:
            q_init = found.quality_initial  # the paper's initial grasp, as without a budget
        if best is None or found.quality > best[1].quality * (1.0 + BETTER_REL):
            best = (chosen, found)
        r += 1
        if time.perf_counter() - t0 + max(spent) > budget:
            break
    chosen, found = best
    return chosen, replace(found, quality_initial=q_init)


def assemble(problem: Problem, chosen: Candidates, found: SearchResult,
             seconds: float) -> Result:
    """Order the locators, verify force closure independently, add the extras."""
    options = problem.options
    chosen = chosen.take(np.lexsort((chosen.s, chosen.loop, chosen.link)))
    Wk = problem.wrench_of(chosen)
    q_closed = simplex_quality(Wk)
    q_hull, u = hull_quality(Wk)  # independent check with Qhull
    fc = q_hull > FC_EPS and q_closed > FC_EPS
    if fc and abs(q_hull - q_closed) > QHULL_AGREE_REL * max(q_closed, 1e-12):
        raise NoForceClosure(f"internal check failed: closed-form Q1 {q_closed} != Qhull {q_hull}")
    q_inf = qinf(Wk)
    centres = chosen.pin_centers(options.pin_diameter)
    close = np.argwhere(np.triu(pins_close(centres, centres, problem.rule_pin_dist), 1))
    if len(close):  # every stage keeps the spacing by this test: a defect, never a result
        a, b = (int(x) for x in close[0])
        raise SolverError(f"internal check failed: pins {a + 1} and {b + 1} are "
                          f"{np.linalg.norm(centres[a] - centres[b]):.3g} mm apart, closer "
                          f"than the spacing of {problem.rule_pin_dist:.3g} mm")
    locators = tuple(
        Locator(id=f"L{i + 1}", link=int(chosen.link[i]) + 1,
                point=(float(chosen.points[i, 0]), float(chosen.points[i, 1])),
                normal=(float(chosen.normals[i, 0]), float(chosen.normals[i, 1])),
                loop=int(chosen.loop[i]), s=float(chosen.s[i]),
                pin_diameter=options.pin_diameter,
                pin_center=(float(centres[i, 0]), float(centres[i, 1])))
        for i in range(len(chosen)))
    return Result(
        part=problem.part, options=options,
        reference_point=(float(problem.c[0]), float(problem.c[1])),
        torque_scale=float(problem.rho), overrides=problem.overrides, locators=locators,
        force_closure=fc, quality_initial=float(found.quality_initial),
        quality_final=float(q_closed), qinf=float(q_inf),
        worst_direction=tuple(map(float, u)) if u is not None else (),
        max_force_unit_load=1.0 / q_inf if q_inf > 0 else float("inf"),
        history=tuple(found.history), iterations=int(found.iterations), seconds=seconds,
        candidates=int(len(problem.candidates)), init_iterations=int(found.init_iterations))

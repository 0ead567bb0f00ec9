"""The default search: many starts climbed together, kicked copies of the best
climbed again, the best distinct ends climbed on with a wider screen, the
best few polished exactly.

Every step of every climber is one batched matrix product over the whole
pool (the rank-one scores of :mod:`fixturegen.kernels`); no Python loop runs
over candidates. The starts, the pool and the exact polish are
:mod:`fixturegen.search`'s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SolverError
from .kernels import snap
from .numerics import FC_EPS
from .search import (
    Pool,
    SearchResult,
    _batched_ascent,
    _quality_of,
    _random_grasp,
    best_improvement,
    initial_grasp,
    stream,
)

__all__ = ["Effort", "default_search", "merged"]


def _distinct_best(ends: np.ndarray, qs: np.ndarray, count: int) -> np.ndarray:
    """Rows of the ``count`` best force-closure grasps of ``ends`` that differ
    from every better one in at least two contacts."""
    rows: list[int] = []
    seen: list[frozenset[int]] = []
    for r in np.argsort(-snap(qs), kind="stable"):
        if len(rows) >= count or qs[r] <= FC_EPS:
            break
        key = frozenset(ends[r].tolist())
        if all(len(key - other) >= 2 for other in seen):
            seen.append(key)
            rows.append(int(r))
    return np.array(rows, int)


def _climb_history(log: list[tuple[np.ndarray, np.ndarray]], r: int) -> list[float]:
    """Q1 (0 while not force closure) of grasp r at its start and after each
    step it took in a logged :func:`_batched_ascent`."""
    out = []
    for rows, vals in log:
        hit = np.nonzero(rows == r)[0]
        if len(hit):
            out.append(max(float(vals[hit[0]]), 0.0))
    return out


@dataclass(frozen=True)
class Effort:
    """How hard :func:`default_search` works: one settings value instead of a
    dozen arguments. ``seed``: of every random stream (:func:`stream`);
    ``restarts``: grasps that climb to the end; ``max_iter``: improvement steps
    per climb; ``kicks``: perturbed copies climbed per round, for ``rounds``
    rounds; ``starts``: random starts (halved down to ``restarts``);
    ``width``: candidates screened per step; ``wide``/``wide_count``: the
    wider screen of the best distinct ends; ``polish``: optima polished
    exactly."""

    seed: int = 0
    restarts: int = 32
    max_iter: int = 500
    kicks: int = 0
    starts: int = 0
    width: int = 64
    polish: int = 8
    rounds: int = 2
    wide: int = 256
    wide_count: int = 48


def default_search(pool: Pool, k: int, effort: Effort) -> SearchResult:
    """Many starts climbed together, kicked copies of the best climbed again,
    the ``wide_count`` best distinct ends climbed on with a ``wide`` screen,
    and the best few polished exactly (the solver then refines them off the
    candidate grid).

    Start 0 is the paper's initial grasp from the same random stream as
    ``paper``, so both report the same ``quality_initial``; the other starts
    are random grasps that touch every link and climb through infeasibility
    on the signed quality.
    """
    seed, restarts, max_iter, kicks = effort.seed, effort.restarts, effort.max_iter, effort.kicks
    n_starts, width, polish, rounds = effort.starts, effort.width, effort.polish, effort.rounds
    wide, wide_count = effort.wide, effort.wide_count
    rng = stream(seed, "initial")
    idx0, init_steps = initial_grasp(pool, k, rng)
    q_init = _quality_of(pool, idx0)
    starts = [idx0]
    for r in range(1, max(n_starts, restarts)):
        g = _random_grasp(pool, k, stream(seed, "start", r), cover=True)
        if g is not None:
            starts.append(g)
    # successive halving: every 3 steps the worse half stops, until `restarts`
    # grasps climb on (measured: half the gap to 20x restarts of plain starts,
    # for twice the time)
    logs: list[list[tuple[np.ndarray, np.ndarray]]] = [[]]
    ends, qs = _batched_ascent(pool, np.array(starts), max_iter, width,
                               keep=restarts if len(starts) > restarts else None, log=logs[0])
    owner = np.column_stack([np.zeros(len(ends), int), np.arange(len(ends))])
    # batched iterated local search: kick one to three contacts of the elite
    # grasps to random candidates and climb all the children at once
    rng = stream(seed, "kicks", restarts)
    for rnd in range(rounds):
        if kicks <= 0:
            break
        elite = np.argsort(-snap(qs), kind="stable")[:6]
        children = ends[rng.choice(elite, size=kicks)].copy()
        for child in children:
            for j in rng.choice(k, size=int(rng.integers(1, 4)), replace=False):
                c = int(rng.integers(len(pool)))
                if pool.clear_of(c, np.delete(child, j)):
                    child[j] = c
        logs.append([])
        c_ends, c_qs = _batched_ascent(pool, children, max_iter, width, log=logs[-1])
        ends, qs = np.concatenate([ends, c_ends]), np.concatenate([qs, c_qs])
        owner = np.concatenate([owner, np.column_stack(
            [np.full(len(c_ends), rnd + 1), np.arange(len(c_ends))])])
    # the best distinct ends climb on with a wider screen: with many
    # contacts the narrow screen stops far below a local optimum, and which
    # end is best shows only after climbing (measured over 16 seeds: 4 to
    # 8 links 0.95-0.98 -> 0.98-0.99 of the best known on average)
    wide_rows = _distinct_best(ends, qs, wide_count)
    wide_log: list[tuple[np.ndarray, np.ndarray]] = []
    if len(wide_rows) and wide > width:
        ends[wide_rows], qs[wide_rows] = _batched_ascent(pool, ends[wide_rows], max_iter, wide,
                                                         log=wide_log)
    widened = {int(r): i for i, r in enumerate(wide_rows)}
    order = np.argsort(-snap(qs), kind="stable")
    optima: list[tuple[float, np.ndarray, tuple[float, ...]]] = []
    seen: list[frozenset[int]] = []
    polished: set[frozenset[int]] = set()
    for r in order:
        if len(optima) >= polish or qs[r] <= FC_EPS:
            break
        key = frozenset(ends[r].tolist())
        # distinct: at least three contacts differ from every optimum kept (a
        # near neighbour is usually the same basin after refinement)
        if any(len(key - other) < 3 for other in seen) or not pool.spaced(ends[r]):
            continue
        seen.append(key)
        hist = _climb_history(logs[owner[r, 0]], int(owner[r, 1]))
        if int(r) in widened:
            hist += _climb_history(wide_log, widened[int(r)])[1:]
        idx, q, _ = best_improvement(pool, ends[r], max_iter, hist)
        done = frozenset(idx.tolist())
        if done in polished:  # two climbs polished to the same grasp: refine it once
            continue
        polished.add(done)
        optima.append((q, idx, tuple(hist)))
    if not optima:  # no start reached force closure: fall back to the paper's grasp
        if not pool.spaced(idx0):
            raise SolverError("no force-closure grasp found whose pins keep the spacing (try "
                              "more candidates or a smaller pin spacing)")
        hist = [q_init]
        idx, q, _ = best_improvement(pool, idx0, max_iter, hist)
        optima.append((q, idx, tuple(hist)))
    # best first; a tie keeps the order of the climb's ranking
    ranked = sorted(range(len(optima)), key=lambda i: (-float(snap(np.array(optima[i][0]))), i))
    optima = [optima[i] for i in ranked]
    q, idx, lineage = optima[0]
    return SearchResult(idx, q_init, q, lineage, len(lineage) - 1, init_steps,
                        tuple((o[1], o[0], o[2]) for o in optima))


def merged(results: list[SearchResult], polish: int) -> SearchResult:
    """One result of several independent searches of the same pool: the best
    ``polish`` of all their optima, best first, each grasp once (ties keep the
    order of the searches); the initial grasp is the first search's. One
    search comes back as it is. Independent seeds fail independently, so two
    searches end in a poor basin together far less often than one does."""
    if len(results) == 1:
        return results[0]
    pooled = sorted((o for r in results for o in r.optima),
                    key=lambda o: -float(snap(np.array(o[1]))))  # stable
    optima: list[tuple[np.ndarray, float, tuple[float, ...]]] = []
    seen: set[frozenset[int]] = set()
    for o in pooled:
        key = frozenset(o[0].tolist())
        if len(optima) < polish and key not in seen:
            seen.add(key)
            optima.append(o)
    first = results[0]
    idx, q, lineage = optima[0]
    return SearchResult(idx, first.quality_initial, q, lineage, len(lineage) - 1,
                        first.init_iterations, tuple(optima))

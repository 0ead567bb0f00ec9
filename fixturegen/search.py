"""Search for the k = m + 1 contacts with the largest Q1.

Both strategies work on a simplex of k wrenches and its inverse augmented
matrix ``B = [W^T; 1]^-1``. Replacing contact j by a candidate with augmented
wrench ``a`` is a rank-one change, so with ``y = B a`` the new inverse is

    row j:      B_j / y_j
    row i != j: B_i - (y_i / y_j) B_j

which gives the quality of *every* candidate in *every* slot from one matrix
product; no Python loop runs over candidates. Those scores, the facet pruning
and the pin-spacing test are the kernels of ``kernels.py``, used from there.

- ``paper``: Algorithm 1 of the paper (nearest facet F_Q, candidates beyond its
  hyperplane, replace a vertex of F_Q, first improvement, stop when none).
- ``default``: many seeded starts climbed at once (``climb.py``: batched steps,
  successive halving down to ``restarts`` climbers, batched iterated local
  search, exact best-improvement polish of the best few), then (by the
  solver) a continuous refinement of each contact along its outline
  (``refine.py``, docs/solver.md).

This module holds the pool, the starts (the paper's initial grasp, LP
vertices, random grasps touching every link, the seed's streams), the paper's
search and the exact polish.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from .errors import SolverError
from .kernels import (
    batched_inverse,
    beyond_nearest_facet,
    gain,
    inverse,
    pins_close,
    signed_quality,
    snap,
    swap_qualities,
    swap_scores,
)
from .mechanics import simplex_quality
from .numerics import FC_EPS, SPAN_MIN

__all__ = ["SearchResult", "swap_qualities", "initial_grasp", "paper_search", "stream",
           "best_improvement", "Pool"]

_LONG = 13  # k above which the initial grasp starts from LP vertices (n > 10 links)


@dataclass
class Pool:
    """Candidate wrenches and the spacing rule between pins.

    aug : (N, m+1) augmented wrenches; centres : (N, 2) pin centres;
    min_dist : smallest allowed distance between two pin centres.
    """

    aug: np.ndarray
    centres: np.ndarray
    min_dist: float
    link: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.aug)

    def slot_allowed(self, idx: np.ndarray, among: np.ndarray | None = None) -> np.ndarray:
        """``(N, k)``: may candidate c (of ``among``, default all) go into slot j,
        given the other contacts?"""
        close = self._close(idx, among)
        count = close.sum(axis=1)
        return (count[:, None] - close) == 0

    def allowed_in(self, idx: np.ndarray, j: int) -> np.ndarray:
        """``(N,)``: may candidate c replace contact j?"""
        return np.logical_not(self._close(np.delete(idx, j)).any(axis=1))

    def _close(self, idx: np.ndarray, among: np.ndarray | None = None) -> np.ndarray:
        centres = self.centres if among is None else self.centres[among]
        return pins_close(centres, self.centres[idx], self.min_dist)

    def clear_of(self, c: int, chosen) -> bool:
        """May candidate c join the contacts ``chosen`` (pin spacing)?"""
        return not pins_close(self.centres[c][None], self.centres[chosen], self.min_dist).any()

    def spaced(self, idx: np.ndarray) -> bool:
        """Do the pins of grasp ``idx`` keep the spacing, pair by pair? A climb
        only checks the contacts it moves in, so a start must already hold."""
        close = pins_close(self.centres[idx], self.centres[idx], self.min_dist)
        return not close[np.triu_indices(len(idx), 1)].any()


@dataclass(frozen=True)
class SearchResult:
    """Indices of the chosen candidates (into the pool) and how the search went.

    history: Q1 (0 while not force closure) of the returned grasp's lineage:
    the start of the climb that produced it, then one entry per accepted
    step (climb, polish); iterations = len(history) - 1.
    """

    indices: np.ndarray
    quality_initial: float
    quality: float
    history: tuple[float, ...]
    iterations: int
    init_iterations: int
    # distinct polished local optima, best first: (indices, Q1, history)
    optima: tuple[tuple[np.ndarray, float, tuple[float, ...]], ...] = ()


def stream(seed: int, role: str, n: int = 0) -> np.random.Generator:
    """The random stream of one use of ``seed``, the only place the rules live:
    the initial grasp ("initial": [seed, 0], shared by both strategies so they
    report the same initial Q1), random start r ("start": [seed, r], r >= 1, so
    start r is the same whatever the number of starts) and the kicks ("kicks":
    [seed, restarts, 1]). Changing a rule changes every result."""
    if role == "initial":
        return np.random.default_rng([seed, 0])
    if role == "start":
        assert n >= 1, "start 0 is the initial grasp"
        return np.random.default_rng([seed, n])
    if role == "kicks":
        return np.random.default_rng([seed, n, 1])
    raise ValueError(f"unknown random stream {role!r}")


def _random_grasp(pool: Pool, k: int, rng: np.random.Generator,
                  cover: bool = False) -> np.ndarray | None:
    """k distinct candidates drawn at random that respect the pin spacing;
    with ``cover``, the first draw of every link comes first (when k allows),
    so that every link is touched unless the spacing refuses its first draw."""
    order = rng.permutation(len(pool))
    if cover and pool.link is not None and len(order):
        links = pool.link[order]
        first_of = np.full(int(links.max()) + 1, len(order))
        np.minimum.at(first_of, links, np.arange(len(order)))  # O(N), unlike a sort
        first_of = first_of[first_of < len(order)]
        if 1 < len(first_of) <= k:
            first = np.zeros(len(order), bool)
            first[first_of] = True
            order = np.concatenate([order[first], order[~first]])
    chosen: list[int] = []
    for c in order:
        if not chosen or pool.clear_of(c, chosen):
            chosen.append(int(c))
            if len(chosen) == k:
                return np.array(chosen)
    return None


def initial_grasp(pool: Pool, k: int, rng: np.random.Generator, max_steps: int = 60,
                  max_draws: int = 40) -> tuple[np.ndarray, int]:
    """The paper's initial force-closure grasp.

    Draw a random grasp; while it is not force closure, take a failing facet
    (one whose hyperplane separates the origin from the hull), and replace a
    vertex shared by the failing facets with the candidate beyond the parallel
    hyperplane through the origin that moves the hull furthest toward the
    origin (best signed quality). Redraw after ``max_steps``.
    Falls back to a guided repair (best signed-quality swap) before giving up.
    Chains of more than 10 links start from LP vertices (:func:`lp_grasp`).
    """
    m = k - 1
    steps = 0
    if k > _LONG:  # random draws of long chains almost never reach force closure
        lp = lp_grasp(pool, k, rng)
        if lp is not None:
            return lp, 1
    for _ in range(max_draws):
        idx = _random_grasp(pool, k, rng)
        if idx is None:
            break
        for _ in range(max_steps):
            steps += 1
            B = inverse(pool.aug[idx])
            if B is None:  # a degenerate simplex: one contact moved at random, pins apart
                j = int(rng.integers(k))
                cand = int(rng.integers(len(pool)))
                if pool.clear_of(cand, np.delete(idx, j)):
                    idx[j] = cand
                continue
            lam = snap(B[:, m])  # structural zeros (origin on a facet) stay zero
            g = np.linalg.norm(B[:, :m], axis=1)
            if np.all(lam > 0) and np.min(lam / g) > FC_EPS:
                return idx, steps
            failing = np.nonzero(lam <= 0)[0]
            if len(failing) == 0:  # inside but on the FC threshold: nudge at random
                failing = np.array([int(np.argmin(lam / g))])
            i_star = int(rng.choice(failing))
            shared = np.setdiff1d(np.arange(k), failing)
            j = int(rng.choice(shared)) if len(shared) else int(
                rng.choice(np.setdiff1d(np.arange(k), [i_star])))
            beyond = snap(pool.aug[:, :m] @ B[i_star, :m]) < 0
            beyond &= pool.allowed_in(idx, j)
            options = np.nonzero(beyond)[0]
            if len(options) == 0:
                break
            # among the candidates beyond H', take the one that moves the hull
            # furthest toward containing the origin
            score = snap(swap_qualities(B, pool.aug[options], signed=True,
                                         slots=np.array([j]))[:, 0])
            idx = idx.copy()
            idx[j] = int(options[int(np.argmax(score))])
    # guided repair: maximise the signed quality until force closure
    idx = _random_grasp(pool, k, rng)
    if idx is None:
        raise SolverError("not enough candidate contacts for the required pin spacing")
    for _ in range(10 * k):
        steps += 1
        B = inverse(pool.aug[idx])
        if B is None:
            redraw = _random_grasp(pool, k, rng)
            if redraw is None:
                break
            idx = redraw
            continue
        if signed_quality(B) > FC_EPS:
            return idx, steps
        q = snap(swap_qualities(B, pool.aug, signed=True))
        q[~pool.slot_allowed(idx)] = -np.inf
        c, slot = np.unravel_index(int(np.argmax(q)), q.shape)
        if q[c, slot] <= signed_quality(B):
            break
        idx = idx.copy()
        idx[slot] = int(c)
    # last resort for long chains, where almost every random grasp leaves some
    # hinge coordinate unreached (a singular simplex that cannot climb): grasps
    # with a contact on every link, climbed together on the signed quality
    draws = [g for g in (_spread_grasp(pool, k, rng) for _ in range(64)) if g is not None]
    if draws:
        ends, qs = _batched_ascent(pool, np.array(draws), 50 * k, 64)
        best = int(np.argmax(snap(qs)))
        if qs[best] > FC_EPS:
            return ends[best], steps + 1
    lp = lp_grasp(pool, k, rng)
    if lp is not None:
        return lp, steps + 1
    raise SolverError("no force-closure grasp found from the candidates (try more candidates "
                      "or a smaller pin spacing)")


def _lp_support(pool: Pool, k: int, cost: np.ndarray) -> np.ndarray | None:
    """Up to k candidates whose hull holds the origin: the support of a vertex
    of the LP ``{lam >= 0, sum lam = 1, W^T lam = 0}``, completed to k by the
    candidates furthest from the affine span so far (a non-singular simplex
    with the origin in it, on its boundary when the vertex is degenerate)."""
    m = k - 1
    b_eq = np.zeros(k)
    b_eq[m] = 1.0
    res = linprog(cost, A_eq=pool.aug.T, b_eq=b_eq, bounds=(0, None), method="highs-ds")
    if res.status != 0:
        return None
    chosen: list[int] = []
    for c in np.argsort(-res.x, kind="stable")[:k]:  # the support, pins kept apart
        if res.x[c] > 0 and (not chosen or pool.clear_of(int(c), chosen)):
            chosen.append(int(c))
    while len(chosen) < k:
        Q, _ = np.linalg.qr(pool.aug[chosen].T)  # orthonormal basis of the span so far
        resid = pool.aug - (pool.aug @ Q) @ Q.T
        score = np.einsum("ij,ij->i", resid, resid)
        score[pins_close(pool.centres, pool.centres[chosen], pool.min_dist).any(axis=1)] = -1.0
        c = int(np.argmax(score))
        if score[c] <= SPAN_MIN:
            return None
        chosen.append(c)
    return np.array(chosen)


def lp_grasp(pool: Pool, k: int, rng: np.random.Generator,
             tries: int = 16) -> np.ndarray | None:
    """A force-closure grasp grown from LP vertices, for parts (long chains)
    where random starts practically never reach force closure.

    A vertex of ``{lam >= 0, sum lam = 1, W^T lam = 0}`` names at most k
    wrenches with the origin in their hull (:func:`_lp_support`); a random cost
    picks a different vertex per try. Those simplices start on or next to
    force closure, and climb together on the signed quality.
    """
    starts = []
    for t in range(tries):
        cost = np.zeros(len(pool)) if t == 0 else rng.random(len(pool))
        g = _lp_support(pool, k, cost)
        if g is not None:
            starts.append(g)
    if not starts:
        return None
    ends, qs = _batched_ascent(pool, np.array(starts), 50 * k, 64)
    best = int(np.argmax(snap(qs)))
    return ends[best] if qs[best] > FC_EPS else None


def _spread_grasp(pool: Pool, k: int, rng: np.random.Generator) -> np.ndarray | None:
    """A random grasp with at least one contact on every link (when k allows)
    that respects the pin spacing."""
    if pool.link is None:
        return _random_grasp(pool, k, rng)
    n = int(pool.link.max()) + 1
    if n > k:
        return _random_grasp(pool, k, rng)
    need = np.ones(n, int) + rng.multinomial(k - n, np.full(n, 1.0 / n))
    chosen: list[int] = []
    for c in rng.permutation(len(pool)):
        lk = int(pool.link[c])
        if need[lk] == 0:
            continue
        if chosen and not pool.clear_of(c, chosen):
            continue
        chosen.append(int(c))
        need[lk] -= 1
        if len(chosen) == k:
            return np.array(chosen)
    return None


def _quality_of(pool: Pool, idx: np.ndarray) -> float:
    return simplex_quality(pool.aug[idx, :-1])


def paper_search(pool: Pool, idx: np.ndarray, max_iter: int) -> SearchResult:
    """Algorithm 1 as published, first improvement in candidate order."""
    idx = idx.copy()
    q = _quality_of(pool, idx)
    history = [q]
    it = 0
    while it < max_iter:
        B = inverse(pool.aug[idx])
        if B is None:
            break
        f, beyond = beyond_nearest_facet(B, pool.aug)  # F_Q is the facet opposite vertex f
        if len(beyond) == 0:
            break
        qs = snap(swap_qualities(B, pool.aug[beyond]))
        qs[:, f] = -np.inf  # only the vertices of F_Q are replaced
        qs[~pool.slot_allowed(idx, beyond)] = -np.inf
        better = np.argwhere(gain(qs, q))  # row-major: candidate, then vertex
        if len(better) == 0:
            break
        c, j = better[0]
        trial = idx.copy()
        trial[j] = beyond[c]
        q_new = _quality_of(pool, trial)
        if not gain(q_new, q):
            break
        idx, q = trial, q_new
        history.append(q)
        it += 1
    return SearchResult(idx, history[0], q, tuple(history), it, 0)


def best_improvement(pool: Pool, idx: np.ndarray, max_iter: int,
                     history: list[float] | None = None) -> tuple[np.ndarray, float, int]:
    """Swap in the best (candidate, slot) pair until no swap improves Q1."""
    idx = idx.copy()
    B = inverse(pool.aug[idx])
    if B is None:
        return idx, 0.0, 0
    q = signed_quality(B)
    it = 0
    while it < max_iter and q > FC_EPS:
        # only a candidate beyond the nearest facet's hyperplane, put in a
        # vertex of that facet, can raise Q1 (every other hull stays inside
        # the half-space u.x <= d), so the exact best swap is found among them
        f, beyond = beyond_nearest_facet(B, pool.aug)
        if len(beyond) == 0:
            break
        qs = snap(swap_qualities(B, pool.aug[beyond]))
        qs[:, f] = -np.inf
        qs[~pool.slot_allowed(idx, beyond)] = -np.inf
        c, j = np.unravel_index(int(np.argmax(qs)), qs.shape)
        if not gain(qs[c, j], q):
            break
        trial = idx.copy()
        trial[j] = beyond[c]
        B_new = inverse(pool.aug[trial])
        if B_new is None:
            break
        q_new = signed_quality(B_new)  # exact, not the rank-one estimate
        if not gain(q_new, q):
            break
        idx, q, B = trial, q_new, B_new
        it += 1
        if history is not None:
            history.append(q)
    return idx, max(q, 0.0), it


def _batched_ascent(pool: Pool, idx: np.ndarray, max_iter: int, width: int,
                    keep: int | None = None, prune_every: int = 3,
                    log: list[tuple[np.ndarray, np.ndarray]] | None = None) -> tuple[
        np.ndarray, np.ndarray]:
    """Many grasps ``idx (R, k)`` climbed at once on the signed quality (so
    grasps that are not yet force closure climb too); only the grasps still
    climbing are computed.

    With ``keep``, every ``prune_every`` steps the worse half of the climbing
    grasps stops (successive halving) until ``keep`` climb on: many starts
    are tried for the price of few. Returns the grasps and their qualities.
    With ``log``, appends per step the rows that moved and their new signed
    quality (so :func:`_climb_history` can tell one grasp's path).
    """
    R = len(idx)
    idx = idx.copy()
    q = np.full(R, -np.inf)
    active = np.ones(R, bool)
    for it in range(max_iter):
        act = np.nonzero(active)[0]
        if len(act) == 0:
            break
        # 32 grasps at a time keep the (R, P, k, k) tensors in cache, which
        # matters most when two workers share the memory bus
        parts = [_ascent_step(pool, idx[act[lo:lo + 32]], width)
                 for lo in range(0, len(act), 32)]
        q_now = np.concatenate([p[0] for p in parts])
        swap = np.concatenate([p[1] for p in parts])
        with np.errstate(invalid="ignore"):
            better = ~np.isfinite(q[act]) | (q_now > q[act])
        q[act] = np.where(better, q_now, q[act])
        with np.errstate(invalid="ignore"):
            moves = better & (swap[:, 0] >= 0) & gain(
                snap(np.nan_to_num(swap[:, 2], neginf=-1e300)),
                np.where(np.isfinite(q[act]), q[act], -1e300))
        rows = act[moves]
        idx[rows, swap[moves, 1].astype(int)] = swap[moves, 0].astype(int)
        if log is not None:
            if it == 0:
                log.append((act, q_now.copy()))
            log.append((rows, swap[moves, 2].copy()))
        active[act] = moves
        if keep is not None and (it + 1) % prune_every == 0:
            climbing = np.nonzero(active)[0]
            if len(climbing) > keep:
                order = np.argsort(-snap(q[climbing]), kind="stable")
                active[climbing[order[max(keep, len(climbing) // 2):]]] = False
    return idx, q


def _ascent_step(pool: Pool, idx: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """One step for grasps ``idx (R, k)``: their signed quality ``(R,)`` and the
    best swap ``(R, 3)`` = (candidate, slot, score), candidate -1 when none.

    Per grasp, the ``width`` candidates furthest beyond its nearest facet (only
    candidates beyond it can raise the quality of a force-closure grasp) are
    scored in every slot with one batched rank-one evaluation. Screening by
    reach rather than by the exact best swap keeps the climb from greedily
    locking into the first basin it meets (measured: better optima than exact
    best improvement).
    """
    R, k = idx.shape
    m = k - 1
    rows = np.arange(R)
    B, ok = batched_inverse(pool.aug[idx])  # (R, k, k)
    lam, G = snap(B[:, :, m]), B[:, :, :m]
    gn = np.sqrt(np.einsum("rii->ri", np.einsum("rim,rjm->rij", G, G)))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(gn > 0, lam / gn, -np.inf)
    f = np.argmin(snap(ratio), axis=1)
    q = np.where(ok, ratio[rows, f], -np.inf)
    # the facet pruning, batched: reach beyond each grasp's nearest facet
    u = -G[rows, f] / np.where(gn[rows, f] > 0, gn[rows, f], 1.0)[:, None]
    qf = np.where(np.isfinite(q), q, 0.0)
    excess = snap(pool.aug[:, :m] @ u.T - qf[None, :])  # (N, R)
    # near an optimum few candidates lie beyond: score no more than the most
    # any grasp has (the same swaps, for less work)
    P = int(np.clip((excess > 0).sum(axis=0).max(), 1, min(width, len(pool))))
    top = np.sort(np.argpartition(-excess, P - 1, axis=0)[:P].T, axis=1)  # (R, P)
    valid = np.take_along_axis(excess.T, top, axis=1) > 0
    Y = np.einsum("rpc,rkc->rpk", pool.aug[top], B)  # Y[r, p, i] = B_i . a_p
    score = swap_scores(B, Y)  # (R, P, j)
    score[rows, :, f] = -np.inf
    score[~valid] = -np.inf
    score[~ok] = -np.inf
    close = pins_close(pool.centres[top], pool.centres[idx], pool.min_dist)
    score[(close.sum(axis=2)[:, :, None] - close) > 0] = -np.inf
    flat = snap(score.reshape(R, -1))
    best = np.argmax(flat, axis=1)
    p, j = np.divmod(best, k)
    value = flat[rows, best]
    cand = np.where(np.isfinite(value), top[rows, p], -1)
    return q, np.column_stack([cand, j, value]).astype(float)

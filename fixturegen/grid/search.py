"""Grid designs near a free-pin grasp: pose the part so n + 2 pins sit in grid holes.

For a seed grasp (k = n + 3 contacts) and a choice of which contact becomes
the sliding clamp, the other n + 2 pin centres are laid on the grid at many
rigid placements; each placement rounds them to grid holes. To first order a
pose change ``dq`` moves pin k's gap by ``J_k dq`` (the wrench row, unscaled),
so the change that makes every rounded hole tangent solves one linear system;
the assignments whose predicted joint changes stay near the limit are solved
exactly (least squares on the n + 2 tangency equations, n + 2 unknowns, the
joint changes bounded by the limit) and checked on the posed geometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from ..candidates import Candidates
from .pose import Chain, link_maps, overlap_area

__all__ = ["Seed", "assignments", "solve_poses", "check_pose", "GAP_TOL"]

#: A pin counts as tangent when its gap is within this (mm), as cutting below -GAP_TOL.
GAP_TOL = 0.01
#: Grid placements tried per seed: rotations (degrees apart) and offsets per pitch.
#: Rotations cover a quarter turn only: the grid looks the same turned by 90 degrees.
ROTATION_STEP_DEG = 1.5
OFFSETS = 6
#: Continuation steps from the placement's gaps to tangency, Newton iterations per step.
STEPS = 6
NEWTON = 6
#: Largest Newton step: mm of translation and radians of any angle.
MAX_MOVE, MAX_TURN = 5.0, 0.1
#: Holes considered round each seed pin centre: a square of 2 REACH on a side.
REACH = 2
#: Weight of a pin's move along the outline against one across it.
SLIDE = 0.25
#: Farthest a pin may sit along the contact tangent from the seed's, in pitches.
SLIDE_CAP = 0.5
#: Placements that go on to the true-gap screen, per seed.
SCREEN = 2000


@dataclass(frozen=True)
class Seed:
    """The n + 2 fixed contacts of a grasp (drawing frame) that become grid pins."""

    link: np.ndarray      # (k,) 0-based
    points: np.ndarray    # (k, 2)
    normals: np.ndarray   # (k, 2) into the material

    def centres(self, radius: float) -> np.ndarray:
        return self.points - radius * self.normals


def _linear_rows(chain: Chain, seed: Seed, radius: float) -> np.ndarray | None:
    """``(k, m)`` gap Jacobian at the drawn pose with the seed's pins; None if singular."""
    q0 = np.concatenate([chain.c, np.zeros(1 + len(chain.hinges))])
    _, _, _, J = chain.contacts(q0, seed.link, seed.centres(radius), radius)
    if np.linalg.cond(J) > 1e10:
        return None
    return J


def assignments(chain: Chain, seed: Seed, radius: float, pitch: float, limit: float,
                top: int) -> tuple[np.ndarray, np.ndarray]:
    """Rigid placements ``q0`` of the drawn part on the grid (grid frame) and hole
    assignments ``(k, 2)`` int, best predicted first.

    Screen 1 (numpy only, every placement): each pin takes the hole nearest
    across its contact tangent within ``SLIDE_CAP`` along it, and the pose
    change follows from the seed's gap Jacobian. Screen 2 (the best
    ``SCREEN`` of those): the holes' true gaps and Jacobians (shapely) predict
    the change again; up to ``top`` assignments within 1.5 times the joint
    limit are kept, best first.
    """
    k = len(seed.link)
    none = (np.zeros((0, 3 + len(chain.hinges))), np.zeros((0, k, 2), np.int64))
    J = _linear_rows(chain, seed, radius)
    if J is None:
        return none
    m = J.shape[1]
    C = seed.centres(radius)
    th = np.radians(np.arange(0.0, 90.0, ROTATION_STEP_DEG))
    off = (np.arange(OFFSETS) + 0.5) / OFFSETS * pitch
    TH, OX, OY = (a.ravel() for a in np.meshgrid(th, off, off, indexing="ij"))
    holes, b = _flat_holes(chain, C, seed, TH, OX, OY, pitch)
    good = np.all(np.isfinite(b), axis=1) & _distinct(holes)
    dq = np.linalg.solve(J, np.where(np.isfinite(b), b, 0.0).T).T
    score = _score(dq, limit) + np.where(good, 0.0, np.inf)
    first = np.argsort(score, kind="stable")[:SCREEN]
    first = first[np.isfinite(score[first])]
    if not len(first):
        return none
    # screen 2: true gaps at the chosen holes
    TH, OX, OY, holes = TH[first], OX[first], OY[first], holes[first]
    N, k = holes.shape[:2]
    q0 = np.column_stack([OX, OY, TH, np.zeros((N, m - 3))])
    gaps, Js = chain.contacts_batch(q0, seed.link, holes * pitch * 1.0, radius)
    well = np.linalg.cond(Js) < 1e8
    dq = np.zeros((N, m))
    dq[well] = np.linalg.solve(Js[well], -gaps[well][..., None])[..., 0]
    score = _score(dq, limit) + np.where(well, 0.0, np.inf)
    order = np.argsort(score, kind="stable")
    keep: list[int] = []
    seen: set[bytes] = set()
    for i in order:  # dedupe by the assignment up to a grid translation
        if not score[i] <= 1.5:
            break
        key = (holes[i] - holes[i, 0]).tobytes()
        if key not in seen:
            seen.add(key)
            keep.append(int(i))
        if len(keep) >= top:
            break
    return q0[keep] + dq[keep], holes[keep]  # the predicted poses: small gaps left


def _score(dq: np.ndarray, limit: float) -> np.ndarray:
    """Predicted largest joint change over the limit (rigid turn beyond 45 degrees: inf)."""
    phi = np.abs(dq[:, 3:]).max(axis=1) if dq.shape[1] > 3 else np.zeros(len(dq))
    return phi / max(limit, 1e-9) + np.where(np.abs(dq[:, 2]) > math.pi / 4, np.inf, 0.0)


def _distinct(holes: np.ndarray) -> np.ndarray:
    codes = np.sort(holes[..., 0] * 1_000_003 + holes[..., 1], axis=1)
    return np.all(np.diff(codes, axis=1) != 0, axis=1)


def _flat_holes(chain: Chain, C: np.ndarray, seed: Seed, TH, OX, OY, pitch: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """Per placement and pin, the hole of the ``(2 REACH)^2`` round the pin centre
    nearest across the contact tangent, at most ``SLIDE_CAP`` pitches along it (the
    outline taken flat there): holes ``(N, k, 2)`` and the gaps the pose change
    must close, ``b = n . (hole - centre)`` in the drawing frame (inf: none)."""
    cs, sn = np.cos(TH)[:, None, None], np.sin(TH)[:, None, None]
    rel = C - chain.c
    placed = np.stack([cs[..., 0] * rel[:, 0] - sn[..., 0] * rel[:, 1] + OX[:, None],
                       sn[..., 0] * rel[:, 0] + cs[..., 0] * rel[:, 1] + OY[:, None]], -1)
    base = np.floor(placed / pitch).astype(np.int64)
    r = np.arange(-REACH + 1, REACH + 1)
    di, dj = (a.ravel() for a in np.meshgrid(r, r, indexing="ij"))
    H = base[:, :, None, :] + np.stack([di, dj], -1)[None, None]  # (N, k, h, 2)
    d = H * pitch - placed[:, :, None, :]  # grid frame
    d = np.stack([cs * d[..., 0] + sn * d[..., 1], -sn * d[..., 0] + cs * d[..., 1]], -1)
    n = seed.normals[None, :, None, :]
    across = np.einsum("nkhd,nkhd->nkh", d, np.broadcast_to(n, d.shape))
    along = d[..., 0] * n[..., 1] - d[..., 1] * n[..., 0]
    far = np.where(np.abs(along) > SLIDE_CAP * pitch, np.inf, 0.0)
    cost = np.abs(across) + SLIDE * np.abs(along) + far
    best = np.argmin(cost, axis=2)[:, :, None]
    pick = np.take_along_axis(H, best[..., None], axis=2)[:, :, 0]
    b = np.take_along_axis(across, best, axis=2)[:, :, 0]
    return pick, np.where(np.isfinite(np.take_along_axis(cost, best, axis=2)[:, :, 0]), b, np.inf)


def solve_poses(chain: Chain, link: np.ndarray, centres: np.ndarray, radius: float,
                q0: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """Poses ``(N, m)`` with every pin tangent (n + 2 equations, n + 2 unknowns)
    for N hole assignments ``centres (N, k, 2)`` at once, and which converged.

    Continuation from the predicted poses ``q0``: their gaps ``g0`` are shrunk
    to ``(1 - s) g0`` in ``STEPS`` steps, damped Newton following each pose; a
    row drops out when it loses its branch, or a joint passes twice the limit
    on the way (the limit itself is checked on the end pose).
    """
    q = np.array(q0, float)
    N = len(q)
    alive = np.ones(N, bool)
    g0, _ = chain.contacts_batch(q, link, centres, radius)
    alive &= np.all(np.isfinite(g0), axis=1)
    for s in np.linspace(0.0, 1.0, STEPS + 1)[1:]:
        target = (1.0 - s) * g0
        for _ in range(NEWTON):
            rows = np.nonzero(alive)[0]
            if not len(rows):
                return q, alive
            gaps, J = chain.contacts_batch(q[rows], link, centres[rows], radius)
            err = gaps - target[rows]
            busy = np.max(np.abs(err), axis=1) > 1e-10
            if not np.any(busy):
                break
            step = np.zeros((len(rows), q.shape[1]))
            step[busy] = _solve_rows(J[busy], -err[busy])
            big = np.maximum(np.abs(step[:, :2]).max(axis=1) / MAX_MOVE,
                             np.abs(step[:, 2:]).max(axis=1) / MAX_TURN)
            q[rows] += step / np.maximum(1.0, np.nan_to_num(big, nan=1.0))[:, None]  # damped
            alive[rows[~np.all(np.isfinite(q[rows]), axis=1)]] = False  # a singular step
        rows = np.nonzero(alive)[0]
        if not len(rows):
            break
        gaps, _ = chain.contacts_batch(q[rows], link, centres[rows], radius)
        err = np.max(np.abs(gaps - target[rows]), axis=1)
        ok = np.isfinite(err) & (err <= (1e-9 if s == 1.0 else 0.05))
        if q.shape[1] > 3:
            ok &= np.abs(q[rows, 3:]).max(axis=1) <= 2.0 * limit
        alive[rows[~ok]] = False
    return q, alive


def _solve_rows(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A_i x_i = b_i`` for a batch; a singular row gets NaN (and drops out)."""
    try:
        return np.linalg.solve(A, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        out = np.full(b.shape, np.nan)
        for i in range(len(A)):
            try:
                out[i] = np.linalg.solve(A[i], b[i])
            except np.linalg.LinAlgError:
                pass
        return out


def check_pose(chain: Chain, q: np.ndarray, link: np.ndarray, centres: np.ndarray,
               radius: float, limit: float) -> str | None:
    """None when the pose is a fixture, else why not: a joint beyond the limit,
    a pin cutting a posed link, or posed links overlapping more than drawn."""
    if len(q) > 3 and np.max(np.abs(q[3:])) > limit + 1e-9:
        return "joint limit"
    posed = chain.posed_polygons(q)
    pins = shapely.points(centres)
    for j, poly in enumerate(posed):
        d = shapely.distance(poly, pins)
        own = link == j
        if np.any(d[own] < radius - GAP_TOL) or np.any(d[own] > radius + GAP_TOL):
            return "pin not tangent"
        if np.any(d[~own] < radius - GAP_TOL):
            return "pin cuts another link"
    extra = overlap_area(posed) - chain.drawn_overlap
    if extra > 1e-4 * float(chain.areas.min()) + 1e-6:
        return "links collide"
    return None


def posed_candidates(chain: Chain, cand: Candidates, q: np.ndarray) -> tuple[np.ndarray, ...]:
    """Candidate contacts ``cand`` (drawing frame) moved to the pose ``q``."""
    alpha, t = link_maps(q, chain.c, chain.hinges)
    a, tt = alpha[cand.link], t[cand.link]
    cs, sn = np.cos(a), np.sin(a)
    P, N = cand.points, cand.normals
    pts = np.column_stack([cs * P[:, 0] - sn * P[:, 1], sn * P[:, 0] + cs * P[:, 1]]) + tt
    nrm = np.column_stack([cs * N[:, 0] - sn * N[:, 1], sn * N[:, 0] + cs * N[:, 1]])
    return pts, nrm

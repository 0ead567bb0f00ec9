"""The sliding clamp of a grid fixture: any outline point with room for its body.

The clamp needs no grid hole: it is mounted anywhere on the plate and pushes
along the contact normal. Every candidate contact of the posed part is a
possible place; the one with the largest Q1 (with the n + 2 pins fixed) whose
body clears the part and the pins is taken.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from ..candidates import Candidates, sample_candidates
from ..clamps import set_force
from ..mechanics import wrenches
from ..numerics import FC_EPS
from ..options import LoadSpec, PlateOptions
from ..plate import preload
from .pose import Chain
from .search import posed_candidates

__all__ = ["ClampSites", "ClampRule", "wrench_rows", "batch_simplex_quality", "clamp_body"]

#: Clamp places checked for room, best Q1 first, before giving up.
TRIES = 60


def wrench_rows(points, normals, link, hinges, c, rho) -> np.ndarray:
    return wrenches(points, normals, np.asarray(link), hinges, c, rho)


def batch_simplex_quality(fixed: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """Q1 ``(N,)`` of the simplex of the ``(m, m)`` fixed wrenches plus each of
    ``extra (N, m)`` (the closed form of docs/mechanics.md, batched); 0 when not
    force closure."""
    m = fixed.shape[1]
    N = len(extra)
    A = np.empty((N, m + 1, m + 1))
    A[:, :m, :m] = fixed.T
    A[:, :m, m] = extra
    A[:, m, :] = 1.0
    det = np.linalg.det(A)
    ok = np.abs(det) > 1e-14
    q = np.zeros(N)
    if not np.any(ok):
        return q
    B = np.linalg.inv(A[ok])
    lam = B[:, :, m]
    g = np.linalg.norm(B[:, :, :m], axis=2)
    val = np.where(np.all(lam > 0, axis=1), np.min(lam / g, axis=1), 0.0)
    q[ok] = np.where(val > FC_EPS, val, 0.0)
    return q


def clamp_body(point: np.ndarray, normal: np.ndarray, radius: float,
               envelope: tuple[float, float]) -> Polygon:
    """The clamp: a pad of ``radius`` touching at ``point`` and the body behind it."""
    length, width = envelope
    pc = point - radius * normal
    u = -normal
    v = np.array([-u[1], u[0]])
    rect = Polygon([pc + v * width / 2, pc + u * length + v * width / 2,
                    pc + u * length - v * width / 2, pc - v * width / 2])
    return rect.union(Point(pc).buffer(radius, quad_segs=16))


@dataclass(frozen=True)
class ClampRule:
    """How the set force follows from the preload, as for the plate's clamp
    (:func:`fixturegen.clamps.set_force`): ``plate.disturbance`` (N),
    ``plate.safety``, ``plate.seating_force`` (N) and the configured load."""

    disturbance: float
    safety: float
    seating: float
    load: LoadSpec | None = None

    @classmethod
    def of(cls, result) -> ClampRule:
        o = result.plate.options if result.plate is not None else PlateOptions()
        return cls(o.disturbance, o.safety, o.seating_force, result.options.load)

    def load_vector(self, m: int, angle: float, rho: float) -> np.ndarray | None:
        """The configured load on the posed part (None without one): its force is
        given in the drawing's frame and turns with link 1 (``angle``); moments
        are scaled by the posed part's ``rho`` (as fixture/load.py does)."""
        if self.load is None:
            return None
        v = np.zeros(m)
        ca, sa = np.cos(angle), np.sin(angle)
        fx, fy = self.load.force
        v[0], v[1] = ca * fx - sa * fy, sa * fx + ca * fy
        v[2] = self.load.moment / rho
        for j, hm in enumerate(self.load.hinge_moments[: m - 3]):
            v[3 + j] = hm / rho
        return v


@dataclass(frozen=True)
class ClampSites:
    """The candidate contacts of the drawn part (drawing frame), sampled once,
    and the rule that gives the clamp's set force."""

    cand: Candidates
    rule: ClampRule

    @classmethod
    def of(cls, result) -> ClampSites:
        opts = result.options.with_changes(check_pins=False)
        return cls(sample_candidates(result.part, opts)[0], ClampRule.of(result))

    def place(self, chain: Chain, q: np.ndarray, fixed: np.ndarray, centres: np.ndarray,
              radius: float, envelope: tuple[float, float], hinges: np.ndarray,
              c: np.ndarray, rho: float):
        """``((link, point, normal), q1, set_force, per_newton)`` of the best clamp
        place, or None: ``per_newton`` is the preload (N per N) of the worst unit
        load, ``set_force`` (N) the rule's force. A place where the clamp cannot
        press the part on the pins has no preload and is passed over."""
        pts, nrm = posed_candidates(chain, self.cand, q)
        link = self.cand.link
        W = wrenches(pts, nrm, link, hinges, c, rho)
        q1 = batch_simplex_quality(fixed, W)
        order = np.argsort(-q1, kind="stable")
        order = order[q1[order] > 0][:TRIES * 4]
        if not len(order):
            return None
        posed = chain.posed_polygons(q)
        pins = shapely.union_all(shapely.buffer(shapely.points(centres), radius, quad_segs=16))
        tried = 0
        for i in order:
            p, n = pts[i], nrm[i]
            inside_other = any(poly.contains(Point(p)) for j, poly in enumerate(posed)
                               if j != link[i])
            if inside_other:
                continue
            tried += 1
            if tried > TRIES:
                break
            body = clamp_body(p, n, radius, envelope).buffer(-1e-6)
            if any(body.intersects(poly) for poly in posed) or body.intersects(pins):
                continue
            Wk = np.vstack([fixed, W[i]])
            worst = preload(Wk, len(fixed), None)
            load = self.rule.load_vector(Wk.shape[1], float(q[2]), rho)
            sol = worst if load is None else preload(Wk, len(fixed), load)
            if worst is None or sol is None:
                continue
            r = self.rule
            force = set_force(float(worst[0]), r.disturbance, r.safety, r.seating,
                              0.0 if load is None else float(sol[0]))
            return (int(link[i]), p, n), float(q1[i]), force, float(worst[0])
        return None

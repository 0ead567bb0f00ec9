"""Every 3-pin grid pose of a rigid part (n = 1), as Brost and Goldberg enumerate them.

A round pin of radius r touching the part has its centre on the part's
outline grown by r: each straight piece gives a line (its outward offset),
each convex corner a circle of radius r about it, each arc a circle of radius
R + r (convex) or R - r (concave). A pose ``T(p) = R(theta) p + t`` puts hole
G on element e when, in t, ``R(theta) n . (G - t) = n . a + r`` (a line) or
``|G - t - R(theta) o| = rho`` (a circle). For three holes and three elements
the first two fix t for each theta (at most two points), and the third
leaves one equation in theta, whose roots are found by sign changes on a
sampling of theta and refined by Newton's method on all three equations.

The window: every triple of holes whose pairwise distances the part can span
(one hole at (0, 0): a design moved by whole pitches is the same design), its
other two holes after the first in reading order (each triple once), theta
over a quarter turn (the grid turned by 90 degrees is the same grid), every
ordered choice of elements whose distances allow the holes' distances. What
is missed: two poses of the same holes and elements less than ``THETA_STEP``
apart, and a root where the third equation only touches zero (a grazing pin).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..model import Arc, Curve, Part, Piece, Segment

__all__ = ["Element", "elements", "rigid_poses", "pose_chunks", "THETA_STEP"]

#: Sampling of theta for the root brackets, radians (0.2 degrees).
THETA_STEP = math.radians(0.2)
#: A corner sharper than this (radians of tangent turn) gets a vertex circle.
CORNER = math.radians(1.0)


@dataclass(frozen=True)
class Element:
    """One piece of the grown outline: a line (``kind`` 0: outward normal ``n``,
    ``c = n . a + r``, foot between ``a`` and ``b``) or a circle (``kind`` 1:
    centre ``o``, radius ``rho``, the contact direction within ``span``)."""

    kind: int
    n: np.ndarray
    c: float
    a: np.ndarray
    b: np.ndarray
    o: np.ndarray
    rho: float
    samples: np.ndarray  # points of the element (drawing frame), for distance bounds


def elements(part: Part, radius: float) -> list[Element]:
    """The grown outline of link 1 (all its loops but none a hinge needs)."""
    lk = part.links[0]
    out: list[Element] = []
    for loop in lk.loops:
        pieces: list[Piece] = []
        for p in loop.pieces:
            if isinstance(p, Curve):  # sampled curves: their chords
                pts = p.points
                pieces += [Segment(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
            else:
                pieces.append(p)
        for i, p in enumerate(pieces):
            if isinstance(p, Segment):
                t = (p.end - p.start) / p.length
                n = np.array([t[1], -t[0]])  # outward: right of the direction of travel
                s = np.linspace(0, 1, max(2, int(p.length) + 1))[:, None]
                pts = p.start + s * (p.end - p.start) + radius * n
                out.append(Element(0, n, float(n @ p.start + radius), p.start, p.end,
                                   np.zeros(2), 0.0, pts))
            elif isinstance(p, Arc):
                convex = p.sweep > 0  # counter-clockwise on an outer loop, material inside
                rho = p.radius + radius if convex else p.radius - radius
                if rho <= 1e-9:
                    continue
                ang = p.start_angle + np.linspace(0, p.sweep, max(3, int(p.length) + 1))
                pts = p.center + rho * np.column_stack([np.cos(ang), np.sin(ang)])
                out.append(Element(1, np.zeros(2), 0.0, np.zeros(2), np.zeros(2), p.center,
                                   rho, pts))
            nxt = pieces[(i + 1) % len(pieces)]
            t1 = p.evaluate(np.array([p.length]))[1][0]
            t2 = nxt.evaluate(np.array([0.0]))[1][0]
            turn = math.atan2(t1[0] * t2[1] - t1[1] * t2[0], float(t1 @ t2))
            if turn > CORNER:  # convex corner (turning left on a ccw loop)
                v = p.evaluate(np.array([p.length]))[0][0]
                a0 = math.atan2(-t1[0], t1[1]) + math.pi  # outward normal of the first piece
                ang = a0 + np.linspace(0, turn, 5)
                pts = v + radius * np.column_stack([np.cos(ang), np.sin(ang)])
                out.append(Element(1, np.zeros(2), 0.0, np.zeros(2), np.zeros(2), v, radius,
                                   pts))
    return out


def _bounds(els: list[Element]) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest distance between points of every two elements."""
    E = len(els)
    lo = np.zeros((E, E))
    hi = np.zeros((E, E))
    for i in range(E):
        for j in range(E):
            d = np.hypot(*(els[i].samples[:, None, :] - els[j].samples[None, :, :]).transpose(
                2, 0, 1))
            lo[i, j], hi[i, j] = d.min(), d.max()
    return lo, hi


@dataclass(frozen=True)
class _Turned:
    """Every element turned by every sampled theta: normals ``Rn`` and centres
    ``Ro`` ``(E, S, 2)``, with the kinds, offsets and radii ``(E,)``."""

    kind: np.ndarray
    Rn: np.ndarray
    Ro: np.ndarray
    c: np.ndarray
    rho: np.ndarray

    @classmethod
    def of(cls, els: list[Element], th: np.ndarray) -> _Turned:
        cs, sn = np.cos(th)[None, :], np.sin(th)[None, :]

        def turn(v):
            return np.stack([cs * v[:, :1] - sn * v[:, 1:], sn * v[:, :1] + cs * v[:, 1:]], -1)
        return cls(np.array([e.kind for e in els]), turn(np.array([e.n for e in els])),
                   turn(np.array([e.o for e in els])), np.array([e.c for e in els]),
                   np.array([e.rho for e in els]))

    def constraint(self, e: int, G: np.ndarray):
        """(line m, rhs) with ``m . t = rhs``, or (circle centre, rho), per theta."""
        if self.kind[e] == 0:
            m = self.Rn[e]
            return m, m @ G - self.c[e]
        return G - self.Ro[e], np.full(self.Ro.shape[1], self.rho[e])

    def constraints(self, es: np.ndarray, G: np.ndarray):
        """:meth:`constraint` for elements ``es`` of one kind: arrays ``(len(es), S, ...)``."""
        if self.kind[es[0]] == 0:
            m = self.Rn[es]
            return m, m @ G - self.c[es, None]
        return G - self.Ro[es], np.repeat(self.rho[es, None], self.Ro.shape[1], axis=1)

    def residuals(self, es: np.ndarray, G: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``(E1, len(es), S)``: how far hole G is from each element ``es`` at the
        poses ``(t (E1, S, 2), theta)``."""
        d = G - t  # (E1, S, 2)
        line = np.einsum("esd,fsd->fes", self.Rn[es], d) - self.c[None, es, None]
        w = d[:, None] - self.Ro[es][None]
        circle = np.hypot(w[..., 0], w[..., 1]) - self.rho[None, es, None]
        return np.where(self.kind[None, es, None] == 0, line, circle)


def _meet(kind1: int, k1, kind2: int, k2) -> list[np.ndarray]:
    """The (up to two) branches of t, ``(..., S, 2)``, where both constraints hold
    (NaN: none); the constraints' arrays broadcast over leading axes."""
    if kind1 == 0 and kind2 == 0:
        (a1, b1), (a2, b2) = k1, k2
        det = a1[..., 0] * a2[..., 1] - a1[..., 1] * a2[..., 0]
        det = np.where(np.abs(det) < 1e-12, np.nan, det)
        x = (b1 * a2[..., 1] - b2 * a1[..., 1]) / det
        y = (a1[..., 0] * b2 - a2[..., 0] * b1) / det
        return [np.stack([x, y], -1)]
    if kind1 != kind2:  # a line m . t = rhs (m unit) and a circle |t - centre| = rho
        (m, rhs), (centre, rho) = (k1, k2) if kind1 == 0 else (k2, k1)
        dist = rhs - np.einsum("...j,...j->...", m, centre)
        h = np.sqrt(np.where(rho ** 2 >= dist ** 2, rho ** 2 - dist ** 2, np.nan))
        foot = centre + dist[..., None] * m
        perp = np.stack([-m[..., 1], m[..., 0]], -1)
        return [foot + h[..., None] * perp, foot - h[..., None] * perp]
    (a1, b1), (a2, b2) = k1, k2  # two circles
    d = a2 - a1
    L = np.hypot(d[..., 0], d[..., 1])
    Ls = np.where(L > 1e-12, L, np.nan)
    x = (L ** 2 + b1 ** 2 - b2 ** 2) / (2 * Ls)
    h = np.sqrt(np.where(b1 ** 2 >= x ** 2, b1 ** 2 - x ** 2, np.nan))
    u = d / Ls[..., None]
    perp = np.stack([-u[..., 1], u[..., 0]], -1)
    base = a1 + x[..., None] * u
    return [base + h[..., None] * perp, base - h[..., None] * perp]


def rigid_poses(part: Part, radius: float, pitch: float) -> tuple[list, dict]:
    """Every pose ``q = (x, y, theta)`` (c's position and the turn, the Chain's
    convention) with three pins tangent, with its holes; and counts."""
    counts = {"hole_triples": 0, "element_triples": 0, "roots": 0}
    poses = [pose for chunk in pose_chunks(part, radius, pitch, counts) for pose in chunk]
    return poses, counts


def pose_chunks(part: Part, radius: float, pitch: float, counts: dict,
                stop: Callable[[], bool] | None = None) -> Iterator[list]:
    """:func:`rigid_poses` a first hole at a time, so that they can be verified as
    they come; ``stop()`` true ends the enumeration before the next hole triple
    (``counts["stopped"]`` is then set)."""
    els = elements(part, radius)
    lo, hi = _bounds(els)
    reach = float(hi.max()) + 1e-6
    span = int(math.ceil(reach / pitch))
    ii, jj = np.meshgrid(np.arange(-span, span + 1), np.arange(-span, span + 1), indexing="ij")
    holes = np.column_stack([ii.ravel(), jj.ravel()])
    after = (holes[:, 0] > 0) | ((holes[:, 0] == 0) & (holes[:, 1] > 0))
    holes = holes[after & (np.hypot(*holes.T) * pitch <= reach)]
    th = np.arange(0.0, math.pi / 2, THETA_STEP)
    c = np.asarray(part.reference_point, float)
    turned = _Turned.of(els, th)
    for bi in range(len(holes)):
        poses: list = []
        for ci in range(bi + 1, len(holes)):
            if stop is not None and stop():
                counts["stopped"] = True
                yield poses
                return
            H = np.array([[0, 0], holes[bi], holes[ci]])
            G = H * pitch
            d = [np.hypot(*(G[1] - G[0])), np.hypot(*(G[2] - G[0])), np.hypot(*(G[2] - G[1]))]
            if d[2] > reach:
                continue
            counts["hole_triples"] += 1
            ok = [(lo <= x + 1.0) & (x - 1.0 <= hi) for x in d]  # pairs 01, 02, 12
            poses += _triple(turned, th, G, H, ok, c, counts)
        yield poses


def _triple(turned: _Turned, th: np.ndarray, G: np.ndarray, H: np.ndarray, ok, c, counts
            ) -> list:
    """The poses of one hole triple: every ordered choice of elements, all second
    and third elements at once per first element and kind of second."""
    out: list = []
    for e0 in range(len(turned.kind)):
        e1all = np.nonzero(ok[0][e0])[0]
        e2s = np.nonzero(ok[1][e0])[0]
        if not len(e1all) or not len(e2s):
            continue
        k0 = turned.constraint(e0, G[0])
        for kind1 in (0, 1):
            e1s = e1all[turned.kind[e1all] == kind1]
            if not len(e1s):
                continue
            mask = ok[2][np.ix_(e1s, e2s)]
            if not mask.any():
                continue
            counts["element_triples"] += int(mask.sum())
            k1 = turned.constraints(e1s, G[1])
            for t in _meet(int(turned.kind[e0]), k0, kind1, k1):
                f = np.where(mask[..., None], turned.residuals(e2s, G[2], t), np.nan)
                valid = np.isfinite(f[..., :-1]) & np.isfinite(f[..., 1:])
                i1, i2, r = np.nonzero(valid & (f[..., :-1] * f[..., 1:] < 0))
                if not len(r):
                    continue
                f0, f1 = f[i1, i2, r], f[i1, i2, r + 1]
                w = f0 / (f0 - f1)  # linear interpolation to the sign change
                th0 = th[r] + w * THETA_STEP
                t0 = t[i1, r] + w[:, None] * (t[i1, r + 1] - t[i1, r])
                cs, sn = np.cos(th0), np.sin(th0)
                xy = np.column_stack([cs * c[0] - sn * c[1], sn * c[0] + cs * c[1]]) + t0
                counts["roots"] += len(r)
                out.extend((np.array([x, y, a]), H) for (x, y), a in zip(xy, th0, strict=True))
    return out

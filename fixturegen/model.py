"""The part as the solver sees it: links, their outlines, hinges, keep-outs.

Independent of any file format. Outlines are kept as exact boundary pieces
(segments, circular arcs, finely sampled curves with their exact tangents) so
that contact normals come from the curve itself, not from a flattened polygon.
Every length is in millimetres.

Orientation convention: outer loops run counter-clockwise, hole loops
clockwise, so the unit normal into the material is always the tangent turned
left, ``n = (-t_y, t_x)``, and the forward direction of docs/result-json.md,
``t = (n_y, -n_x)``, is the loop's own direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np
import shapely
from shapely.geometry import Polygon

from .errors import ModelError

__all__ = [
    "Piece", "Segment", "Arc", "Curve", "Loop", "Link", "Hinge", "Part",
    "left_normal",
]


def ring_signed_area(ring: np.ndarray) -> float:
    """Shoelace area of a closed ring ``(N, 2)`` (first vertex not repeated),
    positive counter-clockwise. Taken about the first vertex: products of raw
    coordinates far from the origin (survey coordinates, 1e9 mm) cancel to
    noise and would flip the orientation of a small loop."""
    d = ring - ring[0]
    x, y = d[:, 0], d[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def left_normal(t: np.ndarray) -> np.ndarray:
    """Tangents ``(N, 2)`` turned +90 degrees: the normal into the material."""
    return np.stack([-t[..., 1], t[..., 0]], axis=-1)


def loop_normals(loops: list[Loop], s: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Points and unit normals ``(r, k, 2)`` at arclengths ``s (r, k)``, column j
    on ``loops[j]``: what ``loops[j].normals`` gives, bit for bit (the pieces'
    own formulas), but in one pass for all columns instead of one call per
    loop and piece. None when a loop has a piece without a closed form."""
    tables = [lp.closed_form for lp in loops]
    if any(t is None for t in tables):
        return None
    r, k = s.shape
    s = np.mod(s, np.array([lp.length for lp in loops]))
    rows = np.empty((r, k, 12))
    for j, (lp, t) in enumerate(zip(loops, tables, strict=True)):  # k gathers, no piece loop
        assert t is not None
        # minimum/maximum, not np.clip: the same integers for a fraction of the overhead
        idx = np.minimum(np.maximum(np.searchsorted(lp.offsets, s[:, j], side="right") - 1, 0),
                         len(t) - 1)
        rows[:, j, :11] = t[idx]
        rows[:, j, 11] = s[:, j] - lp.offsets[idx]
    kind, sl = rows[..., 0], rows[..., 11]
    seg_t = rows[..., 3:5] / rows[..., 5:6]
    seg_p = rows[..., 1:3] + (sl / rows[..., 5])[..., None] * rows[..., 3:5]
    a = rows[..., 9] + sl / rows[..., 8] * rows[..., 10]
    c, sn = np.cos(a), np.sin(a)
    arc_p = rows[..., 6:8] + rows[..., 8:9] * np.stack([c, sn], axis=-1)
    arc_t = rows[..., 10:11] * np.stack([-sn, c], axis=-1)
    arc = (kind == 1.0)[..., None]
    return np.where(arc, arc_p, seg_p), left_normal(np.where(arc, arc_t, seg_t))


def _ro(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


class Piece(Protocol):
    """One boundary piece, parametrised by arclength ``s`` in ``[0, length]``."""

    @property
    def length(self) -> float: ...

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points ``(N, 2)`` and unit tangents ``(N, 2)`` at arclengths ``s``."""
        ...

    def flatten(self, tol: float) -> np.ndarray:
        """Vertices ``(M, 2)`` from start to end within chord error ``tol``."""
        ...

    def reversed(self) -> Piece: ...

    def transformed(self, matrix: np.ndarray, offset: np.ndarray) -> Piece:
        """The piece under ``x -> matrix @ x + offset`` (similarity transforms)."""
        ...

    def farthest_distance(self, point: np.ndarray) -> float: ...


@dataclass(frozen=True)
class Segment:
    """A straight piece from ``start`` to ``end``."""

    start: np.ndarray
    end: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _ro(self.start))
        object.__setattr__(self, "end", _ro(self.end))

    @property
    def length(self) -> float:
        return float(np.hypot(*(self.end - self.start)))

    def evaluate(self, s):
        s = np.asarray(s, dtype=float)
        d = self.end - self.start
        L = self.length
        t = d / L if L > 0 else np.array([1.0, 0.0])
        pts = self.start + np.multiply.outer(s / L if L > 0 else s * 0, d)
        return pts, np.broadcast_to(t, pts.shape).copy()

    def flatten(self, tol):
        return np.array([self.start, self.end])

    def reversed(self):
        return Segment(self.end, self.start)

    def transformed(self, matrix, offset):
        return Segment(matrix @ self.start + offset, matrix @ self.end + offset)

    def farthest_distance(self, point):
        return float(max(np.hypot(*(self.start - point)), np.hypot(*(self.end - point))))


@dataclass(frozen=True)
class Arc:
    """A circular arc: ``center``, ``radius``, ``start_angle`` and signed ``sweep``
    (radians; positive runs counter-clockwise)."""

    center: np.ndarray
    radius: float
    start_angle: float
    sweep: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _ro(self.center))
        if self.radius <= 0 or self.sweep == 0:
            raise ModelError(f"degenerate arc: radius {self.radius}, sweep {self.sweep}")

    @property
    def length(self) -> float:
        return abs(self.sweep) * self.radius

    def _angles(self, s):
        return self.start_angle + np.asarray(s, dtype=float) / self.radius * math.copysign(
            1.0, self.sweep)

    def evaluate(self, s):
        a = self._angles(s)
        c, sn = np.cos(a), np.sin(a)
        pts = self.center + self.radius * np.stack([c, sn], axis=-1)
        sign = math.copysign(1.0, self.sweep)
        tangents = sign * np.stack([-sn, c], axis=-1)
        return pts, tangents

    @property
    def start(self) -> np.ndarray:
        return self.evaluate(np.array([0.0]))[0][0]

    @property
    def end(self) -> np.ndarray:
        return self.evaluate(np.array([self.length]))[0][0]

    def flatten(self, tol):
        tol = min(tol, self.radius)
        step = 2.0 * math.acos(max(-1.0, 1.0 - tol / self.radius))
        n = max(2, int(math.ceil(abs(self.sweep) / max(step, 1e-6))) + 1)
        return self.evaluate(np.linspace(0.0, self.length, n))[0]

    def reversed(self):
        return Arc(self.center, self.radius, self.start_angle + self.sweep, -self.sweep)

    def transformed(self, matrix, offset):
        scale = math.sqrt(abs(np.linalg.det(matrix)))
        mirrored = np.linalg.det(matrix) < 0
        p0 = matrix @ (self.evaluate(np.array([0.0]))[0][0] - self.center)
        start = math.atan2(p0[1], p0[0])
        return Arc(matrix @ self.center + offset, self.radius * scale, start,
                   -self.sweep if mirrored else self.sweep)

    def farthest_distance(self, point):
        d = np.asarray(point, float) - self.center
        ends = self.flatten(self.radius)  # endpoints and a few interior points
        best = float(np.max(np.hypot(*(ends - point).T)))
        away = math.atan2(-d[1], -d[0])  # direction from point through centre
        rel = (away - self.start_angle) * math.copysign(1.0, self.sweep) % (2 * math.pi)
        if rel <= abs(self.sweep):
            best = max(best, float(np.hypot(*d)) + self.radius)
        return best


@dataclass(frozen=True)
class Curve:
    """A smooth curve kept as fine samples with exact unit tangents.

    ``points (N, 2)`` and ``tangents (N, 2)``, N >= 2, from a spline, an ellipse
    or any other curve the importer evaluated. Between samples points are
    interpolated linearly and tangents by normalised interpolation, so the
    normal error is bounded by the sampling density the importer chose.
    """

    points: np.ndarray
    tangents: np.ndarray

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        tan = np.asarray(self.tangents, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or tan.shape != pts.shape:
            raise ModelError("a curve needs N >= 2 points and as many tangents")
        tan = tan / np.linalg.norm(tan, axis=1, keepdims=True)
        object.__setattr__(self, "points", _ro(pts))
        object.__setattr__(self, "tangents", _ro(tan))

    @cached_property
    def _cumulative(self) -> np.ndarray:
        seg = np.hypot(*np.diff(self.points, axis=0).T)
        return np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        return float(self._cumulative[-1])

    @property
    def start(self) -> np.ndarray:
        return self.points[0]

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]

    def evaluate(self, s):
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        cum = self._cumulative
        i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2)
        span = cum[i + 1] - cum[i]
        f = np.where(span > 0, (s - cum[i]) / np.where(span > 0, span, 1.0), 0.0)[..., None]
        pts = self.points[i] * (1 - f) + self.points[i + 1] * f
        tan = self.tangents[i] * (1 - f) + self.tangents[i + 1] * f
        tan /= np.linalg.norm(tan, axis=-1, keepdims=True)
        return pts, tan

    def flatten(self, tol):
        return np.array(self.points)

    def reversed(self):
        return Curve(self.points[::-1], -self.tangents[::-1])

    def transformed(self, matrix, offset):
        return Curve(self.points @ matrix.T + offset, self.tangents @ matrix.T)

    def farthest_distance(self, point):
        return float(np.max(np.hypot(*(self.points - point).T)))

    def kinks(self, angle: float) -> np.ndarray:
        """Arclengths of interior samples where the tangent turns by more than
        ``angle`` radians between neighbours (a corner inside the curve)."""
        t = self.tangents
        cos = np.clip(np.einsum("ij,ij->i", t[:-1], t[1:]), -1.0, 1.0)
        jump = np.nonzero(np.arccos(cos) > angle)[0]
        return self._cumulative[jump + 1] if len(jump) else np.empty(0)


def _piece_start(p: Piece) -> np.ndarray:
    return p.evaluate(np.array([0.0]))[0][0]


def _piece_end(p: Piece) -> np.ndarray:
    return p.evaluate(np.array([p.length]))[0][0]


@dataclass(frozen=True)
class Loop:
    """A closed chain of pieces, each starting where the previous one ends."""

    pieces: tuple[Piece, ...]

    def __post_init__(self) -> None:
        pieces = tuple(p for p in self.pieces if p.length > 0)
        if not pieces:
            raise ModelError("a loop needs at least one piece of positive length")
        total = sum(p.length for p in pieces)
        for a, b in zip(pieces, pieces[1:] + pieces[:1], strict=True):
            gap = float(np.hypot(*(_piece_end(a) - _piece_start(b))))
            if gap > 1e-6 * total + 1e-9:
                raise ModelError(f"loop is not closed: gap of {gap:.3g} mm at "
                                 f"({_piece_end(a)[0]:.3f}, {_piece_end(a)[1]:.3f})")
        object.__setattr__(self, "pieces", pieces)

    @cached_property
    def offsets(self) -> np.ndarray:
        """Arclength at the start of each piece, plus the total at the end."""
        return np.concatenate([[0.0], np.cumsum([p.length for p in self.pieces])])

    @property
    def length(self) -> float:
        return float(self.offsets[-1])

    @cached_property
    def closed_form(self) -> np.ndarray | None:
        """Per piece ``[kind, start x, y, direction x, y, length, centre x, y,
        radius, start angle, sign]`` (kind 0 a segment, 1 an arc), so that
        :func:`loop_normals` evaluates samples of several loops in one pass;
        None when some piece has no closed form here."""
        rows = []
        for p in self.pieces:
            if isinstance(p, Segment):
                d = p.end - p.start
                rows.append([0.0, *p.start, *d, p.length, 0.0, 0.0, 1.0, 0.0, 1.0])
            elif isinstance(p, Arc):
                rows.append([1.0, 0.0, 0.0, 0.0, 0.0, 1.0, *p.center, p.radius, p.start_angle,
                             math.copysign(1.0, p.sweep)])
            else:
                return None
        return np.array(rows, dtype=float)

    def evaluate(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Points and unit tangents at arclengths ``s`` (wrapped round the loop)."""
        s = np.mod(np.asarray(s, dtype=float), self.length)
        idx = np.clip(np.searchsorted(self.offsets, s, side="right") - 1, 0,
                      len(self.pieces) - 1)
        pts = np.empty(s.shape + (2,))
        tan = np.empty(s.shape + (2,))
        # group the samples by piece once (sorting), not with one full-length mask
        # per piece: a loop of 100,000 segments would cost pieces x samples
        flat_idx, flat_s = idx.ravel(), s.ravel()
        order = np.argsort(flat_idx, kind="stable")
        ks, starts = np.unique(flat_idx[order], return_index=True)
        ends = np.append(starts[1:], order.size)
        flat_pts, flat_tan = pts.reshape(-1, 2), tan.reshape(-1, 2)
        for k, a, b in zip(ks, starts, ends, strict=True):  # per piece, vectorized
            sel = order[a:b]
            flat_pts[sel], flat_tan[sel] = self.pieces[k].evaluate(flat_s[sel] - self.offsets[k])
        return pts, tan

    def normals(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Points and unit normals into the material at arclengths ``s``."""
        pts, tan = self.evaluate(s)
        return pts, left_normal(tan)

    def flatten(self, tol: float) -> np.ndarray:
        """Closed ring of vertices (first not repeated) within chord error ``tol``."""
        parts = [p.flatten(tol)[:-1] for p in self.pieces]
        return np.concatenate(parts, axis=0)

    def signed_area(self, tol: float | None = None) -> float:
        return ring_signed_area(self.flatten(tol if tol is not None else self.length * 1e-6))

    def reversed(self) -> Loop:
        return Loop(tuple(p.reversed() for p in reversed(self.pieces)))

    def oriented(self, ccw: bool) -> Loop:
        return self if (self.signed_area() > 0) == ccw else self.reversed()

    def transformed(self, matrix, offset) -> Loop:
        return Loop(tuple(p.transformed(matrix, offset) for p in self.pieces))

    def corners(self, angle: float) -> np.ndarray:
        """Arclengths where the tangent jumps by more than ``angle`` radians:
        piece joints with a turn, and kinks inside sampled curves. No normal is
        defined there, so no contact may sit on them."""
        out: list[float] = []
        n = len(self.pieces)
        for k, piece in enumerate(self.pieces):
            nxt = self.pieces[(k + 1) % n]
            t_end = piece.evaluate(np.array([piece.length]))[1][0]
            t_start = nxt.evaluate(np.array([0.0]))[1][0]
            if np.arccos(np.clip(np.dot(t_end, t_start), -1, 1)) > angle:
                out.append(float(self.offsets[k + 1] % self.length))
            if isinstance(piece, Curve):
                out.extend((piece.kinks(angle) + self.offsets[k]).tolist())
        return np.array(sorted(out))

    def farthest_distance(self, point) -> float:
        return max(p.farthest_distance(np.asarray(point, float)) for p in self.pieces)


@dataclass(frozen=True)
class Link:
    """One rigid link: an outer loop (counter-clockwise) and holes (clockwise)."""

    name: str
    outer: Loop
    holes: tuple[Loop, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "outer", self.outer.oriented(ccw=True))
        object.__setattr__(self, "holes", tuple(h.oriented(ccw=False) for h in self.holes))

    @property
    def flatten_tol(self) -> float:
        """Chord error of :attr:`polygon`, mm: 2e-6 of the outline's length."""
        return max(self.outer.length, 1e-9) * 2e-6

    @property
    def loops(self) -> tuple[Loop, ...]:
        """Outer loop first, then the holes: the index used by contacts."""
        return (self.outer, *self.holes)

    @cached_property
    def polygon(self) -> Polygon:
        """The material as a shapely polygon (curves flattened to ``flatten_tol``)."""
        poly = Polygon(self.outer.flatten(self.flatten_tol),
                       [h.flatten(self.flatten_tol) for h in self.holes])
        if poly.area <= 0:
            raise ModelError(f"link {self.name} has no area")
        return poly

    @property
    def area(self) -> float:
        return float(self.polygon.area)

    @property
    def centroid(self) -> np.ndarray:
        return np.array(self.polygon.centroid.coords[0])

    def transformed(self, matrix, offset) -> Link:
        return Link(self.name, self.outer.transformed(matrix, offset),
                    tuple(h.transformed(matrix, offset) for h in self.holes))


@dataclass(frozen=True)
class Hinge:
    """A revolute hinge at ``point`` joining links ``links[0]`` and ``links[1]``
    (0-based chain indices, consecutive)."""

    point: np.ndarray
    links: tuple[int, int]

    def __post_init__(self) -> None:
        try:
            point = _ro(self.point)
        except (TypeError, ValueError):
            point = None
        if point is None or point.shape != (2,) or not np.all(np.isfinite(point)):
            raise ModelError(f"a hinge point must be two finite numbers [x, y] "
                             f"(got {self.point!r})")
        object.__setattr__(self, "point", point)


@dataclass(frozen=True)
class Part:
    """A planar serial chain: ``links`` in chain order, ``hinges[j]`` joins links
    ``j`` and ``j+1``; optional keep-out polygons where no locator may touch.

    ``source`` names the drawing, ``unit_scale`` is millimetres per drawing unit
    and ``source_units`` its name, so reporters can write back in the drawing's
    own units. ``warnings`` carries what the importer wants the user to know.
    """

    links: tuple[Link, ...]
    hinges: tuple[Hinge, ...] = ()
    keepouts: tuple[Polygon, ...] = ()
    name: str = "part"
    source: str | None = None
    source_units: str = "mm"
    unit_scale: float = 1.0
    warnings: tuple[str, ...] = ()
    index: int | None = None  # k of part ``{stem}-{k}`` of a sheet of several parts

    def __post_init__(self) -> None:
        n = len(self.links)
        if n < 1:
            raise ModelError("a part needs at least one link")
        if len(self.hinges) != n - 1:
            raise ModelError(f"{n} links need {n - 1} hinges, got {len(self.hinges)}")
        for j, h in enumerate(self.hinges):
            if tuple(h.links) != (j, j + 1):
                raise ModelError(f"hinge {j + 1} must join links {j + 1} and {j + 2}")
            self._check_hinge_on_links(j, h)

    def _check_hinge_on_links(self, j: int, h: Hinge) -> None:
        """A hinge's pin goes through both links: its point must lie within (or on
        the outline of) at least one of them, else the part is not what was meant."""
        from shapely import Point

        a, b = self.links[j], self.links[j + 1]
        shells = [Polygon(link.polygon.exterior) for link in (a, b)]
        # a hinge mark drawn a little off the overlap is still meant; 5 % of the
        # links' size apart is not
        tol = 0.05 * max(math.dist(*np.reshape(s.bounds, (2, 2))) for s in shells) + 1e-9
        pin = Point(h.point)
        if min(s.distance(pin) for s in shells) > tol:
            x, y = h.point
            raise ModelError(f"hinge {j + 1} at ({x:.6g}, {y:.6g}) lies outside both links it "
                             f"joins ({a.name} and {b.name})")

    @property
    def n(self) -> int:
        return len(self.links)

    @property
    def dof(self) -> int:
        """m = n + 2: the dimension of the generalized wrench space."""
        return self.n + 2

    @property
    def hinge_points(self) -> np.ndarray:
        """``(n-1, 2)`` hinge positions in chain order."""
        return np.array([h.point for h in self.hinges]).reshape(-1, 2)

    @cached_property
    def reference_point(self) -> np.ndarray:
        """Default c: area-weighted mean of the link centroids (docs/mechanics.md)."""
        areas = np.array([lk.area for lk in self.links])
        cents = np.array([lk.centroid for lk in self.links])
        return areas @ cents / areas.sum()

    def torque_scale(self, c: np.ndarray | None = None) -> float:
        """Default rho: the largest distance from c to any outline point."""
        c = self.reference_point if c is None else np.asarray(c, float)
        return max(loop.farthest_distance(c) for lk in self.links for loop in lk.loops)

    @cached_property
    def size(self) -> float:
        """Twice the largest distance from c to the outline: the length scale
        for relative tolerances (unlike a bounding box, unchanged by rotation)."""
        return 2.0 * self.torque_scale()

    def hinge_holes(self, link_index: int) -> frozenset[int]:
        """Loop indices (1-based among ``loops``) of the holes of a link that hold
        a hinge pin: contacts never go there."""
        link = self.links[link_index]
        out = set()
        for k, hole in enumerate(link.holes, start=1):
            hp = Polygon(hole.flatten(link.flatten_tol))
            for h in self.hinges:
                if link_index in h.links and hp.buffer(hp.length * 1e-6).contains(
                        shapely.Point(h.point)):
                    out.add(k)
        return frozenset(out)

    def transformed(self, matrix, offset=(0.0, 0.0)) -> Part:
        """The part under a similarity ``x -> matrix @ x + offset`` (tests use it
        to check that quality is invariant)."""
        matrix = np.asarray(matrix, float)
        offset = np.asarray(offset, float)
        return Part(
            tuple(lk.transformed(matrix, offset) for lk in self.links),
            tuple(Hinge(matrix @ h.point + offset, h.links) for h in self.hinges),
            tuple(_affine(k, matrix, offset)
                for k in self.keepouts),
            self.name, self.source, self.source_units, self.unit_scale, self.warnings)


def _affine(geom, matrix, offset):
    from shapely import affinity

    a, b = matrix[0]
    d, e = matrix[1]
    return affinity.affine_transform(geom, [a, b, d, e, offset[0], offset[1]])

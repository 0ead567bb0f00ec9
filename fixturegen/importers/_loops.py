"""Open pieces to closed loops, and loops to outlines with holes.

Endpoints are clustered with a k-d tree (every endpoint within the join
tolerance of another is one node), so the pieces form a graph; a component in
which every node has two pieces is one loop, walked in order. Branching
linework (an extra line across an outline) is left to shapely's
``polygonize``; dangling ends are gaps. Nesting uses an STRtree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from shapely.geometry import LineString, Polygon

from ..model import Arc, Curve, Loop, Segment
from ..model import Piece as AnyPiece
from ._entities import Piece


@dataclass(frozen=True)
class Gap:
    """A dangling end on a layer: ``width`` to the nearest other dangling end
    (``inf`` when there is none), ``at`` the middle of the gap."""

    layer: str
    width: float
    at: np.ndarray
    origin: int

    def describe(self, origins) -> str:
        where = f"({self.at[0]:.1f}, {self.at[1]:.1f})"
        who = origins[self.origin]
        if math.isinf(self.width):
            return f"open outline on layer {self.layer}: open end at {where} ({who})"
        return (f"open outline on layer {self.layer}: gap of {fmt_mm(self.width)} mm "
                f"at {where} ({who})")


@dataclass(frozen=True)
class RawLoop:
    """A closed loop on a layer, its flattened ring and the entities it uses."""

    layer: str
    loop: Loop
    ring: np.ndarray  # (N, 2) closed ring, first vertex not repeated
    origins: frozenset[int]

    @property
    def polygon(self) -> Polygon:
        return Polygon(self.ring)


def fmt_mm(v: float) -> str:
    return f"{v:.2g}" if v < 0.1 else f"{v:.2f}"


def _ring_of(pieces: Sequence[AnyPiece]) -> np.ndarray:
    tol = ring_tol_len(pieces)
    return np.concatenate([p.flatten(tol)[:-1] for p in pieces], axis=0)


def ring_tol_len(pieces) -> float:
    """The chord error for rings: the one :class:`Link` uses for its polygon."""
    return max(sum(p.length for p in pieces), 1e-9) * 2e-6


def _snap(piece: Piece, a: np.ndarray, b: np.ndarray) -> Piece:
    """Move a piece's ends onto its nodes where that is exact (segments, curve
    samples); arcs keep their own ends, which are within the join tolerance."""
    if isinstance(piece, Segment):
        return Segment(a, b)
    if isinstance(piece, Curve):
        pts = np.array(piece.points)
        pts[0], pts[-1] = a, b
        return Curve(pts, piece.tangents)
    return piece


def _components(n: int, i: np.ndarray, j: np.ndarray) -> tuple[int, np.ndarray]:
    g = coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n))
    return connected_components(g, directed=False)


def cluster_points(pts: np.ndarray, tol: float) -> tuple[int, np.ndarray]:
    """Label points so that points within ``tol`` of each other share a label."""
    if len(pts) == 0:
        return 0, np.empty(0, int)
    pairs = cKDTree(pts).query_pairs(tol, output_type="ndarray")
    return _components(len(pts), pairs[:, 0], pairs[:, 1])


def chain(layer: str, items: list[tuple[Piece, int]], join_tol: float
          ) -> tuple[list[RawLoop], list[Gap], int]:
    """Join open pieces end to end: the loops, the gaps, and how many duplicate
    pieces were dropped."""
    if not items:
        return [], [], 0
    pieces = [p for p, _ in items]
    oids = np.array([o for _, o in items])
    ends = np.array([(p.start, p.end) for p in pieces], dtype=float)  # (N, 2, 2)
    pts = ends.reshape(-1, 2)
    k, label = cluster_points(pts, join_tol)
    node_xy = np.zeros((k, 2))
    np.add.at(node_xy, label, pts)
    node_xy /= np.bincount(label, minlength=k)[:, None]
    a, b = label[0::2], label[1::2]

    loops: list[RawLoop] = []
    # a piece whose own ends meet is a loop by itself (a closed spline, a full
    # elliptic arc); a short one is a speck and dropped
    self_loop = a == b
    for i in np.nonzero(self_loop)[0]:
        if pieces[i].length > 4 * join_tol:
            lp = Loop((_snap(pieces[i], node_xy[a[i]], node_xy[a[i]]),))
            loops.append(RawLoop(layer, lp, _ring_of(list(lp.pieces)),
                                 frozenset([int(oids[i])])))
    keep = ~self_loop
    # duplicates: same two nodes and the same middle point
    mids = np.array([p.evaluate(np.array([p.length / 2]))[0][0] for p in pieces])
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((hi, lo))
    dup = 0
    seen: dict[tuple[int, int], list[int]] = {}
    for i in order:
        if not keep[i]:
            continue
        key = (int(lo[i]), int(hi[i]))
        group = seen.setdefault(key, [])
        if any(np.hypot(*(mids[i] - mids[g])) <= join_tol for g in group):
            keep[i] = False
            dup += 1
        else:
            group.append(int(i))
    idx = np.nonzero(keep)[0]
    if len(idx) == 0:
        return loops, [], dup
    ea, eb = a[idx], b[idx]
    deg = np.bincount(np.concatenate([ea, eb]), minlength=k)
    ncomp, comp_of_node = _components(k, ea, eb)
    comp = comp_of_node[ea]
    gaps = _gaps(layer, deg, node_xy, ea, eb, idx, oids)
    for c in np.unique(comp):
        sel = idx[comp == c]
        nodes = np.unique(np.concatenate([a[sel], b[sel]]))
        d = deg[nodes]
        if (d == 1).any():
            continue  # an open chain: reported as gaps
        if (d == 2).all():
            loops.append(_walk(layer, [pieces[i] for i in sel], a[sel], b[sel], node_xy,
                               oids[sel]))
        else:
            loops.extend(_polygonize(layer, [pieces[i] for i in sel], a[sel], b[sel],
                                     node_xy, oids[sel], join_tol))
    return loops, gaps, dup


def _gaps(layer, deg, node_xy, ea, eb, idx, oids) -> list[Gap]:
    dangling = np.nonzero(deg == 1)[0]
    if len(dangling) == 0:
        return []
    where = node_xy[dangling]
    # the entity at each dangling node
    owner: dict[int, int] = {}
    for e, (x, y) in enumerate(zip(ea, eb, strict=True)):
        owner.setdefault(int(x), int(oids[idx[e]]))
        owner.setdefault(int(y), int(oids[idx[e]]))
    out = []
    if len(dangling) == 1:
        return [Gap(layer, math.inf, where[0], owner[int(dangling[0])])]
    dist, near = cKDTree(where).query(where, k=2)
    for i, node in enumerate(dangling):
        j = int(near[i, 1])
        if near[j, 1] == i and j < i:
            continue  # the two ends of one gap: reported once
        out.append(Gap(layer, float(dist[i, 1]), 0.5 * (where[i] + where[j]),
                       owner[int(node)]))
    return out


def _walk(layer, pieces, a, b, node_xy, oids) -> RawLoop:
    """Walk a component where every node has two pieces: one loop, in order."""
    at: dict[int, list[int]] = {}
    for e, (x, y) in enumerate(zip(a, b, strict=True)):
        at.setdefault(int(x), []).append(e)
        at.setdefault(int(y), []).append(e)
    out: list[Piece] = []
    e, node = 0, int(a[0])
    used = np.zeros(len(pieces), bool)
    while not used[e]:
        used[e] = True
        forward = int(a[e]) == node
        nxt = int(b[e]) if forward else int(a[e])
        p = pieces[e] if forward else pieces[e].reversed()
        out.append(_snap(p, node_xy[node], node_xy[nxt]))
        node = nxt
        e = next((f for f in at[node] if not used[f]), e)
    return RawLoop(layer, Loop(tuple(out)), _ring_of(out), frozenset(int(o) for o in oids))


def _polygonize(layer, pieces, a, b, node_xy, oids, join_tol) -> list[RawLoop]:
    """Branching linework: shapely finds the faces; the boundary of their union
    is the outline, rebuilt from the pieces that lie on it."""
    lines = []
    tol = ring_tol_len(pieces)
    for p, x, y in zip(pieces, a, b, strict=True):
        f = np.array(p.flatten(tol))
        f[0], f[-1] = node_xy[x], node_xy[y]
        lines.append(LineString(f))
    faces = shapely.get_parts(shapely.polygonize(
        shapely.get_parts(shapely.unary_union(lines))))
    if len(faces) == 0:
        return []
    merged = shapely.get_parts(shapely.union_all(faces))
    mids = shapely.points(np.array([p.evaluate(np.array([p.length / 2]))[0][0]
                                    for p in pieces]))
    out = []
    for poly in merged:
        for ring in [poly.exterior, *poly.interiors]:
            on = np.nonzero(shapely.distance(ring, mids) <= max(join_tol, 1e-9) * 10)[0]
            sub_a, sub_b = a[on], b[on]
            deg = np.bincount(np.concatenate([sub_a, sub_b]))
            if len(on) and (deg[deg > 0] == 2).all() and _components(
                    len(deg), sub_a, sub_b)[0] - int((deg == 0).sum()) == 1:
                out.append(_walk(layer, [pieces[i] for i in on], sub_a, sub_b, node_xy,
                                 oids[on]))
            else:  # cannot map back: keep the ring as segments
                c = np.array(ring.coords)[:-1]
                segs = tuple(Segment(c[i], c[(i + 1) % len(c)]) for i in range(len(c)))
                out.append(RawLoop(layer, Loop(segs), c, frozenset(int(o) for o in oids)))
    return out


def closed_loops(layer: str, items: list[tuple[Loop, int]]) -> list[RawLoop]:
    return [RawLoop(layer, lp, _ring_of(list(lp.pieces)), frozenset([o]))
            for lp, o in items]


@dataclass(frozen=True)
class Outline:
    """An outer loop with its holes (indices into the layer's loop list)."""

    layer: str
    outer: int
    holes: tuple[int, ...]


def nest(loops: list[RawLoop], polys: np.ndarray, join_tol: float
         ) -> tuple[list[Outline], list[int]]:
    """Outer loops and their holes among the loops of one layer, plus the
    indices of duplicate loops dropped.

    A loop is a hole of every outer loop that contains it, unless it also lies
    inside one of that outer loop's holes (then it is an island: a new outer
    loop). Larger loops are classified first, so containers are always known.
    """
    n = len(loops)
    if n == 0:
        return [], []
    dropped = set(_duplicates(polys, join_tol))
    tree = shapely.STRtree(polys)
    inner, outer_ = tree.query(polys, predicate="within")  # polys[inner] within polys[outer]
    pairs = set(zip(inner.tolist(), outer_.tolist(), strict=True))
    containers: dict[int, list[int]] = {}
    for i, j in pairs:
        if i != j and i not in dropped and j not in dropped and (j, i) not in pairs:
            containers.setdefault(i, []).append(j)
    area = shapely.area(polys)
    order = sorted((i for i in range(n) if i not in dropped), key=lambda i: -area[i])
    is_outer: dict[int, bool] = {}
    holes: dict[int, list[int]] = {}
    for i in order:
        cs = containers.get(i, [])
        parents = [c for c in cs if is_outer.get(c)
                   and not any(h in cs for h in holes.get(c, []))]
        is_outer[i] = not parents
        for c in parents:
            holes.setdefault(c, []).append(i)
    outlines = [Outline(loops[i].layer, i, tuple(sorted(holes.get(i, []))))
                for i in order if is_outer[i]]
    return outlines, sorted(dropped)


def _duplicates(polys: np.ndarray, tol: float) -> list[int]:
    """Loops drawn twice (a copied entity, a CIRCLE over an equal ELLIPSE):
    same bounds within ``tol`` and almost no symmetric difference."""
    bounds = shapely.bounds(polys)
    out: set[int] = set()
    for i, j in sorted(map(tuple, cKDTree(bounds).query_pairs(tol, p=np.inf,
                                                              output_type="ndarray"))):
        if i in out or j in out:
            continue
        small = min(polys[i].area, polys[j].area)
        if shapely.area(shapely.symmetric_difference(polys[i], polys[j])) <= 1e-3 * small:
            out.add(max(i, j))
    return sorted(out)


def circle_of(raw: RawLoop) -> tuple[np.ndarray, float] | None:
    """Centre and radius of a round loop (a CIRCLE, or a closed loop whose
    vertices are all within 2 % of one radius), else None."""
    pieces = raw.loop.pieces
    if len(pieces) == 1 and isinstance(pieces[0], Arc) and abs(pieces[0].sweep) > 6.28:
        return np.array(pieces[0].center), pieces[0].radius
    ring = raw.ring
    if len(ring) < 8:
        return None
    c = np.array(Polygon(ring).centroid.coords[0])
    r = np.hypot(*(ring - c).T)
    if r.mean() <= 0 or (r.max() - r.min()) > 0.02 * r.mean():
        return None
    return c, float(r.mean())

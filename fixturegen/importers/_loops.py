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

from ..model import Arc, Curve, Loop, Piece, Segment
from ._cuts import node_crossings
from ._entities import DrawnPiece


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


def _ring_of(pieces: Sequence[Piece]) -> np.ndarray:
    tol = ring_tol_len(pieces)
    return np.concatenate([p.flatten(tol)[:-1] for p in pieces], axis=0)


def ring_tol_len(pieces) -> float:
    """The chord error for rings: the one :class:`Link` uses for its polygon."""
    return max(sum(p.length for p in pieces), 1e-9) * 2e-6


def _snap(piece: DrawnPiece, a: np.ndarray, b: np.ndarray) -> DrawnPiece:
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


@dataclass(frozen=True)
class Joined:
    """Gaps the chaining closed on a layer: how many and the widest, so the
    user hears about drafting slop instead of having it silently fixed."""

    layer: str
    count: int
    widest: float
    at: np.ndarray

    def describe(self) -> str:
        s = "s" if self.count != 1 else ""
        return (f"layer {self.layer}: closed {self.count} gap{s} between entities, up to "
                f"{fmt_mm(self.widest)} mm (widest at ({self.at[0]:.1f}, {self.at[1]:.1f}))")


def _pair_closest(node_xy, dangling, grp, conflict, piece_of, end_of, lengths, linked,
                  parent, closed, join_tol: float, eps: float) -> np.ndarray:
    """Pair the dangling ends of the groups a whole-group merge would spoil (a
    fine tessellation), closest pair first, never a short piece's own two ends
    nor two nodes a piece already joins; fills ``parent`` and ``closed`` and
    returns which nodes were used."""
    used = np.zeros(len(parent), bool)
    pairs = cKDTree(node_xy[dangling]).query_pairs(join_tol, output_type="ndarray")
    if len(pairs):
        pairs = pairs[conflict[grp[pairs[:, 0]]]]
    if not len(pairs):
        return used
    u, v = dangling[pairs[:, 0]], dangling[pairs[:, 1]]
    dist = np.hypot(*(node_xy[u] - node_xy[v]).T)
    for i in np.argsort(dist, kind="stable"):
        a, b = int(u[i]), int(v[i])
        if used[a] or used[b]:
            continue
        own = piece_of[end_of[a]] == piece_of[end_of[b]]
        if own and lengths[piece_of[end_of[a]]] <= 4 * join_tol:
            continue
        if not own and (min(a, b), max(a, b)) in linked:
            continue
        used[a] = used[b] = True
        parent[b] = a
        if dist[i] > eps:
            closed.append((float(dist[i]), 0.5 * (node_xy[a] + node_xy[b])))
    return used


def _join_to_nodes(node_xy, left, others, linked, parent, closed, join_tol: float,
                   eps: float) -> None:
    """A dangling end still left within ``join_tol`` of a node of two or more
    pieces joins it (a line drawn up to a corner)."""
    if not len(others):
        return
    dist, near = cKDTree(node_xy[others]).query(node_xy[left], distance_upper_bound=join_tol)
    for a, d, j in zip(left, dist, near, strict=True):
        if not np.isfinite(d):
            continue
        b = int(others[j])
        if (min(a, b), max(a, b)) in linked:
            continue
        parent[a] = b
        if d > eps:
            closed.append((float(d), 0.5 * (node_xy[a] + node_xy[b])))


def _nodes(pts: np.ndarray, lengths: np.ndarray, join_tol: float
           ) -> tuple[int, np.ndarray, list[tuple[float, np.ndarray]]]:
    """Endpoints (2N, 2; ends 2i and 2i+1 belong to piece i) to graph nodes.

    First ends that coincide (within a tiny tolerance far below any piece) are
    one node. Then dangling ends within ``join_tol`` of each other are one
    node, unless that would join the two ends of a short piece: there they are
    paired, closest pair first (a piece's own two ends only when the piece is
    long, a closed curve), so a loop made of pieces shorter than the tolerance
    (a fine tessellation) keeps its shape. A dangling end still left within
    ``join_tol`` of a node joins that node (a line drawn up to a corner).
    Returns the node count, the node of each end and the gaps closed.
    """
    n_ends = len(pts)
    extent = float(np.hypot(*np.ptp(pts, axis=0))) if n_ends else 0.0
    eps = min(0.1 * join_tol, max(1e-9, 1e-6 * extent))
    k, label = cluster_points(pts, eps)
    piece_of = np.arange(n_ends) // 2
    # node pairs joined by a piece: never merged by the gap closing below
    na, nb = label[0::2], label[1::2]
    linked = set(zip(np.minimum(na, nb).tolist(), np.maximum(na, nb).tolist(), strict=True))
    deg = np.bincount(label, minlength=k)
    node_xy = np.zeros((k, 2))
    np.add.at(node_xy, label, pts)
    node_xy /= np.maximum(np.bincount(label, minlength=k), 1)[:, None]
    closed: list[tuple[float, np.ndarray]] = []
    dangling = np.nonzero(deg == 1)[0]
    if len(dangling) == 0:
        return k, label, closed
    parent = np.arange(k)
    end_of = np.full(k, -1)
    end_of[label] = np.arange(n_ends)  # for dangling nodes: their one end
    # dangling ends within join_tol of each other, transitively: a group with
    # no short piece's two ends in it is one node (two ends: a closed gap;
    # more: a junction, as where strands of a pattern meet); the others (a
    # fine tessellation with slop) are paired closest pair first
    n_grp, grp = cluster_points(node_xy[dangling], join_tol)
    size = np.bincount(grp, minlength=n_grp)
    pc = piece_of[end_of[dangling]]
    short = lengths[pc] <= 4 * join_tol
    order = np.lexsort((grp, pc))
    same = (pc[order][1:] == pc[order][:-1]) & (grp[order][1:] == grp[order][:-1]) & short[
        order][1:]
    conflict = np.zeros(n_grp, bool)
    conflict[grp[order][1:][same]] = True
    whole = (size >= 2) & ~conflict
    merged_any = np.zeros(k, bool)
    if whole.any():
        first = np.full(n_grp, -1)
        sel = np.nonzero(whole[grp])[0]
        for i in sel:  # one pass over the dangling ends of such groups
            g = grp[i]
            node = int(dangling[i])
            if first[g] < 0:
                first[g] = node
            else:
                d = float(np.hypot(*(node_xy[node] - node_xy[first[g]])))
                parent[node] = first[g]
                if d > eps:
                    closed.append((d, 0.5 * (node_xy[node] + node_xy[first[g]])))
            merged_any[node] = True
    used = _pair_closest(node_xy, dangling, grp, conflict, piece_of, end_of, lengths, linked,
                         parent, closed, join_tol, eps)
    left = dangling[~used[dangling] & ~merged_any[dangling]]
    if len(left):
        _join_to_nodes(node_xy, left, np.nonzero(deg >= 2)[0], linked, parent, closed,
                       join_tol, eps)
    root = parent[label]
    _, label = np.unique(root, return_inverse=True)
    return int(label.max()) + 1, label, closed


def merge_collinear(items: list[tuple[DrawnPiece, int]], tol: float
                    ) -> tuple[list[tuple[DrawnPiece, int]], int]:
    """Straight pieces on one line that overlap (by more than ``tol``) become
    one piece spanning both: an entity drawn twice, or an edge drawn in
    overlapping pieces. Returns the pieces and how many were merged away."""
    seg = [i for i, (p, _) in enumerate(items) if isinstance(p, Segment)]
    if len(seg) < 2:
        return items, 0
    p = np.array([items[i][0].start for i in seg], float)
    q = np.array([items[i][0].end for i in seg], float)
    d = q - p
    ln = np.hypot(d[:, 0], d[:, 1])
    d = d / np.where(ln > 0, ln, 1.0)[:, None]
    flip = (d[:, 0] < 0) | ((d[:, 0] == 0) & (d[:, 1] < 0))
    d[flip] *= -1
    extent = max(float(np.hypot(*np.ptp(np.vstack([p, q]), axis=0))), tol)
    ang = np.arctan2(d[:, 1], d[:, 0])
    off = d[:, 0] * p[:, 1] - d[:, 1] * p[:, 0]
    key = np.stack([np.round(ang / (tol / extent)), np.round(off / tol)], axis=1)
    _, grp, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    grp = grp.ravel()
    if (cnt < 2).all():
        return items, 0
    t0 = np.minimum(np.einsum("ij,ij->i", p, d), np.einsum("ij,ij->i", q, d))
    t1 = np.maximum(np.einsum("ij,ij->i", p, d), np.einsum("ij,ij->i", q, d))
    drop: set[int] = set()
    replace: dict[int, DrawnPiece] = {}
    for g in np.nonzero(cnt >= 2)[0]:
        members = np.nonzero(grp == g)[0]
        members = members[np.argsort(t0[members], kind="stable")]
        run = [int(members[0])]
        hi = t1[members[0]]
        for m in [*members[1:].tolist(), None]:
            if m is not None and t0[m] < hi - tol:
                run.append(m)
                hi = max(hi, t1[m])
                continue
            if len(run) > 1:
                ends = np.vstack([p[run], q[run]])
                t = ends @ d[run[0]]
                replace[seg[run[0]]] = Segment(ends[int(np.argmin(t))], ends[int(np.argmax(t))])
                drop.update(seg[r] for r in run[1:])
            if m is not None:
                run, hi = [m], t1[m]
    out = [(replace.get(i, pc), o) for i, (pc, o) in enumerate(items) if i not in drop]
    return out, len(drop)


def split_at_tees(items: list[tuple[DrawnPiece, int]], tol: float
                  ) -> list[tuple[DrawnPiece, int]]:
    """Split straight pieces where a loose end of another piece meets them
    (within ``tol``) away from their own ends: a T-junction, as where a common
    cut line of two nested parts ends on the middle of an edge. Without the
    split that end would dangle and the two parts read as one open outline."""
    pts = piece_ends([p for p, _ in items])
    if len(pts) < 4:
        return items
    near = cKDTree(pts).query_ball_point(pts, tol, return_length=True)
    loose = np.nonzero(near == 1)[0]  # ends no other end meets
    seg = [i for i, (p, _) in enumerate(items) if isinstance(p, Segment)]
    if len(loose) == 0 or not seg:
        return items
    lines = shapely.linestrings([[items[i][0].start, items[i][0].end] for i in seg])
    hit_pt, hit_seg = shapely.STRtree(lines).query(shapely.points(pts[loose]),
                                                   predicate="dwithin", distance=tol)
    cuts: dict[int, list[np.ndarray]] = {}
    for k, j in zip(hit_pt.tolist(), hit_seg.tolist(), strict=True):
        end, i = int(loose[k]), seg[j]
        if end // 2 == i:
            continue  # its own end
        p, q = np.asarray(items[i][0].start, float), np.asarray(items[i][0].end, float)
        d = q - p
        length = float(np.hypot(*d))
        t = float(np.dot(pts[end] - p, d)) / max(length, 1e-300)
        if tol < t < length - tol:
            cuts.setdefault(i, []).append(p + d * (t / length))
    if not cuts:
        return items
    out = []
    for i, (piece, oid) in enumerate(items):
        if i not in cuts:
            out.append((piece, oid))
            continue
        p = np.asarray(piece.start, float)
        q = np.asarray(piece.end, float)
        at = sorted(cuts[i], key=lambda c: float(np.hypot(*(c - p))))
        for a, b in zip([p, *at], [*at, q], strict=True):
            out.append((Segment(a, b), oid))
    return out


def piece_ends(pieces) -> np.ndarray:
    """(2N, 2): start and end of each piece, in turn."""
    if not pieces:
        return np.empty((0, 2))
    return np.array([end_xy(p, e) for p in pieces for e in (False, True)], dtype=float)


def chain(layer: str, items: list[tuple[DrawnPiece, int]], join_tol: float,
          notes: list[str] | None = None
          ) -> tuple[list[RawLoop], list[Gap], int, Joined | None]:
    """Join open pieces end to end: the loops, the gaps, how many duplicate
    pieces were dropped, and the gaps closed (``notes`` gets a warning where
    crossing linework is read as one outline)."""
    if not items:
        return [], [], 0, None
    items, merged = merge_collinear(items, join_tol)
    items = split_at_tees(items, join_tol)
    pieces = [p for p, _ in items]
    oids = np.array([o for _, o in items])
    pts = piece_ends(pieces)
    lengths = np.array([p.length for p in pieces], float)
    k, label, closed = _nodes(pts, lengths, join_tol)
    node_xy = np.zeros((k, 2))
    np.add.at(node_xy, label, pts)
    node_xy /= np.bincount(label, minlength=k)[:, None]
    a, b = label[0::2], label[1::2]
    joined = None
    if closed:
        w = max(closed, key=lambda c: c[0])
        joined = Joined(layer, len(closed), w[0], w[1])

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
    mids = np.array([mid_xy(p) for p in pieces])
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((hi, lo))
    dup = merged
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
        return loops, [], dup, joined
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
                                     node_xy, oids[sel], join_tol, notes))
    return loops, gaps, dup, joined


def _gaps(layer, deg, node_xy, ea, eb, idx, oids) -> list[Gap]:
    """Dangling ends, each paired with the nearest dangling end of another
    piece (the two ends of one open line are not a gap but two open ends)."""
    dangling = np.nonzero(deg == 1)[0]
    if len(dangling) == 0:
        return []
    where = node_xy[dangling]
    # the entity and the piece at each dangling node
    owner: dict[int, int] = {}
    piece: dict[int, int] = {}
    for e, (x, y) in enumerate(zip(ea, eb, strict=True)):
        for nd in (int(x), int(y)):
            owner.setdefault(nd, int(oids[idx[e]]))
            piece.setdefault(nd, e)
    out = []
    k = min(len(dangling), 3)
    dist, near = cKDTree(where).query(where, k=k)
    dist, near = np.asarray(dist).reshape(len(where), k), np.asarray(near).reshape(len(where), k)
    partner = {}
    for i, node in enumerate(dangling):
        for c in range(k):
            j = int(near[i, c])
            if j != i and piece[int(dangling[j])] != piece[int(node)]:
                partner[i] = (j, float(dist[i, c]))
                break
    for i, node in enumerate(dangling):
        if i not in partner:
            out.append(Gap(layer, math.inf, where[i], owner[int(node)]))
            continue
        j, d = partner[i]
        if partner.get(j, (None,))[0] == i and j < i:
            continue  # the two ends of one gap: reported once
        out.append(Gap(layer, d, 0.5 * (where[i] + where[j]), owner[int(node)]))
    return out


def _walk(layer, pieces, a, b, node_xy, oids) -> RawLoop:
    """Walk a component where every node has two pieces: one loop, in order."""
    at: dict[int, list[int]] = {}
    for e, (x, y) in enumerate(zip(a, b, strict=True)):
        at.setdefault(int(x), []).append(e)
        at.setdefault(int(y), []).append(e)
    out: list[DrawnPiece] = []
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
    out = _bridged(out)
    return RawLoop(layer, Loop(tuple(out)), _ring_of(out), frozenset(int(o) for o in oids))


def _bridged(pieces: list[DrawnPiece]) -> list[DrawnPiece]:
    """Arcs keep their exact ends, which may miss the joint by up to the join
    tolerance: a short straight bridge closes each such gap, so the loop is
    closed exactly and the arcs stay exact."""
    if not any(isinstance(p, Arc) for p in pieces):
        return pieces  # segments and curves are snapped onto their nodes
    total = sum(p.length for p in pieces)
    out: list[DrawnPiece] = []
    for p, q in zip(pieces, pieces[1:] + pieces[:1], strict=True):
        out.append(p)
        if not (isinstance(p, Arc) or isinstance(q, Arc)):
            continue
        a, b = end_xy(p, True), end_xy(q, False)
        if math.hypot(b[0] - a[0], b[1] - a[1]) > 5e-7 * total:  # what Loop would refuse
            out.append(Segment(a, b))
    return out


def mid_xy(p: DrawnPiece) -> np.ndarray:
    """The point halfway along a piece (cheap for segments and arcs)."""
    if isinstance(p, Segment):
        return 0.5 * (np.asarray(p.start, float) + np.asarray(p.end, float))
    if isinstance(p, Arc):
        t = p.start_angle + 0.5 * p.sweep
        return np.array((p.center[0] + p.radius * math.cos(t),
                         p.center[1] + p.radius * math.sin(t)))
    return p.evaluate(np.array([p.length / 2]))[0][0]


def end_xy(p: DrawnPiece, end: bool) -> np.ndarray:
    """A piece's start or end point, cheaply (an arc's from its angles)."""
    if isinstance(p, Arc):
        t = p.start_angle + (p.sweep if end else 0.0)
        return np.array((p.center[0] + p.radius * math.cos(t),
                         p.center[1] + p.radius * math.sin(t)))
    if isinstance(p, Segment):
        return np.asarray(p.end if end else p.start, float)
    pts = p.points
    return np.asarray(pts[-1] if end else pts[0], float)


def _polygonize(layer, pieces, a, b, node_xy, oids, join_tol, notes=None) -> list[RawLoop]:
    """Branching linework: shapely finds the faces, rebuilt from the pieces
    that lie on them. Where lines meet at their ends, or straight lines cross
    (split there first), each face is an outline of its own: a line that
    divides an outline is a cut, and parts cut with common lines (as nesting
    software draws them, in a grid too) are parts of their own, not one of
    the whole area. Where a curve crosses a line, the union of the faces is
    one outline, with a warning naming the crossing."""
    known = len(node_xy)
    pieces, a, b, node_xy, oids = node_crossings(pieces, a, b, node_xy, oids, join_tol)
    if len(node_xy) > known and notes is not None:
        at, more = node_xy[known], len(node_xy) - known - 1
        notes.append(f"layer {layer}: straight lines cross at ({at[0]:.1f}, {at[1]:.1f})"
                     + (f" and {more} more places" if more else "")
                     + ": read as common cuts, each area they enclose an outline of its own")
    lines = []
    tol = ring_tol_len(pieces)
    for p, x, y in zip(pieces, a, b, strict=True):
        f = np.array(p.flatten(tol))
        f[0], f[-1] = node_xy[x], node_xy[y]
        lines.append(LineString(f))
    noded = shapely.get_parts(shapely.unary_union(lines))
    faces = shapely.get_parts(shapely.polygonize(noded))
    if len(faces) == 0:
        return []
    # lines that meet only at their ends divide the area into parts (a common
    # cut); lines that cross each other (artwork, a construction line across
    # an outline) are read as one outline: the boundary of the faces' union
    crossing = len(noded) > len(lines)
    merged = shapely.get_parts(shapely.union_all(faces)) if crossing else faces
    if crossing and notes is not None:
        notes.append(_crossing_note(layer, lines, len(faces), len(merged)))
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


def _crossing_note(layer: str, lines: list, faces: int, outlines: int) -> str:
    """Where crossing linework (a curve across a line) was read as one outline."""
    arr = np.array(lines, dtype=object)
    u, v = shapely.STRtree(arr).query(arr, predicate="crosses")
    at = ""
    for i, j in zip(u.tolist(), v.tolist(), strict=True):
        if i < j:
            c = shapely.get_coordinates(shapely.intersection(arr[i], arr[j]))
            if len(c):
                at = f" at ({c[0][0]:.1f}, {c[0][1]:.1f})"
                break
    return (f"layer {layer}: lines cross{at}: the {faces} areas they enclose are read as "
            f"{plural_outlines(outlines)} (the union); if they are parts cut with a "
            "common line, draw the cut as lines that meet at their ends")


def plural_outlines(n: int) -> str:
    return f"{n} outline{'s' if n != 1 else ''}"


def closed_loops(layer: str, items: list[tuple[Loop, int]]) -> list[RawLoop]:
    return [RawLoop(layer, lp, _ring_of(list(lp.pieces)), frozenset([o]))
            for lp, o in items]

"""Common-line cuts as nesting software writes them: cut lines that cross in a
grid, cut LINEs across an outer drawn as one closed polyline, and cut lines
that overshoot the edge they end on by a little (a lead-out).

Each is brought to the form :func:`._loops.chain` already reads as separate
parts (pieces meeting at their ends or at a T), so a sheet of parts cut with
shared lines is never read as one part of the whole area.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..model import Arc, Curve, Loop, Segment
from ._entities import DrawnPiece

#: A cut line's end that runs past the edge it crosses by at most this share
#: of the line's length is a lead-out, trimmed to the edge (with a warning).
OVERSHOOT_REL = 0.02

Items = list[tuple[DrawnPiece, int]]


def _line(piece: DrawnPiece, tol: float):
    return shapely.linestrings(np.asarray(piece.flatten(max(tol, 1e-9)), float))


def _ends(items: Items) -> np.ndarray:
    from ._loops import piece_ends

    return piece_ends([p for p, _ in items])


def _loose(pts: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the ends that no other end meets (within ``tol``)."""
    if len(pts) == 0:
        return np.empty(0, int)
    near = cKDTree(pts).query_ball_point(pts, tol, return_length=True)
    return np.nonzero(near == 1)[0]


def trim_overshoots(items: Items, closed: list[tuple[Loop, int]], tol: float
                    ) -> tuple[Items, list[tuple[float, np.ndarray]]]:
    """Straight open pieces whose loose end runs just past a straight piece
    it crosses (by more than ``tol``, at most ``OVERSHOOT_REL`` of its
    length) end on that piece instead. Returns the pieces and, per trimmed
    end, how far it ran over and where it now ends."""
    pts = _ends(items)
    loose = [e for e in _loose(pts, tol).tolist() if isinstance(items[e // 2][0], Segment)]
    if not loose:
        return items, []
    every = [p for p, _ in items] + [p for lp, _ in closed for p in lp.pieces]
    segs = [(i, p) for i, p in enumerate(every) if isinstance(p, Segment)]
    idx = [i for i, _ in segs]
    lines = shapely.linestrings([[p.start, p.end] for _, p in segs])
    tree = shapely.STRtree(lines)
    out = list(items)
    trimmed = []
    for e in loose:
        i, at_end = e // 2, e % 2 == 1
        seg = out[i][0]
        own = shapely.linestrings([seg.start, seg.end])
        end = shapely.points(pts[e])
        if any(idx[j] != i for j in tree.query(end, predicate="dwithin", distance=tol)):
            continue  # it ends on a piece: a T, not an overshoot
        best = None
        for j in tree.query(own, predicate="crosses"):
            if idx[j] == i:
                continue
            x = shapely.intersection(own, lines[j])
            if x.geom_type != "Point":
                continue
            over = float(shapely.distance(x, end))
            if tol < over <= OVERSHOOT_REL * seg.length and (best is None or over < best[0]):
                best = (over, np.array(x.coords[0]))
        if best is None:
            continue
        p, q = (seg.start, best[1]) if at_end else (best[1], seg.end)
        out[i] = (Segment(np.asarray(p, float), np.asarray(q, float)), out[i][1])
        trimmed.append(best)
    return out, trimmed


def absorb_cut_outlines(items: Items, closed: list[tuple[Loop, int]], tol: float
                        ) -> tuple[Items, list[tuple[Loop, int]]]:
    """Closed loops that open pieces end on (a common cut LINE across an
    outer drawn as one closed polyline) become open pieces, so the cut
    divides them. Only where every loose end of that linework ends on a
    straight piece of a loop or on another piece: a stray line touching a
    part must not open the part's outline."""
    pts = _ends(items)
    loose = _loose(pts, tol)
    if len(loose) == 0 or not closed:
        return items, closed
    owner = [(k, p) for k, (lp, _) in enumerate(closed) if _valid(lp) for p in lp.pieces
             if isinstance(p, Segment)]
    if not owner:
        return items, closed
    n, m = len(items), len(closed)
    loop_lines = shapely.linestrings([[p.start, p.end] for _, p in owner])
    hit_e, hit_l = shapely.STRtree(loop_lines).query(shapely.points(pts[loose]),
                                                     predicate="dwithin", distance=tol)
    open_lines = [_line(p, tol) for p, _ in items]
    hit_e2, hit_p = shapely.STRtree(open_lines).query(shapely.points(pts[loose]),
                                                      predicate="dwithin", distance=tol)
    own = hit_p == loose[hit_e2] // 2
    hit_e2, hit_p = hit_e2[~own], hit_p[~own]
    anchored = np.zeros(len(loose), bool)
    anchored[hit_e] = True
    anchored[hit_e2] = True
    k, label = _clusters(pts, tol)
    # vertices: pieces [0, n), loops [n, n + m), end clusters [n + m, ...)
    piece_of = np.arange(len(pts)) // 2
    src = [piece_of, piece_of[loose[hit_e]], piece_of[loose[hit_e2]]]
    dst = [n + m + label, n + np.array([owner[j][0] for j in hit_l], int), hit_p]
    size = n + m + k
    i, j = np.concatenate(src), np.concatenate(dst)
    g = coo_matrix((np.ones(len(i)), (i, j)), shape=(size, size))
    _, comp = connected_components(g, directed=False)
    bad = set(comp[piece_of[loose[~anchored]]].tolist())
    take = {c for c in range(m) if comp[n + c] not in bad and (
        comp[n + c] in set(comp[piece_of[loose[hit_e]]].tolist()))}
    if not take:
        return items, closed
    out = list(items)
    for c in sorted(take):
        lp, oid = closed[c]
        out.extend((p, oid) for p in lp.pieces  # type: ignore[misc]
                   if isinstance(p, (Segment, Arc, Curve)))
    return out, [x for c, x in enumerate(closed) if c not in take]


def _valid(lp: Loop) -> bool:
    """A loop that may be opened: a valid outline, or a path there and back
    without area (Inkscape writes straight runs of an outline so). One that
    crosses itself round an area (a logo, a figure of eight) is refused
    whole, and a line ending on it must not turn its lobes into parts."""
    from ._loops import _ring_of

    ring = _ring_of(list(lp.pieces))
    if len(ring) < 3:
        return True
    poly = shapely.polygons(ring)
    return bool(shapely.is_valid(poly)) or bool(
        shapely.area(shapely.make_valid(poly)) <= 1e-9 * lp.length ** 2)


def _clusters(pts: np.ndarray, tol: float) -> tuple[int, np.ndarray]:
    from ._loops import cluster_points

    return cluster_points(pts, tol)


def node_crossings(pieces: list, a: np.ndarray, b: np.ndarray, node_xy: np.ndarray,
                   oids: np.ndarray, tol: float):
    """Straight pieces of branching linework that cross each other are split
    at the crossing, which becomes a node: a grid of full-length common cut
    lines divides the sheet into its parts, as a T does. Returns the pieces,
    their end nodes, the nodes and the entity of each piece."""
    seg = [i for i, p in enumerate(pieces) if isinstance(p, Segment)]
    if len(seg) < 2:
        return pieces, a, b, node_xy, oids
    lines = shapely.linestrings([[pieces[i].start, pieces[i].end] for i in seg])
    u, v = shapely.STRtree(lines).query(lines, predicate="crosses")
    keep = u < v
    u, v = u[keep], v[keep]
    if len(u) == 0:
        return pieces, a, b, node_xy, oids
    x = shapely.intersection(lines[u], lines[v])
    point = shapely.get_type_id(x) == 0
    u, v, x = u[point], v[point], x[point]
    if len(u) == 0:
        return pieces, a, b, node_xy, oids
    xy = shapely.get_coordinates(x)
    k, label = _clusters(xy, tol)
    new_xy = np.zeros((k, 2))
    np.add.at(new_xy, label, xy)
    new_xy /= np.bincount(label, minlength=k)[:, None]
    base = len(node_xy)
    cuts: dict[int, set[int]] = {}
    for s, t, lab in zip(u.tolist(), v.tolist(), label.tolist(), strict=True):
        # a crossing within tol of a piece's own end is where it ends (ends
        # drawn a hair past each other): that node, no new one, no split of it
        near = {i: next((int(nd) for nd in (a[i], b[i])
                         if np.hypot(*(node_xy[nd] - new_xy[lab])) <= tol), None)
                for i in (seg[s], seg[t])}
        at = next((nd for nd in near.values() if nd is not None), base + lab)
        for i, nd in near.items():
            if nd is None:
                cuts.setdefault(i, set()).add(at)
    if not cuts:
        return pieces, a, b, node_xy, oids
    used = sorted({nd for c in cuts.values() for nd in c if nd >= base})
    renum = {nd: base + r for r, nd in enumerate(used)}
    cuts = {i: {renum.get(nd, nd) for nd in c} for i, c in cuts.items()}
    nodes = np.vstack([node_xy, new_xy[[nd - base for nd in used]].reshape(-1, 2)])
    out_p, out_a, out_b, out_o = [], [], [], []
    for i, p in enumerate(pieces):
        if i not in cuts:
            out_p.append(p)
            out_a.append(a[i])
            out_b.append(b[i])
            out_o.append(oids[i])
            continue
        start = nodes[a[i]]
        along = sorted(cuts[i], key=lambda nd: float(np.hypot(*(nodes[nd] - start))))
        chain_nodes = [int(a[i]), *along, int(b[i])]
        for s, t in zip(chain_nodes, chain_nodes[1:], strict=False):
            if np.hypot(*(nodes[t] - nodes[s])) <= 1e-12:
                continue
            out_p.append(Segment(nodes[s], nodes[t]))
            out_a.append(s)
            out_b.append(t)
            out_o.append(oids[i])
    return (out_p, np.array(out_a, int), np.array(out_b, int), nodes,
            np.array(out_o))


def cut_lines(layer: str, items: Items, closed: list[tuple[Loop, int]], tol: float,
              notes: list[str]) -> tuple[Items, list[tuple[Loop, int]]]:
    """Open pieces and closed loops of a layer, overshoots trimmed and loops
    that cut lines end on opened (see above); a warning for the trims."""
    if not items:
        return items, closed
    items, trimmed = trim_overshoots(items, closed, tol)
    if trimmed:
        w, at = max(trimmed, key=lambda t: t[0])
        n = len(trimmed)
        notes.append(f"layer {layer}: {n} line end{'s' if n > 1 else ''} running past the "
                     f"edge {'they cross' if n > 1 else 'it crosses'} by up to {w:.2g} mm "
                     f"trimmed to it (a lead-out; widest at ({at[0]:.1f}, {at[1]:.1f}))")
    return absorb_cut_outlines(items, closed, tol)

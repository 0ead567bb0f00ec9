"""Loops to outlines with holes, and sheet borders told from parts.

Nesting uses an STRtree: a loop inside an outer loop is its hole, a loop
inside a hole is an island (a part of its own). A sheet border is decided
from evidence, not from nesting depth alone: see :func:`border_evidence`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from ..model import Arc
from ._loops import RawLoop

#: A border is a rectangle: its area at least this share of its smallest
#: enclosing rectangle's (a frame with a notch or rounded corners still is).
BORDER_RECTANGLE = 0.97
#: ... around at least this share of the other outlines (near the extents).
BORDER_ENCLOSES = 0.9
#: ... holding at least this many outlines that look like parts.
BORDER_PARTS = 2


@dataclass(frozen=True)
class Outline:
    """An outer loop with its holes (indices into the layer's loop list)."""

    layer: str
    outer: int
    holes: tuple[int, ...]


@dataclass(frozen=True)
class Border:
    """An outer loop read as a sheet border, and the evidence."""

    index: int
    encloses: int  # loops inside it
    others: int  # loops besides it
    parts: int  # of its direct holes, those with holes of their own (not round)
    cut: int  # ... and those that are round holes (bolt holes, counterbores)
    furniture: tuple[int, ...] = ()  # outlines drawn against it (title block cells)


def _classify(order, containers, frames, area):
    """Outer loops and their holes, larger loops first (containers known)."""
    is_outer: dict[int, bool] = {}
    holes: dict[int, list[int]] = {}
    for i in order:
        cs = [c for c in containers.get(i, []) if c not in frames]
        parents = [c for c in cs if is_outer.get(c)
                   and not any(h in cs for h in holes.get(c, []))]
        is_outer[i] = not parents
        for c in parents:
            holes.setdefault(c, []).append(i)
    return is_outer, holes


def border_evidence(i: int, loops: list[RawLoop], polys, holes, is_outer, containers,
                    live: set[int]) -> Border | None:
    """Outer loop ``i`` as a sheet border, or None. A border is a rectangle
    that encloses (nearly) every other outline of the drawing, holds at least
    two outlines with holes of their own (parts; empty cut-outs prove
    nothing: a panel's cut-outs look like holeless parts) and is not itself
    cut: no more of its direct holes are round holes holding nothing but
    circles (bolt holes, counterbores, or washers) than parts. So a front
    panel, a plate with counterbores, a plate with a window holding another
    plate and a part nested in another's cut-out stay parts."""
    poly = polys[i]
    rect = shapely.minimum_rotated_rectangle(poly)
    if rect.area <= 0 or poly.area < BORDER_RECTANGLE * rect.area:
        return None
    inside = sum(1 for k in live if k != i and i in containers.get(k, ()))
    others = len(live) - 1
    if others < BORDER_PARTS or inside < BORDER_ENCLOSES * others:
        return None
    parts = cut = 0
    for h in holes.get(i, []):
        islands = [k for k in live if h in containers.get(k, ()) and is_outer.get(k)]
        if circle_of(loops[h]) is not None and all(
                circle_of(loops[k]) is not None for k in islands):
            cut += 1  # a round hole, maybe with a counterbore: a cut (or a washer)
        elif islands:
            parts += 1  # an outline with holes of its own: a part
    if parts < BORDER_PARTS or cut > parts:
        return None
    return Border(i, inside, others, parts, cut)


def _with_furniture(b: Border, loops, polys, holes, is_outer, containers, live,
                    tol: float) -> Border:
    """The border with the outlines inside it that touch its edge and hold
    nothing (a title block's cells, drawn against the frame): frame, not parts."""
    edge = polys[b.index].exterior
    found = []
    for h in holes.get(b.index, []):
        inner = [k for k in live if h in containers.get(k, ())]
        if not inner and edge.distance(polys[h].exterior) <= tol:
            found.append(h)
    return Border(b.index, b.encloses, b.others, b.parts, b.cut, tuple(found))


def nest(loops: list[RawLoop], polys: np.ndarray, join_tol: float, borders: bool = True
         ) -> tuple[list[Outline], list[int], list[Border]]:
    """Outer loops and their holes among the loops of one layer, the indices
    of duplicate loops dropped, and the sheet borders left out.

    A loop is a hole of every outer loop that contains it, unless it also lies
    inside one of that outer loop's holes (then it is an island: a new outer
    loop). With ``borders``, an outer loop that :func:`border_evidence` shows
    to be a sheet border is left out and the rest classified again.
    """
    n = len(loops)
    if n == 0:
        return [], [], []
    dropped = set(_duplicates(polys, join_tol))
    tree = shapely.STRtree(polys)
    inner, outer_ = tree.query(polys, predicate="within")  # polys[inner] within polys[outer]
    pairs = set(zip(inner.tolist(), outer_.tolist(), strict=True))
    containers: dict[int, list[int]] = {}
    for i, j in pairs:
        if i != j and i not in dropped and j not in dropped and (j, i) not in pairs:
            containers.setdefault(i, []).append(j)
    area = shapely.area(polys)
    frames: dict[int, Border] = {}
    for _ in range(4):
        live = {i for i in range(n) if i not in dropped and i not in frames}
        order = sorted(live, key=lambda i: -area[i])
        is_outer, holes = _classify(order, containers, frames, area)
        if not borders:
            break
        found = [b for i in order if is_outer[i] and not [
            c for c in containers.get(i, []) if c not in frames] and (
            b := border_evidence(i, loops, polys, holes, is_outer, containers, live))]
        if not found:
            break
        for b in found:
            b = _with_furniture(b, loops, polys, holes, is_outer, containers, live,
                                join_tol)
            frames[b.index] = b
            frames.update((k, b) for k in b.furniture)
    outlines = [Outline(loops[i].layer, i, tuple(sorted(holes.get(i, []))))
                for i in order if is_outer[i]]
    return outlines, sorted(dropped), [b for k, b in sorted(frames.items()) if k == b.index]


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

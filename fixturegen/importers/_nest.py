"""Loops to outlines with holes, and sheet borders told from parts.

Nesting uses an STRtree: a loop inside an outer loop is its hole, a loop
inside a hole is an island (a part of its own). A sheet border is decided
from evidence, not from nesting depth alone: see :func:`border_evidence`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fnmatch import fnmatchcase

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
    rule: str = ""  # the evidence that decided, in words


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


@dataclass(frozen=True)
class _Nesting:
    """One round of nesting: what :func:`border_evidence` looks at."""

    loops: list[RawLoop]
    polys: np.ndarray
    holes: dict[int, list[int]]
    is_outer: dict[int, bool]
    containers: dict[int, list[int]]
    live: set[int]
    tol: float

    def inside(self, h: int) -> list[int]:
        return [k for k in self.live if h in self.containers.get(k, ())]

    def islands(self, h: int) -> list[int]:
        return [k for k in self.inside(h) if self.is_outer.get(k)]


def _round_cut(nst: _Nesting, h: int) -> bool:
    """A round hole holding nothing but circles: a bolt hole or counterbore."""
    return circle_of(nst.loops[h]) is not None and all(
        circle_of(nst.loops[k]) is not None for k in nst.islands(h))


def _surround(i: int, nst: _Nesting) -> tuple[int, int] | None:
    """(loops inside, other loops) when outer loop ``i`` is a rectangle round
    nearly every other outline (a frame near the drawing's extents), else None."""
    poly = nst.polys[i]
    rect = shapely.minimum_rotated_rectangle(poly)
    if rect.area <= 0 or poly.area < BORDER_RECTANGLE * rect.area:
        return None
    inside = sum(1 for k in nst.live if k != i and i in nst.containers.get(k, ()))
    others = len(nst.live) - 1
    if others < 1 or inside < BORDER_ENCLOSES * others:
        return None
    return inside, others


def furniture_of(i: int, nst: _Nesting) -> list[int]:
    """Direct holes of ``i`` that touch its edge and hold nothing (a title
    block's cells, drawn against the frame): frame, not parts."""
    edge = nst.polys[i].exterior
    return [h for h in nst.holes.get(i, []) if not nst.inside(h)
            and edge.distance(nst.polys[h].exterior) <= nst.tol]


def _one_part(i: int, held: int, nst: _Nesting) -> str | None:
    """Why a frame holding one outline ``held`` is a border, or None: a part
    drawn alone in a drawing frame is the commonest single-part drawing, and
    without this its outline would be the frame's cut-out."""
    if set(nst.holes.get(i, [])) - {held} - set(furniture_of(i, nst)):
        return None  # other cut-outs, not against the edge: a panel, not a frame
    isl = nst.islands(held)
    if isl and all(not nst.inside(k) for k in isl) and any(
            circle_of(nst.loops[k]) is not None for k in isl):
        return f"the one outline it holds has {len(isl)} holes of its own"
    if furniture_of(i, nst):
        return "a title block is drawn against it"
    layer = nst.loops[i].layer
    if not any(nst.loops[k].layer == layer for k in nst.live if k != i):
        return f"it is alone on layer {layer}"
    return None


def border_evidence(i: int, nst: _Nesting) -> Border | None:
    """Outer loop ``i`` as a sheet border, or None. A border is a rectangle
    that encloses (nearly) every other outline of the drawing, holds at least
    two outlines with holes of their own (parts; empty cut-outs prove
    nothing: a panel's cut-outs look like holeless parts) and is not itself
    cut: no more of its direct holes are round holes holding nothing but
    circles (bolt holes, counterbores, or washers) than parts. One held part
    is enough when the rectangle has no round hole at all and either that
    part has holes of its own, a title block is drawn against the frame, or
    the frame is alone on its layer (:func:`_one_part`). So a front panel, a
    plate with counterbores, a plate with a window holding another plate and
    a part nested in another's cut-out stay parts."""
    around = _surround(i, nst)
    if around is None or around[1] < 1:
        return None
    parts = cut = 0
    held = []
    for h in nst.holes.get(i, []):
        if _round_cut(nst, h):
            cut += 1  # a round hole, maybe with a counterbore: a cut (or a washer)
        elif nst.islands(h):
            parts += 1  # an outline with holes of its own: a part
            held.append(h)
    if parts >= BORDER_PARTS and cut <= parts and around[1] >= BORDER_PARTS:
        return Border(i, *around, parts, cut,
                      rule=f"it holds {parts} outlines with holes of their own and {cut} "
                           "round holes")
    if parts != 1 or cut:
        return None
    rule = _one_part(i, held[0], nst)
    return None if rule is None else Border(i, *around, parts, cut, rule=rule)


def _forced(nst: _Nesting, order: list[int], mode: str) -> list[Border]:
    """Borders the user names: ``outer`` (the rectangles round nearly every
    other outline, evidence or not) or a layer pattern (every loop on those
    layers; loops inside another such loop go with it)."""
    if mode == "outer":
        return [Border(i, *a, 0, 0, rule="borders: outer names it") for i in order
                if nst.is_outer[i] and (a := _surround(i, nst))]
    pat = mode.upper()
    named = [i for i in order if fnmatchcase(nst.loops[i].layer.upper(), pat)]
    out = []
    for i in named:
        if any(c in named for c in nst.containers.get(i, ())):
            continue
        inside = [k for k in nst.live if k != i and i in nst.containers.get(k, ())]
        out.append(Border(i, len(inside), len(nst.live) - 1, 0, 0,
                          tuple(k for k in named if k in inside),
                          rule=f"its layer {nst.loops[i].layer} matches borders: {mode!r}"))
    return out


def _doubts(nst: _Nesting, order: list[int]) -> list[tuple[int, int]]:
    """(outline, cut-outs) for rectangles round every other outline that stay
    parts for want of evidence (no round hole; two or more cut-outs, or one
    that holds something): a panel with cut-outs and a sheet border round holeless parts
    look the same, so the user hears of it."""
    out = []
    for i in order:
        if not nst.is_outer[i] or any(c in nst.live for c in nst.containers.get(i, ())):
            continue
        cuts = [h for h in nst.holes.get(i, []) if not _round_cut(nst, h)]
        if len(cuts) < len(nst.holes.get(i, [])):
            continue  # drilled: a plate, never a border of one part
        if (len(cuts) >= BORDER_PARTS or any(nst.inside(h) for h in cuts)) and (
                a := _surround(i, nst)) and a[0] == a[1]:
            out.append((i, len(cuts)))
    return out


def nest(loops: list[RawLoop], polys: np.ndarray, join_tol: float, borders: str = "auto"
         ) -> tuple[list[Outline], list[int], list[Border], list[tuple[int, int]]]:
    """Outer loops and their holes among the loops of one layer, the indices
    of duplicate loops dropped, the sheet borders left out and the outlines
    that may be borders (:func:`_doubts`, with ``auto``).

    A loop is a hole of every outer loop that contains it, unless it also lies
    inside one of that outer loop's holes (then it is an island: a new outer
    loop). With ``borders`` ``auto``, an outer loop that :func:`border_evidence`
    shows to be a sheet border is left out and the rest classified again;
    ``outer`` or a layer pattern names borders first (:func:`_forced`);
    ``none`` finds none.
    """
    n = len(loops)
    if n == 0:
        return [], [], [], []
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
    doubts: list[tuple[int, int]] = []
    for rnd in range(4):
        live = {i for i in range(n) if i not in dropped and i not in frames}
        order = sorted(live, key=lambda i: -area[i])
        is_outer, holes = _classify(order, containers, frames, area)
        nst = _Nesting(loops, polys, holes, is_outer, containers, live, join_tol)
        if borders == "none" or (rnd and borders != "auto"):
            break
        if borders != "auto":
            found = _forced(nst, order, borders)
        else:
            found = [b for i in order if is_outer[i] and not [
                c for c in containers.get(i, []) if c not in frames] and (
                b := border_evidence(i, nst))]
        if not found:
            doubts = _doubts(nst, order) if borders == "auto" else []
            break
        for b in found:
            if not b.furniture:
                b = replace(b, furniture=tuple(furniture_of(b.index, nst)))
            frames[b.index] = b
            frames.update((k, b) for k in b.furniture)
    outlines = [Outline(loops[i].layer, i, tuple(sorted(holes.get(i, []))))
                for i in order if is_outer[i]]
    return (outlines, sorted(dropped),
            [b for k, b in sorted(frames.items()) if k == b.index], doubts)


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

"""Outlines of a sheet that are not parts: specks below ``min_part_area`` and
vector text (the glyphs of a label or licence text on the parts' layer).

Text is told by its layout, not its shapes: glyphs are small outlines of one
height standing side by side in a row, a handful or more of them, each close
to the next. A part of a sheet seldom has several neighbours of its own
height at less than its height's distance in one line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

#: Glyphs in a row: at least this many for a word or a line of text ...
MIN_GLYPHS = 4
#: ... or this many (a short label) when each is under SHORT_SHARE of the
#: median material area of the outlines that are no glyph candidates (three
#: small parts side by side are seldom that much smaller than the rest).
MIN_SHORT = 3
SHORT_SHARE = 0.1
#: A row whose centres are within this angle of the x axis is found as
#: drawn; other clusters are turned onto their own direction first.
LEVEL_DEG = 5.0
#: A glyph is small: its bounding box's diagonal at most this share of the
#: largest outline's.
GLYPH_SHARE = 0.15


@dataclass(frozen=True)
class LeftOut:
    """Outlines that are not parts, by index, and why (one line per reason)."""

    small: tuple[int, ...]
    text: tuple[int, ...]
    notes: tuple[str, ...]


def _at(b) -> str:
    return f"({b[0]:.1f}, {b[1]:.1f})"


def text_rows(boxes: np.ndarray, areas: np.ndarray, small: np.ndarray | None = None
              ) -> np.ndarray:
    """Indices of the boxes ``(N, 4)`` (xmin, ymin, xmax, ymax) that stand in
    rows of text: neighbours of about the same height (within a factor 2),
    bottoms or middles level (within 0.35 of the height), at most 1.2 heights
    apart; a connected row of MIN_GLYPHS or more that is at least three
    heights long and of varied shapes (``areas``): a row of copies of one
    small part, as a nested layout has them, is parts, not text. A row of
    MIN_SHORT whose boxes are all ``small`` (a mask) is a label when it is
    1.5 heights long and of two shapes or more."""
    n = len(boxes)
    if n < MIN_SHORT:
        return np.empty(0, int)
    h = np.maximum(boxes[:, 3] - boxes[:, 1], 1e-12)
    cx = 0.5 * (boxes[:, 0] + boxes[:, 2])
    cy = 0.5 * (boxes[:, 1] + boxes[:, 3])
    reach = 2.5 * float(np.median(h)) + float(np.max(boxes[:, 2] - boxes[:, 0]))
    pairs = cKDTree(np.column_stack([cx, cy])).query_pairs(reach, output_type="ndarray")
    if len(pairs) == 0:
        return np.empty(0, int)
    i, j = pairs[:, 0], pairs[:, 1]
    hm = np.maximum(h[i], h[j])
    similar = np.minimum(h[i], h[j]) >= 0.5 * hm
    level = (np.abs(boxes[i, 1] - boxes[j, 1]) <= 0.35 * hm) | (np.abs(cy[i] - cy[j])
                                                                <= 0.35 * hm)
    gap = np.maximum(boxes[i, 0], boxes[j, 0]) - np.minimum(boxes[i, 2], boxes[j, 2])
    ok = similar & level & (gap <= 1.2 * hm)
    i, j = i[ok], j[ok]
    g = coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n))
    k, label = connected_components(g, directed=False)
    out = []
    for c in range(k):
        sel = np.nonzero(label == c)[0]
        short = len(sel) < MIN_GLYPHS
        if short and (len(sel) < MIN_SHORT or small is None or not small[sel].all()):
            continue
        width = boxes[sel, 2].max() - boxes[sel, 0].min()
        shape = np.column_stack([np.log(np.maximum(areas[sel], 1e-300)),
                                 np.log(np.maximum(boxes[sel, 2] - boxes[sel, 0], 1e-300))])
        kinds = len(np.unique(np.round(shape / 0.05), axis=0))
        long, varied = (1.5, 2) if short else (3, max(3, 0.3 * len(sel)))
        if width >= long * float(np.median(h[sel])) and kinds >= varied:
            out.extend(sel.tolist())
    return np.array(sorted(out), int)


def turned_rows(shells: np.ndarray, areas: np.ndarray, small: np.ndarray | None
                ) -> np.ndarray:
    """:func:`text_rows` along each cluster's own direction (vertical text,
    a label at an angle): outlines of about one size whose boxes are within
    1.2 sizes of each other form a cluster; one that does not run along x
    (LEVEL_DEG) is turned onto the principal axis of its box centres and its
    rows found there."""
    n = len(shells)
    if n < MIN_SHORT:
        return np.empty(0, int)
    b = shapely.bounds(shells)
    size = np.maximum(np.maximum(b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]), 1e-12)
    cen = 0.5 * (b[:, :2] + b[:, 2:])
    pairs = cKDTree(cen).query_pairs(2.5 * float(np.median(size)) + float(size.max()),
                                     output_type="ndarray")
    if len(pairs) == 0:
        return np.empty(0, int)
    i, j = pairs[:, 0], pairs[:, 1]
    gap = np.hypot(*np.maximum(0, np.maximum(b[i, :2] - b[j, 2:], b[j, :2] - b[i, 2:])).T)
    sm = np.maximum(size[i], size[j])
    ok = (np.minimum(size[i], size[j]) >= 0.5 * sm) & (gap <= 1.2 * sm)
    k, label = connected_components(coo_matrix((np.ones(ok.sum()), (i[ok], j[ok])),
                                               shape=(n, n)), directed=False)
    out: list[int] = []
    for c in range(k):
        sel = np.nonzero(label == c)[0]
        if len(sel) < MIN_SHORT:
            continue
        d = cen[sel] - cen[sel].mean(axis=0)
        w, v = np.linalg.eigh(d.T @ d)
        ang = math.degrees(math.atan2(v[1, -1], v[0, -1]))
        if min(abs(ang) % 180, 180 - abs(ang) % 180) <= LEVEL_DEG:
            continue  # along x: text_rows finds it as drawn
        turned = [shapely.affinity.rotate(g, -ang, origin=(0, 0)) for g in shells[sel]]
        rows = text_rows(shapely.bounds(np.array(turned, dtype=object)), areas[sel],
                         None if small is None else small[sel])
        out.extend(sel[rows].tolist())
    return np.array(sorted(out), int)


def _punctuation(boxes: np.ndarray, cand: np.ndarray, text: np.ndarray) -> np.ndarray:
    """Text rows plus the small outlines beside them that the row rule misses
    (commas, dots, dashes, a glyph's detached accent): no taller than the
    glyph next to them and within its height of it."""
    text = np.asarray(text, int)
    if len(text) == 0:
        return text
    for _ in range(3):
        rest = np.setdiff1d(cand, text)
        if len(rest) == 0:
            break
        tb = boxes[text]
        th = tb[:, 3] - tb[:, 1]
        rb = boxes[rest]
        # box-to-box distance (0 when they overlap), each rest box to each glyph
        dx = np.maximum(0, np.maximum(rb[:, None, 0] - tb[None, :, 2], tb[None, :, 0]
                                      - rb[:, None, 2]))
        dy = np.maximum(0, np.maximum(rb[:, None, 1] - tb[None, :, 3], tb[None, :, 1]
                                      - rb[:, None, 3]))
        near = (np.hypot(dx, dy) <= th[None, :]) & (
            (rb[:, 3] - rb[:, 1])[:, None] <= 1.3 * th[None, :]) & (
            (rb[:, 2] - rb[:, 0])[:, None] <= 2.0 * th[None, :])
        add = rest[near.any(axis=1)]
        if len(add) == 0:
            break
        text = np.union1d(text, add)
    return text


def left_out(shells: list, areas: np.ndarray, min_area: float, text_rule: bool,
             keep: set[int] | None = None) -> LeftOut:
    """Which outlines (outer polygons ``shells``, material ``areas`` mm2) are
    no parts: smaller than ``min_area``, or glyphs of text (with ``text_rule``).
    ``keep`` are outlines never left out (a link that a hinge joins)."""
    keep = keep or set()
    n = len(shells)
    small = [i for i in range(n) if areas[i] < min_area and i not in keep]
    text: list[int] = []
    notes = []
    if small:
        b = shapely.bounds(shells[small[0]])
        notes.append(f"{len(small)} outline{'s' if len(small) > 1 else ''} of less than "
                     f"min_part_area ({min_area:g} mm2) material left out, first at "
                     f"{_at(b)}")
    if text_rule and n >= MIN_SHORT:
        arr = np.array(shells, dtype=object)
        boxes = shapely.bounds(arr)
        diag = np.hypot(boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1])
        pool = np.nonzero(diag <= GLYPH_SHARE * diag.max())[0]
        cand = np.array([i for i in pool if i not in keep and i not in set(small)], int)
        rest = np.setdiff1d(np.arange(n), pool)
        tiny = (areas[cand] < SHORT_SHARE * float(np.median(areas[rest]))) if len(
            rest) else None
        if len(cand):
            outer = shapely.area(arr)
            rows = np.union1d(cand[text_rows(boxes[cand], outer[cand], tiny)],
                              cand[turned_rows(arr[cand], outer[cand], tiny)])
            text = _punctuation(boxes, cand, rows).tolist()
        if text:
            notes.append(f"{len(text)} outlines read as text, not parts (small outlines of "
                         f"one height in rows; text_rule: false reads them), first at "
                         f"{_at(boxes[text[0]])}")
    return LeftOut(tuple(small), tuple(text), tuple(notes))

"""One walk of a result into plain geometry that every drawing backend shares.

:func:`scene` turns a :class:`~fixturegen.result.Result` into a :class:`Scene`:
link rings, hinges, keep-outs, and per locator the contact, pin, normal and
tolerance stretch, all in millimetres. The DXF and PDF backends only map those
points into their own frame (drawing units, paper points) and pick pens, so the
fixture drawn in the CAD file and in the report cannot disagree.

Also here: the standard drawing scales, arrow and tick shapes, keep-out hatch
lines, and a greedy label placer; each works in whatever frame it is given.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon, box

from ..result import Result

__all__ = ["LinkRings", "LocatorMarks", "Scene", "scene", "standard_scale", "scale_label",
           "arrow", "ticks", "hatch", "leader", "place_labels", "Fact", "facts",
           "report_date", "Point"]

Point = tuple[float, float]

#: Paper scales a shop drawing may use, largest first (paper mm per part mm).
STANDARD_SCALES = (10.0, 5.0, 2.0, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)


@dataclass(frozen=True)
class LinkRings:
    """A link's outline as closed rings ``(N, 2)`` (first vertex not repeated)."""

    index: int
    name: str
    outer: np.ndarray
    holes: tuple[np.ndarray, ...]


@dataclass(frozen=True)
class LocatorMarks:
    """What is drawn for one locator, in mm.

    ``normal`` points into the material; ``tolerance`` is the outline stretch
    ``(N, 2)`` the contact may move along (None when not computed).
    """

    id: str
    link: int
    point: np.ndarray
    normal: np.ndarray
    pin_center: np.ndarray
    pin_radius: float
    tolerance: np.ndarray | None


@dataclass(frozen=True)
class Scene:
    """The part and its fixture as geometry, millimetres."""

    links: tuple[LinkRings, ...]
    hinges: np.ndarray
    keepouts: tuple[np.ndarray, ...]
    locators: tuple[LocatorMarks, ...]
    reference: np.ndarray

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of outlines and pins."""
        pts = [lk.outer for lk in self.links] + list(self.keepouts)
        pts += [np.array([lc.pin_center - lc.pin_radius, lc.pin_center + lc.pin_radius])
                for lc in self.locators]
        allp = np.concatenate(pts)
        return (float(allp[:, 0].min()), float(allp[:, 1].min()),
                float(allp[:, 0].max()), float(allp[:, 1].max()))

    @property
    def size(self) -> float:
        """Diagonal of :attr:`bounds`: the length that sizes arrows and text."""
        x0, y0, x1, y1 = self.bounds
        return float(math.hypot(x1 - x0, y1 - y0)) or 1.0

    def polygons(self) -> list[Polygon]:
        """Link material as shapely polygons (obstacles for labels)."""
        return [Polygon(lk.outer, list(lk.holes)) for lk in self.links]


def _tolerance_path(loop, s: float, minus: float, plus: float, step: float) -> np.ndarray:
    """Points along ``loop`` from ``s - minus`` to ``s + plus``, corners kept."""
    a, b = s - minus, s + plus
    n = int(min(400, max(2, math.ceil((b - a) / step) + 1)))
    ss = np.linspace(a, b, n)
    length = loop.length
    joints = [o + k * length for o in loop.offsets[:-1] for k in (-1, 0, 1)]
    ss = np.unique(np.concatenate([ss, [j for j in joints if a < j < b]]))
    return loop.evaluate(ss)[0]


def scene(result: Result, chord: float = 2e-4) -> Scene:
    """Walk the result once: outlines, hinges, keep-outs and locator marks (mm).

    chord: the drawing's chord error relative to each outline's length; a
    thumbnail can take 10x coarser outlines than a sheet drawn to scale.
    """
    part = result.part
    links = tuple(
        LinkRings(i + 1, lk.name, _ring(lk.outer, lk, chord),
                  tuple(_ring(h, lk, chord) for h in lk.holes))
        for i, lk in enumerate(part.links))
    keepouts = tuple(np.asarray(k.exterior.coords)[:-1] for k in part.keepouts) + tuple(
        np.asarray(k, float) for k in result.options.keepouts)
    step = part.size / 500.0
    marks = []
    for lc in result.locators:
        p, n = np.asarray(lc.point, float), np.asarray(lc.normal, float)
        r = 0.5 * result.pin_diameter(lc)
        centre = np.asarray(lc.pin_center, float) if lc.pin_center is not None else p - r * n
        tol = None
        if lc.tolerance_mm is not None:
            loop = part.links[lc.link - 1].loops[lc.loop]
            tol = _tolerance_path(loop, lc.s, lc.tolerance_mm[0], lc.tolerance_mm[1], step)
        marks.append(LocatorMarks(lc.id, lc.link, p, n, centre, r, tol))
    return Scene(links, part.hinge_points, keepouts, tuple(marks),
                 np.asarray(result.reference_point, float))


def _ring(loop, link, chord: float) -> np.ndarray:
    """A loop flattened for drawing: invisible chord error on paper, and finely
    sampled curves thinned to that error too (shapely ``simplify``)."""
    tol = max(link.flatten_tol, link.outer.length * chord)
    ring = loop.flatten(tol)
    if len(ring) > 64:
        thin = shapely.simplify(shapely.LinearRing(ring), tol, preserve_topology=False)
        coords = np.asarray(thin.coords)[:-1]
        if len(coords) >= 3:
            ring = coords
    return ring


def standard_scale(extent: tuple[float, float], room: tuple[float, float]) -> float:
    """The largest standard scale at which ``extent`` (mm) fits ``room`` (paper mm)."""
    w, h = max(extent[0], 1e-9), max(extent[1], 1e-9)
    for s in STANDARD_SCALES:
        if w * s <= room[0] and h * s <= room[1]:
            return s
    return min(room[0] / w, room[1] / h)  # beyond 1:100: exact fit, said as 1:N


def scale_label(s: float) -> str:
    """``2.0 -> "2:1"``, ``0.5 -> "1:2"``."""
    if s >= 1:
        return f"{s:g}:1"
    return f"1:{1 / s:.3g}"


def arrow(tail: np.ndarray, direction: np.ndarray, length: float,
          head: float) -> tuple[np.ndarray, np.ndarray]:
    """Shaft ``(2, 2)`` from ``tail`` along ``direction`` and head triangle ``(3, 2)``."""
    d = np.asarray(direction, float) / (np.linalg.norm(direction) or 1.0)
    tip = tail + length * d
    side = np.array([-d[1], d[0]]) * head * 0.35
    base = tip - head * d
    return np.array([tail, base]), np.array([tip, base + side, base - side])


def ticks(marks: LocatorMarks, half: float) -> list[np.ndarray]:
    """Short strokes across the outline at both ends of the tolerance stretch."""
    if marks.tolerance is None:
        return []
    out = []
    for end in (marks.tolerance[0], marks.tolerance[-1]):
        out.append(np.array([end - half * marks.normal, end + half * marks.normal]))
    return out


def hatch(ring: np.ndarray, spacing: float) -> list[np.ndarray]:
    """45-degree hatch segments ``(2, 2)`` clipped to the polygon ``ring``."""
    poly = Polygon(ring)
    if poly.is_empty or poly.area <= 0:
        return []
    x0, y0, x1, y1 = poly.bounds
    span = (x1 - x0) + (y1 - y0)
    lines = [LineString([(x0 + t, y0), (x0 + t - span, y0 + span)])
             for t in np.arange(spacing / 2, 2 * span, spacing)]
    cut = poly.intersection(MultiLineString(lines))
    parts = getattr(cut, "geoms", [cut])
    return [np.asarray(g.coords) for g in parts if isinstance(g, LineString) and not g.is_empty]


def leader(pin: np.ndarray, radius: float, centre: np.ndarray,
           size: Point) -> tuple[np.ndarray, np.ndarray]:
    """The segment from a pin's edge to the edge of its label box (a leader line)."""
    d = np.asarray(centre, float) - pin
    dist = float(np.linalg.norm(d)) or 1.0
    u = d / dist
    # where the ray from the centre back to the pin leaves the box
    t = min(size[0] / 2 / max(abs(u[0]), 1e-12), size[1] / 2 / max(abs(u[1]), 1e-12))
    return pin + u * radius, centre - u * min(t, dist)


def place_labels(anchors: Sequence[np.ndarray], outward: Sequence[np.ndarray],
                 sizes: Sequence[Point], gap: float,
                 obstacles: Sequence[Polygon] = (),
                 keep: Callable[[Polygon], bool] | None = None) -> list[np.ndarray]:
    """Centres for label boxes ``sizes[i] = (w, h)`` near ``anchors[i]``.

    Each label starts just beyond its anchor along ``outward[i]`` (away from the
    part) and, when it would cover an earlier label or an obstacle, moves
    further out and swings up to 75 degrees either side; the candidate with the
    fewest collisions, then the shortest distance, wins. Greedy and
    deterministic, which is enough for the handful of locators a chain needs.
    """
    placed: list[Polygon] = []
    tree = shapely.STRtree(list(obstacles)) if obstacles else None
    out: list[np.ndarray] = []
    for a, d, (w, h) in zip(anchors, outward, sizes, strict=True):
        d = np.asarray(d, float) / (np.linalg.norm(d) or 1.0)
        best: tuple[float, float, np.ndarray] | None = None
        for ring in range(6):
            dist = gap + ring * 0.6 * max(w, h)
            for swing in (0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75):
                c, s = math.cos(math.radians(swing)), math.sin(math.radians(swing))
                v = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])
                # the box's half extent along v, so its near edge sits at dist
                reach = 0.5 * (abs(v[0]) * w + abs(v[1]) * h)
                centre = np.asarray(a, float) + v * (dist + reach)
                rect = box(centre[0] - w / 2, centre[1] - h / 2, centre[0] + w / 2,
                           centre[1] + h / 2)
                hits = 3.0 * sum(rect.intersects(p) for p in placed)
                if tree is not None:
                    hits += len(tree.query(rect, predicate="intersects"))
                if keep is not None and not keep(rect):
                    hits += 2.0
                cost = (hits, dist + abs(swing) * 0.01 * w)
                if best is None or cost < best[:2]:
                    best = (cost[0], cost[1], centre)
            if best is not None and best[0] == 0:
                break
        assert best is not None
        out.append(best[2])
        cx, cy = best[2]
        placed.append(box(cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2))
    return out


@dataclass(frozen=True)
class Fact:
    """One line of the title block / metrics box: ``key`` for selection."""

    key: str
    label: str
    value: str


def report_date() -> str:
    """Today (UTC), or the day of ``SOURCE_DATE_EPOCH`` for reproducible files."""
    import datetime as dt
    import os
    import time

    stamp = int(os.environ.get("SOURCE_DATE_EPOCH", time.time()))
    return dt.datetime.fromtimestamp(stamp, dt.UTC).date().isoformat()


def facts(result: Result, version: str) -> list[Fact]:
    """What the result says, from its ``result.json`` values: lengths to 3
    decimals (mm), Q1 and the other qualities to 4 significant digits.

    Force closure is re-checked here with Qhull on the reported locators, not
    taken from the search, so the report vouches for the file it describes.
    """
    from ..mechanics import FC_EPS, hull_quality

    doc = result.to_json()
    q = doc["quality"]
    s = doc["search"]
    part = result.part
    q_hull, _ = hull_quality(result.wrenches())
    fc = "yes" if q_hull > FC_EPS else "NO"
    ratio = f"{result.ratio:.3f}" if math.isfinite(result.ratio) else "inf"
    out = [
        Fact("part", "part", str(doc["source"])),
        Fact("links", "links / hinges / locators",
             f"{part.n} / {len(part.hinges)} / {len(result.locators)}"),
        Fact("fc", "force closure",
             f"{fc} (recomputed with Qhull from the locators: Q1 = {q_hull:.4g})"),
        Fact("quality", "Q1 initial -> final",
             f"{q['initial']:.4g} -> {q['final']:.4g} (x {ratio})"),
        Fact("qinf", "Qinf", f"{q['qinf']:.4g}"),
        Fact("worst", "worst perturbation direction",
             "(" + ", ".join(f"{v:.4g}" for v in q["worst_direction"]) + ")"),
        Fact("force", "largest locator force per unit load", f"{q['max_force_unit_load']:.3f}"),
    ]
    if "load_check" in doc:
        lc = doc["load_check"]
        kind = "worst-case unit load" if lc["worst_case"] else "configured load"
        out.append(Fact("load", "load check", f"max {lc['max_force']:.3f} N at {lc['max_locator']} "
                                              f"({kind})"))
    over = set(doc.get("overrides", ()))
    rp, ts = doc["reference_point"], doc["torque_scale"]
    out += [
        Fact("search", "search", f"{s['strategy']}, seed {s['seed']}, {s['iterations']} "
                                 f"iterations, {s['seconds']} s, {s['candidates']} candidates"),
        Fact("frame", "reference point / torque scale",
             f"({rp[0]:.3f}, {rp[1]:.3f}){' (set)' if 'reference_point' in over else ''}"
             f" / {ts:.3f} mm"
             f"{' (set)' if 'torque_scale' in over else ''}"),
    ]
    if result.tolerance_alpha is not None:
        out.append(Fact("alpha", "tolerances keep", f"Q1 >= {result.tolerance_alpha} x final"))
    out += [Fact("date", "date", report_date()),
            Fact("version", "fixturegen", version or "unknown")]
    return out

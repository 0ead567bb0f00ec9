"""Parts built in code: named test parts and a generator of random chains.

Public so that users can test their own pipelines the way fixturegen tests
itself; used by the test suite and the benchmarks.
"""

from __future__ import annotations

import math

import numpy as np

from .model import Arc, Hinge, Link, Loop, Part, Segment

__all__ = ["polygon_loop", "circle_loop", "rounded_bar", "bar_chain", "disc_on_hinge",
           "random_chain", "plate_with_hole"]


def polygon_loop(points) -> Loop:
    """A closed loop of straight segments through ``points``."""
    pts = np.asarray(points, float)
    return Loop(tuple(Segment(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))))


def circle_loop(center, radius: float) -> Loop:
    """A full circle as two half arcs."""
    return Loop((Arc(center, radius, 0.0, math.pi), Arc(center, radius, math.pi, math.pi)))


def rounded_bar(a, b, radius: float, hole_radius: float = 0.0, holes_at=()) -> tuple[Loop, tuple]:
    """A slot-shaped bar from ``a`` to ``b`` with round ends of ``radius`` and
    optional round holes at ``holes_at``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    ang = math.atan2(d[1], d[0])
    nrm = np.array([-math.sin(ang), math.cos(ang)]) * radius
    outer = Loop((
        Segment(a - nrm, b - nrm),
        Arc(b, radius, ang - math.pi / 2, math.pi),
        Segment(b + nrm, a + nrm),
        Arc(a, radius, ang + math.pi / 2, math.pi),
    ))
    holes = tuple(circle_loop(h, hole_radius) for h in holes_at) if hole_radius > 0 else ()
    return outer, holes


def bar_chain(n: int, length: float = 60.0, width: float = 16.0, bend: float = 25.0,
              pin: float = 3.0) -> Part:
    """n rounded bars joined end to end, each turned by ``bend`` degrees."""
    pts = [np.zeros(2)]
    ang = 0.0
    for i in range(n):
        ang += math.radians(bend if i % 2 == 0 else -0.6 * bend)
        pts.append(pts[-1] + length * np.array([math.cos(ang), math.sin(ang)]))
    links = []
    for i in range(n):
        holes_at = [pts[j] for j in (i, i + 1) if 0 < j < n]
        outer, holes = rounded_bar(pts[i], pts[i + 1], width / 2, pin, holes_at)
        links.append(Link(f"LINK-{i + 1}", outer, holes))
    hinges = tuple(Hinge(pts[j], (j - 1, j)) for j in range(1, n))
    return Part(tuple(links), hinges, name=f"chain{n}")


def plate_with_hole() -> Part:
    """An L-shaped plate with a round hole: a single rigid part."""
    outer = polygon_loop([(0, 0), (80, 0), (80, 30), (30, 30), (30, 60), (0, 60)])
    return Part((Link("LINK-PLATE", outer, (circle_loop((15, 15), 5.0),)),), name="plate")


def disc_on_hinge() -> Part:
    """A bar with a disc link centred on its only hinge: every contact on the
    disc has zero moment about the hinge, so no grasp can be force closure."""
    bar, holes = rounded_bar((0, 0), (60, 0), 8.0)
    disc = circle_loop((60, 0), 20.0)
    return Part((Link("LINK-BAR", bar), Link("LINK-DISC", disc)),
                (Hinge(np.array((60.0, 0.0)), (0, 1)),), name="disc_on_hinge")


def random_chain(n: int, rng: np.random.Generator, scale: float = 100.0) -> Part:
    """A random serial chain of star-shaped polygon links (with an arc edge)
    whose consecutive links overlap at their hinge."""
    links, hinges = [], []
    centre = np.zeros(2)
    heading = rng.uniform(0, 2 * math.pi)
    size = scale / (n + 1)
    for i in range(n):
        count = int(rng.integers(5, 9))
        angles = np.sort(rng.uniform(0, 2 * math.pi, count))
        radii = size * rng.uniform(0.55, 1.0, count)
        pts = centre + np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
        # replace the first edge by an outward arc through its endpoints
        p, q = pts[0], pts[1]
        d = q - p
        chord = float(np.hypot(*d))
        outward = np.array([d[1], -d[0]]) / chord  # right of p->q on a CCW outline
        sag = 0.15 * chord
        r = (chord ** 2 / 4 + sag ** 2) / (2 * sag)
        c_arc = (p + q) / 2 - outward * (r - sag)
        a0 = math.atan2(p[1] - c_arc[1], p[0] - c_arc[0])
        a1 = math.atan2(q[1] - c_arc[1], q[0] - c_arc[0])
        sweep = (a1 - a0) % (2 * math.pi)
        pieces = [Arc(c_arc, r, a0, sweep)] + [Segment(pts[j], pts[(j + 1) % count])
                                                for j in range(1, count)]
        links.append(Link(f"LINK-{i + 1}", Loop(tuple(pieces))))
        if i < n - 1:
            step = size * rng.uniform(0.9, 1.3)
            heading += rng.uniform(-0.8, 0.8)
            hinge = centre + 0.5 * step * np.array([math.cos(heading), math.sin(heading)])
            hinges.append(hinge)
            centre = centre + step * np.array([math.cos(heading), math.sin(heading)])
    return Part(tuple(links), tuple(Hinge(_on_links(h, links[i], links[i + 1]), (i, i + 1))
                                    for i, h in enumerate(hinges)), name=f"random{n}")


def _on_links(point: np.ndarray, a: Link, b: Link) -> np.ndarray:
    """``point`` if it lies on one of the two links (as a pin must), else a
    point of their overlap (or of the first link's outline nearest the second):
    a random link's outline can leave a gap of angles where the hinge
    direction points."""
    from shapely import Point
    from shapely.ops import nearest_points

    pa, pb = a.polygon, b.polygon
    pin = Point(point)
    if pa.covers(pin) or pb.covers(pin):
        return point
    overlap = pa.intersection(pb)
    if not overlap.is_empty and overlap.area > 0:
        q = overlap.representative_point()
    else:
        q = nearest_points(pa, pb)[0]
    return np.array([q.x, q.y])

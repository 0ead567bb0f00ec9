"""Where labels go on the plate drawing: never over a hole, a dimension or
another label.

Every text is a box measured with a real font (DejaVu Sans through ezdxf,
wider than the usual CAD fonts) and grown by a little air; a label is tried
at rings of positions round its hole (nearest first, eight directions) and
takes the first one inside its region that touches nothing taken so far. The
tests measure the written TEXT entities the same way and check no two boxes
meet.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from shapely.geometry import LineString, Point, box
from shapely.geometry.base import BaseGeometry

__all__ = ["text_width", "text_box", "Space"]

AIR = 0.15  # share of the text height kept free round a text


@cache
def _font(height: float):
    from ezdxf.fonts import fonts

    return fonts.make_font("DejaVuSans.ttf", height)


@cache
def text_width(text: str, height: float) -> float:
    """Width (mm) of ``text`` at cap height ``height``: DejaVu Sans and 10 % more
    (CAD fonts such as LibreCAD's run up to a few per cent wider on long lines)."""
    return max(1.1 * float(_font(round(height, 3)).text_width(text)), 0.6 * height * len(text))


def text_box(text: str, x: float, y: float, height: float, align: str = "LEFT"):
    """The box of a TEXT inserted at (x, y) with ``align`` (LEFT, RIGHT, MIDDLE_CENTER,
    CENTER): from the descenders to above the caps, with air."""
    w = text_width(text, height)
    if align in ("MIDDLE_CENTER", "CENTER"):
        x0 = x - w / 2
    elif align == "RIGHT":
        x0 = x - w
    else:
        x0 = x
    y0 = y - height / 2 if align == "MIDDLE_CENTER" else y
    a = AIR * height
    return box(x0 - a, y0 - 0.3 * height - a, x0 + w + a, y0 + 1.1 * height + a)


class Space:
    """What is taken on the sheet (shapely geometries) and where a block may go."""

    def __init__(self) -> None:
        self.taken: list[BaseGeometry] = []
        self.soft: list[BaseGeometry] = []  # reference lines a label avoids when it can
        self._bounds: dict[int, tuple[int, np.ndarray]] = {}

    def _near(self, geoms: list[BaseGeometry], bounds) -> list[BaseGeometry]:
        """The geometries whose bounding boxes meet ``bounds`` (a numpy pre-filter)."""
        key = id(geoms)
        n, arr = self._bounds.get(key, (-1, np.zeros((0, 4))))
        if n != len(geoms):
            arr = np.array([g.bounds for g in geoms]).reshape(-1, 4)
            self._bounds[key] = (len(geoms), arr)
        x0, y0, x1, y1 = bounds
        hit = (arr[:, 0] <= x1) & (arr[:, 2] >= x0) & (arr[:, 1] <= y1) & (arr[:, 3] >= y0)
        return [geoms[i] for i in np.flatnonzero(hit)]

    def take(self, geom: BaseGeometry) -> None:
        self.taken.append(geom)

    def take_circle(self, centre, radius: float) -> None:
        self.taken.append(Point(centre).buffer(radius, quad_segs=16))

    def take_line(self, a, b, width: float = 0.2) -> None:
        self.taken.append(LineString([a, b]).buffer(width / 2))

    def free(self, geom: BaseGeometry, strict: bool = False) -> bool:
        b = geom.bounds
        if strict and any(geom.intersects(t) for t in self._near(self.soft, b)):
            return False
        return not any(geom.intersects(t) for t in self._near(self.taken, b))

    def place(self, centre, clearance: float, size: tuple[float, float], region,
              rings: int = 10, step: float | None = None, leader: bool = True
              ) -> tuple[tuple[float, float], bool] | None:
        """Lower-left corner of a free ``size`` box near ``centre`` inside ``region`` (a box)
        and whether it needs a leader (it is not in the first ring; the leader must be
        free too unless ``leader`` is False: then none is drawn); None if no room."""
        w, h = size
        step = step or max(h, 3.0)
        cx, cy = float(centre[0]), float(centre[1])
        if self.soft:  # clear of the reference lines first, then over them
            got = self._place(cx, cy, clearance, w, h, region, rings, step, leader, True)
            if got is not None:
                return got
        return self._place(cx, cy, clearance, w, h, region, rings, step, leader, False)

    def _place(self, cx: float, cy: float, clearance: float, w: float, h: float, region,
               rings: int, step: float, leader: bool, strict: bool):
        for ring in range(rings):
            d = clearance + ring * step
            for k in range(8):
                a = math.radians(45 * k + (22.5 if ring % 2 else 0.0))
                dx, dy = math.cos(a), math.sin(a)
                # the box's nearest point lies d away along (dx, dy)
                x0 = cx + dx * d + (0.0 if dx > 1e-9 else -w if dx < -1e-9 else -w / 2)
                y0 = cy + dy * d + (0.0 if dy > 1e-9 else -h if dy < -1e-9 else -h / 2)
                rx0, ry0, rx1, ry1 = region.bounds  # regions are boxes
                if x0 < rx0 or y0 < ry0 or x0 + w > rx1 or y0 + h > ry1:
                    continue
                b = box(x0, y0, x0 + w, y0 + h)
                if self.free(b, strict):
                    needs = leader and ring > 0
                    if needs:
                        line = LineString([(cx + dx * clearance, cy + dy * clearance),
                                           _nearest(b, cx, cy)])
                        if not self.free(line.buffer(0.1)):
                            continue
                    return (x0, y0), needs
        return None


def _nearest(b, cx: float, cy: float) -> tuple[float, float]:
    x0, y0, x1, y1 = b.bounds
    return (min(max(cx, x0), x1), min(max(cy, y0), y1))

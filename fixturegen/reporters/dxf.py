"""``PART.fixture.dxf``: the input drawing with the fixture drawn on new layers.

Every entity of the source drawing is kept as it was (layers, handles, blocks,
units); the fixture goes on ``FIXTURE-*`` layers so a CAD user can switch it on
and off. Coordinates are written in the drawing's own units (result lengths are
mm, divided by ``part.unit_scale``). A part built in code gets a new drawing
with its link outlines on their own layers first.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
from shapely.geometry import Point as ShapelyPoint

from ..errors import FixturegenError
from ..result import Result
from . import ReportContext
from ._draw import Scene, arrow, facts, leader, place_labels, scene, ticks
from ._dxfsave import new_drawing, save_deterministic

__all__ = ["DxfReporter", "LAYERS"]

#: Layer name -> ACI colour of what the reporter adds.
LAYERS = {
    "FIXTURE-LOCATORS": 1,   # red: pin circles and contact points
    "FIXTURE-NORMALS": 5,    # blue: normal arrows into the material
    "FIXTURE-LABELS": 6,     # magenta: L1.. with coordinates
    "FIXTURE-TOLERANCE": 3,  # green: tolerance stretches and end ticks
    "FIXTURE-INFO": 8,       # grey: title block
}
#: Layers of a drawing made from a part built in code.
NEW_DRAWING_LAYERS = {"HINGE": 30, "KEEPOUT": 1}
_UNITS = {"mm": 4, "cm": 5, "m": 6, "inch": 1, "in": 1, "ft": 2, "foot": 2, "feet": 2,
          "um": 13, "micron": 13}


class DxfReporter:
    """The annotated drawing."""

    name = "dxf"
    suffix = ".fixture.dxf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        doc = _open(context.source_path) if context.source_path else _new_drawing(result)
        _Pen(doc, 1.0 / result.part.unit_scale).annotate(result, context)
        save_deterministic(doc, out_path)


def _open(path: Path):
    """Read the source drawing; fall back to ezdxf's recover mode for a damaged one."""
    import ezdxf
    from ezdxf import recover

    try:
        return ezdxf.readfile(path)
    except ezdxf.DXFStructureError:
        try:
            doc, _auditor = recover.readfile(path)
        except ezdxf.DXFStructureError as exc:
            raise FixturegenError(f"{path}: cannot reopen the drawing to annotate: {exc}") \
                from exc
        return doc
    except OSError as exc:
        raise FixturegenError(f"{path}: cannot reopen the drawing to annotate: {exc}") from exc


def _new_drawing(result: Result):
    """A drawing of a part built in code: one layer per link, hinges, keep-outs."""

    doc = new_drawing("R2010")
    part = result.part
    doc.header["$INSUNITS"] = _UNITS.get(part.source_units.lower(),
                                         4 if part.unit_scale == 1 else 0)
    pen = _Pen(doc, 1.0 / part.unit_scale)
    sc = scene(result)
    for lk in sc.links:
        layer = re.sub(r"[<>/\\\":;?*|=,]", "_", lk.name) or f"LINK-{lk.index}"
        pen.layer(layer, 7)
        for ring in (lk.outer, *lk.holes):
            pen.polyline(ring, layer, closed=True)
    for name, colour in NEW_DRAWING_LAYERS.items():
        pen.layer(name, colour)
    for h in sc.hinges:
        pen.msp.add_point(pen.u(h), dxfattribs={"layer": "HINGE"})
        pen.msp.add_circle(pen.u(h), 0.01 * sc.size * pen.k, dxfattribs={"layer": "HINGE"})
    for ring in sc.keepouts:
        pen.polyline(ring, "KEEPOUT", closed=True)
    return doc


class _Pen:
    """Writes mm geometry into a drawing's modelspace in drawing units."""

    def __init__(self, doc, k: float) -> None:
        self.doc, self.k, self.msp = doc, k, doc.modelspace()
        self.r12 = doc.dxfversion <= "AC1009"

    def u(self, p) -> tuple[float, float]:
        """A mm point in drawing units."""
        return (float(p[0]) * self.k, float(p[1]) * self.k)

    def layer(self, name: str, colour: int) -> None:
        if name not in self.doc.layers:
            self.doc.layers.add(name, color=colour)

    def polyline(self, pts: np.ndarray, layer: str, closed: bool = False) -> None:
        verts = (np.asarray(pts, float) * self.k).tolist()  # as u() does, all points at once
        attribs = {"layer": layer}
        if self.r12:
            self.msp.add_polyline2d(verts, close=closed, dxfattribs=attribs)
        else:
            self.msp.add_lwpolyline(verts, close=closed, dxfattribs=attribs)

    def line(self, seg: np.ndarray, layer: str) -> None:
        self.msp.add_line(self.u(seg[0]), self.u(seg[1]), dxfattribs={"layer": layer})

    def text(self, s: str, at, height: float, layer: str, align: str = "MIDDLE_CENTER") -> None:
        from ezdxf.enums import TextEntityAlignment

        t = self.msp.add_text(s, height=height * self.k, dxfattribs={"layer": layer})
        t.set_placement(self.u(at), align=TextEntityAlignment[align])

    def annotate(self, result: Result, context: ReportContext) -> None:
        """Draw the fixture layers (mm in, drawing units out)."""
        for name, colour in LAYERS.items():
            self.layer(name, colour)
        sc = scene(result)
        h = _text_height(sc)
        arrow_len = max(3.0 * max((m.pin_radius for m in sc.locators), default=1.0),
                        0.05 * sc.size)
        for m in sc.locators:
            self.msp.add_circle(self.u(m.pin_center), m.pin_radius * self.k,
                                dxfattribs={"layer": "FIXTURE-LOCATORS"})
            self.msp.add_point(self.u(m.point), dxfattribs={"layer": "FIXTURE-LOCATORS"})
            shaft, head = arrow(m.point, m.normal, arrow_len, 0.3 * arrow_len)
            self.line(shaft, "FIXTURE-NORMALS")
            self.msp.add_solid([self.u(p) for p in head],
                               dxfattribs={"layer": "FIXTURE-NORMALS"})
            if m.tolerance is not None:
                self.polyline(m.tolerance, "FIXTURE-TOLERANCE")
                for t in ticks(m, 0.6 * h):
                    self.line(t, "FIXTURE-TOLERANCE")
        low = self._labels(sc, result, h)
        self._title(sc, result, context, h, low)

    def _labels(self, sc: Scene, result: Result, h: float) -> float:
        """``L1`` over its coordinates (drawing units), pushed clear of the part;
        returns the lowest label edge (mm) so the title block stays below."""
        digits = max(0, 3 + math.ceil(math.log10(max(result.part.unit_scale, 1e-9)) - 1e-9))
        unit = result.part.source_units
        lines = [(m.id, f"({m.point[0] * self.k:.{digits}f}, {m.point[1] * self.k:.{digits}f})"
                        f" {unit}") for m in sc.locators]
        small = 0.6 * h
        sizes = [(max(len(a) * 0.9 * h, len(b) * 0.9 * small), 1.25 * h + 1.25 * small)
                 for a, b in lines]
        obstacles = sc.polygons() + [ShapelyPoint(m.pin_center).buffer(m.pin_radius)
                                     for m in sc.locators]
        centres = place_labels([m.pin_center for m in sc.locators],
                               [-m.normal for m in sc.locators], sizes,
                               gap=max(m.pin_radius for m in sc.locators) + 0.4 * h,
                               obstacles=obstacles)
        for m, (a, b), c, (bw, bh) in zip(sc.locators, lines, centres, sizes, strict=True):
            self.text(a, c + np.array([0.0, bh / 4]), h, "FIXTURE-LABELS")
            self.text(b, c - np.array([0.0, bh / 4]), small, "FIXTURE-LABELS")
            start, end = leader(m.pin_center, m.pin_radius, c, (bw, bh))
            if np.linalg.norm(end - start) > 0.5 * h:
                self.line(np.array([start, end]), "FIXTURE-LABELS")
        return min((c[1] - bh / 2 for c, (_bw, bh) in zip(centres, sizes, strict=True)),
                   default=math.inf)

    def _title(self, sc: Scene, result: Result, context: ReportContext, h: float,
               low: float) -> None:
        """A framed title block below the part, left-aligned with it."""
        keep = ("part", "links", "quality", "fc", "date", "version")
        rows = [f"{f.label}: {f.value}" for f in facts(result, context.version)
                if f.key in keep]
        rows.insert(0, "FIXTURE  (fixturegen)")
        x0, y0, _x1, _y1 = sc.bounds
        th = 0.8 * h
        pitch = 1.6 * th
        width = max(len(r) for r in rows) * 0.9 * th + 2 * th
        top = min(y0, low) - 2 * h
        bottom = top - pitch * len(rows) - th
        self.polyline(np.array([(x0, top), (x0 + width, top), (x0 + width, bottom),
                                (x0, bottom)]), "FIXTURE-INFO", closed=True)
        for i, row in enumerate(rows):
            self.text(row, (x0 + th, top - pitch * (i + 1)), th, "FIXTURE-INFO",
                      align="LEFT")


def _text_height(sc: Scene) -> float:
    """Label height, mm: legible beside the part whatever its size."""
    return max(sc.size / 70.0, 0.4 * max((m.pin_radius for m in sc.locators), default=1.0))


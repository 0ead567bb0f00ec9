"""``PART.plate.dxf``: the plate drawing a machine shop drills from.

Plate coordinates in millimetres, datum (0, 0) at the plate's lower-left
corner, ``$INSUNITS`` = 4. Layers: ``PLATE-OUTLINE`` (the plate),
``PLATE-HOLES`` (one circle per reamed pin hole, its diameter),
``PLATE-CLAMP`` (clamp body outline, pressure pad, mounting holes),
``PLATE-PART`` (the part's outlines, for reference) and ``PLATE-TEXT``
(hole table, title block, centre marks and the baseline dimensions from the
datum to every hole). The geometry is the one :mod:`fixturegen.plate`
computed and ``result.json["plate"]`` holds; this module only draws it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plate import Plate
from ..result import Result
from . import ReportContext
from ._draw import report_date
from ._dxfsave import new_drawing, save_deterministic

__all__ = ["PlateReporter", "LAYERS", "hole_rows", "bom_rows"]

#: Layer name -> ACI colour.
LAYERS = {"PLATE-OUTLINE": 7, "PLATE-HOLES": 1, "PLATE-CLAMP": 5, "PLATE-PART": 8,
          "PLATE-TEXT": 3}


def hole_rows(plate: Plate) -> list[list[str]]:
    """The hole table (header first): pin holes, then the clamp's mounting holes."""
    rows = [["ID", "X", "Y", "DIA", "FIT", "POS TOL", "FOR"]]
    for h in plate.holes:
        tol = "-" if h.position_tolerance is None else f"{h.position_tolerance:.3f}"
        rows.append([h.id, f"{h.center[0]:.3f}", f"{h.center[1]:.3f}", f"{h.diameter:g}",
                     h.fit, tol, f"pin {h.locator}"])
    if plate.clamp is not None:
        for i, q in enumerate(plate.clamp.mounting_holes):
            rows.append([f"C{i + 1}", f"{q[0]:.3f}", f"{q[1]:.3f}", plate.clamp.thread,
                         "tapped", "ISO 2768-m", f"clamp {plate.clamp.locator}"])
    return rows


def bom_rows(plate: Plate) -> list[list[str]]:
    """Bill of materials (header first): position, quantity, item, designation."""
    o = plate.options
    w, h = plate.size
    rows = [["POS", "QTY", "ITEM", "DESIGNATION"],
            ["1", "1", "plate", f"{w:g} x {h:g} x {plate.thickness:g} mm, {o.material}"],
            ["2", f"{len(plate.holes)}", "dowel pin", o.pin]]
    if plate.clamp is not None:
        rows.append(["3", "1", "clamp", f"{o.clamp_designation} (at {plate.clamp.locator}, "
                                        f"preload {plate.clamp.preload:.1f} N)"])
        rows.append(["4", f"{len(plate.clamp.mounting_holes)}", "screw",
                     f"ISO 4762 - {plate.clamp.thread} (clamp mounting)"])
    return rows


class PlateReporter:
    """The plate drawing."""

    name = "plate"
    suffix = ".plate.dxf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        doc = plate_drawing(result, context) if result.plate is not None else _no_plate(result)
        save_deterministic(doc, out_path)


def _no_plate(result: Result):
    """A drawing that says why there is no plate (the part's other outputs stay)."""

    doc = new_drawing("R2010")
    doc.header["$INSUNITS"] = 4
    for name, colour in LAYERS.items():
        doc.layers.add(name, color=colour)
    doc.modelspace().add_text(f"NO PLATE: the locators of {result.part.source or result.part.name}"
                              " are not in force closure", height=5.0,
                              dxfattribs={"layer": "PLATE-TEXT"})
    return doc


def plate_drawing(result: Result, context: ReportContext):
    """The ezdxf document of the plate."""
    from ezdxf.enums import TextEntityAlignment

    plate = result.plate
    assert plate is not None
    doc = new_drawing("R2010", setup=True)
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    th = max(2.5, round(max(plate.size) / 80.0, 1))  # text height, mm
    # programs that recompute dimensions (LibreCAD) read these header defaults
    for key, value in {"$DIMTXT": 0.7 * th, "$DIMASZ": 0.6 * th, "$DIMSCALE": 1.0,
                       "$DIMLFAC": 1.0, "$DIMDEC": 3, "$DIMDSEP": 46, "$DIMGAP": 0.3 * th,
                       "$DIMEXE": 0.5 * th, "$DIMEXO": 0.5 * th, "$DIMTAD": 1}.items():
        doc.header[key] = value
    for name, colour in LAYERS.items():
        doc.layers.add(name, color=colour)
    msp = doc.modelspace()
    W, H = plate.size

    def text(s: str, at, height: float = th, align: str = "LEFT") -> None:
        t = msp.add_text(s, height=height, dxfattribs={"layer": "PLATE-TEXT"})
        t.set_placement((float(at[0]), float(at[1])), align=TextEntityAlignment[align])

    msp.add_lwpolyline([(0, 0), (W, 0), (W, H), (0, H)], close=True,
                       dxfattribs={"layer": "PLATE-OUTLINE"})
    for lk in result.part.links:
        for loop in lk.loops:
            ring = plate.to_plate(loop.flatten(lk.flatten_tol))
            msp.add_lwpolyline(ring.tolist(), close=True,
                               dxfattribs={"layer": "PLATE-PART"})
    mark = 0.6 * max((h.diameter for h in plate.holes), default=6.0)
    for h in plate.holes:
        c = h.center
        msp.add_circle(c, h.diameter / 2, dxfattribs={"layer": "PLATE-HOLES"})
        for d in ((1, 0), (0, 1)):
            a = (c[0] - d[0] * mark, c[1] - d[1] * mark)
            b = (c[0] + d[0] * mark, c[1] + d[1] * mark)
            msp.add_line(a, b, dxfattribs={"layer": "PLATE-TEXT"})
        text(h.id, (c[0] + 0.6 * h.diameter, c[1] + 0.6 * h.diameter), 0.8 * th)
    if plate.clamp is not None:
        cl = plate.clamp
        msp.add_lwpolyline(list(cl.envelope), close=True, dxfattribs={"layer": "PLATE-CLAMP"})
        pad = next((lc.pin_diameter for lc in result.locators if lc.id == cl.locator), 6.0)
        msp.add_circle(cl.center, (pad or 6.0) / 2, dxfattribs={"layer": "PLATE-CLAMP"})
        push = np.asarray(cl.direction)
        tip = np.asarray(cl.center)
        body = float(np.linalg.norm(np.subtract(cl.envelope[1], cl.envelope[0])))
        tail = tip - push * 0.5 * max(body, 1.0)
        msp.add_line(tuple(tail), tuple(tip), dxfattribs={"layer": "PLATE-CLAMP"})
        for q in cl.mounting_holes:
            size = float(cl.thread.lstrip("Mm").split("x")[0]) if cl.thread[1:2].isdigit() \
                else 6.0
            msp.add_circle(q, size / 2, dxfattribs={"layer": "PLATE-CLAMP"})
        mid = np.mean(np.asarray(cl.envelope), axis=0)
        text(f"CLAMP {cl.locator}", mid, 0.8 * th, "MIDDLE_CENTER")
    _dimensions(msp, plate, th)
    _tables(result, plate, context, text, th)
    return doc


def _dimensions(msp, plate: Plate, th: float) -> None:
    """Baseline dimensions from the datum: X below the plate, Y left of it."""
    attribs = {"layer": "PLATE-TEXT"}
    doc = msp.doc
    if "PLATE" not in doc.dimstyles:
        # a real dimension style (not only overrides), so every CAD program,
        # LibreCAD included, renders the same text height and decimals
        style = doc.dimstyles.duplicate_entry("EZDXF", "PLATE")
        for key, value in {"dimtxt": 0.7 * th, "dimasz": 0.6 * th, "dimdec": 3,
                           "dimexe": 0.5 * th, "dimexo": 0.5 * th, "dimgap": 0.3 * th,
                           "dimtad": 1, "dimzin": 8, "dimlfac": 1.0}.items():
            style.dxf.set(key, value)
    pitch = 2.2 * th
    xs = sorted({round(h.center[0], 3) for h in plate.holes})
    ys = sorted({round(h.center[1], 3) for h in plate.holes})
    for i, x in enumerate(xs):
        hole = next(h for h in plate.holes if round(h.center[0], 3) == x)
        dim = msp.add_linear_dim(base=(0.0, -pitch * (i + 1)), p1=(0.0, 0.0),
                                 p2=hole.center, angle=0, dimstyle="PLATE",
                                 dxfattribs=attribs)
        dim.render()
    for i, y in enumerate(ys):
        hole = next(h for h in plate.holes if round(h.center[1], 3) == y)
        dim = msp.add_linear_dim(base=(-pitch * (i + 1), 0.0), p1=(0.0, 0.0),
                                 p2=hole.center, angle=90, dimstyle="PLATE",
                                 dxfattribs=attribs)
        dim.render()


def _tables(result: Result, plate: Plate, context: ReportContext, text, th: float) -> None:
    """Hole table right of the plate, title block and bill of materials below it."""
    W, H = plate.size
    x0 = W + 4 * th
    widths = (5, 10, 10, 6, 7, 11, 10)  # characters per column
    rows = hole_rows(plate)
    y = H
    text("HOLE TABLE (mm, from the datum at the lower-left corner)", (x0, y), th)
    for row in rows:
        y -= 1.7 * th
        x = x0
        for cell, w in zip(row, widths, strict=True):
            text(cell, (x, y), 0.8 * th)
            x += w * 0.8 * th
    # below the stacked X dimensions
    bottom = -2.2 * th * (len({round(h.center[0], 3) for h in plate.holes}) + 1) - 2 * th
    cl = plate.clamp
    title = [
        f"FIXTURE PLATE  {result.part.source or result.part.name}",
        f"plate {W:g} x {plate.size[1]:g} x {plate.thickness:g} mm, {plate.options.material}",
        f"datum: lower-left corner; drawing point ({plate.origin[0]:.3f}, "
        f"{plate.origin[1]:.3f}) mm at the datum, rotation {plate.rotation_deg:.6g} deg",
        f"{len(plate.holes)} pin holes {plate.options.fit}; position tolerance: radius of "
        "the true-position circle",
        (f"clamp at {cl.locator}: preload {cl.preload:.2f} N "
         f"({'worst-case unit load' if cl.worst_case else 'configured load'})"
         if cl is not None else "no clamp"),
    ]
    if cl is not None:
        title.append("reactions: " + ", ".join(f"{k} {v:.2f} N" for k, v in cl.reactions))
    title += [f"fixturegen {context.version or '-'}   {report_date()}"]
    y = bottom
    for line in title:
        text(line, (0.0, y), th if line is title[0] else 0.8 * th)
        y -= 1.7 * th
    y -= 0.8 * th
    text("BILL OF MATERIALS", (0.0, y), th)
    for row in bom_rows(plate):
        y -= 1.7 * th
        x = 0.0
        for cell, w in zip(row, (5, 5, 12, 60), strict=True):
            text(cell, (x, y), 0.8 * th)
            x += w * 0.8 * th
    for warning in plate.warnings:
        y -= 1.7 * th
        text(f"WARNING: {warning}", (0.0, y), 0.8 * th)

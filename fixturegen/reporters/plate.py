"""``PART.plate.dxf``: the plate drawing a machine shop drills from.

Plate coordinates in millimetres, datum (0, 0) at the plate's lower-left
corner, ``$INSUNITS`` = 4, drawn 1:1. One layer per CAM operation
(``PLATE-OUTLINE`` contour, ``PLATE-HOLES`` drill and ream, ``PLATE-TAP``
drill and tap, ``PLATE-CBORE`` counterbore), the reference geometry on layers
of its own in thin phantom lines (part, clamp body, pressure pad), and the
drawing on ``PLATE-DIM``, ``PLATE-CENTER``, ``PLATE-THREAD`` and
``PLATE-TEXT``: datums A, B, C, callouts, the hole table, general notes, the
bill of materials and an ISO 7200 title block (docs/plate.md has the table).
The geometry is the one :mod:`fixturegen.plate` computed and
``result.json["plate"]`` holds; this module only draws it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from shapely.geometry import LinearRing, box

from ..plate_model import Plate
from ..result import Result
from . import ReportContext
from ._dxfsave import new_drawing, save_deterministic
from ._plate_sheet import Sheet, draw_tables
from .holes import DrillRow, drill_list

__all__ = ["PlateReporter", "LAYERS", "hole_rows", "bom_rows", "plate_drawing"]

#: layer -> (ACI colour, linetype, lineweight in 1/100 mm, what it holds)
LAYERS = {
    "PLATE-OUTLINE": (7, "CONTINUOUS", 50, "contour: the plate rectangle (0, 0) to (w, h)"),
    "PLATE-HOLES": (1, "CONTINUOUS", 35, "drill and ream: one CIRCLE per pin hole, its "
                                         "diameter, nothing else"),
    "PLATE-TAP": (6, "CONTINUOUS", 35, "drill and tap: one CIRCLE per tapped hole, the tap "
                                       "drill diameter"),
    "PLATE-CBORE": (4, "CONTINUOUS", 35, "drill and counterbore: through hole and "
                                         "counterbore CIRCLEs of the corner holes"),
    "PLATE-THREAD": (6, "CONTINUOUS", 13, "thread major diameter, a 3/4 ARC (ISO 6410); not "
                                          "an operation of its own"),
    "PLATE-CENTER": (8, "CENTER", 13, "centre lines of the holes"),
    "PLATE-CLAMP": (5, "PHANTOM", 13, "reference: clamp body outline and push axis"),
    "PLATE-PAD": (5, "PHANTOM", 13, "reference: the clamp's pressure pad (a polyline, not "
                                    "a hole)"),
    "PLATE-PART": (8, "PHANTOM", 13, "reference: the part's outlines"),
    "PLATE-DIM": (3, "CONTINUOUS", 18, "dimensions (style PLATE)"),
    "PLATE-TEXT": (3, "CONTINUOUS", 25, "labels, callouts, datum symbols, hole table, notes, "
                                        "bill of materials, title block, warnings"),
}


def hole_rows(plate: Plate) -> list[list[str]]:
    """The hole table (header first), the drill list's rows."""
    rows = [["ID", "X", "Y", "HOLE", "POSITION \u2300 (A B C)", "FOR"]]
    for r in drill_list(plate):
        pos = "ISO 2768-mK" if r.position_zone is None else f"\u2300{r.position_zone:.3f}"
        rows.append([r.id, f"{r.x:.3f}", f"{r.y:.3f}", r.callout, pos, r.purpose])
    return rows


def bom_rows(plate: Plate) -> list[list[str]]:
    """Bill of materials in ISO form (header first)."""
    from ._plate_text import bom_rows as rows

    return rows(plate)


class PlateReporter:
    """The plate drawing."""

    name = "plate"
    suffix = ".plate.dxf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        doc = plate_drawing(result, context) if result.plate is not None else _no_plate(result)
        save_deterministic(doc, out_path)


def _layers(doc) -> None:
    for name, (colour, ltype, weight, _what) in LAYERS.items():
        doc.layers.add(name, color=colour, linetype=ltype, lineweight=weight)


def _no_plate(result: Result):
    """A drawing that says why there is no plate (the part's other outputs stay)."""
    doc = new_drawing("R2010", setup=True)
    doc.header["$INSUNITS"] = 4
    _layers(doc)
    doc.modelspace().add_text(f"NO PLATE: the locators of {result.part.source or result.part.name}"
                              " are not in force closure", height=5.0,
                              dxfattribs={"layer": "PLATE-TEXT"})
    return doc


def _zone_text(z: float) -> str:
    """``0.05`` for 0.050: a zone as an inspector reads it (0.000 stays: it is no typo)."""
    return f"{z:.3f}".rstrip("0") if z > 0 else "0.000"


def plate_drawing(result: Result, context: ReportContext):
    """The ezdxf document of the plate."""
    plate = result.plate
    assert plate is not None
    doc = new_drawing("R2010", setup=True)
    sheet = Sheet(doc, plate)
    _layers(doc)
    msp = doc.modelspace()
    W, H = plate.size
    msp.add_lwpolyline([(0, 0), (W, 0), (W, H), (0, H)], close=True,
                       dxfattribs={"layer": "PLATE-OUTLINE"})
    for lk in result.part.links:
        for loop in lk.loops:
            ring = plate.to_plate(loop.flatten(lk.flatten_tol))
            msp.add_lwpolyline(ring.tolist(), close=True, dxfattribs={"layer": "PLATE-PART"})
            sheet.space.soft.append(LinearRing(ring).buffer(0.2))
    rows = drill_list(plate)
    _holes(msp, sheet, rows)
    if plate.clamp is not None:
        _clamp(msp, sheet, plate)
    sheet.dimensions()
    sheet.datums()
    _labels(sheet, plate, rows)
    draw_tables(sheet, result, plate, context, hole_rows(plate))
    return doc


def _holes(msp, sheet: Sheet, rows: list[DrillRow]) -> None:
    """Every hole on its operation's layer, with centre lines; all taken."""
    for r in rows:
        c = (r.x, r.y)
        if r.operation == "drill and ream":
            msp.add_circle(c, r.diameter / 2, dxfattribs={"layer": "PLATE-HOLES"})
            outer = r.diameter / 2
        elif r.operation == "drill and tap":
            assert r.drill_diameter is not None
            msp.add_circle(c, r.drill_diameter / 2, dxfattribs={"layer": "PLATE-TAP"})
            msp.add_arc(c, r.diameter / 2, 100.0, 350.0, dxfattribs={"layer": "PLATE-THREAD"})
            outer = r.diameter / 2
        else:
            assert r.counterbore_diameter is not None
            msp.add_circle(c, r.diameter / 2, dxfattribs={"layer": "PLATE-CBORE"})
            msp.add_circle(c, r.counterbore_diameter / 2, dxfattribs={"layer": "PLATE-CBORE"})
            outer = r.counterbore_diameter / 2
        arm = outer + 2.0
        for d in ((1.0, 0.0), (0.0, 1.0)):
            a = (c[0] - d[0] * arm, c[1] - d[1] * arm)
            b = (c[0] + d[0] * arm, c[1] + d[1] * arm)
            msp.add_line(a, b, dxfattribs={"layer": "PLATE-CENTER"})
        sheet.space.take_circle(c, arm + 0.3)


def _clamp(msp, sheet: Sheet, plate: Plate) -> None:
    """Clamp body and push axis, pressure pad: reference geometry."""
    cl = plate.clamp
    assert cl is not None
    msp.add_lwpolyline(list(cl.envelope), close=True, dxfattribs={"layer": "PLATE-CLAMP"})
    sheet.space.soft.append(LinearRing(cl.envelope).buffer(0.2))
    push = np.asarray(cl.direction)
    pad = np.asarray(cl.pad_center)
    body = float(np.linalg.norm(np.subtract(cl.envelope[1], cl.envelope[0])))
    tail = pad - push * 0.6 * max(body, 1.0)
    msp.add_line(tuple(tail), tuple(pad), dxfattribs={"layer": "PLATE-CLAMP"})
    r = cl.entry.pad_diameter / 2
    # two half circles as bulges: a closed polyline, so no CAM takes it for a hole
    msp.add_lwpolyline([(pad[0] - r, pad[1], 0, 0, 1.0), (pad[0] + r, pad[1], 0, 0, 1.0)],
                       format="xyseb", close=True, dxfattribs={"layer": "PLATE-PAD"})
    sheet.space.take_circle(tuple(pad), r + 0.3)


def _labels(sheet: Sheet, plate: Plate, rows: list[DrillRow]) -> None:
    """Hole ids and callouts, the clamp's label: each where nothing else is."""
    region = box(0.5, 0.5, plate.size[0] - 0.5, plate.size[1] - 0.5)
    cl = plate.clamp
    if cl is not None:
        entry = cl.entry.id
        mid = np.mean(np.asarray(cl.envelope), axis=0)
        from ._plate_text import force_text

        sheet.label(tuple(mid), 0.0, [f"CLAMP {entry} AT {cl.locator}",
                                      f"SET TO {force_text(cl.set_force)}"], region,
                    force=True, leader=False)
    groups: dict[str, list[DrillRow]] = {}
    for r in rows:
        groups.setdefault(r.operation, []).append(r)
    for op, members in groups.items():
        for n, r in enumerate(members):
            lines = [f"{r.id}  {r.callout}"] if op == "drill and ream" else (
                [f"{r.id}"] if n else _group_callout(members))
            frame = r.position_zone if op == "drill and ream" else None
            placed = sheet.label((r.x, r.y), _clearance(r), lines, region,
                                 frame=None if frame is None else _zone_text(frame))
            if placed is None and op != "drill and ream":  # beside the plate, on a leader
                placed = sheet.label((r.x, r.y), _clearance(r), lines, region, force=True)
            if placed is None:  # no room: the id alone, the table has the rest
                sheet.label((r.x, r.y), _clearance(r), [r.id], region, force=True)


def _group_callout(members: list[DrillRow]) -> list[str]:
    ids = ", ".join(m.id for m in members) if len(members) <= 2 else \
        f"{members[0].id}-{members[-1].id}"
    head, _, tail = members[0].callout.partition(" / ")
    return [f"{ids}: {len(members)}x {head}", tail] if tail else [f"{ids}: {head}"]


def _clearance(r: DrillRow) -> float:
    outer = r.counterbore_diameter or r.diameter
    return outer / 2 + 2.6


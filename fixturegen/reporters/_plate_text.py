"""The words of the plate drawing, shared by the DXF and the report page: the
ISO 7200 title block fields, the general notes, the bill of materials in ISO
form and the plate stock.
"""

from __future__ import annotations

import math

from ..hardware import counterbore
from ..plate_model import Plate, pin_designation
from ..result import Result
from ..threads import parse_thread
from ._draw import report_date

__all__ = ["title_fields", "general_notes", "bom_rows", "stock", "force_text", "set_text",
           "FLAT_BAR_WIDTHS", "STOCK_THICKNESSES"]

#: hot-rolled flat bar widths, EN 10058 (mm)
FLAT_BAR_WIDTHS = (10, 12, 15, 16, 20, 25, 30, 35, 40, 45, 50, 60, 65, 70, 75, 80, 90, 100,
                   110, 120, 130, 140, 150)
#: flat bar and plate thicknesses, EN 10058 / EN 10029 (mm)
STOCK_THICKNESSES = (5, 6, 8, 10, 12, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 90, 100,
                     120, 150)
_FACE_ALLOWANCE = 2.0  # mm of thickness ground off the two faces
_EDGE_ALLOWANCE = 3.0  # mm milled off the sawn edges (datums B and C are machined)


def force_text(newtons: float) -> str:
    """A force for the shop: whole newtons, never "0 N" (a force below 1 N is 1 N)."""
    return f"{max(1, math.ceil(newtons - 1e-9)):d} N"


def set_text(plate: Plate) -> str:
    """``set the clamp to X N`` (with the rule that gave X), or that there is none."""
    cl = plate.clamp
    if cl is None:
        return "no clamp: every locator is a fixed pin"
    o = plate.options
    rule = (f"{cl.preload_per_newton:.3g} N/N x {o.disturbance:g} N disturbance x "
            f"safety {o.safety:g}, at least {o.seating_force:g} N")
    return f"set the clamp to {force_text(cl.set_force)} ({rule})"


def stock(plate: Plate) -> str:
    """The raw stock: standard flat bar when the plate is narrow enough, else plate."""
    w, h = sorted(plate.size)
    t_raw = next((t for t in STOCK_THICKNESSES if t >= plate.thickness + _FACE_ALLOWANCE),
                 math.ceil(plate.thickness + _FACE_ALLOWANCE))
    length = 5 * math.ceil((h + _EDGE_ALLOWANCE) / 5)
    width = next((b for b in FLAT_BAR_WIDTHS if b >= w + _EDGE_ALLOWANCE), None)
    if width is not None:
        return f"flat bar EN 10058 - {width} x {t_raw}, cut to {length}"
    return (f"plate EN 10029 - {t_raw}, cut to {length} x "
            f"{5 * math.ceil((w + _EDGE_ALLOWANCE) / 5)}")


def title_fields(result: Result, plate: Plate, version: str) -> list[tuple[str, str]]:
    """ISO 7200 fields (label, value), in the order the title block shows them."""
    o = plate.options
    name = result.part.name or "part"
    W, H = plate.size
    return [
        ("Title", f"Fixture plate for {result.part.source or name}"),
        ("Drawing number", o.drawing_number or f"FG-{name}"),
        ("Revision", o.revision),
        ("Sheet", "1/1"),
        ("Scale", "1:1"),
        ("Units", "mm"),
        ("Projection", "first angle (E)"),
        ("Material", o.material),
        ("Stock", stock(plate)),
        ("Finished size", f"{W:g} x {H:g} x {plate.thickness:g}"),
        ("Drawn by", o.drawn_by or ""),
        ("Checked", ""),
        ("Date", o.date or report_date()),
        ("Document type", "detail drawing, fixture plate"),
        ("Created by", f"fixturegen {version or '-'}"),
    ]


def general_notes(plate: Plate) -> list[str]:
    """The general notes: tolerances, edges, flatness, datums, holes, clamp."""
    o = plate.options
    notes = [
        "GENERAL TOLERANCES ISO 2768-mK",
        "EDGES ISO 13715: EXTERNAL -0.3 (BREAK), INTERNAL +0.3",
        "FLATNESS 0.02 ON THE LOCATING FACE A (ISO 1101); BOTH FACES GROUND",
        "DATUMS: A THE LOCATING FACE, B THE LOWER EDGE, C THE LEFT EDGE (B, C MACHINED "
        "SQUARE TO A); COORDINATES FROM C (X) AND B (Y)",
        f"PIN HOLES \u2300{plate.holes[0].diameter:g} {o.fit} THRU, REAMED; DOWEL PINS "
        f"PRESSED IN FROM FACE A, {plate.pin_engagement:g} DEEP" if plate.holes else
        "NO PIN HOLES",
        "THREADS ISO 261, DRAWN TO ISO 6410, TOLERANCE 6H",
    ]
    if plate.clamp is not None:
        notes.append(set_text(plate).upper())
    return [f"{i + 1}. {n}" for i, n in enumerate(notes)]


def bom_rows(plate: Plate) -> list[list[str]]:
    """Bill of materials (header first): position, quantity, item, designation."""
    o = plate.options
    W, H = plate.size
    rows = [["POS", "QTY", "ITEM", "DESIGNATION"],
            ["1", "1", "plate", f"{W:g} x {H:g} x {plate.thickness:g} mm, {o.material}; "
                                f"stock {stock(plate)}"],
            ["2", f"{len(plate.holes)}", "dowel pin", pin_designation(plate)]]
    pos = 3
    cl = plate.clamp
    if cl is not None:
        what = f"{cl.entry.id}: {o.clamp_designation or cl.entry.designation}"
        rows.append([str(pos), "1", "clamp", f"{what}; at {cl.locator}, "
                                             f"{set_text(plate)}"])
        thread = parse_thread(cl.thread)
        rows.append([str(pos + 1), f"{len(cl.mounting_holes)}", "screw",
                     f"ISO 4762 - {thread.size} x {cl.screw_length} - 8.8 (clamp)"])
        pos += 2
    if plate.fastening:
        cb = counterbore(parse_thread(o.mounting_thread))
        rows.append([str(pos), f"{len(plate.fastening)}", "screw",
                     f"ISO 4762 - {cb.thread.size} x {plate.fastening_screw_length} - 8.8 "
                     "(plate to machine table, T-slot nuts)"])
    return rows

"""``PART.holes.csv``: the drill list, one row per hole of the plate, for CAM and
inspection.

Plate coordinates (mm) from the datums B (the lower edge, y = 0) and C (the
left edge, x = 0), on the locating face A. Rows: the reamed pin holes (H1..),
the clamp's tapped mounting holes (C1..), the counterbored holes that fasten
the plate to the machine table (M1..). The same rows make the hole table of
the plate drawing and of the report, so the three never disagree.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

from ..atomic import atomic_path
from ..hardware import counterbore, tapped_hole
from ..plate_model import Hole, Plate
from ..result import Result
from ..threads import parse_thread
from . import ReportContext

__all__ = ["HolesReporter", "DrillRow", "drill_list", "zone", "COLUMNS"]

COLUMNS = ("id", "x", "y", "diameter", "fit_or_thread", "operation", "depth",
           "drill_diameter", "drill_depth", "counterbore_diameter", "counterbore_depth",
           "position_zone", "for")


def zone(hole: Hole) -> float | None:
    """The ISO 1101 position zone DIAMETER (mm) of a pin hole, or None."""
    z = getattr(hole, "position_zone", None)
    if z is not None:
        return float(z)
    return None if hole.position_tolerance is None else 2 * hole.position_tolerance


@dataclass(frozen=True)
class DrillRow:
    """One hole of the drill list; ``depth`` None is THRU; lengths mm."""

    id: str
    x: float
    y: float
    diameter: float
    fit_or_thread: str
    operation: str
    depth: float | None
    drill_diameter: float | None
    drill_depth: float | None
    counterbore_diameter: float | None
    counterbore_depth: float | None
    position_zone: float | None
    purpose: str
    callout: str

    def cells(self) -> list[str]:
        """The CSV cells (empty: not applicable; depth THRU)."""
        def num(v: float | None, nd: int = 3) -> str:
            return "" if v is None else f"{v:.{nd}f}".rstrip("0").rstrip(".")

        return [self.id, f"{self.x:.3f}", f"{self.y:.3f}", num(self.diameter),
                self.fit_or_thread, self.operation,
                "THRU" if self.depth is None else num(self.depth), num(self.drill_diameter),
                "THRU" if self.drill_diameter is not None and self.drill_depth is None
                else num(self.drill_depth), num(self.counterbore_diameter),
                num(self.counterbore_depth),
                "" if self.position_zone is None else f"{self.position_zone:.3f}",
                self.purpose]


def drill_list(plate: Plate) -> list[DrillRow]:
    """Every hole of the plate, pin holes first."""
    rows = []
    for h in plate.holes:
        rows.append(DrillRow(h.id, h.center[0], h.center[1], h.diameter, h.fit,
                             "drill and ream", None, None, None, None, None, zone(h),
                             f"pin {h.locator}", f"\u2300{h.diameter:g} {h.fit} THRU"))
    cl = plate.clamp
    if cl is not None:
        thread = parse_thread(cl.thread, "clamp mounting thread")
        tap = tapped_hole(thread, cl.screw_length, cl.entry.base_thickness, plate.thickness)
        for i, q in enumerate(cl.mounting_holes):
            rows.append(DrillRow(f"C{i + 1}", q[0], q[1], thread.diameter,
                                 f"{thread.size}-{thread.tolerance or '6H'}", "drill and tap",
                                 tap.thread_depth, thread.tap_drill, tap.drill_depth, None, None,
                                 None, f"clamp {cl.locator}", tap.callout()))
    if plate.fastening:
        cb = counterbore(parse_thread(plate.options.mounting_thread, "plate.mounting_thread"))
        for i, q in enumerate(plate.fastening):
            rows.append(DrillRow(f"M{i + 1}", q[0], q[1], cb.hole, f"ISO 4762 - {cb.thread.size}",
                                 "drill and counterbore", None, None, None, cb.diameter,
                                 cb.depth, None, "plate to machine table", cb.callout()))
    return rows


class HolesReporter:
    """The drill list."""

    name = "holes"
    suffix = ".holes.csv"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(COLUMNS)
        if result.plate is not None:
            for row in drill_list(result.plate):
                writer.writerow(row.cells())
        with atomic_path(out_path) as tmp:
            Path(tmp).write_text(buf.getvalue(), encoding="utf-8")

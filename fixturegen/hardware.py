"""Standard hardware of the plate: dowel pin and screw lengths, tapped and
counterbored holes, each from the standard's own table.

- Dowel pins ISO 8734 (hardened, type A): pressed ``engagement`` deep into the
  reamed through hole (default the plate thickness, at most 2.5 d), standing
  the part's thickness plus :data:`PIN_LEAD` above the locating face; the
  length is the next standard length up.
- Socket head cap screws ISO 4762: the clamped thickness plus 1.5 d of thread
  in steel, the next standard length up; the tapped hole is that thread depth
  plus 1 mm, its tap drill 3 pitches deeper, or THRU when that passes the plate.
- Counterbores for ISO 4762 heads (through hole ISO 273 medium, counterbore
  as ISO 4762's head diameter and height plus clearance, the DIN 974-1 row).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .threads import Thread

__all__ = ["PIN_LENGTHS", "SCREW_LENGTHS", "PIN_LEAD", "pin_length", "screw_length",
           "TappedHole", "tapped_hole", "Counterbore", "counterbore"]

#: ISO 8734 preferred lengths, mm
PIN_LENGTHS = (3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 35, 40, 45, 50,
               55, 60, 65, 70, 75, 80, 85, 90, 95, 100)
#: ISO 4762 preferred lengths, mm
SCREW_LENGTHS = (5, 6, 8, 10, 12, 16, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 80, 90, 100,
                 110, 120, 130, 140, 150, 160, 180, 200)
PIN_LEAD = 2.0  # mm of pin above the part: it guides the part on
_ENGAGE = 1.5  # thread engagement in steel, in nominal diameters

#: thread diameter -> (through hole, counterbore diameter, counterbore depth), mm
_CBORE = {3.0: (3.4, 6.5, 3.4), 4.0: (4.5, 8.0, 4.6), 5.0: (5.5, 10.0, 5.7),
          6.0: (6.6, 11.0, 6.8), 8.0: (9.0, 15.0, 9.0), 10.0: (11.0, 18.0, 11.0),
          12.0: (13.5, 20.0, 13.0), 16.0: (17.5, 26.0, 17.5), 20.0: (22.0, 33.0, 21.5)}


def _next_length(table: tuple[int, ...], length: float) -> int:
    """The smallest standard length >= ``length`` (the longest one past the table)."""
    return next((x for x in table if x >= length - 1e-9), table[-1])


def pin_length(diameter: float, plate_thickness: float, part_thickness: float,
               engagement: float | None = None) -> tuple[int, float]:
    """(standard length, engagement used) of a dowel pin, mm."""
    e = min(plate_thickness, 2.5 * diameter) if engagement is None else min(engagement,
                                                                            plate_thickness)
    return _next_length(PIN_LENGTHS, e + part_thickness + PIN_LEAD), e


def screw_length(thread: Thread, clamped: float, room: float) -> int:
    """Standard length of an ISO 4762 screw through ``clamped`` mm into a tapped
    hole in ``room`` mm of material (the longest that fits when 1.5 d does not)."""
    want = clamped + _ENGAGE * thread.diameter
    length = _next_length(SCREW_LENGTHS, want)
    if length - clamped > room:  # shorter, but still in the material
        fitting = [x for x in SCREW_LENGTHS if x - clamped <= room]
        length = fitting[-1] if fitting else SCREW_LENGTHS[0]
    return length


@dataclass(frozen=True)
class TappedHole:
    """A tapped hole: thread depth and tap drill depth (None: THRU), mm."""

    thread: Thread
    thread_depth: float | None
    drill_depth: float | None

    def callout(self) -> str:
        """ISO 6410 wording: ``M6 - 6H DEPTH 11 / TAP DRILL ⌀5 DEPTH 14``."""
        t = self.thread
        name = t.size + f" - {t.tolerance or '6H'}"
        if self.thread_depth is None:
            return f"{name} THRU / TAP DRILL \u2300{t.tap_drill:g} THRU"
        return (f"{name} DEPTH {self.thread_depth:g} / TAP DRILL \u2300{t.tap_drill:g} "
                f"DEPTH {self.drill_depth:g}")


def tapped_hole(thread: Thread, screw: float, clamped: float, plate_thickness: float
                ) -> TappedHole:
    """The tapped hole a screw of length ``screw`` through ``clamped`` mm needs."""
    depth = math.ceil(screw - clamped + 1.0)
    drill = math.ceil(depth + 3 * thread.pitch)
    if drill >= plate_thickness - 1.0:
        return TappedHole(thread, None, None)
    return TappedHole(thread, float(depth), float(drill))


@dataclass(frozen=True)
class Counterbore:
    """A counterbored through hole for an ISO 4762 screw (mm)."""

    thread: Thread
    hole: float
    diameter: float
    depth: float

    def callout(self) -> str:
        return (f"\u2300{self.hole:g} THRU / COUNTERBORE \u2300{self.diameter:g} DEPTH "
                f"{self.depth:g} (ISO 4762 - {self.thread.size})")


def counterbore(thread: Thread) -> Counterbore:
    """The counterbore for ``thread`` (DIN 974-1 row for ISO 4762 heads)."""
    hole, dia, depth = _CBORE.get(thread.diameter) or (
        round(1.1 * thread.diameter, 1), round(1.6 * thread.diameter + 2, 1),
        round(1.1 * thread.diameter, 1))
    return Counterbore(thread, hole, dia, depth)

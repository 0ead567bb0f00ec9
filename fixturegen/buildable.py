"""Buildable to tolerance: the shop's process as rules of the search, and the check.

Q1 is a max-min, so an unconstrained optimum sits on its constraints: a pin at
exactly the smallest gap, a contact at the end of the stretch where its pin
fits. Such a contact cannot move one way, its tolerance interval is zero on
that side, and every plate hole coupled to it through the clamp gets a zero
position zone. A plate like that cannot be drilled.

So the process inputs become rules of the search itself:

- the rules every stage obeys (:meth:`Process.rules`): a pin keeps the
  profile tolerance plus the clearance from every link it does not touch,
  and two pins keep the web plus the required zone between their holes;
- the room (:class:`~fixturegen.problem.Problem` ``room``): when the
  unconstrained optimum leaves a hole below the required zone, the search
  runs again on rules eroded by a slide room along the outline (every rule
  must hold within the room of a contact) and with pins that far further
  apart. The room is sized from the first-order sensitivity of the contacts
  to the pins (:func:`~fixturegen.plate.sensitivity`) and grown until the
  certified zones meet the requirement. One filter carries it, so the
  discrete search, the exact polish and both refinements share it;
- the check (:func:`check`): the certified zones of the chosen plate, the
  clearance to other links and the webs, measured on the final design.

Pure geometry: no DXF, PDF or YAML here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import shapely

from .options import PlateOptions, SolveOptions
from .result import Buildable, Result
from .zones import FIRST_ORDER, sensitivity_of

__all__ = ["Process", "REPAIR_TRIES", "ROOM_TRIES", "check", "first_room", "meets",
           "next_room", "room_needed", "tradeoff_rows"]

#: at most this many searches with room after the unconstrained one
ROOM_TRIES = 4
#: at most this many pushes of the unconstrained design to the room it needs
REPAIR_TRIES = 5
#: the room a push leaves over what the first-order zones need, growing per attempt
_ROOM_MARGIN = (1.1, 1.35, 1.7, 2.0, 2.4)
_CLEAR_EPS = 1e-6  # mm: measuring slack of the clearance check


@dataclass(frozen=True)
class Process:
    """What the shop can hold: the inputs that decide whether a plate is buildable.

    profile_tolerance : how far the real outline may lie from the drawn one;
    zone : the position zone (diameter) the shop holds on a pin hole;
    fit_play : pin displacement in its hole besides the position error;
    min_web : least plate material between two holes; pad_room : least gap
    between the clamp pad and any pin.
    """

    profile_tolerance: float = 0.1
    zone: float = 0.05
    fit_play: float = 0.01
    min_web: float = 2.0
    pad_room: float = 1.0

    @classmethod
    def of(cls, plate: PlateOptions | None) -> Process:
        plate = plate or PlateOptions()
        return cls(plate.part.profile_tolerance, plate.position_zone_required, plate.fit_play,
                   plate.min_web, plate.pad_room)

    def clearance(self, options: SolveOptions) -> float:
        """Gap a pin keeps from every link it does not touch: the profile
        tolerance (that link may bulge by it) plus the clearance, which by
        default is the profile tolerance again (the part seats on its real
        outline, which may lie that far inside the drawn one, so the whole
        part can shift that much towards the pin)."""
        extra = options.pin_clearance
        return self.profile_tolerance + (self.profile_tolerance if extra is None else extra)

    def pin_gap(self, options: SolveOptions) -> float:
        """Gap between two pins: the web between their holes, plus the zone
        each may be drilled off by (half of it per hole)."""
        return max(options.min_pin_gap, self.min_web + self.zone)

    def rules(self, options: SolveOptions) -> SolveOptions:
        """The options every stage of the solve obeys (candidates, refinement,
        tolerance intervals, the pin spacing), with the process folded in."""
        return replace(options, pin_clearance=self.clearance(options),
                       min_pin_gap=self.pin_gap(options))

    @property
    def hole_error(self) -> float:
        """Radius (mm) a pin centre may be off: half the zone plus the play."""
        return 0.5 * self.zone + self.fit_play


def first_room(result: Result, process: Process) -> float:
    """Slide room (mm) a search should keep so that the zones may meet the
    requirement, from the design found without room.

    A hole zone of radius e needs every contact i to have ``e sum_j A_ij``
    of interval on each side, within the first order's share of it
    (:func:`_need`). The sensitivity A of the design at hand is the guess:
    its median row, as the rows of the next design differ.
    """
    rows = _row_sums(result)
    s = float(np.median(rows)) if rows is not None and len(rows) else 4.0
    return _need(process.hole_error, max(s, 1.0))


def room_needed(result: Result, process: Process, attempt: int = 0) -> np.ndarray | None:
    """Room (mm) per locator, in the result's order, that the required zone
    needs: a zone of radius e on every hole keeps contact i inside its
    interval when ``e sum_j A_ij`` fits on each side within the first
    order's share (:func:`_need`, :func:`~fixturegen.zones.hole_zones`), with a margin that
    grows per ``attempt`` as the moved design's sensitivity differs. None
    without a plate and clamp to measure it on."""
    rows = _row_sums(result)
    if rows is None:
        return None
    margin = _ROOM_MARGIN[min(attempt, len(_ROOM_MARGIN) - 1)]
    return margin * _need(process.hole_error, rows)


def next_room(room: float, result: Result, process: Process) -> float:
    """A larger room after a search whose design still left a hole short."""
    plate = result.plate
    got = plate.min_zone if plate is not None else None
    if got is None or got <= 0:
        return room * 2.5
    return room * min(3.0, max(1.5, 1.15 * process.zone / got))


def _need(e: float, rows):
    """The interval (mm, each side) a contact needs when every hole may be
    ``e`` off: its first-order slide ``e sum_j A_ij`` (``rows``) within the
    share of the interval the zones give the first order
    (:data:`~fixturegen.zones.FIRST_ORDER`)."""
    return e * rows / FIRST_ORDER


def _row_sums(result: Result) -> np.ndarray | None:
    plate = result.plate
    if plate is None or plate.clamp is None:
        return None
    clamp = [lc.id for lc in result.locators].index(plate.clamp.locator)
    A = sensitivity_of(result, clamp)
    return None if A is None else A.sum(axis=1)


def meets(result: Result, process: Process) -> bool:
    """Do the certified hole zones of the design's plate meet the requirement?

    With no zone required the holes must still take the fit's play: a zone is
    reported as 0 both when a hole may sit exactly where drawn and when the
    play alone already moves a contact out of its interval."""
    plate = result.plate
    if plate is None:
        return False
    z = plate.min_zone
    if z is None or z < process.zone - 1e-9:
        return False
    return process.zone > 0 or not _short_of_play(result, process)


def _short_of_play(result: Result, process: Process) -> list[str]:
    """The locators whose certified interval cannot take the slide that the
    fit's play of every hole gives them (first order, as the zones)."""
    if process.fit_play <= 0 or any(lc.tolerance_mm is None for lc in result.locators):
        return []
    rows = _row_sums(result)
    if rows is None:
        return []
    need = _need(process.fit_play, rows)
    return [lc.id for lc, n in zip(result.locators, need, strict=True)
            if min(lc.tolerance_mm) < n - 1e-9]  # type: ignore[arg-type]


def check(result: Result, process: Process, rules: SolveOptions) -> Buildable:
    """The final design measured against the process: certified hole zones,
    pins clear of the links they do not touch, webs between holes, and a
    clamp. Each reason names the rule and the contact that limit the part."""
    reasons: list[str] = []
    plate = result.plate
    if not result.force_closure or plate is None:
        return Buildable(False, ("no force-closure grasp: no plate",))
    by_id = {lc.id: lc for lc in result.locators}
    holes = plate.holes if process.zone > 0 else ()
    unknown = [h.id for h in holes if h.position_zone is None]
    if unknown:  # one reason, not one per hole: the cause is one setting
        reasons.append(f"{', '.join(unknown)}: no certified position zone "
                       "(solver.tolerances is off)")
    for h in holes:
        if h.position_zone is not None and h.position_zone < process.zone - 1e-9:
            lim = by_id.get(h.limited_by or h.locator, by_id[h.locator])
            minus, plus = lim.tolerance_mm or (0.0, 0.0)
            reasons.append(f"{h.id} ({h.locator}): position zone {h.position_zone:.3f} mm < "
                           f"required {process.zone:g} mm, limited by {lim.id} "
                           f"(certified interval -{minus:.3f}/+{plus:.3f} mm{_ends(lim)})")
    if process.zone <= 0:
        short = _short_of_play(result, process)
        if short:
            reasons.append(f"{', '.join(short)}: the certified interval cannot take the fit's "
                           f"play (plate.fit_play {process.fit_play:g} mm per hole), although "
                           "no position zone is required")
    if plate.clamp is None:
        reasons.append("no locator has room for the clamp: every locator is a fixed pin")
    reasons += _clearances(result, process, rules)
    reasons += _webs(result, process)
    return Buildable(not reasons, tuple(reasons))


def _ends(lc) -> str:
    if lc.interval_ends is None:
        return ""
    return f"; it ends at: {lc.interval_ends[0]} / {lc.interval_ends[1]}"


def _clearances(result: Result, process: Process, rules: SolveOptions) -> list[str]:
    need = process.profile_tolerance
    out = []
    polys = [lk.polygon for lk in result.part.links]
    for lc in result.locators:
        if lc.pin_center is None:
            continue
        r = 0.5 * (lc.pin_diameter or 0.0)
        pin = shapely.Point(lc.pin_center)
        for i, poly in enumerate(polys):
            if i == lc.link - 1:
                continue
            gap = float(poly.distance(pin)) - r
            if gap < need - _CLEAR_EPS:
                out.append(f"{lc.id}: pin {gap:.3f} mm from link {i + 1}, less than "
                           f"part.profile_tolerance {need:g} mm")
    return out


def _webs(result: Result, process: Process) -> list[str]:
    out = []
    locs = [lc for lc in result.locators if lc.pin_center is not None]
    for a in range(len(locs)):
        for b in range(a + 1, len(locs)):
            la, lb = locs[a], locs[b]
            d = math.dist(la.pin_center, lb.pin_center)  # type: ignore[arg-type]
            web = d - 0.5 * ((la.pin_diameter or 0.0) + (lb.pin_diameter or 0.0)) - process.zone
            if web < process.min_web - 1e-6:
                out.append(f"{la.id}/{lb.id}: web {web:.3f} mm between their holes (a zone "
                           f"{process.zone:g} mm off), less than plate.min_web "
                           f"{process.min_web:g} mm")
    return out


def tradeoff_rows(designs: list[tuple[float | None, float]], zones: list[float],
                  final: tuple[float, float, bool]
                  ) -> tuple[tuple[float, float | None], ...]:
    """``(zone, q1)`` rows: the best Q1 among the certified designs whose
    smallest zone is at least ``zone``, never rising with the zone; None where
    no design met on the way leaves it (the search looks no further than the
    requirement, so a row above it may stay unknown). When the chosen design
    is buildable, the row at the required zone is its Q1.

    designs : (smallest zone or None, Q1) of every design certified on the
    way; final : (required zone, Q1 of the chosen design, whether it meets it).
    """
    req, q_final, ok = final
    rows: list[tuple[float, float | None]] = []
    for z in sorted(set(zones) | {req}):
        qs = [q for mz, q in designs if (mz if mz is not None else 0.0) >= z - 1e-9]
        if ok and z <= req + 1e-12:
            qs.append(q_final)  # the chosen design leaves at least the required zone
        if ok and abs(z - req) < 1e-12:
            qs = [q_final]  # the answer at the requirement is the design returned
        rows.append((z, max(qs) if qs else None))
    # never rising with the zone (a design that leaves more also leaves less)
    out: list[tuple[float, float | None]] = []
    for z, q in reversed(rows):
        above = out[-1][1] if out else None
        out.append((z, q if above is None else above if q is None else max(q, above)))
    return tuple(reversed(out))

"""The fixture plate as data: its holes, its clamp and how it maps the drawing.

What :func:`fixturegen.plate.compute_plate` produces and a
:class:`~fixturegen.result.Result` holds: frozen dataclasses and their
``result.json`` form, with no computation behind them, so the result can hold
a plate without importing the code that lays one out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .clamps import ClampEntry
from .options import PlateOptions

__all__ = ["Hole", "ClampCandidate", "Clamp", "Plate", "rotation_matrix", "pin_designation"]


@dataclass(frozen=True)
class Hole:
    """A reamed hole for one fixed pin, plate coordinates (mm)."""

    id: str
    locator: str
    center: tuple[float, float]
    diameter: float
    fit: str
    position_tolerance: float | None
    position_zone: float | None = None  # ISO 1101 zone diameter, 2 x position_tolerance
    limited_by: str | None = None  # the locator whose interval bounds this hole's zone


@dataclass(frozen=True)
class ClampCandidate:
    """Why a locator was or was not taken as the clamp: the catalogue entry that
    fits there (with the force it would be set to), or what blocks every entry."""

    locator: str
    fits: bool
    preload: float | None
    blocked_by: str | None = None
    catalog_id: str | None = None
    set_force: float | None = None


@dataclass(frozen=True)
class Clamp:
    """The clamp: it pushes along ``direction`` (into the part) through its locator.

    center (the locator's pin centre), direction, envelope (4 corners),
    mounting_holes, pad_center: plate coordinates. reactions: fixed locator id ->
    force (N) at the preload. preload_per_newton: worst-case preload per newton
    of disturbance (N/N); set_force: what the shop sets the clamp to (N).
    """

    locator: str
    center: tuple[float, float]
    direction: tuple[float, float]
    preload: float
    reactions: tuple[tuple[str, float], ...]
    envelope: tuple[tuple[float, float], ...]
    mounting_holes: tuple[tuple[float, float], ...]
    thread: str
    load: tuple[float, ...]
    worst_case: bool
    entry: ClampEntry  # the catalogue clamp: its pad, thread and base
    preload_per_newton: float = 0.0
    set_force: float = 0.0
    pad_center: tuple[float, float] = (0.0, 0.0)
    screw_length: int = 0


@dataclass(frozen=True)
class Plate:
    """The plate: ``R(rotation_deg) . (p - origin)`` maps a drawing point p to it."""

    origin: tuple[float, float]
    rotation_deg: float
    size: tuple[float, float]
    thickness: float
    holes: tuple[Hole, ...]
    clamp: Clamp | None
    options: PlateOptions
    candidates: tuple[ClampCandidate, ...] = ()
    warnings: tuple[str, ...] = field(default=())
    pin_length: int = 0
    pin_engagement: float = 0.0
    fastening: tuple[tuple[float, float], ...] = ()
    fastening_screw_length: int = 0
    position_zone_required: float = 0.0

    @property
    def min_zone(self) -> float | None:
        """The smallest hole zone (diameter, mm); None without tolerances."""
        zones = [h.position_zone for h in self.holes]
        known = [z for z in zones if z is not None]
        if not zones or len(known) < len(zones):
            return None
        return float(min(known))

    def to_plate(self, p) -> np.ndarray:
        """Drawing points ``(..., 2)`` in plate coordinates."""
        R = rotation_matrix(self.rotation_deg)
        return (np.asarray(p, float) - np.asarray(self.origin)) @ R.T

    def to_json(self) -> dict[str, Any]:
        def r(x: float, nd: int = 6) -> float:
            return round(float(x), nd)

        def pt(p, nd: int = 6) -> list[float]:
            return [r(p[0], nd), r(p[1], nd)]

        clamp = None
        if self.clamp is not None:
            c = self.clamp
            e = c.entry
            clamp = {"locator": c.locator, "center": pt(c.center), "direction": pt(c.direction, 12),
                     "preload": r(c.preload), "reactions": {k: r(v) for k, v in c.reactions},
                     "envelope": [pt(q) for q in c.envelope],
                     "mounting_holes": [{"center": pt(q), "thread": c.thread}
                                        for q in c.mounting_holes],
                     "load": [r(v) for v in c.load], "worst_case": c.worst_case,
                     "preload_per_newton": r(c.preload_per_newton),
                     "set_force": r(c.set_force, 1),
                     "catalog_id": None if e is None else e.id,
                     "designation": self.options.clamp_designation or (
                         None if e is None else e.designation),
                     "kind": None if e is None else e.kind,
                     "force_range": None if e is None else [r(e.force[0]), r(e.force[1])],
                     "pad_center": pt(c.pad_center),
                     "pad_diameter": None if e is None else r(e.pad_diameter),
                     "stroke": None if e is None else r(e.stroke),
                     "screw_length": c.screw_length}
        return {
            "origin": pt(self.origin), "rotation_deg": r(self.rotation_deg, 9),
            "size": pt(self.size), "thickness": r(self.thickness),
            "material": self.options.material, "margin": r(self.options.margin),
            "position_zone_required": r(self.position_zone_required, 3),
            "holes": [{"id": h.id, "locator": h.locator, "center": pt(h.center),
                       "diameter": r(h.diameter), "fit": h.fit,
                       "position_tolerance": None if h.position_tolerance is None
                       else r(h.position_tolerance, 3),
                       "position_zone": None if h.position_zone is None
                       else r(h.position_zone, 3),
                       "limited_by": h.limited_by} for h in self.holes],
            "clamp": clamp,
            "clamp_candidates": [{"locator": c.locator, "fits": c.fits,
                                  "preload": None if c.preload is None else r(c.preload),
                                  "blocked_by": c.blocked_by, "catalog_id": c.catalog_id,
                                  "set_force": None if c.set_force is None
                                  else r(c.set_force, 1)} for c in self.candidates],
            "pins": {"designation": pin_designation(self), "count": len(self.holes),
                     "length": self.pin_length, "engagement": r(self.pin_engagement)},
            "part_thickness": r(self.options.part.thickness),
            "mounting": {"kind": self.options.mounting, "thread": self.options.mounting_thread,
                         "holes": [pt(q) for q in self.fastening],
                         "screw_length": self.fastening_screw_length},
            "warnings": list(self.warnings),
        }


def rotation_matrix(deg: float) -> np.ndarray:
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def pin_designation(plate: Plate) -> str:
    """The dowel pins as ordered: ``plate.pin``, or ISO 8734 with the computed length
    and the locators' pin diameter (a plate has a hole for every locator but the
    clamp's, so at least three)."""
    if plate.options.pin is not None:
        return plate.options.pin
    return f"ISO 8734 - {plate.holes[0].diameter:g} x {plate.pin_length} - A - St"

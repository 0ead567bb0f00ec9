"""Clamps from a catalogue: the set force, the entry chosen, where it sits.

A clamp is a part one can buy, so the plate takes it from a catalogue
(the built-in ``clamp_catalog.yaml`` shipped with fixturegen, or the user's
``plate.clamp_catalog``). Per locator that could clamp:

- the **set force** is the force the shop sets the clamp to: the worst
  preload per newton of disturbance (N/N) times ``plate.disturbance`` (N)
  times ``plate.safety``, never below ``plate.seating_force`` (and, with a
  configured load, never below ``safety`` times its preload);
- the **entry** is the smallest one (footprint area) whose body fits on the
  plate beside the part and whose force range covers the set force.

Pure geometry here (shapely): the YAML is read by :mod:`fixturegen.config.catalog`
and reaches this module as :class:`ClampEntry` values.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from shapely.geometry import Point as ShapelyPoint
from shapely.geometry import Polygon

__all__ = ["ClampEntry", "Placement", "set_force", "place", "choose_entry", "catalogue_for"]

PAD_ROOM = 1.0  # mm: least gap between the pressure pad and any pin


@dataclass(frozen=True)
class ClampEntry:
    """One catalogue clamp, in its own frame: ``along`` from the pad centre away
    from the part, ``across`` to its left (mm, N)."""

    id: str
    kind: str
    designation: str
    footprint: tuple[float, float]
    mounting_holes: tuple[tuple[float, float], ...]
    mounting_thread: str
    base_thickness: float
    pad_diameter: float
    stroke: float
    force: tuple[float, float]

    @property
    def area(self) -> float:
        return self.footprint[0] * self.footprint[1]

    def covers(self, force: float) -> bool:
        return self.force[0] <= force <= self.force[1]


@dataclass(frozen=True)
class Placement:
    """An entry placed at a locator, drawing coordinates: pad centre, body corners,
    mounting hole centres."""

    entry: ClampEntry
    pad_center: np.ndarray
    envelope: np.ndarray
    holes: np.ndarray


def set_force(per_newton: float, disturbance: float, safety: float, seating: float,
              configured: float = 0.0) -> float:
    """The force to set the clamp to (N): ``max(seating, safety * max(per_newton *
    disturbance, configured))``; ``configured`` is the preload of a configured load."""
    return float(max(seating, safety * max(per_newton * disturbance, configured)))


def place(entry: ClampEntry, contact, normal) -> Placement:
    """``entry`` pushing along ``normal`` (unit, into the part) with its pad touching
    the part at ``contact``."""
    n = np.asarray(normal, float)
    u = -n / np.linalg.norm(n)  # along: away from the part
    v = np.array([-u[1], u[0]])  # across
    pc = np.asarray(contact, float) + u * entry.pad_diameter / 2
    length, width = entry.footprint
    env = np.array([pc + v * width / 2, pc + u * length + v * width / 2,
                    pc + u * length - v * width / 2, pc - v * width / 2])
    holes = np.array([pc + u * a + v * c for a, c in entry.mounting_holes]).reshape(-1, 2)
    return Placement(entry, pc, env, holes)


def _blocked(pl: Placement, obstacles, pins: Sequence[tuple[str, Any, float]],
             min_web: float, hole_major: float, pad_room: float = PAD_ROOM,
             zone: float = 0.0) -> str | None:
    """None when the placed clamp fits, else what it hits: the part or a keep-out
    (body or pad overlapping), a pin (body touching is allowed; the pad keeps
    ``pad_room``; the mounting holes keep ``min_web`` of plate to the pin hole, which
    may sit half the position ``zone`` off)."""
    body = Polygon(pl.envelope).buffer(-1e-6)
    pad = ShapelyPoint(pl.pad_center).buffer(pl.entry.pad_diameter / 2 - 1e-6, quad_segs=32)
    for name, geom in obstacles:
        if body.intersects(geom) or pad.intersects(geom):
            return name
    for pid, centre, r in pins:
        c = np.asarray(centre, float)
        if body.intersects(ShapelyPoint(c).buffer(r, quad_segs=32)):
            return f"pin {pid}"
        if np.linalg.norm(c - pl.pad_center) < r + pl.entry.pad_diameter / 2 + pad_room:
            return f"pin {pid}"
        if len(pl.holes) and np.min(np.linalg.norm(pl.holes - c, axis=1)) < (
                r + hole_major / 2 + min_web + zone / 2):
            return f"pin {pid}"
    return None


def choose_entry(entries: Sequence[ClampEntry], force: float, contact, normal, obstacles,
                 pins, min_web: float, major: dict[str, float],
                 max_footprint: tuple[float, float] | None = None,
                 pad_room: float = PAD_ROOM, zone: float = 0.0
                 ) -> tuple[Placement | None, str | None]:
    """The smallest entry that covers ``force`` and fits, placed; or None and why not.

    ``pins``: (locator id, centre, radius) of every other pin; ``major``: thread
    name -> nominal diameter of the mounting holes."""
    first_reason = None
    if not entries:
        return None, "no catalogue entry (plate.clamp_thread, plate.clamp_catalog)"
    ordered = sorted(entries, key=lambda e: (e.area, e.force[1], e.id))
    covering = [e for e in ordered if e.covers(force)]
    if not covering:
        top = max((e.force[1] for e in entries), default=0.0)
        return None, f"force {force:.3g} N (no catalogue clamp covers it, largest {top:g} N)"
    for entry in covering:
        if max_footprint is not None and (entry.footprint[0] > max_footprint[0]
                                          or entry.footprint[1] > max_footprint[1]):
            first_reason = first_reason or "plate.clamp_envelope"
            continue
        pl = place(entry, contact, normal)
        why = _blocked(pl, obstacles, pins, min_web, major[entry.mounting_thread], pad_room,
                       zone)
        if why is None:
            return pl, None
        first_reason = first_reason or why
    return None, first_reason


def catalogue_for(path: str | None) -> tuple[ClampEntry, ...]:
    """The catalogue ``plate.clamp_catalog`` names (None: the built-in one). The
    YAML is read by the config package, imported here only when no catalogue was
    handed in."""
    from .config.clamp_file import read_entries

    return read_entries(path)

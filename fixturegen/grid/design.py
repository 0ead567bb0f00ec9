"""What a grid design is, and its ``result.json["grid"]`` form (docs/grid.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["GridLocator", "GridClamp", "GridFixture", "GridDesign"]


def _r(x: float, nd: int = 6) -> float:
    return round(float(x), nd)


def _pt(p, nd: int = 6) -> list[float]:
    return [_r(p[0], nd), _r(p[1], nd)]


@dataclass(frozen=True)
class GridLocator:
    """A fixed pin in grid hole ``hole`` (i, j), touching 1-based ``link`` at
    ``point`` with ``normal`` into the material; grid coordinates, mm."""

    id: str
    link: int
    hole: tuple[int, int]
    center: tuple[float, float]
    point: tuple[float, float]
    normal: tuple[float, float]


@dataclass(frozen=True)
class GridClamp:
    """The sliding clamp: pushes along ``normal`` (into the part) at ``point``;
    ``set_force`` (N) is what the shop sets it to, by the plate's rule (the
    worst preload per newton ``preload_per_newton`` times the disturbance and
    the safety factor, at least the seating force), so both fixtures compare."""

    link: int
    point: tuple[float, float]
    normal: tuple[float, float]
    set_force: float
    preload_per_newton: float | None = None


@dataclass(frozen=True)
class GridFixture:
    """One verified design: the pose (per link ``x -> R x + t``, drawing mm to grid
    mm), the change at each hinge, the pins, the clamp and the posed part's Q1."""

    transforms: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...]
    joint_angles_deg: tuple[float, ...]
    locators: tuple[GridLocator, ...]
    clamp: GridClamp
    q1: float
    reference_point: tuple[float, float]
    torque_scale: float
    hinges: tuple[tuple[float, float], ...]

    def matrix(self, link: int) -> np.ndarray:
        """The 2x3 map of 0-based ``link``."""
        return np.array(self.transforms[link], float)

    def apply(self, link: int, pts: np.ndarray) -> np.ndarray:
        """Drawing points ``(N, 2)`` of 0-based ``link`` in grid coordinates."""
        M = self.matrix(link)
        return np.asarray(pts, float) @ M[:, :2].T + M[:, 2]

    def body(self) -> dict[str, Any]:
        return {
            "link_transforms": [[[_r(v, 12) for v in row] for row in M] for M in self.transforms],
            "joint_angles_deg": [_r(a, 9) for a in self.joint_angles_deg],
            "locators": [{"id": lc.id, "link": lc.link, "grid": list(lc.hole),
                          "center": _pt(lc.center, 9), "point": _pt(lc.point, 9),
                          "normal": _pt(lc.normal, 12)} for lc in self.locators],
            "clamp": {"link": self.clamp.link, "point": _pt(self.clamp.point, 9),
                      "normal": _pt(self.clamp.normal, 12),
                      "set_force": _r(self.clamp.set_force, 1),
                      "preload_per_newton": None if self.clamp.preload_per_newton is None
                      else _r(self.clamp.preload_per_newton)},
            "q1": _r(self.q1, 9),
            "reference_point": _pt(self.reference_point, 9),
            "torque_scale": _r(self.torque_scale, 9),
        }


@dataclass(frozen=True)
class GridDesign:
    """The grid search's answer: the best force-closure fixture and alternatives,
    or none with the reason; how the search went (``stopped``: it ran out of
    time, so ``complete`` is false)."""

    pitch: float
    hole_diameter: float
    pin_diameter: float
    max_joint_change_deg: float
    best: GridFixture | None
    alternatives: tuple[GridFixture, ...]
    reason: str | None
    complete: bool
    stats: dict[str, Any]
    seconds: float
    size: tuple[int, int] | None = None
    clamp_envelope: tuple[float, float] = (40.0, 20.0)
    stopped: str | None = None  # why the search ended before its window did (a deadline)

    @property
    def q1(self) -> float | None:
        return None if self.best is None else self.best.q1

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {"pitch": _r(self.pitch), "hole_diameter": _r(self.hole_diameter),
                               "pin_diameter": _r(self.pin_diameter),
                               "max_joint_change_deg": _r(self.max_joint_change_deg)}
        if self.best is None:
            doc.update({"q1": None, "reason": self.reason, "alternatives": []})
        else:
            doc.update(self.best.body())
            doc["alternatives"] = [alt.body() for alt in self.alternatives]
        doc["search"] = {"complete": self.complete, "seconds": _r(self.seconds, 4),
                         **self.stats}
        if self.stopped is not None:
            doc["search"]["stopped"] = self.stopped
        return doc

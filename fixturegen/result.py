"""What a solve produces, and its ``result.json`` form (docs/result-json.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .model import Part
from .options import SolveOptions

if TYPE_CHECKING:
    from .grid.design import GridDesign
    from .plate_model import Plate

SCHEMA = "fixturegen.result/1"


def _r(x: float, nd: int = 6) -> float:
    """Rounding used everywhere a number is shown (JSON, PDF, DXF labels)."""
    return round(float(x), nd)


def _pt(p, nd: int = 6) -> list[float]:
    return [_r(p[0], nd), _r(p[1], nd)]


@dataclass(frozen=True)
class Locator:
    """One frictionless locator: contact ``point`` on ``link`` (1-based) with the
    unit ``normal`` into the material; ``loop``/``s`` place it on the outline
    (loop 0 is the outer loop, arclength ``s`` in mm along the loop)."""

    id: str
    link: int
    point: tuple[float, float]
    normal: tuple[float, float]
    loop: int = 0
    s: float = 0.0
    pin_diameter: float | None = None
    pin_center: tuple[float, float] | None = None
    tolerance_mm: tuple[float, float] | None = None
    force: float | None = None
    interval_ends: tuple[str, str] | None = None  # what ends the interval back and forth


@dataclass(frozen=True)
class LoadCheck:
    """Locator forces (N) that balance a load with the smallest peak force."""

    load: tuple[float, ...]
    forces: tuple[float, ...]
    max_force: float
    max_locator: str
    worst_case: bool = False


@dataclass(frozen=True)
class Buildable:
    """Whether the design can be built to the shop's process, and if not why:
    each reason names the rule and the contact that limit the part."""

    ok: bool
    reasons: tuple[str, ...] = ()


@dataclass(frozen=True)
class Alternative:
    """Another design of the same part, ranked below the chosen one."""

    locators: tuple[Locator, ...]
    q1: float
    min_zone: float | None
    clamp: str | None
    preload: float | None
    buildable: bool


def locator_json(lc: Locator) -> dict[str, Any]:
    """One locator as ``result.json`` writes it."""
    d: dict[str, Any] = {"id": lc.id, "link": lc.link, "point": _pt(lc.point, 9),
                         "normal": _pt(lc.normal, 12)}
    if lc.pin_center is not None:
        d["pin_diameter"] = _r(lc.pin_diameter or 0.0)
        d["pin_center"] = _pt(lc.pin_center)
    if lc.tolerance_mm is not None:
        d["tolerance_mm"] = [_r(lc.tolerance_mm[0], 3), _r(lc.tolerance_mm[1], 3)]
    if lc.interval_ends is not None:
        d["tolerance_ends"] = list(lc.interval_ends)
    if lc.force is not None:
        d["force"] = _r(lc.force)
    return d


@dataclass(frozen=True)
class Result:
    """A solved part: the grasp, its quality and how the search went."""

    part: Part
    options: SolveOptions
    reference_point: tuple[float, float]
    torque_scale: float
    overrides: tuple[str, ...]
    locators: tuple[Locator, ...]
    force_closure: bool
    quality_initial: float
    quality_final: float
    qinf: float
    worst_direction: tuple[float, ...]
    max_force_unit_load: float
    history: tuple[float, ...]
    iterations: int
    seconds: float
    candidates: int
    init_iterations: int = 0
    tolerance_alpha: float | None = None
    load_check: LoadCheck | None = None
    plate: Plate | None = None
    buildable: Buildable | None = None
    tradeoff: tuple[tuple[float, float | None], ...] = ()  # (zone mm, best Q1 leaving it)
    alternatives: tuple[Alternative, ...] = ()
    grid: GridDesign | None = None  # with ``fixture: grid`` (docs/grid.md)

    @property
    def seed(self) -> int:
        return self.options.seed

    @property
    def strategy(self) -> str:
        return self.options.strategy

    @property
    def ratio(self) -> float:
        return self.quality_final / self.quality_initial if self.quality_initial > 0 else float(
            "inf")

    def pin_diameter(self, lc: Locator) -> float:
        """The diameter of the pin at ``lc``: the locator's own (the solver sets it from
        ``options.pin_diameter``, which refuses 0), the options' for a locator built
        without one. Every drawing and the plate ask here."""
        return self.options.pin_diameter if lc.pin_diameter is None else lc.pin_diameter

    def wrenches(self) -> np.ndarray:
        """``(k, m)`` generalized wrenches of the locators (docs/mechanics.md)."""
        from .mechanics import wrenches

        pts = np.array([lc.point for lc in self.locators])
        nrm = np.array([lc.normal for lc in self.locators])
        link = np.array([lc.link - 1 for lc in self.locators])
        return wrenches(pts, nrm, link, self.part.hinge_points,
                        np.array(self.reference_point), self.torque_scale)

    def to_json(self) -> dict[str, Any]:
        """The ``result.json`` document of docs/result-json.md (plus extensions)."""
        part = self.part
        locs = [locator_json(lc) for lc in self.locators]
        doc: dict[str, Any] = {
            "schema": SCHEMA,
            "source": part.source or part.name,
            "units": "mm",
            "links": [{"index": i + 1, "name": lk.name, "area": _r(lk.area),
                       "centroid": _pt(lk.centroid), "holes": len(lk.holes)}
                      for i, lk in enumerate(part.links)],
            "hinges": [{"index": j + 1, "links": [h.links[0] + 1, h.links[1] + 1],
                        "point": _pt(h.point, 9)} for j, h in enumerate(part.hinges)],
            "reference_point": _pt(self.reference_point, 9),
            "torque_scale": _r(self.torque_scale, 9),
            "locators": locs,
            "force_closure": bool(self.force_closure),
            "quality": {"metric": "ferrari_canny_l1", "initial": _r(self.quality_initial, 9),
                        "final": _r(self.quality_final, 9), "qinf": _r(self.qinf, 9),
                        "worst_direction": [_r(v, 9) for v in self.worst_direction],
                        "max_force_unit_load": _r(self.max_force_unit_load, 6)},
            "search": {"seed": self.seed, "strategy": self.strategy,
                       "iterations": self.iterations,
                       "initial_iterations": self.init_iterations,
                       "seconds": _r(self.seconds, 4),
                       "candidates": self.candidates, "restarts": self.options.restarts,
                       "history": [_r(q, 9) for q in self.history]},
            "drawing_units": part.source_units,
        }
        if self.overrides:
            doc["overrides"] = list(self.overrides)
        if self.tolerance_alpha is not None:
            doc["tolerance_alpha"] = self.tolerance_alpha
        if self.load_check is not None:
            chk = self.load_check
            doc["load_check"] = {"load": [_r(v) for v in chk.load],
                                 "forces": [_r(v) for v in chk.forces],
                                 "max_force": _r(chk.max_force),
                                 "max_locator": chk.max_locator, "worst_case": chk.worst_case}
        if self.plate is not None:
            doc["plate"] = self.plate.to_json()
        if self.buildable is not None:
            doc["buildable"] = {"ok": self.buildable.ok, "reasons": list(self.buildable.reasons)}
        if self.tradeoff:
            doc["tradeoff"] = [{"zone": _r(z, 3), "q1": None if q is None else _r(q, 9)}
                               for z, q in self.tradeoff]
        if self.buildable is not None:
            doc["alternatives"] = [
                {"locators": [locator_json(lc) for lc in a.locators], "q1": _r(a.q1, 9),
                 "min_zone": None if a.min_zone is None else _r(a.min_zone, 3),
                 "clamp": a.clamp, "preload": None if a.preload is None else _r(a.preload),
                 "buildable": a.buildable} for a in self.alternatives]
        if self.grid is not None:
            doc["grid"] = self.grid.to_json()
        if part.warnings:
            doc["warnings"] = list(part.warnings)
            doc["import"] = {"warnings": list(part.warnings)}
        if part.index is not None:
            doc["part"] = part.index  # part k of a sheet: output {stem}-{k}
        return doc

"""Every option of a part, declared once: how to read it, solve it and build its plate.

Each field is an :func:`~fixturegen.declare.option` with its type, default,
bounds and description; the YAML schema and docs/config.md (built by
``fixturegen.config``) and the validation of values built in Python all come
from these declarations, so the two ways in cannot drift apart. The nesting
mirrors the YAML: :class:`ImportSettings` is the top level of a part (its
layer patterns in ``layers:``), :class:`SolveOptions` is ``solver:`` (its
``load:`` a :class:`LoadSpec`), :class:`PlateOptions` is ``plate:`` and
:class:`GridOptions` is ``grid:``.
"""

from __future__ import annotations

from dataclasses import dataclass

from .declare import Options, SimplePolygon, option

__all__ = ["STRATEGIES", "ImportSettings", "LoadSpec", "SolveOptions", "PlateOptions",
           "GridOptions", "FIXTURES"]

STRATEGIES = ("default", "paper")
UNITS = ("mm", "cm", "m", "inch", "in", "ft", "um")
CLAMP_PATTERN = r"^(auto|none|L[1-9][0-9]*)$"
#: What a part's fixture is built as: a drilled plate or pins on a modular grid.
FIXTURES = ("plate", "grid")


@dataclass(frozen=True)
class ImportSettings(Options):
    """How to read a drawing (docs/dxf-convention.md). ``join_tol`` defaults to a
    share of the drawing's extent because drafting slop grows with its size."""

    links: str = option("LINK*", section="layers", doc="layers whose closed outlines are links")
    hinges: str = option("HINGE*", section="layers", doc="layers whose marks are hinges")
    keepout: str = option("KEEPOUT*", section="layers",
                          doc="layers whose outlines are keep-outs")
    include_hidden: bool = option(False, section="layers",
                                  doc="also read frozen and switched-off layers")
    hinge_source: str = option("layer", choices=("layer", "holes"),
                               doc="layer (hinge marks) or holes (coincident pin holes)")
    units: str | None = option(None, choices=UNITS,
                               doc="override of the drawing's $INSUNITS (null: honour it)")
    join_tol: float | None = option(None, gt=0,
                                    doc="largest gap closed when chaining open pieces, mm "
                                        "(null: 1e-4 of the drawing's extent, at least 0.01)")
    parts: str = option("one", choices=("one", "each"),
                        doc="one (the drawing is one part) or each (every group of "
                            "hinge-joined links is a part of its own)")
    hole_tol: float = option(0.05, gt=0, doc="largest distance between pin-hole centres "
                                             "that make a hinge, mm")
    flatten_rel: float = option(1e-5, gt=0, lt=0.1,
                                doc="curve flattening error relative to the part size")
    base_link: str | None = option(None, doc="name of the link to make link 1 "
                                             "(null: the documented chain end)")


@dataclass(frozen=True)
class LoadSpec(Options):
    """An external load on the part, for the load check."""

    force: tuple[float, float] = option((0.0, 0.0),
                                        doc="force [fx, fy] at the reference point, N")
    moment: float = option(0.0, doc="moment about the reference point, N·mm")
    hinge_moments: tuple[float, ...] = option((), doc="one moment per hinge, N·mm")


@dataclass(frozen=True)
class SolveOptions(Options):
    """How to search for locators.

    The ``default`` strategy screens ``starts`` random grasps by successive
    halving (every 3 steps the worse half stops) down to ``restarts`` that
    climb to the end, then climbs ``kicks`` perturbed copies of the best ones
    in rounds of iterated local search, and refines the best optima along
    their outlines; ``paper`` is Algorithm 1 as published. Same seed, same
    result.

    ``budget_s`` (anytime search, default strategy): rounds of the default
    search with new seeds, round 0 exactly the search without a budget, until
    the next would pass this many seconds of solve time; the best grasp is
    kept. The result then depends on the machine's speed; for the same seed a
    larger budget runs a longer prefix of the same rounds, so it never gives a
    lower Q1, nor one below no budget.
    """

    strategy: str = option("default", choices=STRATEGIES,
                           doc="default (restarts + refinement) or paper (Algorithm 1)")
    seed: int = option(0, ge=0, doc="seed of every random choice")
    budget_s: float | None = option(None, gt=0,
                                    doc="anytime search: seconds per part, best grasp kept "
                                        "(null: fixed, machine-independent effort)")
    restarts: int = option(32, ge=1, doc="grasps that climb to the end (best one kept)")
    starts: int = option(256, ge=1, doc="random starts, halved every 3 steps down to restarts")
    kicks: int = option(32, ge=0, doc="perturbed copies of the best grasps climbed again, "
                                      "per round (three times as many for 7 to 10 links)")
    candidates: int = option(2000, ge=10, doc="target number of candidate contacts")
    spacing: float | None = option(None, gt=0, doc="candidate spacing along the outline, mm "
                                                   "(null: outline length / candidates)")
    corner_angle_deg: float = option(20.0, ge=0, le=180,
                                     doc="tangent jump that makes a sharp corner, degrees")
    corner_clearance: float | None = option(None, ge=0,
                                            doc="no contact this close to a sharp corner, mm "
                                                "(null: 0.5 % of the part size)")
    use_holes: bool = option(False, doc="allow contacts on holes other than pin holes")
    reference_point: tuple[float, float] | None = option(
        None, doc="override of c [x, y], mm (null: area-weighted centroid)")
    torque_scale: float | None = option(None, gt=0, doc="override of rho, mm (null: farthest "
                                                        "outline point from c)")
    max_iterations: int = option(500, ge=1, doc="cap on improvement steps per start")
    refine: bool = option(True, doc="continuous refinement of contacts")
    pin_diameter: float = option(6.0, ge=0, doc="locator pin diameter, mm")
    pin_clearance: float = option(0.0, ge=0, doc="gap a pin keeps from the other links, mm")
    check_pins: bool = option(True, doc="drop contacts whose pin would overlap the part")
    allowed_links: tuple[int, ...] | None = option(
        None, ge=1, min_items=1, doc="1-based links locators may touch (null: all)")
    reachable: tuple[SimplePolygon, ...] | None = option(
        None, doc="polygons [[x, y], ...] a contact must lie in (null: anywhere)")
    keepouts: tuple[SimplePolygon, ...] = option(
        (), doc="extra keep-out polygons besides the drawing's")
    min_pin_gap: float = option(0.0, ge=0, doc="minimum gap between pins, mm")
    tolerances: bool = option(True, doc="compute locator tolerance intervals")
    tolerance_alpha: float = option(0.5, gt=0, lt=1, doc="intervals keep Q1 >= alpha * Q1_opt")
    load: LoadSpec | None = option(None, doc="external load {force, moment, hinge_moments} "
                                             "(null: worst case only)")


@dataclass(frozen=True)
class PlateOptions(Options):
    """How the plate is laid out and what it is made of (docs/plate.md)."""

    clamp: str = option("auto", pattern=CLAMP_PATTERN, pattern_words="auto, none or L<k>",
                        doc="auto (the locator with room for the clamp body and the smallest "
                            "preload), none, or a locator L<k>")
    clamp_envelope: tuple[float, float] = option(
        (40.0, 20.0), gt=0, le=1000,
        doc="[length, width] of the clamp body, mm, from the clamp's pin "
            "centre outwards along the normal")
    clamp_thread: str = option("M6", doc="thread of the clamp's two mounting holes")
    clamp_designation: str = option("push clamp, body 40 x 20 mm, pressure pad 6 mm",
                                    doc="clamp in the bill of materials")
    margin: float = option(20.0, ge=0, le=1000,
                           doc="plate material round the part, pins and clamp, mm")
    rotation: str = option("0", choices=("0", "auto"), spellings={0: "0"},
                           doc="0 (plate axes = drawing axes) or auto (the smallest plate)")
    thickness: float = option(15.0, gt=0, doc="plate thickness, mm")
    material: str = option("S355J2 steel plate, ground both faces",
                           doc="plate material (bill of materials)")
    fit: str = option("H7", pattern=r"^[A-Za-z]{1,2}[0-9]{1,2}$",
                      pattern_words="an ISO 286 hole fit like H7", doc="ISO fit of the pin holes")
    fit_play: float = option(0.01, ge=0, doc="pin displacement in its hole besides position "
                                             "error (fit play + pin radius deviation), mm")
    min_tolerance: float = option(0.01, ge=0, doc="warn when a hole position tolerance is "
                                                  "below this, mm")
    pin: str = option("ISO 8734 - 6 m6 x 20", doc="dowel pin designation (bill of materials)")


@dataclass(frozen=True)
class GridOptions(Options):
    """The modular grid plate a ``fixture: grid`` design uses (docs/grid.md):
    pins in holes on a square grid, the joint angles as the freedom."""

    pitch: float = option(25.0, gt=0, le=1000, doc="distance between grid holes, mm")
    hole_diameter: float = option(8.0, gt=0, le=100, doc="diameter of the grid holes, mm")
    pin_diameter: float | None = option(None, gt=0, le=100,
                                        doc="locating pin diameter above the plate, mm "
                                            "(null: the hole diameter)")
    max_joint_change_deg: float = option(15.0, ge=0, le=90,
                                         doc="largest change of a joint angle from the "
                                             "drawing, degrees")
    size: tuple[int, int] | None = option(None, ge=1, doc="[holes in x, holes in y] of the "
                                                          "grid plate (null: large enough)")
    clamp_envelope: tuple[float, float] = option(
        (40.0, 20.0), gt=0, le=1000,
        doc="[length, width] of the sliding clamp body, mm, from its pad outwards "
            "along the normal")
    clamp_designation: str = option("sliding grid clamp, body 40 x 20 mm",
                                    doc="clamp in the setup sheet")
    alternatives: int = option(4, ge=0, le=50, doc="designs reported besides the best one")

    @property
    def pin(self) -> float:
        """The pin diameter in use (the hole's when not given)."""
        return self.hole_diameter if self.pin_diameter is None else self.pin_diameter

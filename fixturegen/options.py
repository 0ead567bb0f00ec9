"""Every option of a part, declared once: how to read it, solve it and build its plate.

Each field is an :func:`~fixturegen.declare.option` with its type, default,
bounds and description; the YAML schema and docs/config.md (built by
``fixturegen.config``) and the validation of values built in Python all come
from these declarations, so the two ways in cannot drift apart. The nesting
mirrors the YAML: :class:`ImportSettings` is the top level of a part (its
layer patterns in ``layers:``), :class:`SolveOptions` is ``solver:`` (its
``load:`` a :class:`LoadSpec`), :class:`PlateOptions` is ``plate:`` (its
:class:`PartSpec` the top-level ``part:``) and :class:`GridOptions` is ``grid:``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from .declare import Options, SimplePolygon, option
from .threads import THREAD_PATTERN, THREAD_WORDS, check_thread

__all__ = ["STRATEGIES", "ImportSettings", "LoadSpec", "SolveOptions", "PartSpec",
           "PlateOptions", "GridOptions", "FIXTURES", "Strategy", "Parts", "HingeSource",
           "Fixture"]


class Strategy(StrEnum):
    """``solver.strategy``: the default search, or the paper's Algorithm 1."""

    DEFAULT = "default"
    PAPER = "paper"


class Parts(StrEnum):
    """``parts``: the drawing is one part, or each hinge-joined group is one."""

    ONE = "one"
    EACH = "each"


class HingeSource(StrEnum):
    """``hinge_source``: marks on the hinge layers, or coincident pin holes."""

    LAYER = "layer"
    HOLES = "holes"


class Fixture(StrEnum):
    """``fixture``: a drilled plate, or pins on a modular grid."""

    PLATE = "plate"
    GRID = "grid"


STRATEGIES = tuple(s.value for s in Strategy)
UNITS = ("mm", "cm", "m", "inch", "in", "ft", "um",
         "mil", "uin", "dm", "km", "nm", "yd", "mi", "us_ft", "us_in", "us_yd", "us_mi")
#: Executor kind -> what it is, in the order the docs list them (the config's
#: ``executor.kind``, the CLI's ``--executor`` and the executors' registry).
EXECUTOR_KINDS: dict[str, str] = {"serial": "in this process",
                                  "process": "a pool of worker processes",
                                  "dask": "a dask.distributed cluster"}
CLAMP_PATTERN = r"^(auto|none|L[1-9][0-9]*)$"
#: auto, none, outer, or an fnmatch layer pattern (no blank or control characters
#: at the ends, so a stray space does not quietly match nothing)
BORDERS_PATTERN = r"^[^\s\x00-\x1f](?:[^\x00-\x1f]*[^\s\x00-\x1f])?$"
#: What a part's fixture is built as: a drilled plate or pins on a modular grid.
FIXTURES = tuple(f.value for f in Fixture)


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
    hinge_source: HingeSource = option(HingeSource.LAYER,
                                       choices=tuple(h.value for h in HingeSource),
                               doc="layer (hinge marks) or holes (coincident pin holes)")
    units: str | None = option(None, choices=UNITS,
                               doc="override of the drawing's $INSUNITS (null: honour it)")
    join_tol: float | None = option(None, gt=0, le=1e6,
                                    doc="largest gap closed when chaining open pieces, mm "
                                        "(null: 1e-4 of the drawing's extent, at least 0.01)")
    parts: Parts = option(Parts.ONE, choices=tuple(p.value for p in Parts),
                        doc="one (the drawing is one part) or each (every group of "
                            "hinge-joined links is a part of its own)")
    borders: str = option("auto", pattern=BORDERS_PATTERN,
                          pattern_words="auto, none, outer or a layer-name pattern",
                          doc="auto (a rectangle round nearly every outline, holding parts "
                              "or one part in a drawing frame, without round holes, is a "
                              "sheet border and left out), "
                              "none (every outline may be a part), outer (the rectangle "
                              "round every other outline is a border, evidence or not) or "
                              "a layer-name pattern (every outline on those layers is "
                              "border or title block)")
    min_part_area: float = option(1.0, ge=0, le=1e12,
                                  doc="on a sheet (parts: each or links \"*\"), outlines "
                                      "of less material area are left out (specks), mm2")
    text_rule: bool = option(True, doc="on a sheet, rows of small outlines of "
                                       "one height (vector text, logos) are not parts")
    hole_tol: float = option(0.05, gt=0, le=1000, doc="largest distance between pin-hole centres "
                                             "that make a hinge, mm")
    flatten_rel: float = option(1e-5, gt=0, lt=0.1,
                                doc="curve flattening error relative to the part size")
    base_link: str | None = option(None, doc="name of the link to make link 1 "
                                             "(null: the documented chain end)")


@dataclass(frozen=True)
class LoadSpec(Options):
    """An external load on the part, for the load check."""

    force: tuple[float, float] = option((0.0, 0.0), ge=-1e9, le=1e9,
                                        doc="force [fx, fy] at the reference point, N")
    moment: float = option(0.0, ge=-1e12, le=1e12,
                           doc="moment about the reference point, N·mm")
    hinge_moments: tuple[float, ...] = option((), ge=-1e12, le=1e12,
                                              doc="one moment per hinge, N·mm")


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

    strategy: Strategy = option(Strategy.DEFAULT, choices=STRATEGIES,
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
    spacing: float | None = option(None, gt=0, le=1e6,
                                   doc="candidate spacing along the outline, mm "
                                       "(null: outline length / candidates)")
    corner_angle_deg: float = option(20.0, ge=0, le=180,
                                     doc="tangent jump that makes a sharp corner, degrees")
    corner_clearance: float | None = option(None, ge=0, le=1e6,
                                            doc="no contact this close to a sharp corner, mm "
                                                "(null: 0.5 % of the part size)")
    use_holes: bool = option(False, doc="allow contacts on holes other than pin holes")
    reference_point: tuple[float, float] | None = option(
        None, ge=-1e12, le=1e12, doc="override of c [x, y], mm (null: area-weighted centroid)")
    torque_scale: float | None = option(None, ge=1e-6, le=1e12,
                                        doc="override of rho, mm (null: farthest "
                                            "outline point from c)")
    max_iterations: int = option(500, ge=1, doc="cap on improvement steps per start")
    refine: bool = option(True, doc="continuous refinement of contacts")
    pin_diameter: float = option(6.0, gt=0, le=1e6, doc="locator pin diameter, mm")
    pin_clearance: float | None = option(
        None, ge=0, le=1e6,
        doc="gap a pin keeps from the other links beyond part.profile_tolerance, mm "
            "(null: the profile tolerance again, as the part may seat that far over)")
    check_pins: bool = option(True, doc="drop contacts whose pin would overlap the part")
    allowed_links: tuple[int, ...] | None = option(
        None, ge=1, min_items=1, doc="1-based links locators may touch (null: all)")
    reachable: tuple[SimplePolygon, ...] | None = option(
        None, doc="polygons [[x, y], ...] a contact must lie in (null: anywhere)")
    keepouts: tuple[SimplePolygon, ...] = option(
        (), doc="extra keep-out polygons besides the drawing's")
    min_pin_gap: float = option(0.0, ge=0, le=10_000, doc="minimum gap between pins, mm")
    tolerances: bool = option(True, doc="compute locator tolerance intervals")
    tolerance_alpha: float = option(0.5, gt=0, lt=1, doc="intervals keep Q1 >= alpha * Q1_opt")
    load: LoadSpec | None = option(None, doc="external load {force, moment, hinge_moments} "
                                             "(null: worst case only)")
    alternatives: int = option(3, ge=0, le=20, doc="ranked alternative designs reported besides "
                                                   "the chosen one (each differs in at least "
                                                   "two contacts)")


@dataclass(frozen=True)
class PartSpec(Options):
    """What the drawing does not say about the part: how it is made (YAML ``part:``)."""

    thickness: float = option(3.0, gt=0, le=1000, doc="part thickness, mm (dowel pin length)")
    profile_tolerance: float = option(
        0.1, ge=0, le=1e6, doc="how far the real outline may lie from the drawn one, mm "
                              "(0.1: laser or waterjet cut)")


@dataclass(frozen=True)
class PlateOptions(Options):
    """How the plate is laid out, clamped, fastened and drawn (docs/plate.md).

    ``part`` is the top-level YAML section ``part:`` (it describes the part, not the
    plate, but only the plate uses it)."""

    clamp: str = option("auto", pattern=CLAMP_PATTERN, pattern_words="auto, none or L<k>",
                        doc="auto (the locator where a catalogue clamp fits, smallest "
                            "preload), none, or a locator L<k>")
    clamp_catalog: str | None = option(None, doc="clamp catalogue YAML file, relative to the "
                                                 "config (null: the built-in catalogue)")
    clamp_envelope: tuple[float, float] | None = option(
        None, gt=0, le=1000,
        doc="largest clamp body [length, width], mm, from the pad centre outwards along the "
            "normal (null: any catalogue size)")
    clamp_thread: str | None = option(None, pattern=THREAD_PATTERN, pattern_words=THREAD_WORDS,
                                      check=check_thread,
                                      doc="only catalogue clamps with this mounting thread "
                                          "(null: any)")
    clamp_designation: str | None = option(None, doc="the clamp in the bill of materials (null: "
                                                     "the catalogue entry's designation)")
    disturbance: float = option(20.0, gt=0, le=1e6,
                                doc="force the part must resist while it is worked on, N")
    safety: float = option(2.0, ge=1, le=100, doc="factor on the clamp force")
    seating_force: float = option(10.0, gt=0, le=1e6,
                                  doc="least clamp set force (seats the part on the pins), N")
    min_web: float = option(2.0, ge=0, le=1e6,
                            doc="least plate material between two holes, and between a pin "
                                "hole and the clamp's holes, mm")
    margin: float = option(20.0, ge=0, le=1e6,
                           doc="plate material round the part, pins and clamp, mm")
    rotation: str = option("0", choices=("0", "auto"), spellings={0: "0"},
                           doc="0 (plate axes = drawing axes) or auto (the smallest plate)")
    thickness: float = option(15.0, gt=0, le=500, doc="plate thickness, mm")
    material: str = option("S355J2 steel plate, ground both faces",
                           doc="plate material (bill of materials)")
    mounting: str = option("corners", choices=("corners", "none"),
                           doc="corners (four counterbored holes for ISO 4762 screws to a "
                               "machine table) or none")
    mounting_thread: str = option("M8", pattern=THREAD_PATTERN, pattern_words=THREAD_WORDS,
                                  check=check_thread, doc="screws of the plate's corner holes")
    fit: str = option("H7", pattern=r"^[A-Za-z]{1,2}[0-9]{1,2}$",
                      pattern_words="an ISO 286 hole fit like H7", doc="ISO fit of the pin holes")
    fit_play: float = option(0.01, ge=0, le=100,
                             doc="pin displacement in its hole besides position "
                                 "error (fit play + pin radius deviation), mm")
    min_tolerance: float = option(0.01, ge=0, le=100,
                                  doc="warn when a hole position zone radius is below this, mm")
    position_zone_required: float = option(
        0.05, ge=0, le=1e6, doc="diameter of the ISO 1101 position zone the shop holds on a pin "
                               "hole, mm (0: no requirement); the grasp is chosen to leave it")
    pad_room: float = option(1.0, ge=0, le=1e6, doc="least gap between the clamp's pad and any "
                                                    "pin, mm")
    tradeoff_zones: tuple[float, ...] = option(
        (0.0, 0.02, 0.05, 0.1, 0.2), ge=0, le=1e6, min_items=1,
        doc="zone diameters (mm) of the Q1 price table (the required zone is added)")
    pin: str | None = option(None, doc="dowel pin designation (null: ISO 8734 - d x L - A - St, "
                                       "L from the plate, the engagement and the part)")
    pin_engagement: float | None = option(None, gt=0, le=500,
                                          doc="depth of the dowel pin in the plate, mm (null: "
                                              "the plate thickness, at most 2.5 pin diameters)")
    drawing_number: str | None = option(None, doc="drawing number in the title block (null: "
                                                  "FG-<part name>)")
    revision: str = option("A", doc="drawing revision")
    drawn_by: str | None = option(None, doc="drawn by, title block (null: left blank)")
    date: str | None = option(None, doc="date in the title block (null: today, UTC)")
    part: PartSpec = option(PartSpec(), section="part", doc="the part (YAML: top-level part:)")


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

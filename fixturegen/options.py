"""Solver options: one frozen value, every field with a documented default.

The YAML config (``fixturegen.config``) maps onto this; the core never reads
YAML itself.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .errors import ConfigError

STRATEGIES = ("default", "paper")


@dataclass(frozen=True)
class LoadSpec:
    """An external load on the part: a force (N) at the reference point and a
    moment (N·mm) about it; hinge moments (N·mm) optional, one per hinge."""

    force: tuple[float, float] = (0.0, 0.0)
    moment: float = 0.0
    hinge_moments: tuple[float, ...] = ()


@dataclass(frozen=True)
class SolveOptions:
    """How to search for locators.

    strategy: ``default`` (batched best-improvement with restarts and
        continuous refinement) or ``paper`` (Algorithm 1 as published).
    seed: seed of every random choice; same seed, same result.
    restarts: grasps of the default strategy that climb to the end (best kept).
    starts: random starts screened by successive halving down to ``restarts``
        (every 3 steps the worse half of the climbing grasps stops).
    kicks: perturbed copies of the best grasps climbed again, per round (two
        rounds of iterated local search after the starts).
    candidates: target number of candidate contacts when ``spacing`` is unset
        (spacing = total outline length / candidates).
    spacing: distance between candidate contacts along the outline, mm.
    corner_angle_deg: a tangent jump larger than this is a sharp corner.
    corner_clearance: no candidate closer than this (mm, along the outline) to a
        sharp corner; default 0.5 % of the part's size.
    use_holes: allow contacts on holes other than hinge pin holes.
    reference_point, torque_scale: overrides of c and rho (docs/mechanics.md).
    max_iterations: cap on improvement steps per start.
    refine: continuous refinement of each contact along its edge.
    pin_diameter: locator pin diameter, mm.
    pin_clearance: gap a pin must keep from every link other than the one it
        touches, mm.
    check_pins: drop candidates whose tangent pin would overlap the part.
    allowed_links: 1-based links locators may touch (None: all).
    reachable: polygons (lists of (x, y), mm) a contact must lie in (None: anywhere).
    keepouts: extra keep-out polygons (lists of (x, y), mm) besides the drawing's.
    min_pin_gap: minimum gap between two pins, mm (centre distance >= diameter + gap).
    tolerances: compute locator tolerance intervals.
    tolerance_alpha: intervals keep Q1 >= alpha * Q1_opt.
    load: external load for the load check (None: worst case only).
    budget_s: anytime search (default strategy): independent rounds of a
        smaller search, each refined, until the next would pass this many
        seconds of solve time; the best grasp is kept (None: the fixed,
        machine-independent default effort). The result then depends on the
        machine's speed; for the same seed a larger budget runs a longer
        prefix of the same rounds, so it never gives a lower Q1.
    """

    strategy: str = "default"
    seed: int = 0
    restarts: int = 32
    starts: int = 256
    kicks: int = 32
    candidates: int = 2000
    spacing: float | None = None
    corner_angle_deg: float = 20.0
    corner_clearance: float | None = None
    use_holes: bool = False
    reference_point: tuple[float, float] | None = None
    torque_scale: float | None = None
    max_iterations: int = 500
    refine: bool = True
    pin_diameter: float = 6.0
    pin_clearance: float = 0.0
    check_pins: bool = True
    allowed_links: tuple[int, ...] | None = None
    reachable: tuple[tuple[tuple[float, float], ...], ...] | None = None
    keepouts: tuple[tuple[tuple[float, float], ...], ...] = ()
    min_pin_gap: float = 0.0
    tolerances: bool = True
    tolerance_alpha: float = 0.5
    load: LoadSpec | None = field(default=None)
    budget_s: float | None = None

    def __post_init__(self) -> None:
        problems = []
        if self.strategy not in STRATEGIES:
            problems.append(f"strategy must be one of {', '.join(STRATEGIES)}")
        if self.restarts < 1:
            problems.append("restarts must be >= 1")
        if self.starts < 1:
            problems.append("starts must be >= 1")
        if self.candidates < 10:
            problems.append("candidates must be >= 10")
        if self.spacing is not None and self.spacing <= 0:
            problems.append("spacing must be > 0")
        if self.torque_scale is not None and self.torque_scale <= 0:
            problems.append("torque_scale must be > 0")
        if self.pin_diameter < 0:
            problems.append("pin_diameter must be >= 0")
        if not 0 < self.tolerance_alpha < 1:
            problems.append("tolerance_alpha must be in (0, 1)")
        if self.max_iterations < 1:
            problems.append("max_iterations must be >= 1")
        if self.budget_s is not None and not self.budget_s > 0:
            problems.append("budget_s must be > 0")
        if problems:
            raise ConfigError("; ".join(problems))

    def with_changes(self, **changes) -> SolveOptions:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

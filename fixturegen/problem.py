"""``Problem``: what every step of ``solve`` shares, fixed before the search.

The frame (c, rho), the candidate contacts in the canonical order, the filter
that decides which contacts are usable and the wrench function of the
canonical frame travel together from the sampling to the tolerances, so no
step re-derives them and no helper needs a dozen arguments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .candidates import CandidateFilter, Candidates, sample_candidates
from .canonical import CanonicalFrame
from .model import Part
from .options import SolveOptions
from .search import Pool

__all__ = ["Problem", "frame"]


def frame(part: Part, options: SolveOptions) -> tuple[np.ndarray, float, tuple[str, ...]]:
    """Reference point c, torque scale rho and which of them were overridden."""
    overrides = []
    if options.reference_point is not None:
        c = np.asarray(options.reference_point, float)
        overrides.append("reference_point")
    else:
        c = part.reference_point
    if options.torque_scale is not None:
        rho = float(options.torque_scale)
        overrides.append("torque_scale")
    else:
        rho = part.torque_scale(c)
    return c, rho, tuple(overrides)


@dataclass(frozen=True, eq=False)
class Problem:
    """A part, its options and everything derived from them for the search.

    c, rho, overrides : the frame (:func:`frame`); canon : the canonical frame
    the search computes in; candidates : the usable contacts, in the
    canonical order; filt : the rules that admitted them (the refinement and
    the tolerances obey the same); room : mm each contact of the search must
    be free to slide either way under every rule, and each pair of pins to
    spare (0 for the unconstrained search; see :mod:`fixturegen.buildable`).
    """

    part: Part
    options: SolveOptions
    c: np.ndarray
    rho: float
    overrides: tuple[str, ...]
    canon: CanonicalFrame
    candidates: Candidates
    filt: CandidateFilter
    room: float = 0.0

    @classmethod
    def of(cls, part: Part, options: SolveOptions, room: float = 0.0) -> Problem:
        """Frame the part and sample its candidates (the first two steps)."""
        c, rho, overrides = frame(part, options)
        cand, filt = sample_candidates(part, options, room)
        canon = CanonicalFrame.of(cand.points, cand.link, c, rho) if len(cand) else \
            CanonicalFrame(np.asarray(c, float), float(rho), np.eye(2))
        cand = cand.take(canon.order(cand.points, cand.link))
        return cls(part, options, np.asarray(c, float), float(rho), overrides, canon, cand, filt,
                   float(room))

    @property
    def k(self) -> int:
        """Number of locators, n + 3."""
        return self.part.dof + 1

    @property
    def pin_dist(self) -> float:
        """Smallest allowed distance between two pin centres in the search:
        the rule, plus the room of both pins."""
        return self.rule_pin_dist + 2.0 * self.room

    @property
    def rule_pin_dist(self) -> float:
        """Smallest allowed distance between two pin centres (the rule)."""
        return self.options.pin_diameter + self.options.min_pin_gap

    @property
    def rules(self) -> CandidateFilter:
        """The rules themselves, without the room (tolerance intervals)."""
        return self.filt.without_room()

    @property
    def sense(self) -> float:
        """+1, or -1 when the canonical frame mirrors the drawing."""
        return float(np.sign(np.linalg.det(self.canon.R)))

    def wrench_of(self, cs: Candidates) -> np.ndarray:
        """Wrenches ``(N, m)`` of contacts in the canonical frame."""
        return self.canon.wrenches(cs.points, cs.normals, cs.link, self.part.hinge_points)

    def order(self, cs: Candidates) -> np.ndarray:
        """The canonical order of any contacts (a mirrored outline runs the other way)."""
        return self.canon.order(cs.points, cs.link)

    def pool(self, cs: Candidates) -> Pool:
        """The search pool of contacts ``cs``: augmented wrenches, pin centres,
        the pin spacing and the links."""
        W = self.wrench_of(cs)
        centres = cs.pin_centers(self.options.pin_diameter)
        return Pool(np.column_stack([W, np.ones(len(W))]), centres, self.pin_dist, cs.link)

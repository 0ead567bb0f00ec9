"""The free-pin grasps a grid design starts from.

The solver's optimum first; then the distinct local optima of a shorter run
of the same search with the grid's pin diameter (a grid pin is often larger
than the solver's), which give other hole patterns when the optimum's pins
cannot all be brought onto grid holes.
"""

from __future__ import annotations

import numpy as np

from ..climb import Effort, default_search
from ..errors import FixturegenError
from ..problem import Problem

__all__ = ["grasp_seeds"]

#: The shorter search: starts, restarts, kicks; and how many optima to keep.
STARTS, RESTARTS, KICKS, OPTIMA = 64, 8, 8, 4


def grasp_seeds(result, pin_diameter: float) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(link (k,), points (k, 2), normals (k, 2))`` per grasp, the optimum first."""
    out = [(np.array([lc.link - 1 for lc in result.locators]),
            np.array([lc.point for lc in result.locators], float),
            np.array([lc.normal for lc in result.locators], float))]
    opts = result.options.with_changes(pin_diameter=pin_diameter, restarts=RESTARTS,
                                       kicks=KICKS, starts=STARTS, tolerances=False)
    try:
        problem = Problem.of(result.part, opts)
        if len(problem.candidates) < problem.k:
            return out
        pool = problem.pool(problem.candidates)
        found = default_search(pool, problem.k, Effort(opts.seed, RESTARTS, opts.max_iterations,
                                                       KICKS, STARTS, polish=OPTIMA))
    except FixturegenError:
        return out
    for idx, q, _ in found.optima[:OPTIMA]:
        if q <= 0:
            continue
        cs = problem.candidates.take(np.asarray(idx))
        out.append((np.asarray(cs.link), np.asarray(cs.points), np.asarray(cs.normals)))
    return out

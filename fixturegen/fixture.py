"""Making the grasp buildable: locator tolerances and the load check.

Tolerances follow the sufficient condition proven in mechanics.md: with the
outward unit facet normals ``u_j`` of the optimal simplex and ``r = alpha * Q``,
a locator may sit anywhere on its outline stretch where ``u_j . w'_i >= r``
for every ``j != i``; any combination of such placements keeps ``Q1 >= r``.
Intervals also end where the pin would no longer fit (same rules as the
candidates), so every placement inside them is buildable.
"""

from __future__ import annotations

from dataclasses import replace
import numpy as np

from .candidates import Candidates, CandidateFilter
from .mechanics import min_peak_forces, simplex_facets, zonotope_facet
from .result import LoadCheck, Result

__all__ = ["finish", "tolerance_intervals", "load_vector"]


def _stretch(ok: np.ndarray) -> int:
    """Number of leading True values."""
    bad = np.nonzero(~ok)[0]
    return int(bad[0]) if len(bad) else len(ok)


def tolerance_intervals(result: Result, filt: CandidateFilter, wrench_of,
                        alpha: float) -> list[tuple[float, float]]:
    """(minus, plus) in mm for each locator; plus runs along the loop direction."""
    part = result.part
    Wk = result.wrenches()
    U, _ = simplex_facets(Wk)
    r = alpha * result.quality_final
    step = filt.spacing / 16.0
    out = []
    for i, lc in enumerate(result.locators):
        loop = part.links[lc.link - 1].loops[lc.loop]
        others = np.delete(U, i, axis=0)
        reach = 0.5 * loop.length
        n_steps = max(1, int(reach / step))
        ext = []
        for sign in (-1.0, 1.0):
            s = lc.s + sign * step * np.arange(1, n_steps + 1)
            pts, nrm = loop.normals(s)
            cand = Candidates(pts, nrm, np.full(len(s), lc.link - 1), np.full(len(s), lc.loop),
                              np.mod(s, loop.length))
            good = _stretch(np.all(wrench_of(cand) @ others.T >= r, axis=1))
            if good:
                good = _stretch(filt.mask(cand.take(np.arange(good))))
            # back off one step: the condition is only known at the samples
            ext.append(max(0.0, (good - 1) * step))
        out.append((ext[0], ext[1]))
    return out


def load_vector(result: Result) -> np.ndarray:
    """The configured load as a generalized wrench in the scaled coordinates."""
    spec = result.options.load
    m = result.part.dof
    v = np.zeros(m)
    v[0], v[1] = spec.force
    v[2] = spec.moment / result.torque_scale
    for j, hm in enumerate(spec.hinge_moments[: m - 3]):
        v[3 + j] = hm / result.torque_scale
    return v


def finish(result: Result, filt: CandidateFilter, wrench_of) -> Result:
    """Add tolerances and the load check to a solved grasp."""
    opts = result.options
    if not result.force_closure:
        return result
    locators = result.locators
    alpha = None
    if opts.tolerances:
        alpha = opts.tolerance_alpha
        tols = tolerance_intervals(result, filt, wrench_of, alpha)
        locators = tuple(replace(lc, tolerance_mm=t) for lc, t in zip(locators, tols))
    Wk = result.wrenches()
    if opts.load is not None:
        load, worst = load_vector(result), False
    else:
        _, u = zonotope_facet(Wk)
        load, worst = -u, True  # the unit load that needs the largest peak force
    check = None
    solved = min_peak_forces(Wk, load)
    if solved is not None:
        forces, peak = solved
        top = int(np.argmax(forces))
        check = LoadCheck(tuple(map(float, load)), tuple(map(float, forces)), peak,
                          locators[top].id, worst)
        locators = tuple(replace(lc, force=float(f)) for lc, f in zip(locators, forces))
    return replace(result, locators=locators, tolerance_alpha=alpha, load_check=check)

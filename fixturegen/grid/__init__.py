"""Fixtures on a modular grid plate: n + 2 pins in grid holes, one sliding clamp.

``design_grid(result, options)`` takes a solved part (its free-pin optimum is
the seed) and returns a :class:`GridDesign`: the part posed (moved rigidly and
its joints opened or closed within a limit) so that n + 2 pins in grid holes
touch it, the clamp placed for the largest Q1 of the posed part, ranked
designs, or the reason none was found. numpy, scipy and shapely only.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from ..options import GridOptions
from .budget import Deadline
from .design import GridClamp, GridDesign, GridFixture, GridLocator
from .pose import Chain, link_maps
from .search import Seed, assignments, check_pose, solve_poses
from .seeds import grasp_seeds

if TYPE_CHECKING:
    from ..result import Result

__all__ = ["design_grid", "with_grid", "GridDesign", "GridFixture", "GridLocator", "GridClamp"]

#: Assignments solved exactly per seed and clamp choice (best predicted first).
TOP = 1000
#: Designs after which no further seed grasp is tried.
ENOUGH = 12


def design_grid(result: Result, options: GridOptions | None = None, *,
                method: str = "auto", deadline: float | None = None) -> GridDesign:
    """The best force-closure grid fixture of ``result``'s part: for one link every
    3-pin pose of the window (``method="auto"``), else near the free-pin optima
    (always so with ``method="seeded"``, which tests compare with the complete one).

    ``deadline`` (a :data:`fixturegen.grid.budget.clock` value): the search stops
    there with the best design so far, incomplete, and says so
    (``search.stopped``), so a long search never makes the part time out."""
    from .clamp import ClampSites

    opts = options or GridOptions()
    t0 = time.perf_counter()
    part = result.part
    radius = 0.5 * opts.pin
    limit = math.radians(opts.max_joint_change_deg)
    stats: dict = {"seeds": 0, "assignments": 0, "solved": 0, "rejected": {}, "verified": 0}
    stop = Deadline(deadline)

    def design(best, alternatives, reason, complete=False):
        stopped = None
        if stats.get("stopped"):
            stopped = (f"stopped at the part's deadline after {time.perf_counter() - t0:.1f} s "
                       "(the part's timeout less the room its reports need)")
            if best is None:
                reason = f"the search {stopped}, before it found a design: {reason}"
            else:
                stopped += ": the best design found so far"
        return GridDesign(opts.pitch, opts.hole_diameter, opts.pin, opts.max_joint_change_deg,
                          best, tuple(alternatives), reason, complete and stopped is None,
                          stats, time.perf_counter() - t0, opts.size, opts.clamp_envelope,
                          stopped)

    if part.n == 1 and method == "auto":  # rigid: every 3-pin pose of the window, no seed
        return _rigid(result, opts, design, stats, stop)
    if not result.force_closure or len(result.locators) != part.n + 3:
        return design(None, [], "the free-pin search found no force-closure grasp to start from")
    chain = Chain(part)
    sites = ClampSites.of(result)
    found: dict[tuple, GridFixture] = {}
    k = part.n + 3
    late = stop.passed()  # the seeds are a search of their own
    if late:
        stats["stopped"] = True
    seeds = [] if late else grasp_seeds(result, opts.pin)
    tasks = [(g, lnk, pts, nrm, clamp_at) for g, (lnk, pts, nrm) in enumerate(seeds)
             for clamp_at in range(k)]
    for g, lnk, pts, nrm, clamp_at in tasks:
        if clamp_at == 0 and g > 0 and len(found) >= ENOUGH:
            break  # enough designs from the grasps so far: the rest would cost time
        if stop.passed():
            stats["stopped"] = True
            break
        keep = np.array([i for i in range(k) if i != clamp_at])
        seed = Seed(lnk[keep], pts[keep], nrm[keep])
        stats["seeds"] += 1
        q0s, hole_sets = assignments(chain, seed, radius, opts.pitch, limit, TOP)
        _verify(chain, sites, opts, seed.link, q0s, hole_sets, stats, found, stop)
    return _ranked(found, opts, stats, design,
                   f"no force-closure grid fixture within {opts.max_joint_change_deg:g} "
                   "degrees of joint change near the free-pin optima")


def _rigid(result: Result, opts: GridOptions, design, stats, stop: Deadline) -> GridDesign:
    """n = 1: every pose of the window with three pins tangent (rigid.py), verified
    a first hole at a time (so a deadline leaves the best of those so far)."""
    from .clamp import ClampSites
    from .rigid import pose_chunks

    chain = Chain(result.part)
    radius = 0.5 * opts.pin
    sites = ClampSites.of(result)
    counts = {"hole_triples": 0, "element_triples": 0, "roots": 0}
    found: dict[tuple, GridFixture] = {}
    link = np.zeros(3, dtype=np.int64)
    rejected = stats["rejected"]
    for poses in pose_chunks(result.part, radius, opts.pitch, counts, stop.passed):
        stats.update(counts)
        if not poses or stats.get("stopped"):
            continue
        q0s = np.array([q for q, _ in poses])
        hole_sets = np.array([h for _, h in poses])
        gaps, _ = chain.contacts_batch(q0s, link, (hole_sets * opts.pitch).astype(float), radius)
        near = np.max(np.abs(gaps), axis=1) < 0.5  # roots of an element's extension: not poses
        key = "tangent to an element's extension only"
        rejected[key] = rejected.get(key, 0) + int(np.sum(~near))
        _verify(chain, sites, opts, link, q0s[near], hole_sets[near], stats, found, stop)
        if stats.get("stopped"):
            break
    stats.update(counts)
    return _ranked(found, opts, stats, design, f"no force-closure 3-pin grid fixture in the "
                   f"window ({counts['hole_triples']} hole triples, "
                   f"{counts['element_triples']} element triples, {counts['roots']} poses)",
                   complete=True)


def _verify(chain: Chain, sites, opts: GridOptions, link: np.ndarray, q0s: np.ndarray,
            hole_sets: np.ndarray, stats: dict, found: dict, stop: Deadline) -> None:
    """Solve the assignments exactly, check them and keep the fixtures in ``found``
    (until ``stop`` passes: ``stats["stopped"]``)."""
    radius = 0.5 * opts.pin
    limit = math.radians(opts.max_joint_change_deg)
    rejected = stats["rejected"]
    stats["assignments"] += len(q0s)
    if not len(q0s):
        return
    qs, ok = solve_poses(chain, link, (hole_sets * opts.pitch).astype(float), radius, q0s, limit)
    rejected["no tangent pose"] = rejected.get("no tangent pose", 0) + int(np.sum(~ok))
    for q, holes in zip(qs[ok], hole_sets[ok], strict=True):
        if stop.passed():
            stats["stopped"] = True
            return
        stats["solved"] += 1
        why = check_pose(chain, q, link, (holes * opts.pitch).astype(float), radius, limit)
        fixture = None
        if why is None:
            fixture, why = _fixture(chain, sites, opts, q, link, holes, radius)
        if why is not None:
            rejected[why] = rejected.get(why, 0) + 1
            continue
        assert fixture is not None
        stats["verified"] += 1
        rel = holes - holes.min(0)
        key = (tuple(sorted(map(tuple, rel))), tuple(np.round(q[3:], 4)),
               round(float(q[2]) % (math.pi / 2), 4))
        if key not in found or found[key].q1 < fixture.q1:
            found[key] = fixture


def _ranked(found: dict, opts: GridOptions, stats: dict, design, none: str,
            complete: bool = False) -> GridDesign:
    ranked = sorted(found.values(), key=lambda f: -f.q1)
    if not ranked:
        why = ", ".join(f"{v} {k}" for k, v in sorted(stats["rejected"].items()) if v) or "none"
        return design(None, [], f"{none} ({stats['assignments']} hole assignments solved; "
                      f"rejected: {why})", complete)
    return design(ranked[0], ranked[1:1 + opts.alternatives], None, complete)


def with_grid(result: Result, options: GridOptions | None = None, *,
              deadline: float | None = None) -> Result:
    """``result`` with its grid design (``result.grid``). The drilled plate's
    verdict and zone trade-off are dropped: a grid fixture is judged by its
    design (the plate stays as the free-pin yardstick, not as what is built)."""
    from dataclasses import replace

    return replace(result, grid=design_grid(result, options, deadline=deadline), buildable=None,
                   tradeoff=())


def _fixture(chain: Chain, sites, opts: GridOptions, q: np.ndarray, link: np.ndarray,
             holes: np.ndarray, radius: float) -> tuple[GridFixture | None, str | None]:
    """The verified fixture of a tangent pose: clamp, Q1, window; or why not."""
    from ..mechanics import wrenches
    from .window import fit_window

    centres = (holes * opts.pitch).astype(float)
    _, points, normals, _ = chain.contacts(q, link, centres, radius)
    c, rho = chain.frame(q)
    H = chain.posed_hinges(q)
    W = wrenches(points, normals, link, H, c, rho)
    clamp = sites.place(chain, q, W, centres, radius, opts.clamp_envelope, H, c, rho)
    if clamp is None:
        return None, "no clamp place with force closure"
    shift = fit_window(chain, q, holes, radius, opts)
    if shift is None:
        return None, "outside the grid plate"
    q = q.copy()
    q[:2] += shift * opts.pitch
    holes = holes + shift
    off = shift * opts.pitch
    alpha, t = link_maps(q, chain.c, chain.hinges)
    transforms = tuple(((math.cos(a), -math.sin(a), float(tt[0])),
                        (math.sin(a), math.cos(a), float(tt[1])))
                       for a, tt in zip(alpha, t, strict=True))
    order = np.argsort(link, kind="stable")
    locs = tuple(GridLocator(f"L{r + 1}", int(link[i]) + 1, (int(holes[i, 0]), int(holes[i, 1])),
                             tuple(map(float, holes[i] * opts.pitch)),  # type: ignore[arg-type]
                             tuple(map(float, points[i] + off)),  # type: ignore[arg-type]
                             tuple(map(float, normals[i])))  # type: ignore[arg-type]
                 for r, i in enumerate(order))
    cl, q1, force, per_newton = clamp
    grid_clamp = GridClamp(int(cl[0]) + 1, (float(cl[1][0] + off[0]), float(cl[1][1] + off[1])),
                           (float(cl[2][0]), float(cl[2][1])), force, per_newton)
    fixture = GridFixture(transforms, tuple(math.degrees(v) for v in q[3:]), locs, grid_clamp,
                          q1, (float(c[0] + off[0]), float(c[1] + off[1])), float(rho),
                          tuple((float(h[0] + off[0]), float(h[1] + off[1])) for h in H))
    return fixture, None

"""The fixture plate: which locator clamps, how hard, and where the holes go.

A solved grasp has k = m + 1 locators for m degrees of freedom. A plate with
k rigid pins would over-constrain the part (it could not be loaded, and any
drilling error would leave one pin loose), so one locator becomes a clamp that
pushes the part against the m others, which are dowel pins in reamed holes.
This module turns a :class:`~fixturegen.result.Result` into that plate:

- the clamp: the locator where a catalogue clamp fits (:mod:`fixturegen.clamps`:
  the smallest entry whose force range covers the set force) and which needs
  the smallest preload; the preload is the least clamp force that keeps every
  fixed pin pressing under the load of the load check, solved in closed form
  (the m fixed wrenches are a basis, so the reactions are affine in the
  preload), and the set force the shop uses is the worst preload per newton
  times the disturbance and a safety factor;
- the layout: the smallest (or an unrotated) rectangle round the part, pins
  and clamp body, grown by a margin, with its datum at the lower-left corner
  and counterbored corner holes to fasten it; the dowel pin and screw lengths
  (:mod:`fixturegen.hardware`);
- the holes, each with a position tolerance that keeps every contact inside
  its certified tolerance interval (first-order sensitivity of the contacts
  to pin displacements, the higher-order slides measured on the exact
  settling, :mod:`fixturegen.zones`; docs/plate.md gives the argument).

Pure geometry and linear algebra: no DXF, PDF or YAML here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.ops import unary_union

from .clamps import ClampEntry, Placement, catalogue_for, choose_entry, place, set_force
from .errors import ConfigError
from .hardware import counterbore, pin_length, screw_length
from .options import PlateOptions
from .plate_model import Clamp, ClampCandidate, Hole, Plate, pin_designation, rotation_matrix
from .result import Result
from .threads import parse_thread
from .zones import hole_zones, position_tolerances, sensitivity, zone_radii

__all__ = ["PlateOptions", "Hole", "Clamp", "ClampCandidate", "Plate", "compute_plate",
           "with_plate", "preload", "rotation_matrix", "position_tolerances", "pin_designation",
           "hole_zones", "zone_radii", "sensitivity"]



def _split(W: np.ndarray, clamp: int) -> tuple[np.ndarray, np.ndarray] | None:
    """``(W_F^-1, a)``: the inverse of the fixed wrenches and the reactions per
    unit clamp force, or None when the locator cannot press the part onto the
    others (``a`` not positive)."""
    fixed = [i for i in range(len(W)) if i != clamp]
    try:
        inv = np.linalg.inv(W[fixed])
    except np.linalg.LinAlgError:
        return None
    a = -(W[clamp] @ inv)  # = -W_F^-T w_c
    scale = float(np.abs(a).max()) or 1.0
    if np.any(a <= 1e-12 * scale):
        return None
    return inv, a


def preload(W: np.ndarray, clamp: int, load: np.ndarray | None
            ) -> tuple[float, np.ndarray, np.ndarray] | None:
    """Least clamp force, the fixed locators' reactions and the load (closed form).

    With the clamp force P along its wrench, equilibrium of the m fixed
    wrenches ``W_F`` (a basis) gives ``f_F = P a + b`` with
    ``a = -W_F^-T w_c`` and ``b = -W_F^-T load``; force closure makes
    ``a > 0`` (the grasp's null vector, scaled), so every reaction grows with
    P and the least P with ``f_F >= 0`` is ``max(0, max_i -b_i / a_i)``.

    ``load`` None: the unit load that needs the largest preload. ``-b_i`` is
    ``g_i . v`` with ``g_i`` column i of ``W_F^-1``, largest over unit loads
    ``v`` at ``v = g_i / |g_i|``, so that load needs ``max_i |g_i| / a_i``.
    None when the locator cannot clamp.
    """
    W = np.asarray(W, float)
    split = _split(W, clamp)
    if split is None:
        return None
    inv, a = split
    if load is None:
        norms = np.linalg.norm(inv, axis=0)
        i = int(np.argmax(norms / a))
        load = inv[:, i] / norms[i]
    load = np.asarray(load, float)
    b = -(load @ inv)
    P = max(0.0, float(np.max(-b / a)))
    f = np.maximum(P * a + b, 0.0)  # rounding: the binding reaction is exactly zero
    return P, f, load


def _obstacles(result: Result) -> list[tuple[str, Any]]:
    part = result.part
    out: list[tuple[str, Any]] = [("part", _union([lk.polygon for lk in part.links]))]
    keep = list(part.keepouts) + [Polygon(k) for k in result.options.keepouts]
    if keep:
        out.append(("keep-out", _union(keep)))
    return out


def _union(polys):
    """Their union; links that overlap in near-coincident edges can make GEOS
    give up on the exact one, and then the union of their valid forms (or,
    failing that, the collection itself) serves for the overlap tests."""
    try:
        return unary_union(polys)
    except shapely.errors.GEOSException:
        try:
            return unary_union([shapely.make_valid(p) for p in polys])
        except shapely.errors.GEOSException:
            return shapely.GeometryCollection(list(polys))


def _bounds(R: np.ndarray, pts: np.ndarray, discs: np.ndarray, radii: np.ndarray):
    q = pts @ R.T
    c = discs @ R.T
    lo = np.minimum(q.min(axis=0), (c - radii[:, None]).min(axis=0))
    hi = np.maximum(q.max(axis=0), (c + radii[:, None]).max(axis=0))
    return lo, hi


def _rotation(opts: PlateOptions, pts: np.ndarray, discs: np.ndarray, radii: np.ndarray
              ) -> float:
    """0, or the angle (deg, in (-45, 45]) of the smallest grown rectangle.

    The grown area ``(w + 2m)(h + 2m)`` is a product of positive concave
    functions of the angle between consecutive hull-edge directions, so its
    minimum is at a hull-edge direction (as for the minimum-area rectangle).
    Areas are compared in whole millimetres, as the plate is cut, so a turn
    that saves less than that is not taken (the smaller angle wins a tie).
    """
    if opts.rotation == "0":
        return 0.0
    from scipy.spatial import ConvexHull

    ring = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    allp = np.vstack([pts] + [c + r * np.column_stack([np.cos(ring), np.sin(ring)])
                              for c, r in zip(discs, radii, strict=True)])
    hull = allp[ConvexHull(allp).vertices]
    edges = np.roll(hull, -1, axis=0) - hull
    angles = -np.degrees(np.arctan2(edges[:, 1], edges[:, 0]))
    angles = np.round((angles + 45.0) % 90.0 - 45.0, 6)
    angles = np.where(angles == -45.0, 45.0, angles)
    best, best_area = 0.0, math.inf
    m = opts.margin
    for a in sorted(set([0.0, *map(float, angles)]), key=abs):
        lo, hi = _bounds(rotation_matrix(a), pts, discs, radii)
        area = float(np.prod(np.ceil(hi - lo + 2 * m - 1e-6)))  # the plate as cut
        if area < best_area * (1 - 1e-9):
            best, best_area = a, area
    return best


def _ends(lc) -> str:
    """What ends a locator's interval on its shorter side, for the messages."""
    if lc.interval_ends is None or lc.tolerance_mm is None:
        return ""
    side = 0 if lc.tolerance_mm[0] <= lc.tolerance_mm[1] else 1
    return f" ({'-' if side == 0 else '+'} end: {lc.interval_ends[side]})"


@dataclass(frozen=True)
class _Candidates:
    """Per locator: its placed catalogue clamp (or why none), its preloads."""

    cands: list[ClampCandidate]
    solved: dict[int, tuple[float, np.ndarray, np.ndarray]]
    unit: dict[int, float]
    force: dict[int, float]
    placed: dict[int, Placement]
    fallback: dict[int, Placement]  # the smallest entry for the force, fitting or not
    #: the measured hole zones per clamp tried (:func:`hole_zones`), kept for the plate
    zones: dict[int, tuple[list[float], list[int]] | None] = field(default_factory=dict)


def _catalogue(opts: PlateOptions, catalog) -> tuple[tuple[ClampEntry, ...], dict[str, float]]:
    entries = tuple(catalogue_for(opts.clamp_catalog) if catalog is None else catalog)
    if opts.clamp_thread is not None:
        want = parse_thread(opts.clamp_thread, "plate.clamp_thread").size
        entries = tuple(e for e in entries if parse_thread(e.mounting_thread).size == want)
    major = {e.mounting_thread: parse_thread(e.mounting_thread).diameter for e in entries}
    return entries, major


def _candidates(result: Result, opts: PlateOptions, load, entries, major) -> _Candidates:
    """Every locator tried as the clamp: preloads, set force, the catalogue entry."""
    locs = result.locators
    W = result.wrenches()
    obstacles = _obstacles(result)
    pins = [(lc.id, np.asarray(lc.pin_center if lc.pin_center is not None else lc.point, float),
             0.5 * result.pin_diameter(lc)) for lc in locs]
    out = _Candidates([], {}, {}, {}, {}, {})
    for i, lc in enumerate(locs):
        sol = preload(W, i, load)
        worst = preload(W, i, None)
        if sol is None or worst is None:
            out.cands.append(ClampCandidate(lc.id, False, None, "cannot press the part on "
                                                                "the other pins"))
            continue
        out.solved[i], out.unit[i] = sol, worst[0]
        F = set_force(worst[0], opts.disturbance, opts.safety, opts.seating_force,
                      0.0 if load is None else sol[0])
        out.force[i] = F
        placed, why = choose_entry(entries, F, lc.point, lc.normal, obstacles,
                                   [p for j, p in enumerate(pins) if j != i], opts.min_web,
                                   major, opts.clamp_envelope, opts.pad_room,
                                   opts.position_zone_required)
        if placed is not None:
            out.placed[i] = placed
        elif entries:
            covering = [e for e in entries if e.covers(F)] or [max(entries,
                                                                   key=lambda e: e.force[1])]
            out.fallback[i] = place(min(covering, key=lambda e: (e.area, e.id)), lc.point,
                                    lc.normal)
        out.cands.append(ClampCandidate(lc.id, placed is not None, sol[0], why,
                                        None if placed is None else placed.entry.id, F))
    return out


def _by_zone(result: Result, ok: list[int], c: _Candidates, opts: PlateOptions) -> int:
    """The clamp among the locators with room for it: of those whose holes all
    keep the required zone, the one with the smallest preload; when none
    does, the one that leaves the largest smallest zone."""
    solved = c.solved

    def zone(i: int, measure: bool) -> float:
        z = hole_zones(result, i, opts.fit_play, measure=measure)
        if measure:
            c.zones[i] = z
        return math.inf if z is None else 2.0 * min(z[0], default=math.inf)

    need = opts.position_zone_required - 1e-9
    # first order first (cheap), then the higher-order slides measured, in the
    # order of preference, only as far as needed
    rough = {i: zone(i, False) for i in ok}
    measured = {}
    for i in sorted((i for i in ok if rough[i] >= need), key=lambda i: (solved[i][0], i)):
        measured[i] = zone(i, True)
        if measured[i] >= need:
            return i
    for i in ok:
        if i not in measured:
            measured[i] = zone(i, True)
    return min(ok, key=lambda i: (-measured[i], solved[i][0], i))


def _choose_clamp(result: Result, opts: PlateOptions, c: _Candidates
                  ) -> tuple[int | None, list[str]]:
    """Which locator clamps (None: every locator is a fixed pin), and warnings."""
    ids = [lc.id for lc in result.locators]
    if opts.clamp == "none":
        return None, []
    if opts.clamp == "auto":
        ok = [i for i in c.placed if i in c.solved]
        if ok:
            return _by_zone(result, ok, c, opts), []
        why = "; ".join(f"{k.locator}: {k.blocked_by}" for k in c.cands)
        return None, [f"no catalogue clamp fits at any locator ({why}): every locator is a "
                      "fixed pin; set plate.clamp, plate.clamp_catalog or plate.disturbance"]
    if opts.clamp not in ids:
        raise ConfigError(f"plate.clamp: {opts.clamp} is not a locator of this part "
                          f"({', '.join(ids)})")
    i = ids.index(opts.clamp)
    if i not in c.solved:
        raise ConfigError(f"plate.clamp: {opts.clamp} cannot press the part onto the "
                          "other locators")
    if i not in c.placed:
        if i not in c.fallback:
            raise ConfigError("plate.clamp: the clamp catalogue has no entry "
                              "(plate.clamp_thread or plate.clamp_catalog)")
        c.placed[i] = c.fallback[i]
        return i, [f"no catalogue clamp fits at {opts.clamp} ({c.cands[i].blocked_by}); "
                   f"{c.placed[i].entry.id} is drawn there anyway (plate.clamp)"]
    return i, []


def _fastening_margin(opts: PlateOptions) -> tuple[float, float]:
    """(margin, corner hole inset): with corner holes the margin leaves their
    counterbores ``min_web`` clear of everything the plate carries."""
    if opts.mounting == "none":
        return opts.margin, 0.0
    cb = counterbore(parse_thread(opts.mounting_thread))
    inset = math.ceil(2 * (cb.diameter / 2 + 4.0)) / 2  # 4 mm of plate to the edge
    need = inset + (cb.diameter / 2 + opts.min_web) / math.sqrt(2)
    return max(opts.margin, math.ceil(need)), inset


def compute_plate(result: Result, opts: PlateOptions | None = None,
                  catalog: tuple[ClampEntry, ...] | None = None) -> Plate | None:
    """The plate of a solved grasp (None when the grasp is not force closure).

    ``catalog``: the clamp catalogue (None: ``opts.clamp_catalog`` or the built-in)."""
    opts = opts or PlateOptions()
    if not result.force_closure or not result.locators:
        return None
    locs = result.locators
    k = len(locs)
    # the configured load; without one, per clamp the unit load it resists worst
    load = None if result.options.load is None or result.load_check is None else \
        np.array(result.load_check.load)
    entries, major = _catalogue(opts, catalog)
    cands = _candidates(result, opts, load, entries, major)
    clamp, warnings = _choose_clamp(result, opts, cands)
    # layout: everything the plate carries, grown by the margin
    pts = [np.asarray(lk.outer.flatten(lk.flatten_tol)) for lk in result.part.links]
    discs = np.array([lc.pin_center if lc.pin_center is not None else lc.point for lc in locs],
                     float)
    radii = np.array([0.5 * result.pin_diameter(lc) for lc in locs])
    if clamp is not None:
        pl = cands.placed[clamp]
        pts.append(pl.envelope)
        discs = np.vstack([discs, pl.pad_center])
        radii = np.append(radii, pl.entry.pad_diameter / 2)
    allpts = np.vstack(pts)
    m, inset = _fastening_margin(opts)
    rot = _rotation(opts.with_changes(margin=m), allpts, discs, radii)
    R = rotation_matrix(rot)
    lo, hi = _bounds(R, allpts, discs, radii)
    corner = lo - m
    origin = np.round(R.T @ corner, 6)
    size = np.ceil((hi - lo + 2 * m) - 1e-6)  # whole millimetres, extra to the right/top

    def to_plate(p) -> np.ndarray:
        return (np.asarray(p, float) - origin) @ R.T

    zones = cands.zones[clamp] if clamp in cands.zones else \
        hole_zones(result, clamp, opts.fit_play)
    tols, limits = (None, None) if zones is None else zones
    fixed = [i for i in range(k) if i != clamp]
    holes = []
    for n_hole, i in enumerate(fixed):
        lc = locs[i]
        c = to_plate(discs[i])
        t = None if tols is None else tols[n_hole]
        by = None if limits is None else locs[limits[n_hole]].id
        holes.append(Hole(f"H{n_hole + 1}", lc.id, (float(c[0]), float(c[1])),
                          float(2 * radii[i]), opts.fit, t,
                          None if t is None else round(2.0 * t, 3), by))
        if t is not None and (t < opts.min_tolerance
                              or 2.0 * t < opts.position_zone_required - 1e-9):
            lim = locs[limits[n_hole]] if limits is not None else lc
            minus, plus = lim.tolerance_mm or (0.0, 0.0)
            warnings.append(f"hole H{n_hole + 1} ({lc.id}): position zone {2 * t:.3f} mm is "
                            f"below the required {opts.position_zone_required:g} mm "
                            f"(plate.position_zone_required), limited by {lim.id}, whose "
                            f"certified interval is -{minus:g}/+{plus:g} mm{_ends(lim)}")
    if tols is None:
        warnings.append("no certified locator tolerances (solver.tolerances is off): hole "
                        "position tolerances are not given")
    clamp_out = None
    if clamp is not None:
        P, f, used = cands.solved[clamp]
        pl = cands.placed[clamp]
        n = np.asarray(locs[clamp].normal, float)
        thread = parse_thread(pl.entry.mounting_thread)
        clamp_out = Clamp(
            locator=locs[clamp].id, center=_pt(to_plate(discs[clamp])),
            direction=_pt(R @ n), preload=float(P),
            reactions=tuple((locs[i].id, float(fi)) for i, fi in zip(fixed, f, strict=True)),
            envelope=tuple(_pt(q) for q in to_plate(pl.envelope)),
            mounting_holes=tuple(_pt(q) for q in to_plate(pl.holes)),
            thread=pl.entry.mounting_thread, load=tuple(map(float, used)),
            worst_case=load is None, entry=pl.entry, preload_per_newton=cands.unit[clamp],
            set_force=cands.force[clamp], pad_center=_pt(to_plate(pl.pad_center)),
            screw_length=screw_length(thread, pl.entry.base_thickness, opts.thickness - 1.0))
    pin_d = re.search(r"-\s*([0-9.]+)\s*(?:m6|x)", opts.pin or "")
    if pin_d and abs(float(pin_d.group(1)) - result.options.pin_diameter) > 1e-9:
        warnings.append(f"plate.pin {opts.pin!r} does not match solver.pin_diameter "
                        f"{result.options.pin_diameter:g} mm")
    L, engage = pin_length(float(2 * radii.max()) if not holes else holes[0].diameter,
                           opts.thickness, opts.part.thickness, opts.pin_engagement)
    W_, H_ = float(size[0]), float(size[1])
    fastening: tuple[tuple[float, float], ...] = ()
    fscrew = 0
    if opts.mounting == "corners":
        fastening = ((inset, inset), (W_ - inset, inset), (W_ - inset, H_ - inset),
                     (inset, H_ - inset))
        cb = counterbore(parse_thread(opts.mounting_thread))
        fscrew = screw_length(cb.thread, opts.thickness - cb.depth, 1e9)
    return Plate(origin=(float(origin[0]), float(origin[1])), rotation_deg=float(rot),
                 size=(W_, H_), thickness=float(opts.thickness),
                 holes=tuple(holes), clamp=clamp_out, options=opts,
                 candidates=tuple(cands.cands), warnings=tuple(warnings), pin_length=L,
                 pin_engagement=engage, fastening=fastening, fastening_screw_length=fscrew,
                 position_zone_required=float(opts.position_zone_required))


def _pt(p) -> tuple[float, float]:
    return (float(p[0]), float(p[1]))


def with_plate(result: Result, opts: PlateOptions | None = None,
               catalog: tuple[ClampEntry, ...] | None = None) -> Result:
    """The result with its plate (unchanged when there is no force closure)."""
    return replace(result, plate=compute_plate(result, opts, catalog))

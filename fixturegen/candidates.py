"""Candidate contacts: where a locator may touch the part, with its normal.

Each loop is sampled piece by piece at the midpoints of equal sub-intervals,
so the candidate set moves with the part under translation, rotation,
mirroring and scaling, and the normal comes from the piece's own tangent
(exact on arcs and sampled curves). Candidates are then filtered: sharp
corners (no normal), hinge pin holes, keep-outs, unreachable regions, and pins
that would overlap the part.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from . import limits
from .errors import SolverError
from .model import Part
from .options import SolveOptions

__all__ = ["Candidates", "CandidateFilter", "sample_candidates", "shifted"]


def _ro(a) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Candidates:
    """Named arrays of candidate contacts.

    points, normals : (N, 2); link, loop : (N,) int (0-based link, loop 0 =
    outer); s : (N,) arclength along the loop, mm.
    """

    points: np.ndarray
    normals: np.ndarray
    link: np.ndarray
    loop: np.ndarray
    s: np.ndarray

    def __post_init__(self) -> None:
        for name in ("points", "normals", "link", "loop", "s"):
            object.__setattr__(self, name, _ro(getattr(self, name)))

    def __len__(self) -> int:
        return len(self.s)

    def take(self, idx) -> Candidates:
        return Candidates(self.points[idx], self.normals[idx], self.link[idx],
                          self.loop[idx], self.s[idx])

    @staticmethod
    def of_locators(locators) -> Candidates:
        """The contacts of placed locators (anything with point, normal, a
        1-based link, loop and s, as :class:`~fixturegen.result.Locator`)."""
        locs = list(locators)
        return Candidates(np.array([lc.point for lc in locs], float).reshape(-1, 2),
                          np.array([lc.normal for lc in locs], float).reshape(-1, 2),
                          np.array([lc.link - 1 for lc in locs]),
                          np.array([lc.loop for lc in locs]),
                          np.array([lc.s for lc in locs], float))

    @staticmethod
    def concat(parts: list[Candidates]) -> Candidates:
        return Candidates(*(np.concatenate([getattr(p, f) for p in parts])
                            for f in ("points", "normals", "link", "loop", "s")))

    def pin_centers(self, diameter: float) -> np.ndarray:
        """Centres ``(N, 2)`` of round pins of ``diameter`` tangent at each contact."""
        return self.points - 0.5 * diameter * self.normals


class CandidateFilter:
    """Decides which contacts are usable; shared by the global sampling and by
    the local refinement of the search so both obey the same rules.

    ``room`` (mm) erodes the rules along the outline: with room, a contact is
    usable only when every rule also holds everywhere within ``room`` of it
    on its loop, so a grasp made of such contacts can slide that far either
    way (the tolerance intervals and the plate's hole zones need it). The
    search and the refinement use the eroded rules; the tolerance intervals
    use the rules themselves (:meth:`without_room`), so their certified
    stretches run on past the room.
    """

    def __init__(self, part: Part, options: SolveOptions, spacing: float,
                 room: float = 0.0) -> None:
        self.part = part
        self.options = options
        self.room = float(room)
        size = part.size
        self.corner_clear = (options.corner_clearance if options.corner_clearance is not None
                             else 0.005 * size)
        angle = np.radians(options.corner_angle_deg)
        self.corners = {(i, j): loop.corners(angle)
                        for i, lk in enumerate(part.links) for j, loop in enumerate(lk.loops)}
        self.allowed_loops: set[tuple[int, int]] = set()
        allowed_links = (set(range(part.n)) if options.allowed_links is None
                         else {a - 1 for a in options.allowed_links})
        for i, lk in enumerate(part.links):
            if i not in allowed_links:
                continue
            hinge_holes = part.hinge_holes(i)
            for j in range(len(lk.loops)):
                if j == 0 or (options.use_holes and j not in hinge_holes):
                    self.allowed_loops.add((i, j))
        keep = list(part.keepouts) + [Polygon(p) for p in options.keepouts]
        self.keepout = shapely.union_all(keep) if keep else None
        self.reachable = (shapely.union_all([Polygon(p) for p in options.reachable])
                          if options.reachable else None)
        self.polygons = [lk.polygon for lk in part.links]
        # prepared copies: distance tests against them are an order faster
        self.prepared = [shapely.transform(p, lambda xy: xy) for p in self.polygons]
        shapely.prepare(self.prepared)
        if self.keepout is not None:
            shapely.prepare(self.keepout)
        self.flat_tol = max(lk.flatten_tol for lk in part.links)
        self.spacing = spacing

    def with_room(self, room: float) -> CandidateFilter:
        """The same rules eroded by ``room`` mm along the outline."""
        other = copy.copy(self)
        other.room = float(room)
        return other

    def without_room(self) -> CandidateFilter:
        return self if self.room == 0.0 else self.with_room(0.0)

    def mask(self, c: Candidates) -> np.ndarray:
        """Boolean ``(N,)``: which candidates every rule allows, within
        ``room`` of them too."""
        ok = self.base_mask(c)
        if self.room <= 0.0 or not ok.any():
            return ok
        sel = np.nonzero(ok)[0]
        for off in self._probes():
            if not len(sel):
                break
            good = self.base_mask(shifted(self.part, c.take(sel), off))
            sel = sel[good]
        out = np.zeros(len(c), bool)
        out[sel] = True
        return out

    def _probes(self) -> np.ndarray:
        """Offsets (mm) at which the rules must hold too: every half spacing
        (at most six steps a side) out to the room, and an eighth of a spacing
        each way, so that no contact sits at the very edge of a rule and no
        stretch where a rule fails (a concave joint, a corner's clearance: a
        spacing or more long) hides between two probes; the steepest first."""
        room, h = self.room, self.spacing
        step = max(min(0.5 * room, 0.5 * h), room / 6.0)
        out = [min(h / 8.0, room)]
        out += [step * i for i in range(1, int(np.floor(room / step + 1e-9)) + 1)]
        if out[-1] < room - 1e-12:
            out.append(room)
        side = np.array(sorted(set(out), reverse=True))
        return np.ravel(np.column_stack([-side, side]))

    def room_of(self, c: Candidates, reach: float, steps: int = 48) -> np.ndarray:
        """``(N, 2)`` mm: how far each contact can slide back and forth along
        its loop (up to ``reach``) before a rule first fails (sampled every
        ``reach / steps``, the last good sample counted)."""
        out = np.full((len(c), 2), float(reach))
        if not len(c):
            return out
        for side, sign in enumerate((-1.0, 1.0)):
            live = np.arange(len(c))
            for t in range(1, steps + 1):
                d = reach * t / steps
                good = self.base_mask(shifted(self.part, c.take(live), sign * d))
                bad = live[~good]
                out[bad, side] = reach * (t - 1) / steps
                live = live[good]
                if not len(live):
                    break
        return out

    def base_mask(self, c: Candidates) -> np.ndarray:
        """Boolean ``(N,)``: which candidates every rule allows."""
        ok = np.ones(len(c), bool)
        for _name, rule in self._rules():
            ok &= rule(c, ok)
        return ok

    def why(self, c: Candidates) -> list[str]:
        """Per candidate the first rule that refuses it ("" when none does)."""
        out = [""] * len(c)
        ok = np.ones(len(c), bool)
        for name, rule in self._rules():
            now = rule(c, ok)
            for i in np.nonzero(ok & ~now)[0]:
                out[int(i)] = name
            ok &= now
        return out

    def _rules(self):
        """The rules in order, each ``(name, f(c, ok) -> mask)`` (``ok`` the
        candidates still in, so an expensive rule can skip the others)."""
        rules = [("a loop that may not be touched", self._loop_allowed),
                 ("corner clearance", self._clear_of_corners)]
        opt = self.options
        r = 0.5 * opt.pin_diameter
        if self.keepout is not None:
            rules.append(("keep-out", lambda c, ok: ~shapely.dwithin(
                self.keepout, shapely.points(c.pin_centers(opt.pin_diameter)), r)))
        if self.reachable is not None:
            rules.append(("reach", lambda c, ok: shapely.covers(self.reachable,
                                                                shapely.points(c.points))))
        if opt.check_pins and r > 0:
            rules.append(("pin fit and clearance", lambda c, ok: self._pins_fit(c)))
        return rules

    def _loop_allowed(self, c: Candidates, ok: np.ndarray) -> np.ndarray:
        width = 1 + max((j for _, j in self.allowed_loops), default=0)
        keys = np.array([i * width + j for i, j in self.allowed_loops], dtype=np.int64)
        return np.isin(c.link.astype(np.int64) * width + c.loop, keys) & (c.loop < width)

    def _clear_of_corners(self, c: Candidates, ok: np.ndarray) -> np.ndarray:
        out = np.ones(len(c), bool)
        for key, corners in self.corners.items():
            if len(corners) == 0:
                continue
            sel = (c.link == key[0]) & (c.loop == key[1])
            if not sel.any():
                continue
            L = self.part.links[key[0]].loops[key[1]].length
            d = np.abs(c.s[sel, None] - corners[None, :])
            d = np.minimum(d, L - d).min(axis=1)
            out[sel] = d >= self.corner_clear
        return out

    def _pins_fit(self, c: Candidates) -> np.ndarray:
        """A pin tangent at the contact (grown by the clearance) must not cut
        into its own link, and must keep the clearance from every other link."""
        opt = self.options
        r = 0.5 * opt.pin_diameter
        rc = r + (opt.pin_clearance or 0.0)
        slack = 2.0 * self.flat_tol + 1e-9 * self.part.size
        ok = np.ones(len(c), bool)
        own_centres = shapely.points(c.points - rc * c.normals)
        centres = shapely.points(c.pin_centers(opt.pin_diameter))
        reach = max(rc - slack, 0.0)
        for i, poly in enumerate(self.prepared):
            own = c.link == i
            if own.any():
                ok[own] &= ~shapely.dwithin(poly, own_centres[own], reach)
            other = ~own
            if other.any():
                ok[other] &= ~shapely.dwithin(poly, centres[other], reach)
        return ok

    def at(self, link: int, loop: int, s: np.ndarray) -> Candidates:
        """Usable candidates at arclengths ``s`` of one loop (local refinement)."""
        lp = self.part.links[link].loops[loop]
        s = np.mod(np.asarray(s, float), lp.length)
        pts, nrm = lp.normals(s)
        cand = Candidates(pts, nrm, np.full(len(s), link), np.full(len(s), loop), s)
        return cand.take(np.nonzero(self.mask(cand))[0])


def shifted(part: Part, c: Candidates, ds: float) -> Candidates:
    """The contacts ``c`` moved ``ds`` mm along their loops (one call per loop)."""
    pts = np.empty((len(c), 2))
    nrm = np.empty((len(c), 2))
    s = np.empty(len(c))
    keys = c.link.astype(np.int64) * 100003 + c.loop
    for key in np.unique(keys):
        sel = np.nonzero(keys == key)[0]
        lp = part.links[int(c.link[sel[0]])].loops[int(c.loop[sel[0]])]
        ss = np.mod(c.s[sel] + ds, lp.length)
        pts[sel], nrm[sel] = lp.normals(ss)
        s[sel] = ss
    return Candidates(pts, nrm, c.link, c.loop, s)


def default_spacing(part: Part, options: SolveOptions) -> float:
    """Spacing giving about ``options.candidates`` samples over all outlines."""
    if options.spacing is not None:
        return options.spacing
    total = sum(loop.length for lk in part.links for loop in lk.loops)
    return total / options.candidates


def _sample_loop(loop, spacing: float) -> np.ndarray:
    """Arclengths of piece-wise midpoint samples (invariant under reversal)."""
    out = []
    for k, piece in enumerate(loop.pieces):
        count = max(1, int(np.ceil(piece.length / spacing - 1e-9)))
        out.append(loop.offsets[k] + (np.arange(count) + 0.5) * piece.length / count)
    return np.concatenate(out)


def sample_candidates(part: Part, options: SolveOptions, room: float = 0.0
                      ) -> tuple[Candidates, CandidateFilter]:
    """All usable candidate contacts of a part, loop by loop in outline order
    (the solver puts them in its canonical order, see ``canonical.py``)."""
    spacing = default_spacing(part, options)
    filt = CandidateFilter(part, options, spacing, room)
    count = sum(max(1, math.ceil(piece.length / spacing - 1e-9))
                for i, j in filt.allowed_loops for piece in part.links[i].loops[j].pieces)
    if count > limits.MAX_CANDIDATES:
        raise SolverError(f"{count:,} candidate contacts at a spacing of {spacing:.3g} mm, more "
                          f"than {limits.MAX_CANDIDATES:,} (limit MAX_CANDIDATES): use a larger "
                          f"solver.spacing or fewer solver.candidates")
    chunks = []
    for i, lk in enumerate(part.links):
        for j, loop in enumerate(lk.loops):
            if (i, j) not in filt.allowed_loops:
                continue
            s = _sample_loop(loop, spacing)
            pts, nrm = loop.normals(s)
            chunks.append(Candidates(pts, nrm, np.full(len(s), i), np.full(len(s), j), s))
    if not chunks:
        empty = np.zeros((0, 2))
        return Candidates(empty, empty, np.zeros(0, int), np.zeros(0, int), np.zeros(0)), filt
    cand = Candidates.concat(chunks)
    cand = cand.take(np.nonzero(filt.mask(cand))[0])
    return cand, filt

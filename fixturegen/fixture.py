"""Making the grasp buildable: locator tolerances and the load check.

Tolerances follow the sufficient condition proven in docs/mechanics.md and
docs/fixture.md: for unit vectors ``u_1 .. u_k`` (one per locator) and
``r = alpha * Q``, a locator i may sit anywhere on its outline stretch where
``u_j . w'_i >= r`` for every ``j != i``; any combination of such placements
keeps ``Q1 >= r``. The facet normals of the optimal simplex are one valid
choice; the default method chooses the ``u_j`` so that the intervals grow as
evenly and as far as possible (max-min in mm), because for fixed intervals
the best ``u_j`` is the max-margin direction separating the origin from the
other locators' wrench sets (a least-distance problem). Whatever the vectors,
the intervals are certified on the exact outline: every piece is sampled with
its own one-sided end values and a Lipschitz bound closes the gaps between
samples, so no placement between samples can fail. Intervals also end where
the pin would no longer fit (the candidate rules), so every placement inside
them is buildable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import nnls

from .candidates import CandidateFilter, Candidates
from .mechanics import min_peak_forces, simplex_facets, wrenches, zonotope_facet
from .model import Arc, Curve, Loop, Segment, left_normal
from .result import LoadCheck, Result

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["METHODS", "finish", "tolerance_intervals", "keep_pins_apart", "load_vector",
           "ldp_direction"]

METHODS = ("widened", "facets")

_LOSS = 0.25        # Lipschitz back-off per sample gap, as a fraction of r (refined later)
_TURN = math.radians(2.0)  # curved stretches enter the optimisation every 2 degrees
_R_OPT = 1.01       # the optimisation aims at r * 1.01 so the exact check keeps its extents
_T_TOL = 1e-3       # mm: precision of the even growth
_SAFE = 1e-9        # relative margin on r against rounding in the final check


@dataclass(frozen=True)
class _End:
    """One locator's outline walked one way from its contact.

    d : (G,) distance from the contact along the outline, mm, non-decreasing
        (equal consecutive values are the two one-sided ends at a piece joint);
    W : (G, m) wrenches; lip : (G-1,) Lipschitz bound of the wrench in
    arclength on each gap; cap : last sample index every rule allows (pin
    fits, and moving this locator alone keeps ``Q1 >= r``); coarse : sample
    indices that represent the wrench curve for the optimisation; piece,
    local : (G,) the piece of the loop and the arclength on it of each sample
    (a gap of positive length lies inside one piece).
    """

    locator: int
    d: np.ndarray
    W: np.ndarray
    lip: np.ndarray
    cap: int
    coarse: np.ndarray
    piece: np.ndarray
    local: np.ndarray

    @property
    def reach(self) -> float:
        return float(self.d[self.cap])

    def endpoint(self, x: float) -> np.ndarray:
        """Wrench at distance ``x`` by linear interpolation (optimisation only)."""
        g = int(np.clip(np.searchsorted(self.d, x, side="right") - 1, 0, max(self.cap - 1, 0)))
        if self.cap == 0:
            return self.W[0]
        span = self.d[g + 1] - self.d[g]
        f = float(np.clip((x - self.d[g]) / span, 0.0, 1.0)) if span > 0 else 1.0
        return (1.0 - f) * self.W[g] + f * self.W[g + 1]


def _curvature_bound(piece) -> float:
    """Upper bound of |dn/ds| on a piece (normalised-lerp tangents for curves)."""
    if isinstance(piece, Segment):
        return 0.0
    if isinstance(piece, Arc):
        return 1.0 / piece.radius
    if isinstance(piece, Curve):
        t = piece.tangents
        ell = np.hypot(*np.diff(piece.points, axis=0).T)
        ang = np.arccos(np.clip(np.einsum("ij,ij->i", t[:-1], t[1:]), -1.0, 1.0))
        ok = ell > 0
        # nlerp turns fastest mid-way: 2 tan(theta/2) per unit parameter
        return float(np.max(2.0 * np.tan(np.minimum(ang[ok], 3.1) / 2.0) / ell[ok])) if ok.any() \
            else 0.0
    s = np.linspace(0.0, piece.length, 257)
    n = left_normal(piece.evaluate(s)[1])
    return 2.0 * float(np.max(np.hypot(*np.diff(n, axis=0).T) / np.diff(s)))


def _lipschitz(kappa, radii: np.ndarray, rho: float) -> np.ndarray:
    """Bound of |dw/ds|: |dn/ds| <= kappa and each moment row
    ``(p - x) x n / rho`` changes by at most ``(1 + kappa |p - x|) / rho``.

    kappa : (...,); radii : (..., T) distances to the T moment centres."""
    kappa = np.asarray(kappa, float)
    rows = (1.0 + kappa[..., None] * radii) / rho
    return np.sqrt(kappa ** 2 + np.sum(rows ** 2, axis=-1))


class _Geometry:
    """What the certified walk needs about the part and the solved grasp."""

    def __init__(self, result: Result, filt: CandidateFilter, r: float) -> None:
        self.result, self.filt, self.r = result, filt, r
        self.part = result.part
        self.c = np.array(result.reference_point)
        self.rho = result.torque_scale
        self.hinges = self.part.hinge_points
        self.W0 = result.wrenches()
        self.B0 = np.linalg.inv(np.vstack([self.W0.T, np.ones(len(self.W0))]))
        self.h0 = filt.spacing / 16.0

    def wrench_of(self, cs: Candidates) -> np.ndarray:
        """Wrenches in the frame of docs/mechanics.md, the one ``result.wrenches()`` and
        result.json use (the search may work in a rotated frame of its own)."""
        return wrenches(cs.points, cs.normals, cs.link, self.hinges, self.c, self.rho)

    def centres(self, link: int) -> np.ndarray:
        """Moment centres ``(T, 2)`` whose rows of the wrench depend on link (0-based)."""
        return np.vstack([self.c[None, :], self.hinges[:link]])

    def walk(self, i: int, sign: float, length: float) -> tuple:
        """Samples from locator i's contact over ``length`` mm in direction ``sign``.

        Each piece is sampled on its own with both end values, so a tangent jump
        at a joint is a gap of zero length between two samples; the step keeps
        the Lipschitz loss below ``_LOSS * r``.
        """
        lc = self.result.locators[i]
        loop: Loop = self.part.links[lc.link - 1].loops[lc.loop]
        centres = self.centres(lc.link - 1)
        P = len(loop.pieces)
        s0 = float(np.mod(lc.s, loop.length))
        k = int(np.clip(np.searchsorted(loop.offsets, s0, side="right") - 1, 0, P - 1))
        la = s0 - loop.offsets[k]
        p0, n0 = loop.normals(np.array([s0]))
        ds, pt_parts, nrm_parts = [np.zeros(1)], [p0], [n0]
        kap_parts: list[np.ndarray] = []
        pcs, loc = [np.array([k])], [np.array([la])]
        u, visited = 0.0, 0
        while True:
            piece = loop.pieces[k]
            plen = piece.length
            avail = plen - la if sign > 0 else la
            take = max(0.0, min(avail, length - u))
            kappa = _curvature_bound(piece)
            far = np.array([piece.farthest_distance(x) for x in centres])
            step = min(self.h0, _LOSS * self.r / float(_lipschitz(kappa, far, self.rho)))
            step = max(step, self.h0 / 64.0)  # finer gaps: the exact check decides
            n = int(math.ceil(take / step)) + 1 if take > 0 else 1
            uu = np.linspace(0.0, take, n)
            p, t = piece.evaluate(np.clip(la + sign * uu, 0.0, plen))
            ds.append(u + uu)
            pcs.append(np.full(n, k))
            loc.append(np.clip(la + sign * uu, 0.0, plen))
            pt_parts.append(p)
            nrm_parts.append(left_normal(t))
            kap_parts.append(np.full(n, kappa))
            u += take
            visited += 1
            if take < avail or u >= length or visited > P + 1:
                break
            k = (k + (1 if sign > 0 else -1)) % P
            la = 0.0 if sign > 0 else loop.pieces[k].length
        d = np.concatenate(ds)
        pts = np.concatenate(pt_parts)
        nrm = np.concatenate(nrm_parts)
        kap = np.concatenate([np.array([0.0]), *kap_parts])
        # gap g lies inside the piece of its right sample (a joint gap has length 0)
        gap = np.diff(d)
        R = np.maximum(np.linalg.norm(pts[:-1, None, :] - centres[None], axis=2),
                       np.linalg.norm(pts[1:, None, :] - centres[None], axis=2)) + gap[:, None] / 2
        lip = np.where(gap > 0, _lipschitz(kap[1:], R, self.rho), 0.0)
        return d, pts, nrm, lip, np.concatenate(pcs), np.concatenate(loc)

    def single_q(self, i: int, W: np.ndarray) -> np.ndarray:
        """Q1 ``(N,)`` of the grasp with locator i moved to each wrench of ``W (N, m)``
        (Sherman-Morrison update of the simplex inverse)."""
        B = self.B0
        m = W.shape[1]
        a = np.column_stack([W, np.ones(len(W))]) - np.append(self.W0[i], 1.0)
        z = a @ B.T                          # (N, k): B @ a per row
        den = 1.0 + z[:, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            f = z / den[:, None]             # row l of the new inverse: B_l - f_l B_i
            lam = B[None, :, m] - f * B[i, m]
            G = B[:, :m]
            g2 = (np.sum(G ** 2, axis=1)[None] - 2.0 * f * (G @ G[i])[None]
                  + f ** 2 * float(G[i] @ G[i]))
            q = np.min(lam / np.sqrt(np.maximum(g2, 0.0)), axis=1)
        bad = (np.abs(den) < 1e-12) | np.any(lam <= 0, axis=1) | ~np.isfinite(q)
        return np.where(bad, 0.0, q)

    def end(self, i: int, sign: float) -> _End:
        """Walk out until a rule or the single-move quality stops it (doubling)."""
        lc = self.result.locators[i]
        loop = self.part.links[lc.link - 1].loops[lc.loop]
        reach = 0.5 * loop.length
        length = min(reach, max(32 * self.h0, 0.02 * self.part.size))
        while True:
            d, pts, nrm, lip, piece, local = self.walk(i, sign, length)
            n = len(d)
            cand = Candidates(pts, nrm, np.full(n, lc.link - 1), np.full(n, lc.loop),
                              np.mod(lc.s + sign * d, loop.length))
            W = self.wrench_of(cand)
            # the candidate rules on samples no farther apart than h0 (and at joints)
            # first the cheap cap: moving this locator alone must keep Q1 >= r
            q = self.single_q(i, W)
            low = np.nonzero(q < self.r)[0]
            last = max(0, int(low[0]) - 1) if len(low) else n - 1
            # then the candidate rules (shapely, the costly part) up to that cap,
            # on samples no farther apart than h0 (and at joints)
            probe = np.zeros(n, bool)
            probe[1:] = (np.floor(d[1:] / self.h0) != np.floor(d[:-1] / self.h0)) | (
                np.diff(d) == 0)
            probe[0] = probe[last] = True
            where = np.nonzero(probe[: last + 1])[0]
            ok_rule = self.filt.mask(cand.take(where))
            bad = where[~ok_rule]
            if len(bad):
                prev_ok = where[ok_rule & (where < bad[0])]
                last = int(prev_ok[-1]) if len(prev_ok) else 0
            if last < n - 1 or length >= reach:
                break
            length = min(reach, 2.0 * length)
        nrm_turn = np.arccos(np.clip(np.einsum("ij,ij->i", nrm[:-1], nrm[1:]), -1.0, 1.0))
        turn = np.concatenate([[0.0], np.cumsum(nrm_turn)])
        keep = np.zeros(n, bool)
        keep[0] = True
        keep[1:] = (np.floor(turn[1:] / _TURN) != np.floor(turn[:-1] / _TURN)) | (np.diff(d) == 0)
        keep[1:-1] |= np.diff(d)[1:] == 0  # both one-sided values at a joint
        coarse = np.nonzero(keep[: last + 1])[0]
        return _End(i, d, W, lip, last, coarse, piece, local)

    def wrenches_on(self, end: _End, piece: np.ndarray, local: np.ndarray) -> np.ndarray:
        """Exact wrenches ``(N, m)`` at arclengths ``local`` of the given pieces."""
        lc = self.result.locators[end.locator]
        loop = self.part.links[lc.link - 1].loops[lc.loop]
        pts = np.empty((len(local), 2))
        tan = np.empty((len(local), 2))
        for k in np.unique(piece):  # a loop over pieces, vectorised over points
            sel = piece == k
            pts[sel], tan[sel] = loop.pieces[k].evaluate(local[sel])
        n = len(local)
        cand = Candidates(pts, left_normal(tan), np.full(n, lc.link - 1), np.full(n, lc.loop),
                          np.mod(loop.offsets[piece] + local, loop.length))
        return self.wrench_of(cand)


def ldp_direction(G: np.ndarray) -> tuple[float, np.ndarray | None, np.ndarray]:
    """Max-margin unit direction ``u`` for the rows of ``G (N, m)``.

    Returns ``(margin, u, support)`` with ``margin = max_{|u|<=1} min_k u . g_k``,
    the distance from the origin to CH(G), via least-distance programming
    (Lawson-Hanson: ``min |x|`` subject to ``G x >= 1`` through NNLS); margin 0
    and u None when the origin is in CH(G). ``support`` flags the rows that
    touch the separating plane.
    """
    N, m = G.shape
    E = np.vstack([G.T, np.ones(N)])
    f = np.zeros(m + 1)
    f[m] = 1.0
    lam, rnorm = nnls(E, f)
    res = E @ lam - f
    if rnorm < 1e-12 or abs(res[m]) < 1e-300:
        return 0.0, None, np.zeros(N, bool)
    x = -res[:m] / res[m]
    nx = float(np.linalg.norm(x))
    u = x / nx
    return float(np.min(G @ u)), u, lam > 0


def _gap_low(Fa: np.ndarray, Fb: np.ndarray, lip_gap: np.ndarray) -> np.ndarray:
    """Lower bound of ``u_j . w`` on gaps: ``min(f_a, f_b, (f_a + f_b - L delta) / 2)``.

    Fa, Fb : (N, J) values at the gap ends; lip_gap : (N,) Lipschitz bound times length.
    """
    mid = 0.5 * (Fa + Fb - lip_gap[:, None])
    return np.minimum(mid, np.minimum(Fa, Fb))


def _extent(geo: _Geometry, end: _End, others: np.ndarray, r: float) -> float:
    """How far ``others (J, m)`` certify ``u_j . w >= r`` from the contact along ``end``.

    Gaps that pass at their samples but not with the Lipschitz term are split
    and checked again on exact wrenches (up to three rounds), so the bound
    costs almost nothing where the condition holds with some room.
    """
    c = end.cap
    if c == 0:
        return 0.0
    F = end.W[: c + 1] @ others.T
    gap = np.diff(end.d[: c + 1])
    lipg = end.lip[:c] * gap
    ok = np.all(_gap_low(F[:-1], F[1:], lipg) >= r, axis=1)
    hard = np.any(F < r, axis=1)
    first_hard = int(np.argmax(hard)) if hard.any() else c + 1
    soft = np.nonzero(~ok[: max(first_hard - 1, 0)])[0]
    if len(soft):
        slack = np.min(np.minimum(F[soft], F[soft + 1]) - r, axis=1)
        for factor in (1.5, 4.0, 16.0):
            need = np.ceil(factor * lipg[soft] / (2.0 * np.maximum(slack, 1e-300)))
            parts = np.clip(need, 2, 512).astype(int)
            t = np.concatenate([np.arange(p + 1) / p for p in parts])
            owner = np.repeat(np.arange(len(soft)), parts + 1)
            g = soft[owner]
            local = end.local[g] + t * (end.local[g + 1] - end.local[g])
            Fs = geo.wrenches_on(end, end.piece[g + 1], local) @ others.T
            lo = _gap_low(Fs[:-1], Fs[1:], (end.lip[g] * gap[g] / parts[owner])[:-1])
            inner = owner[:-1] == owner[1:]  # sub-gaps, not the joins between gaps
            bad = np.zeros(len(soft), bool)
            np.logical_or.at(bad, owner[:-1][inner], ~np.all(lo[inner] >= r, axis=1))
            ok[soft[~bad]] = True
            soft, slack = soft[bad], slack[bad]
            if not len(soft):
                break
    bad = np.nonzero(~ok)[0]
    return float(end.d[bad[0]] if len(bad) else end.d[c])


def _certify(geo: _Geometry, ends: list[_End], U: np.ndarray, r: float) -> np.ndarray | None:
    """Extents ``(2k,)`` in mm that the vectors ``U (k, m)`` certify, or None
    when U does not even certify the nominal grasp.

    On a gap of length ``delta`` between samples a and b, ``f = u_j . w`` obeys
    ``f >= (f_a + f_b - L delta) / 2`` (|u_j| = 1, L the wrench Lipschitz bound),
    so the gap is safe when that, f_a and f_b are all >= r.
    """
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    k = len(U)
    nominal = geo.W0 @ U.T
    off = ~np.eye(k, dtype=bool)
    if np.any(nominal.T[off] < r):
        return None
    return np.array([_extent(geo, end, np.delete(U, end.locator, axis=0), r) for end in ends])


class _Widen:
    """Even growth of all interval ends (water-filling) under the best vectors.

    For given extents the best ``u_j`` is the max-margin direction for the
    wrench sets of the locators other than j; all ends grow together until
    some margin reaches the target, the ends that bind are frozen, the rest
    grow on.
    """

    def __init__(self, ends: list[_End], k: int, target: float, start: np.ndarray) -> None:
        self.ends, self.k, self.target = ends, k, target
        self.caps = np.array([e.reach for e in ends])
        self.start = np.minimum(start, self.caps)

    def sets(self, x: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Per locator: sample wrenches inside the extents, and which row is an
        end point (tagged with its end index, -1 otherwise)."""
        rows: list[list[np.ndarray]] = [[] for _ in range(self.k)]
        tags: list[list[np.ndarray]] = [[] for _ in range(self.k)]
        for e, end in enumerate(self.ends):
            idx = end.coarse[end.d[end.coarse] < x[e]]
            rows[end.locator] += [end.W[idx], end.endpoint(x[e])[None]]
            tags[end.locator] += [np.full(len(idx), -1), np.array([e])]
        return [np.vstack(r) for r in rows], [np.concatenate(t) for t in tags]

    def margins(self, x: np.ndarray, support: bool = False):
        S, T = self.sets(x)
        marg, U, sup = np.zeros(self.k), [], []
        for j in range(self.k):
            G = np.vstack([S[i] for i in range(self.k) if i != j])
            tg = np.concatenate([T[i] for i in range(self.k) if i != j])
            marg[j], u, s = ldp_direction(G)
            U.append(u)
            sup.append(tg[s])
        return (marg, U, sup) if support else marg

    def run(self) -> np.ndarray | None:
        """Unit vectors ``(k, m)`` for the final extents, or None."""
        x = self.start.copy()
        active = self.caps > x + _T_TOL
        level = float(x[active].min()) if active.any() else 0.0
        for _ in range(2 * len(self.ends) + 1):
            if not active.any():
                break

            def at(t: float, x=x, active=active) -> np.ndarray:
                y = x.copy()
                y[active] = np.maximum(self.start[active], np.minimum(t, self.caps[active]))
                return y

            hi = float(self.caps[active].max())
            m_hi = self.margins(at(hi))
            g_hi = float(m_hi.min() - self.target)
            if g_hi >= 0:
                x = at(hi)
                break
            lo = level
            g_lo = float(self.margins(at(lo)).min() - self.target)
            if g_lo < 0:
                break
            side = 0
            for _ in range(40):  # Illinois regula falsi on the monotone min margin
                if hi - lo <= _T_TOL:
                    break
                t = hi - g_hi * (hi - lo) / (g_hi - g_lo) if g_hi != g_lo else 0.5 * (lo + hi)
                t = float(np.clip(t, lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)))
                m_t = self.margins(at(t))
                g_t = float(m_t.min() - self.target)
                if g_t >= 0:
                    lo, g_lo = t, g_t
                    if side == -1:
                        g_hi *= 0.5
                    side = -1
                else:
                    hi, g_hi, m_hi = t, g_t, m_t
                    if side == 1:
                        g_lo *= 0.5
                    side = 1
            x, level = at(lo), lo
            frozen = active & (self.caps <= lo + _T_TOL)
            _, _, sup = self.margins(x, support=True)
            failing = np.nonzero(m_hi < self.target)[0]
            for j in failing:
                tags = sup[j][sup[j] >= 0]
                frozen[tags[active[tags]]] = True
            if not (frozen & active).any():
                for j in failing:
                    frozen |= active & np.array([e.locator != j for e in self.ends])
            active &= ~frozen
        _, U, _ = self.margins(x, support=True)
        if any(u is None for u in U):
            return None
        return np.array(U)


def _leximin_better(a: np.ndarray, b: np.ndarray) -> bool:
    """True when ``a`` has the larger sorted extents (first clear difference)."""
    sa, sb = np.sort(a), np.sort(b)
    diff = np.nonzero(np.abs(sa - sb) > _T_TOL)[0]
    return bool(len(diff)) and bool(sa[diff[0]] > sb[diff[0]])


def tolerance_intervals(result: Result, problem: Problem, alpha: float = 0.5,
                        method: str = "widened") -> list[tuple[float, float]]:
    """(minus, plus) in mm for each locator; plus runs along the loop direction.

    The certificate is computed in the frame of ``result.wrenches()``
    (docs/mechanics.md), whatever frame the search used.

    method: ``facets`` uses the facet normals of the optimal simplex;
    ``widened`` (default) also tries the evenly grown vectors and keeps
    whichever certifies the larger intervals (max-min). Values are rounded down
    to 0.001 mm so the reported numbers stay inside the certified stretch.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}")
    r = alpha * result.quality_final
    r_cert = r * (1.0 + _SAFE)
    geo = _Geometry(result, problem.filt, r_cert)
    k = len(result.locators)
    ends = [geo.end(i, sign) for i in range(k) for sign in (-1.0, 1.0)]
    U_f, _ = simplex_facets(geo.W0)
    best = _certify(geo, ends, U_f, r_cert)
    if best is None:
        best = np.zeros(2 * k)
    if method == "widened":
        start = _certify(geo, ends, U_f, r * _R_OPT)
        start = np.zeros(2 * k) if start is None else start
        U_w = _Widen(ends, k, r * _R_OPT, start).run()
        wide = _certify(geo, ends, U_w, r_cert) if U_w is not None else None
        if wide is not None and _leximin_better(wide, best):
            best = wide
    best = np.floor(best * 1000.0) / 1000.0
    return [(float(best[2 * i]), float(best[2 * i + 1])) for i in range(k)]


def keep_pins_apart(result: Result, tols: list[tuple[float, float]],
                    samples: int = 48) -> list[tuple[float, float]]:
    """Shrink intervals until no two pins, each anywhere inside its interval,
    come closer than ``pin_diameter + min_pin_gap`` (centre to centre).

    The tolerance certificate holds for every combination of placements, so a
    sub-interval keeps it; only buildability is at stake here. Pin centres are
    sampled along each interval; for every pair that comes too close, the two
    ends where it does are shortened (to 80 %), until every pair clears the
    spacing plus the sampling step.
    """
    opts = result.options
    need = opts.pin_diameter + opts.min_pin_gap
    k = len(result.locators)
    widths = [list(t) for t in tols]
    if need <= 0 or k < 2:
        return [(t[0], t[1]) for t in widths]
    u = np.linspace(-1.0, 1.0, 2 * samples + 1)
    loops = [result.part.links[lc.link - 1].loops[lc.loop] for lc in result.locators]
    for _ in range(200):
        centres, offs = [], []
        for lc, loop, (minus, plus) in zip(result.locators, loops, widths, strict=True):
            off = np.where(u < 0, u * minus, u * plus)
            pts, nrm = loop.normals(lc.s + off)
            centres.append(pts - 0.5 * opts.pin_diameter * nrm)
            offs.append(off)
        moved = False
        for i in range(k):
            for j in range(i + 1, k):
                d = np.linalg.norm(centres[i][:, None, :] - centres[j][None, :, :], axis=2)
                a, b = np.unravel_index(int(np.argmin(d)), d.shape)
                step = max(*widths[i], *widths[j]) / samples  # centres move ~1 mm per mm
                if need + step - d[a, b] <= 1e-9:
                    continue
                for loc, idx in ((i, a), (j, b)):
                    if offs[loc][idx] != 0:  # shorten the end that comes too close
                        side = 0 if offs[loc][idx] < 0 else 1
                        widths[loc][side] = math.floor(widths[loc][side] * 800.0) / 1000.0
                        moved = True
        if not moved:  # clear, or only nominal pins this close: nothing to give
            break
    return [(t[0], t[1]) for t in widths]


def load_vector(result: Result) -> np.ndarray:
    """The configured load as a generalized wrench in the scaled coordinates."""
    spec = result.options.load
    assert spec is not None, "load_vector needs options.load"
    m = result.part.dof
    v = np.zeros(m)
    v[0], v[1] = spec.force
    v[2] = spec.moment / result.torque_scale
    for j, hm in enumerate(spec.hinge_moments[: m - 3]):
        v[3 + j] = hm / result.torque_scale
    return v


def finish(result: Result, problem: Problem) -> Result:
    """Add tolerances and the load check to a solved grasp of ``problem``."""
    opts = result.options
    if not result.force_closure:
        return result
    locators = result.locators
    alpha = None
    if opts.tolerances:
        alpha = opts.tolerance_alpha
        tols = keep_pins_apart(result, tolerance_intervals(result, problem, alpha=alpha))
        locators = tuple(replace(lc, tolerance_mm=t) for lc, t in zip(locators, tols, strict=True))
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
        locators = tuple(replace(lc, force=float(f))
                         for lc, f in zip(locators, forces, strict=True))
    return replace(result, locators=locators, tolerance_alpha=alpha, load_check=check)

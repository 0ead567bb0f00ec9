"""Ellipses and splines as :class:`Curve` pieces sampled from the curve
itself, with tangents from its derivative, fine enough that the chord error
and the tangent turn between samples stay within bounds."""

from __future__ import annotations

import math

import numpy as np
from ezdxf.math import BSpline

from .. import limits
from ..errors import LimitExceeded
from ..model import Arc, Curve

#: Tangent turn allowed between neighbouring curve samples; the interpolated
#: tangent between them is then within half of it of the true one.
MAX_TURN = math.radians(0.5)
_TAU = 2.0 * math.pi


def _xy(v) -> np.ndarray:
    return np.array((v[0], v[1]), dtype=float)


def _unit(d: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Normalised derivatives; where one vanishes (a cusp, doubled control
    points) the local secant stands in."""
    n = np.linalg.norm(d, axis=1)
    bad = n <= 1e-12 * max(float(n.max(initial=0.0)), 1e-300)
    if bad.any():
        d = d.copy()
        d[bad] = fallback[bad]
        n = np.linalg.norm(d, axis=1)
    return d / np.where(n > 0, n, 1.0)[:, None]


def make_curve(pts: np.ndarray, der: np.ndarray) -> Curve | None:
    """A Curve from samples and derivatives: coincident neighbours dropped (a
    spline with doubled control points samples one spot twice), zero
    derivatives replaced by the local secant. None when nothing is left."""
    keep = np.ones(len(pts), bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-12 * max(
        float(np.abs(pts).max(initial=0.0)), 1.0)
    pts, der = pts[keep], der[keep]
    if len(pts) < 2:
        return None
    return Curve(pts, _unit(der, _secants(pts)))


def _secants(p: np.ndarray) -> np.ndarray:
    s = np.empty_like(p)
    s[1:-1] = p[2:] - p[:-2]
    s[0] = p[1] - p[0]
    s[-1] = p[-1] - p[-2]
    return s


def sample_bspline(spline: BSpline, rel: float) -> tuple[np.ndarray, np.ndarray]:
    """Points and derivatives along a B-spline, refined until the chord error
    is below ``rel`` times the curve's size and the tangent turns less than
    MAX_TURN between neighbours. Tangents are the spline's own derivative."""
    ctrl = np.array([(p[0], p[1]) for p in spline.control_points])
    size = float(np.hypot(*(ctrl.max(axis=0) - ctrl.min(axis=0)))) or 1.0
    tol = rel * size
    knots = np.unique(np.clip(np.asarray(spline.knots(), float), 0.0, spline.max_t))
    per = max(4, 2 * spline.degree)
    t = np.unique(np.concatenate(
        [np.linspace(a, b, per + 1) for a, b in zip(knots[:-1], knots[1:], strict=False)]
        or [np.array([0.0, spline.max_t])]))

    def ev(params):
        d = np.array(list(spline.derivatives(params, n=1)), dtype=float)
        return d[:, 0, :2], d[:, 1, :2]

    _check_samples(len(t), "SPLINE")
    pts, der = ev(t)
    for _ in range(24):
        mid = 0.5 * (t[:-1] + t[1:])
        mp, md = ev(mid)
        chord = pts[1:] - pts[:-1]
        clen = np.hypot(chord[:, 0], chord[:, 1])
        off = mp - pts[:-1]
        cross = np.abs(chord[:, 0] * off[:, 1] - chord[:, 1] * off[:, 0])
        err = np.where(clen > 0, cross / np.where(clen > 0, clen, 1.0), np.hypot(*off.T))
        u = _unit(der, _secants(pts))
        turn = np.arccos(np.clip(np.einsum("ij,ij->i", u[:-1], u[1:]), -1.0, 1.0))
        bad = ((err > tol) | (turn > MAX_TURN)) & (np.diff(t) > 1e-12 * max(spline.max_t, 1))
        if not bad.any():
            break
        _check_samples(len(t) + int(bad.sum()), "SPLINE")
        t = np.concatenate([t, mid[bad]])
        order = np.argsort(t, kind="stable")
        t = t[order]
        pts = np.concatenate([pts, mp[bad]])[order]
        der = np.concatenate([der, md[bad]])[order]
    return pts, der


def _check_samples(n: int, what: str) -> None:
    if n > limits.MAX_CURVE_SAMPLES:
        raise LimitExceeded(f"{what} needs more than {limits.MAX_CURVE_SAMPLES:,} samples "
                            "(limit MAX_CURVE_SAMPLES; a larger flatten_rel needs fewer)")


def _ellipse_params(start: float, span: float, a: float, b: float, rel: float) -> np.ndarray:
    """Parameters of an ellipse's samples: the union of an even parameter grid
    (chord error <= rel * a, since |P''| <= a) and an even grid in the normal's
    angle psi (tangent turn <= MAX_TURN; t = atan2(b sin psi, a cos psi)). A thin
    ellipse turns fast only near its tips, so this costs ~1,400 samples at any
    axis ratio where an even parameter grid fine enough for the tips needs ~1/ratio."""
    n_t = max(3, int(math.ceil(span / math.sqrt(8.0 * rel))) + 1)
    n_psi = int(math.ceil(_TAU / MAX_TURN)) + 1
    _check_samples(n_t + n_psi, "ELLIPSE")
    t_grid = np.linspace(0.0, span, n_t)
    psi = np.linspace(0.0, _TAU, n_psi)
    t_psi = np.mod(np.arctan2(b * np.sin(psi), a * np.cos(psi)) - start, _TAU)
    t_psi = t_psi[t_psi < span]
    t = np.unique(np.concatenate([t_grid, t_psi]))
    keep = np.ones(len(t), bool)
    keep[1:] = np.diff(t) > 1e-15 * max(span, 1.0)
    t = t[keep]
    t[-1] = span
    return start + t


def _ellipse_pieces(ce, rel: float, sign: float) -> tuple[Arc | Curve | None, bool]:
    """An ELLIPSE (ezdxf ConstructionEllipse, WCS) as one piece, and whether it
    is a full ellipse. A circular one becomes an exact Arc."""
    span = float(ce.param_span)
    full = span >= _TAU - 1e-9
    a = float(np.hypot(ce.major_axis[0], ce.major_axis[1]))
    b = a * float(ce.ratio)
    centre = _xy(ce.center)
    if abs(ce.ratio - 1.0) < 1e-9:
        p0 = _xy(ce.start_point) - centre
        return Arc(centre, a, math.atan2(p0[1], p0[0]), (_TAU if full else span) * sign), full
    params = _ellipse_params(float(ce.start_param), span, a, b, rel)
    pts = np.array([(v[0], v[1]) for v in ce.vertices(params)])
    tan = np.array([(v[0], v[1]) for v in ce.tangents(params)])
    if full:
        pts[-1] = pts[0]
    return make_curve(pts, tan), full



def hatch_rings(hatch, rel: float) -> list[np.ndarray]:
    """The boundary paths of a HATCH (WCS, drawing units) as closed rings,
    flattened within ``rel`` of each path's size: a zone drawn filled (a
    keep-out) is its boundary. ezdxf's ``path.from_hatch`` reads polyline and
    edge paths alike (lines, arcs, ellipses, splines)."""
    from ezdxf import path as ezpath

    out = []
    for p in ezpath.from_hatch(hatch):
        ctrl = np.array([(v[0], v[1]) for v in p.control_vertices()], float).reshape(-1, 2)
        if len(ctrl) < 3:
            continue
        size = float(np.hypot(*np.ptp(ctrl, axis=0)))
        ring = np.array([(v[0], v[1]) for v in p.flattening(max(rel * size, 1e-12))], float)
        if len(ring) > 1 and np.allclose(ring[0], ring[-1]):
            ring = ring[:-1]
        if len(ring) >= 3:
            out.append(ring)
    return out

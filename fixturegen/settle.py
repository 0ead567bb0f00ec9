"""Where a part settles when its pins are moved: the exact motion, not the first-order one.

The hole zones (:mod:`fixturegen.zones`) bound the contacts' slides with a
linear model. This module solves the same question exactly, so the zones can
measure how far the linear model is off instead of assuming it: the pins'
centres are moved, the part (rigid or hinged) is posed so that every fixed pin
touches its link again, the clamp's pad slides along its own axis until it
touches too, and the contacts' new arclengths are read off the outline.

Configuration ``q = (x, y, theta, phi_1 .. phi_(n-1))``: link 1 is turned by
``theta`` about the reference point ``c`` and moved so that ``c`` lands on
``(x, y)``; hinge j turns the links beyond it by ``phi_j`` about the hinge.

Core module: geometry and linear algebra only.
"""

from __future__ import annotations

import math

import numpy as np

from .result import Result

__all__ = ["gap_jacobian", "link_maps", "link_maps_batch", "rot", "rotate", "settle", "turn"]

_TOL = 1e-9        # mm: gap at which the pose counts as settled, per metre from the origin
_MAX_STEPS = 25    # Newton steps at most (it converges in three to five)
_H = 1e-5          # mm: difference step of the foot's Newton
_FOOT_NEWTON = 8   # Newton steps of a foot
_BRACKET = 2.0     # mm: how far a foot is searched from where it was
_BISECT = 40       # bisections of a foot at a vertex (to 2 mm / 2^40)
_JUMPS = 4         # times at most a contact may jump to a nearer point of its loop
_SCAN = 1.0        # mm: how far along the loop a concave joint may hide a nearer point
_JOINT_STEP = 1e-6  # mm: a start just either side of a joint
_SCAN_SLACK = 1e-7  # mm: nearer by less than this is the same contact


def rot(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def link_maps(q: np.ndarray, c: np.ndarray, hinges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angles ``(n,)`` and offsets ``(n, 2)`` of every link's rigid map at ``q``."""
    n = len(hinges) + 1
    alpha = np.empty(n)
    t = np.empty((n, 2))
    alpha[0] = q[2]
    t[0] = q[:2] - rot(q[2]) @ c
    for j, h in enumerate(hinges):
        alpha[j + 1] = alpha[j] + q[3 + j]
        t[j + 1] = rot(alpha[j]) @ h + t[j] - rot(alpha[j + 1]) @ h
    return alpha, t


def rotate(a: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``R(a_i) p`` for every angle of ``a (N,)``: ``(N, 2)``."""
    return turn(np.cos(a), np.sin(a), p)


def turn(cs: np.ndarray, sn: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v (..., 2)`` turned by the angles whose cosines and sines are
    ``cs, sn`` (broadcast against ``v``'s leading axes; ``-sn`` turns back)."""
    return np.stack([cs * v[..., 0] - sn * v[..., 1], sn * v[..., 0] + cs * v[..., 1]], -1)


def link_maps_batch(q: np.ndarray, c: np.ndarray, hinges: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`link_maps` for ``q (N, m)``: angles ``(N, n)``, offsets ``(N, n, 2)``."""
    N = len(q)
    n = len(hinges) + 1
    alpha = np.empty((N, n))
    t = np.empty((N, n, 2))
    alpha[:, 0] = q[:, 2]
    t[:, 0] = q[:, :2] - rotate(q[:, 2], c)
    for j, h in enumerate(hinges):
        alpha[:, j + 1] = alpha[:, j] + q[:, 3 + j]
        t[:, j + 1] = rotate(alpha[:, j], h) + t[:, j] - rotate(alpha[:, j + 1], h)
    return alpha, t


def gap_jacobian(u: np.ndarray, posed: np.ndarray, q: np.ndarray, alpha: np.ndarray,
                 t: np.ndarray, link: np.ndarray, hinges: np.ndarray) -> np.ndarray:
    """``(N, k, m)``: d gap / d q of pins whose outward unit vectors ``u (N, k, 2)``
    point from the posed material points ``posed (N, k, 2)`` of 0-based links
    ``link (k,)`` (the maps ``alpha, t`` of :func:`link_maps_batch` at ``q``):
    a gap shrinks as the material point moves towards its pin."""
    N, k = u.shape[:2]
    J = np.zeros((N, k, q.shape[1]))
    J[..., :2] = -u
    r = posed - q[:, None, :2]
    J[..., 2] = -(u[..., 1] * r[..., 0] - u[..., 0] * r[..., 1])
    for j, h in enumerate(hinges):
        H = rotate(alpha[:, j], h) + t[:, j]
        r = posed - H[:, None, :]
        col = -(u[..., 1] * r[..., 0] - u[..., 0] * r[..., 1])
        J[..., 3 + j] = np.where(link[None, :] > j, col, 0.0)
    return J


def settle(result: Result, clamp: int, moved: np.ndarray) -> np.ndarray | None:
    """Exact slides ``(C, k)`` (mm along each contact's loop, positive with
    growing arclength) of the result's contacts when the fixed pins' centres
    are moved by ``moved (C, k, 2)`` (the clamp's row is ignored: its pad
    follows the part along its push direction). None when some
    configuration does not settle (the pins no longer hold the part near its
    place).

    The slides are measured from the drawn contacts: a drawn pin that the
    part touches elsewhere first (beside a slight concave kink, within the
    pin-fit rule's slack) slides by that jump even when nothing moves.

    Per configuration: the pose q in which every fixed pin is one radius
    from its loop (Newton on the m gap equations, every configuration at
    once), then the pad's travel to touch the part. A gap is measured from
    the pin centre's foot on the loop itself (arcs, splines and segments as
    drawn, not flattened), found where the centre stops being ahead of the
    loop's tangent, so a pin that rolls round a polyline's vertex keeps its
    contact at the vertex; when a nearer foot lies beyond a concave piece
    joint within 1 mm (a slight concave kink, which the pin reaches before
    its contact does), the contact jumps there and the part settles again.
    """
    part, locs = result.part, result.locators
    k, m = len(locs), part.dof
    c = np.asarray(result.reference_point, float)
    hinges = part.hinge_points
    link = np.array([lc.link - 1 for lc in locs])
    r = np.array([0.5 * result.pin_diameter(lc) for lc in locs])
    loops = [part.links[lc.link - 1].loops[lc.loop] for lc in locs]
    centre0 = np.array([np.asarray(lc.point) - r[i] * np.asarray(lc.normal)
                        for i, lc in enumerate(locs)])
    fixed = np.array([i for i in range(k) if i != clamp])
    tol = _TOL * max(1.0, float(np.abs(centre0).max()) / 1000.0)  # far out, doubles round coarser
    C = len(moved)
    centres = np.repeat(centre0[None], C, axis=0)
    centres[:, fixed] += np.asarray(moved, float)[:, fixed]
    q = np.tile(np.concatenate([c, np.zeros(m - 2)]), (C, 1))
    s = np.tile(np.array([lc.s for lc in locs], float), (C, 1))
    n_c = np.asarray(locs[clamp].normal, float)
    travel = np.zeros(C)
    joints = [_concave_joints(lp) for lp in loops]
    for _ in range(_JUMPS):
        posed = _posed(q, centres, s, link, loops, r, c, hinges, tol, fixed, clamp,
                       centre0[clamp], n_c, travel)
        if posed is None:
            return None
        q, travel = posed
        centres[:, clamp] = centre0[clamp] + travel[:, None] * n_c
        # a pin whose nearest point of the outline is not the foot followed
        # (a concave kink: the contact jumps across it) touches there instead
        jumped = _nearest(q, centres, s, link, loops, joints, c, hinges, tol)
        if jumped is None:
            break
        s = jumped
    else:
        return None
    length = np.array([lp.length for lp in loops])
    s0 = np.array([lc.s for lc in locs], float)
    return (s - s0 + 0.5 * length) % length - 0.5 * length


def _posed(q, centres, s, link, loops, r, c, hinges, tol, fixed, clamp, pad0, n_c, travel):
    """Newton on the fixed pins' gaps (q), then on the pad's (its travel from
    its drawn centre ``pad0`` along ``n_c``), from the feet ``s`` (updated in
    place); None when it does not converge."""
    sub = [loops[i] for i in fixed]
    for _ in range(_MAX_STEPS):
        gaps, J, s[:, fixed] = _gaps(q, centres[:, fixed], s[:, fixed], link[fixed], sub, r[fixed],
                                     c, hinges, tol)
        if not np.all(np.isfinite(gaps)):
            return None
        if np.max(np.abs(gaps)) < tol:
            break
        try:
            q = q - np.linalg.solve(J, gaps[..., None])[..., 0]
        except np.linalg.LinAlgError:
            return None
    else:
        return None
    travel = travel.copy()
    for _ in range(_MAX_STEPS):
        pad = (pad0 + travel[:, None] * n_c)[:, None]
        gap, Jc, s[:, [clamp]] = _gaps(q, pad, s[:, [clamp]], link[[clamp]], [loops[clamp]],
                                       r[[clamp]], c, hinges, tol, along=n_c)
        if not np.all(np.isfinite(gap)):
            return None
        if np.max(np.abs(gap)) < tol:
            return q, travel
        travel -= gap[:, 0] / np.where(np.abs(Jc[:, 0, 0]) > 1e-12, Jc[:, 0, 0], -1.0)
    return None


def _nearest(q, centres, s, link, loops, joints_of, c, hinges, tol) -> np.ndarray | None:
    """The feet ``s`` with each one replaced by a nearer foot of its loop on
    the far side of a concave piece joint within ``_SCAN`` mm (where the pin
    touches first); None when every foot is the nearest. Only concave joints
    can hide a nearer point next to a foot: elsewhere the outline turns away."""
    _maps, local = _in_links(q, centres, link, c, hinges)
    out = s.copy()
    moved = False
    for i, (lp, joints) in enumerate(zip(loops, joints_of, strict=True)):
        if not len(joints):
            continue
        ahead = (joints[None, :] - s[:, i, None] + 0.5 * lp.length) % lp.length - 0.5 * lp.length
        near = np.nonzero((np.abs(ahead) <= _SCAN).any(axis=0))[0]
        if not len(near):
            continue
        here, _t = lp.evaluate(s[:, i])
        best = np.linalg.norm(local[:, i] - here, axis=1)
        for o in near:
            for side in (-_JOINT_STEP, _JOINT_STEP):
                x = _foot(lp, local[:, i], s[:, i] + ahead[:, o] + side, tol)
                p, _tt = lp.evaluate(x)
                dist = np.linalg.norm(local[:, i] - p, axis=1)
                nearer = dist < best - max(tol, _SCAN_SLACK)
                if nearer.any():
                    out[nearer, i] = x[nearer]
                    best = np.where(nearer, dist, best)
                    moved = True
    return out if moved else None


def _concave_joints(loop) -> np.ndarray:
    """Arclengths of the loop's piece joints where it turns away from the
    material (the tangent turns right: the inward normal is the left one)."""
    o = np.asarray(loop.offsets[:-1], float) if len(loop.offsets) > 1 else np.zeros(0)
    if not len(o):
        return o
    _p, before = loop.evaluate(o - _JOINT_STEP)
    _p, after = loop.evaluate(o + _JOINT_STEP)
    turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    return o[turn < -1e-9]


def _foot(loop, b: np.ndarray, s: np.ndarray, tol: float) -> np.ndarray:
    """Arclengths ``(C,)`` near ``s`` of the feet of points ``b (C, 2)`` (in
    the link's frame) on ``loop``: where ``(b - p(s)) . t(s)`` changes sign,
    by Newton, and by bisection where Newton does not settle (a vertex)."""
    x = s.copy()
    step3 = np.array([-_H, 0.0, _H])
    for _ in range(_FOOT_NEWTON):
        g3 = _ahead(loop, np.repeat(b, 3, axis=0), (x[:, None] + step3).ravel()).reshape(-1, 3)
        g, dg = g3[:, 1], (g3[:, 2] - g3[:, 0]) / (2.0 * _H)
        if np.all(np.abs(g) <= tol):
            return x
        step = np.where(dg < -1e-9, -g / np.where(dg < -1e-9, dg, -1.0), 0.0)
        x = x + np.clip(step, -_BRACKET, _BRACKET)
    bad = np.abs(_ahead(loop, b, x)) > tol
    if bad.any():  # a vertex: bisect on the sign of "ahead" in a bracket round s
        lo, hi = s[bad] - _BRACKET, s[bad] + _BRACKET
        for _ in range(_BISECT):
            mid = 0.5 * (lo + hi)
            fwd = _ahead(loop, b[bad], mid) > 0
            lo, hi = np.where(fwd, mid, lo), np.where(fwd, hi, mid)
        x[bad] = 0.5 * (lo + hi)
    return x


def _ahead(loop, b: np.ndarray, x: np.ndarray) -> np.ndarray:
    """How far ``b`` lies ahead of the loop's point at ``x`` along its tangent."""
    p, t = loop.evaluate(x)
    return np.einsum("cd,cd->c", b - p, t)


def _gaps(q: np.ndarray, centres: np.ndarray, s: np.ndarray, link: np.ndarray, loops: list,
          r: np.ndarray, c: np.ndarray, hinges: np.ndarray, tol: float,
          along: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Signed gaps ``(C, p)`` of pins at world ``centres (C, p, 2)`` to their
    loops posed by ``q (C, m)`` (negative inside the material), their
    Jacobian ``(C, p, m)`` in q (or, with ``along``, ``(C, p, 1)`` in a move
    of the pins along it), and the feet's arclengths (searched near ``s``)."""
    C, p = centres.shape[:2]
    maps, local = _in_links(q, centres, link, c, hinges)
    cs, sn = np.cos(maps[0][:, link]), np.sin(maps[0][:, link])
    feet = np.column_stack([_foot(lp, local[:, i], s[:, i], tol) for i, lp in enumerate(loops)])
    near = np.empty((C, p, 2))
    inward = np.empty((C, p, 2))
    for i, lp in enumerate(loops):
        near[:, i], inward[:, i] = lp.normals(feet[:, i])
    gv = local - near
    dist = np.hypot(gv[..., 0], gv[..., 1])
    sign = np.where(np.einsum("cpd,cpd->cp", gv, inward) > 0, -1.0, 1.0)
    u_local = sign[..., None] * gv / np.maximum(dist, 1e-300)[..., None]
    u = turn(cs, sn, u_local)  # outward, world
    gaps = sign * dist - r[None]
    if along is not None:
        return gaps, (u @ along)[..., None], feet
    posed = turn(cs, sn, near) + maps[1][:, link]
    return gaps, gap_jacobian(u, posed, q, *maps, link, hinges), feet


def _in_links(q: np.ndarray, centres: np.ndarray, link: np.ndarray, c: np.ndarray,
              hinges: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray]:
    """The links' maps at ``q (C, m)`` (:func:`link_maps_batch`) and the
    points ``centres (C, p, 2)`` in the frames of their links ``link (p,)``."""
    maps = link_maps_batch(q, c, hinges)
    a, t = maps[0][:, link], maps[1][:, link]
    return maps, turn(np.cos(a), -np.sin(a), centres - t)

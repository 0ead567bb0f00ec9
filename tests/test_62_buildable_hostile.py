"""Hostile tests of the buildable claims, from a pass that set out to break
them: each states a claim and measures it on the geometry, with the settling
helpers of test_21 (each failed before its fix)."""

from __future__ import annotations

import math

import numpy as np
from test_21_buildable import _Outline, _settle

from fixturegen import solve
from fixturegen.options import PlateOptions, SolveOptions
from fixturegen.testing import bar_chain, random_chain
from fixturegen.zones import _contact_frames, sensitivity

_FAST = SolveOptions(candidates=800, restarts=4, kicks=4)


def _slides(result, moved):
    """Contact slides (mm along the outline) with the fixed pins at ``moved``."""
    locs = result.locators
    outlines0 = [_Outline(result.part.links[lc.link - 1].loops[lc.loop]) for lc in locs]
    s0 = [o.s(lc.point) for o, lc in zip(outlines0, locs, strict=True)]
    centres, outlines = _settle(result, moved)
    out = []
    for i, o in enumerate(outlines):
        s = o.s(centres[i])
        out.append((s - s0[i] + 0.5 * o.length) % o.length - 0.5 * o.length)
    return np.array(out)


def test_no_zone_requirement_still_keeps_the_contacts_inside_their_intervals_under_the_fit_play():
    """position_zone_required=0 ("no requirement") gave buildable.ok with every
    hole zone 0.000 and intervals with a 0 side; the fit play (0.01 mm) alone,
    which every pin has, then slid contacts out of their certified intervals.
    The design must take the play (pushed like any other), or say it cannot."""
    plate = PlateOptions(position_zone_required=0.0)
    # a part whose intervals cannot take the play at all (a play of 0.5 mm) says so ...
    stuck = solve(bar_chain(3), SolveOptions(), plate.with_changes(fit_play=0.5))
    assert not stuck.buildable.ok
    assert any("fit's play" in r for r in stuck.buildable.reasons), stuck.buildable.reasons
    # ... and one that can is moved until it does, and then does
    result = solve(random_chain(4, np.random.default_rng(3), scale=120.0), SolveOptions(), plate)
    assert result.buildable.ok, result.buildable.reasons
    locs = result.locators
    clamp = [lc.id for lc in locs].index(result.plate.clamp.locator)
    play = plate.fit_play
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(8):
        moved = {}
        for i, lc in enumerate(locs):
            if i != clamp:
                a = rng.uniform(0, 2 * math.pi)
                moved[i] = np.asarray(lc.pin_center) + play * np.array([math.cos(a), math.sin(a)])
        ds = _slides(result, moved)
        for d, lc in zip(ds, locs, strict=True):
            minus, plus = lc.tolerance_mm
            worst = max(worst, d - plus, -minus - d)
    assert worst <= 1e-3, f"a contact left its certified interval by {worst:.4f} mm " \
                          f"with the holes drilled exactly (fit play only)"


def test_the_sensitivity_of_a_contact_is_what_the_part_does():
    """zones.sensitivity (the first-order slide per mm of pin motion, which sizes
    every hole zone and every push's room) took the link's motion at the
    contact, not at the pin centre, and so left out the turn of the link
    (r * omega): measured slides were up to 1.4 times the model's on straight
    edges (and 40 times on a small entry). Measured here on the contacts on
    straight pieces: on an arc the flattened outline the settling projects
    onto is a polyline, whose straight pieces slide (1 + r/R) times faster
    than the arc itself, so there the measurement and not the model is off."""
    result = solve(bar_chain(3), _FAST)
    locs = result.locators
    clamp = [lc.id for lc in locs].index(result.plate.clamp.locator)
    fixed = [i for i in range(len(locs)) if i != clamp]
    N = np.array([lc.normal for lc in locs])
    T, Wt, ratio = _contact_frames(result)
    A = sensitivity(result.wrenches(), N, T, Wt, ratio, clamp)
    base = {i: np.asarray(locs[i].pin_center, float) for i in fixed}
    h = 1e-3
    G = np.zeros((len(locs), len(fixed), 2))
    for col, j in enumerate(fixed):
        for ax in range(2):
            step = np.zeros(2)
            step[ax] = h
            plus, minus = dict(base), dict(base)
            plus[j], minus[j] = base[j] + step, base[j] - step
            G[:, col, ax] = (_slides(result, plus) - _slides(result, minus)) / (2 * h)
    measured = np.linalg.norm(G, axis=2)
    straight = np.abs(ratio - 1.0) < 1e-6
    assert straight.sum() >= 3
    big = (measured > 0.1) & straight[:, None]
    rel = measured[big] / A[big]
    assert 0.95 <= rel.min() and rel.max() <= 1.05, rel


def _worst_way(result) -> float:
    """Move, for each contact and either way, every hole by its radius (zone
    / 2 + the fit's play) in the direction that slides that contact the
    farthest (finite differences of this file's own settling); assert every
    contact stays within the shorter side of its interval (the zones keep it
    there, whichever way a hole moves) and return the largest share of it
    that a moved contact used."""
    locs = result.locators
    clamp = [lc.id for lc in locs].index(result.plate.clamp.locator)
    fixed = [i for i in range(len(locs)) if i != clamp]
    radius = {h.locator: 0.5 * h.position_zone + result.plate.options.fit_play
              for h in result.plate.holes}
    base = {i: np.asarray(locs[i].pin_center, float) for i in fixed}
    h = 1e-3
    G = np.zeros((len(locs), len(fixed), 2))
    for col, j in enumerate(fixed):
        for ax in range(2):
            plus, minus = dict(base), dict(base)
            plus[j] = base[j] + h * np.eye(2)[ax]
            minus[j] = base[j] - h * np.eye(2)[ax]
            G[:, col, ax] = (_slides(result, plus) - _slides(result, minus)) / (2 * h)
    worst = 0.0
    for i, lc in enumerate(locs):
        for sign in (1.0, -1.0):
            moved = {j: base[j] + sign * radius[locs[j].id] * G[i, col]
                     / max(np.linalg.norm(G[i, col]), 1e-12) for col, j in enumerate(fixed)}
            ds = _slides(result, moved)
            for d, other in zip(ds, locs, strict=True):
                assert abs(d) <= min(other.tolerance_mm) + 2e-4, \
                    (lc.id, other.id, d, other.tolerance_mm)
            worst = max(worst, abs(ds[i]) / max(min(lc.tolerance_mm), 1e-12))
    return worst


def test_holes_moved_the_worst_way_for_each_contact_keep_it_inside_its_interval(monkeypatch):
    """The zones give the first-order slides up to 90 % of each interval and
    measure the rest on the exact settling (fixturegen.settle); this checks
    them where random directions rarely go: for each contact, every hole
    moved by its radius (zone / 2 + the fit's play) in the direction that
    slides that contact the farthest, either way. The directions come from
    finite differences of this file's own settling (least squares on a
    finely flattened outline, so that a pin rolling over the flattening's
    vertices reads to a fraction of a micron), not from the zones' model."""
    import test_21_buildable

    monkeypatch.setattr(test_21_buildable, "_FINE", 1e-8)
    result = solve(bar_chain(3), _FAST)
    assert result.buildable.ok, result.buildable.reasons
    worst = _worst_way(result)
    assert worst > 0.3  # the moves do use the zones: not a vacuous pass


def test_a_contact_beside_a_slight_concave_kink_is_measured_across_it(monkeypatch):
    """A contact just before a 3 degree concave kink of a polyline: its pin
    reaches the next segment before the contact does and then rolls onto it,
    so the contact jumps about r * 3 degrees across the kink. The exact
    settling followed the foot on the first segment (the pin cutting 4 µm
    into the second), measured no higher-order slide there, and holes moved
    inside their zones slid the contact up to 2.4 times past its interval."""
    import test_21_buildable

    from fixturegen.model import Link, Part
    from fixturegen.testing import polygon_loop

    monkeypatch.setattr(test_21_buildable, "_FINE", 1e-8)
    d = math.radians(3.0)
    part = Part((Link("LINK-1", polygon_loop([(0, 0), (300, 0), (600, -300 * math.tan(d)),
                                              (600, 400), (0, 400)])),), name="kink")

    def box(x0, x1, y0, y1):
        return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))

    reach = (box(295, 300.005, -5, 5), box(-5, 5, 20, 380), box(595, 605, 20, 380),
             box(20, 250, 395, 405))
    result = solve(part, _FAST.with_changes(spacing=0.5, reachable=reach))
    near_kink = [lc for lc in result.locators if abs(lc.point[0] - 300.0) < 1.0
                 and abs(lc.point[1]) < 1e-6]
    assert near_kink, "no contact beside the kink: the case is not built"
    _worst_way(result)


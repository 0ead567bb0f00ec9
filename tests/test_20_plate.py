"""The fixture plate: holes where the pins are, a clamp that fits and the least
preload, checked against an LP and against a closed form of our own."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import linprog
from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

from fixturegen import SolveOptions, solve
from fixturegen.errors import ConfigError
from fixturegen.options import LoadSpec
from fixturegen.plate import PlateOptions, compute_plate, preload, with_plate
from fixturegen.testing import bar_chain, plate_with_hole, random_chain
from fixturegen.zones import FIRST_ORDER

FAST = SolveOptions(candidates=500, restarts=4, kicks=4)
PARTS = {
    "plate": lambda: solve(plate_with_hole(), FAST),
    "chain2": lambda: solve(bar_chain(2), FAST),
    "chain3_load": lambda: solve(bar_chain(3), FAST.with_changes(
        load=LoadSpec(force=(5.0, -20.0), moment=100.0, hinge_moments=(30.0, -10.0)))),
    "random3": lambda: solve(random_chain(3, np.random.default_rng(3)), FAST),
}


@pytest.fixture(scope="module", params=sorted(PARTS))
def solved(request):
    return PARTS[request.param]()


@pytest.fixture(scope="module", params=["0", "auto"])
def plated(request, solved):
    result = with_plate(solved, PlateOptions(rotation=request.param))
    return result, result.to_json()


def R(deg: float) -> np.ndarray:
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def to_drawing(doc_plate: dict, q) -> np.ndarray:
    """Plate point back to the drawing: p = R^T q + origin."""
    return np.asarray(q, float) @ R(doc_plate["rotation_deg"]) + np.asarray(doc_plate["origin"])


def material(result):
    return unary_union([lk.polygon for lk in result.part.links])


def lp_preload(W: np.ndarray, clamp: int, load: np.ndarray) -> tuple[float, np.ndarray]:
    """Independent: minimise P with W_F^T f + P w_c = -load, f >= 0, P >= 0."""
    fixed = [i for i in range(len(W)) if i != clamp]
    A_eq = np.column_stack([W[fixed].T, W[clamp]])
    cost = np.zeros(len(fixed) + 1)
    cost[-1] = 1.0
    res = linprog(cost, A_eq=A_eq, b_eq=-load, bounds=[(0, None)] * (len(fixed) + 1),
                  method="highs")
    assert res.status == 0
    return float(res.x[-1]), res.x[:-1]


def null_space_preload(W: np.ndarray, clamp: int, load: np.ndarray) -> float:
    """Independent closed form: every equilibrium is f = f_p + t lam0 (lam0 > 0,
    the grasp's null vector); the clamp force is f_c; the fixed forces must be
    >= 0, so t >= max(-f_p,i / lam0_i) over fixed i, and the least f_c follows."""
    f_p = np.linalg.lstsq(W.T, -load, rcond=None)[0]
    lam0 = np.linalg.svd(W.T)[2][-1]
    lam0 = lam0 * np.sign(lam0.sum())
    fixed = [i for i in range(len(W)) if i != clamp]
    t = max(np.max(-f_p[fixed] / lam0[fixed]), -f_p[clamp] / lam0[clamp])
    return float(f_p[clamp] + t * lam0[clamp])


def test_hole_centres_map_back_to_their_pins(plated):
    result, doc = plated
    p = doc["plate"]
    pins = {lc["id"]: lc for lc in doc["locators"]}
    clamp = p["clamp"]["locator"] if p["clamp"] else None
    assert sorted(h["locator"] for h in p["holes"]) == sorted(i for i in pins if i != clamp)
    for h in p["holes"]:
        lc = pins[h["locator"]]
        expect = R(p["rotation_deg"]) @ (np.array(lc["pin_center"]) - np.array(p["origin"]))
        assert np.allclose(h["center"], expect, atol=2e-6), h
        assert h["diameter"] == pytest.approx(lc["pin_diameter"])
        assert h["fit"] == "H7"
    if clamp:
        lc = pins[clamp]
        expect = R(p["rotation_deg"]) @ (np.array(lc["pin_center"]) - np.array(p["origin"]))
        assert np.allclose(p["clamp"]["center"], expect, atol=2e-6)
        assert np.allclose(p["clamp"]["direction"], R(p["rotation_deg"]) @ lc["normal"],
                           atol=1e-9)


def test_holes_clear_each_other_and_the_part(plated):
    result, doc = plated
    p = doc["plate"]
    mat = material(result)
    pts = [to_drawing(p, h["center"]) for h in p["holes"]]
    for a, ha in zip(pts, p["holes"], strict=True):
        r = ha["diameter"] / 2
        assert not mat.contains(Point(a))
        assert mat.distance(Point(a)) >= r - 1e-3  # tangent, not overlapping
        for b, hb in zip(pts, p["holes"], strict=True):
            if hb is not ha:
                assert np.linalg.norm(a - b) >= r + hb["diameter"] / 2 - 1e-9


def test_plate_holds_everything_with_its_margin(plated):
    result, doc = plated
    p = doc["plate"]
    W, H = p["size"]
    m = p["margin"]
    assert m == 20.0 and W == int(W) and H == int(H)
    eps = 2e-6
    for h in p["holes"]:
        (x, y), r = h["center"], h["diameter"] / 2
        assert m - eps <= x - r and x + r <= W - m + eps
        assert m - eps <= y - r and y + r <= H - m + eps
    outline = np.vstack([lk.outer.flatten(lk.flatten_tol) for lk in result.part.links])
    q = (outline - np.array(p["origin"])) @ R(p["rotation_deg"]).T
    assert q.min() >= m - eps and (q.max(axis=0) <= np.array([W, H]) - m + eps).all()
    if p["clamp"]:
        env = np.array(p["clamp"]["envelope"])
        assert env.min() >= m - eps and (env.max(axis=0) <= np.array([W, H]) - m + eps).all()
    # tight: some feature touches the margin on the left and at the bottom
    lows = [q.min(axis=0)] + [np.array(h["center"]) - h["diameter"] / 2 for h in p["holes"]]
    if p["clamp"]:
        lows.append(np.array(p["clamp"]["envelope"]).min(axis=0))
    assert np.allclose(np.min(lows, axis=0), m, atol=1e-5)


def test_preload_and_reactions_equal_an_independent_lp(plated):
    result, doc = plated
    clamp = doc["plate"]["clamp"]
    assert clamp is not None
    W = result.wrenches()
    ids = [lc.id for lc in result.locators]
    c = ids.index(clamp["locator"])
    # the exact (unrounded) load and preload agree with the LP to solver precision;
    # result.json's 6-decimal copies agree to their rounding
    exact = result.plate.clamp
    load = np.array(exact.load)
    P, f = lp_preload(W, c, load)
    assert exact.preload == pytest.approx(P, rel=1e-6, abs=1e-6)
    assert exact.preload == pytest.approx(null_space_preload(W, c, load), rel=1e-6, abs=1e-6)
    assert clamp["preload"] == pytest.approx(P, rel=1e-5, abs=1e-5)
    fixed = [i for i in ids if i != clamp["locator"]]
    assert list(clamp["reactions"]) == fixed
    # the reactions balance the load with that preload, all >= 0, one of them 0
    r = np.array([clamp["reactions"][i] for i in fixed])
    assert r.min() >= 0
    assert np.allclose(W[[ids.index(i) for i in fixed]].T @ r + clamp["preload"] * W[c],
                       -load, atol=1e-5 * max(1.0, P))
    if P > 1e-9:
        assert r.min() == pytest.approx(0.0, abs=1e-6)
    assert np.allclose(r, f, atol=1e-5 * max(1.0, P))


def test_configured_load_is_the_load_and_worst_case_is_worst(plated):
    result, doc = plated
    clamp = doc["plate"]["clamp"]
    W = result.wrenches()
    c = [lc.id for lc in result.locators].index(clamp["locator"])
    if result.options.load is not None:
        assert not clamp["worst_case"]
        assert np.allclose(clamp["load"], doc["load_check"]["load"])
        return
    assert clamp["worst_case"]
    assert np.linalg.norm(clamp["load"]) == pytest.approx(1.0)
    rng = np.random.default_rng(0)
    loads = rng.normal(size=(300, W.shape[1]))
    loads /= np.linalg.norm(loads, axis=1, keepdims=True)
    worst = max(null_space_preload(W, c, v) for v in loads)
    assert worst <= clamp["preload"] * (1 + 1e-9)
    assert worst >= 0.5 * clamp["preload"]  # the sampled loads come near it


def test_auto_picks_the_fitting_clamp_with_the_least_preload(plated):
    result, doc = plated
    p = doc["plate"]
    W = result.wrenches()
    ids = [lc.id for lc in result.locators]
    mat = material(result)
    fitting = []
    for cand in p["clamp_candidates"]:
        i = ids.index(cand["locator"])
        lc = result.locators[i]
        plate = compute_plate(result, PlateOptions(clamp=lc.id, rotation="0"))
        env = Polygon(to_drawing(plate.to_json(), plate.clamp.envelope))
        hits = env.buffer(-1e-5).intersects(mat)
        if cand["fits"]:
            assert not hits
            fitting.append(i)
        if result.options.load is not None:
            assert cand["preload"] == pytest.approx(
                lp_preload(W, i, np.array(result.load_check.load))[0], rel=1e-6, abs=1e-6)
    assert fitting
    # of the fitting clamps whose hole zones meet the requirement, the least
    # preload; when none meets, the one that leaves the largest zone
    req = PlateOptions().position_zone_required
    zone = {i: compute_plate(result, PlateOptions(clamp=ids[i], rotation="0")).min_zone
            for i in fitting}
    meeting = [i for i in fitting if zone[i] >= req - 1e-9]
    if meeting:
        assert p["clamp"]["locator"] == min((p["clamp_candidates"][i]["preload"], ids[i])
                                            for i in meeting)[1]
    else:
        assert zone[ids.index(p["clamp"]["locator"])] == max(zone.values())


def test_a_clamp_never_lands_on_a_keepout(solved):
    first = compute_plate(solved)
    assert first is not None and first.clamp is not None
    env = [tuple(map(float, q)) for q in
           to_drawing(first.to_json(), first.clamp.envelope)]
    blocked = dataclasses.replace(solved, options=solved.options.with_changes(
        keepouts=solved.options.keepouts + (tuple(env),)))
    second = compute_plate(blocked)
    cands = {c.locator: c for c in second.candidates}
    assert not cands[first.clamp.locator].fits
    assert cands[first.clamp.locator].blocked_by == "keep-out"
    if second.clamp is not None:
        assert second.clamp.locator != first.clamp.locator
        env2 = Polygon(to_drawing(second.to_json(), second.clamp.envelope))
        assert not env2.buffer(-1e-5).intersects(Polygon(env))
        assert not env2.buffer(-1e-5).intersects(material(solved))
    else:
        assert any("no catalogue clamp fits" in w for w in second.warnings)


def test_choices_none_and_explicit(solved):
    none = compute_plate(solved, PlateOptions(clamp="none")).to_json()
    assert none["clamp"] is None and len(none["holes"]) == len(solved.locators)
    last = solved.locators[-1].id
    forced = compute_plate(solved, PlateOptions(clamp=last)).to_json()
    assert forced["clamp"]["locator"] == last
    assert last not in [h["locator"] for h in forced["holes"]]
    with pytest.raises(ConfigError, match="L99"):
        compute_plate(solved, PlateOptions(clamp="L99"))
    with pytest.raises(ConfigError, match=r"clamp: must be auto, none or L<k> \(got .L0.\)"):
        PlateOptions(clamp="L0")


def test_auto_rotation_gives_the_smallest_plate(solved):
    flat = compute_plate(solved, PlateOptions(rotation="0"))
    auto = compute_plate(solved, PlateOptions(rotation="auto"))
    assert np.prod(auto.size) <= np.prod(flat.size)
    # brute force over angles, same geometry (outlines, pins, the same clamp body)
    outline = np.vstack([lk.outer.flatten(lk.flatten_tol) for lk in solved.part.links])
    env = to_drawing(auto.to_json(), auto.clamp.envelope)
    ring = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    pins = [np.asarray(lc.pin_center) + 3.0 * np.column_stack([np.cos(ring), np.sin(ring)])
            for lc in solved.locators]
    pts = np.vstack([outline, env, *pins])
    best = min(np.prod(np.ptp(pts @ R(a).T, axis=0) + 40.0) for a in np.arange(0, 90, 0.25))
    dims = np.ptp(pts @ R(auto.rotation_deg).T, axis=0) + 40.0
    # plates are compared as cut, in whole millimetres: the turn taken may be up
    # to one millimetre per side larger than the best raw rectangle, never more
    assert np.prod(dims) <= best * (1 + 1e-6) + dims.sum() + 1.0


def test_position_tolerances_and_their_warnings(solved):
    p = compute_plate(solved)
    for h in p.holes:
        lc = next(lc for lc in solved.locators if lc.id == h.locator)
        assert h.position_tolerance is not None
        # never more than half the contact's own interval (a pin moved along the
        # outline slides its contact about as far)
        assert h.position_tolerance <= 0.5 * min(lc.tolerance_mm) * 1.5 + 1e-9
        low = h.position_tolerance < 0.01
        assert low == any(w.startswith(f"hole {h.id} ") for w in p.warnings)
    loose = compute_plate(solved, PlateOptions(fit_play=0.0))
    for a, b in zip(p.holes, loose.holes, strict=True):
        assert b.position_tolerance >= a.position_tolerance
        assert b.position_tolerance - a.position_tolerance <= 0.0101


def test_no_tolerances_no_position_tolerance():
    result = solve(bar_chain(2), FAST.with_changes(tolerances=False))
    p = compute_plate(result)
    assert all(h.position_tolerance is None for h in p.holes)
    assert any("tolerances" in w for w in p.warnings)


def test_preload_closed_form_on_random_grasps(solved):
    W = solved.wrenches()
    rng = np.random.default_rng(5)
    for load in rng.normal(size=(40, W.shape[1])) * 10:
        for c in range(len(W)):
            got = preload(W, c, load)
            assert got is not None
            P, f, used = got
            assert np.allclose(used, load)
            ref, f_ref = lp_preload(W, c, load)
            assert P == pytest.approx(ref, rel=1e-6, abs=1e-7)
            assert np.allclose(f, f_ref, atol=1e-6 * max(1.0, ref))


def test_contact_stretch_is_one_sided_at_a_polygon_vertex():
    """A contact on a vertex of a polygon (a flattened curve) must not difference
    across the tangent jump: both sides are straight, the stretch is 1."""
    from fixturegen.zones import _contact_frames

    result = solve(plate_with_hole(), FAST.with_changes(tolerances=False))
    loop = result.part.links[0].outer
    for s in loop.offsets[:-1]:  # every vertex, convex and concave (the L's inner corner)
        moved = dataclasses.replace(result, locators=tuple(
            dataclasses.replace(lc, link=1, loop=0, s=float(s)) for lc in result.locators))
        _, _, ratio = _contact_frames(moved)
        assert np.allclose(ratio, 1.0, atol=1e-6)


def test_position_tolerance_keeps_every_contact_in_its_interval_nonlinear():
    """Independent of the first-order analysis: move every hole of a rigid
    part by its position tolerance plus the fit's play (random directions),
    let the part settle on the fixed pins with the clamp's pad sliding on its
    axis (solved exactly on the outline, fsolve), and measure how far each
    contact went along the outline."""
    from scipy.optimize import fsolve
    from shapely.geometry import LinearRing

    from fixturegen.model import Link, Part
    from fixturegen.testing import rounded_bar

    outer, _ = rounded_bar((0, 0), (80, 20), 15)
    result = solve(Part((Link("BAR", outer),), name="bar"), FAST)
    plate = compute_plate(result)
    ids = [lc.id for lc in result.locators]
    c = ids.index(plate.clamp.locator)
    fixed = [ids.index(h.locator) for h in plate.holes]
    ring_pts = outer.flatten(1e-4)
    ring = LinearRing(ring_pts)
    r = 3.0
    pins0 = np.array([lc.pin_center for lc in result.locators])
    pad_axis = np.array(result.locators[c].normal)
    s0 = np.array([ring.project(Point(lc.point)) for lc in result.locators])
    budget = np.array([min(lc.tolerance_mm) for lc in result.locators])
    e = np.array([h.position_tolerance for h in plate.holes]) + plate.options.fit_play
    assert e.min() > 0.05

    def moved(pose):
        x, y, th = pose
        rot = R(math.degrees(th))
        return LinearRing(ring_pts @ rot.T + (x, y)), rot

    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(25):
        ang = rng.uniform(0, 2 * np.pi, len(fixed))
        pins = pins0.copy()
        pins[fixed] += e[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])

        def gaps(v, pins=pins):
            lr, _ = moved(v[:3])
            pads = pins.copy()
            pads[c] = pins0[c] + v[3] * pad_axis
            return [lr.distance(Point(p)) - r for p in pads]

        sol, info, ok, _ = fsolve(gaps, np.zeros(4), full_output=True, xtol=1e-12)
        assert ok == 1 and np.max(np.abs(gaps(sol))) < 1e-7
        lr, rot = moved(sol[:3])
        pads = pins.copy()
        pads[c] = pins0[c] + sol[3] * pad_axis
        for i in range(len(pads)):
            foot = np.array(lr.interpolate(lr.project(Point(pads[i]))).coords[0])
            back = (foot - sol[:2]) @ rot  # into the part's own frame
            ds = ring.project(Point(back)) - s0[i]
            ds = (ds + ring.length / 2) % ring.length - ring.length / 2
            assert abs(ds) <= budget[i], (i, ds, budget[i])
            worst = max(worst, abs(ds) / budget[i])
    # inside (asserted above), the first order's share with a little for the
    # higher order (zones.FIRST_ORDER), and not vacuous
    assert 0.05 < worst <= FIRST_ORDER * 1.05


def test_plate_is_core_no_file_formats():
    import subprocess
    import sys

    code = ("import sys, fixturegen.plate; bad = [m for m in ('ezdxf', 'reportlab', 'yaml', "
            "'pydantic', 'fixturegen.cli', 'fixturegen.config') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr

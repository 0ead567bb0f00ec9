"""Grid fixtures, checked independently of the search that made them.

Every design is re-measured from its own numbers: pins on grid points, rigid
transforms that agree at the hinges, joints within the limit, tangency and no
cutting measured with shapely on the posed outlines (not the solver's
residual), and force closure and Q1 of the posed part by an LP and by the
facets of the wrench simplex computed here.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from scipy.optimize import linprog
from shapely import affinity

from fixturegen.grid import GridDesign, GridFixture, design_grid
from fixturegen.model import Link, Part
from fixturegen.options import GridOptions, SolveOptions
from fixturegen.solver import solve
from fixturegen.testing import bar_chain, polygon_loop

TOL = 0.01  # mm, tangency and cutting
FAST = SolveOptions(candidates=600, restarts=4, kicks=4, tolerances=False)


def _posed(poly, M):
    return affinity.affine_transform(poly, [M[0][0], M[0][1], M[1][0], M[1][1], M[0][2], M[1][2]])


def _apply(M, p):
    M = np.asarray(M, float)
    return M[:, :2] @ np.asarray(p, float) + M[:, 2]


def _wrench(p, n, link, hinges, c, rho):
    """The generalized wrench of docs/mechanics.md, written out again here."""
    def cross(a, b):
        return a[0] * b[1] - a[1] * b[0]
    w = [n[0], n[1], cross(p - c, n) / rho]
    w += [cross(p - h, n) / rho if link > j else 0.0 for j, h in enumerate(hinges)]
    return np.array(w)


def _lp_margin(W):
    """max t: W^T lam = 0, sum lam = 1, lam >= t (> 0 iff the origin is strictly inside)."""
    k, m = W.shape
    cost = np.zeros(k + 1)
    cost[-1] = -1.0
    A_eq = np.zeros((m + 1, k + 1))
    A_eq[:m, :k] = W.T
    A_eq[m, :k] = 1.0
    A_ub = np.hstack([-np.eye(k), np.ones((k, 1))])  # t - lam_i <= 0
    res = linprog(cost, A_ub=A_ub, b_ub=np.zeros(k), A_eq=A_eq, b_eq=np.eye(m + 1)[m],
                  bounds=[(0, None)] * k + [(None, None)], method="highs")
    assert res.status == 0
    return -res.fun


def _in_hull(W, x):
    k = len(W)
    res = linprog(np.zeros(k), A_eq=np.vstack([W.T, np.ones(k)]), b_eq=np.append(x, 1.0),
                  bounds=[(0, None)] * k, method="highs")
    return res.status == 0


def _facet_q1(W):
    """Distance from the origin to the nearest facet of the simplex of W, by the
    null space of each facet's m points (not the barycentric closed form)."""
    k, m = W.shape
    best, best_u = np.inf, None
    for j in range(k):
        F = np.delete(W, j, axis=0)
        A = np.hstack([F, -np.ones((m, 1))])  # u . f - d = 0 for the facet's points
        u_d = np.linalg.svd(A)[2][-1]
        u, d = u_d[:m], u_d[m]
        s = np.linalg.norm(u)
        u, d = u / s, d / s
        if u @ W[j] > d:  # orient outwards (away from the opposite vertex)
            u, d = -u, -d
        if d < best:
            best, best_u = d, u
    return best, best_u


#: Posed links may overlap more than drawn by this share of the smallest link's area.
OVERLAP_TOL = 2e-4


def _pairwise_overlap(polys) -> float:
    return sum(polys[i].intersection(polys[j]).area
               for i in range(len(polys)) for j in range(i + 1, len(polys)))


def overlap_excess(part, Ms) -> float:
    """How much more area the links posed by ``Ms`` share than the drawn links
    (shapely on the polygons, not the search's own measure)."""
    drawn = [lk.polygon for lk in part.links]
    posed = [_posed(poly, M) for poly, M in zip(drawn, Ms, strict=True)]
    return _pairwise_overlap(posed) - _pairwise_overlap(drawn)


def verify_fixture(part, design: GridDesign, fx: GridFixture) -> None:
    r = design.pin_diameter / 2
    Ms = [np.asarray(M, float) for M in fx.transforms]
    assert len(Ms) == part.n
    for M in Ms:
        R = M[:, :2]
        assert np.allclose(R.T @ R, np.eye(2), atol=1e-9)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-9)
    limit = design.max_joint_change_deg + 1e-9
    for j, h in enumerate(part.hinges):
        assert np.allclose(_apply(Ms[j], h.point), _apply(Ms[j + 1], h.point), atol=1e-9)
        R1, R2 = Ms[j][:, :2], Ms[j + 1][:, :2]
        rel = R2 @ R1.T
        angle = math.degrees(math.atan2(rel[1, 0], rel[0, 0]))
        assert angle == pytest.approx(fx.joint_angles_deg[j], abs=1e-7)
        assert abs(angle) <= limit
    posed = [_posed(lk.polygon, M) for lk, M in zip(part.links, Ms, strict=True)]
    smallest = min(lk.polygon.area for lk in part.links)
    assert overlap_excess(part, Ms) <= OVERLAP_TOL * smallest + 1e-6  # no new link collision
    holes = [lc.hole for lc in fx.locators]
    assert len(set(holes)) == len(holes) == part.n + 2
    for lc in fx.locators:
        i, j = lc.hole
        assert lc.center == (i * design.pitch, j * design.pitch)  # exactly on the grid point
        pin = shapely.Point(lc.center)
        for li, poly in enumerate(posed):
            d = poly.distance(pin)
            if li == lc.link - 1:
                assert abs(d - r) <= TOL, (lc.id, d, r)
            else:
                assert d >= r - TOL, (lc.id, "cuts link", li + 1, d)
        own = posed[lc.link - 1]
        assert own.boundary.distance(shapely.Point(lc.point)) <= TOL
        n = np.asarray(lc.normal)
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-9)
        assert np.allclose(np.asarray(lc.point) - r * n, lc.center, atol=TOL)
    cl = fx.clamp
    assert posed[cl.link - 1].boundary.distance(shapely.Point(cl.point)) <= TOL
    assert not any(poly.contains(shapely.Point(np.asarray(cl.point) - 0.5 * np.asarray(cl.normal)))
                   for poly in posed)  # pushes from outside the material
    # the posed part's own c and rho, and its wrenches, recomputed here
    areas = np.array([p.area for p in posed])
    cents = np.array([p.centroid.coords[0] for p in posed])
    c = areas @ cents / areas.sum()
    rho = max(float(np.max(np.hypot(*(np.asarray(ring.coords) - c).T)))
              for p in posed for ring in [p.exterior, *p.interiors])
    assert rho == pytest.approx(fx.torque_scale, rel=1e-5)
    H = [_apply(Ms[j], h.point) for j, h in enumerate(part.hinges)]
    contacts = [(lc.point, lc.normal, lc.link - 1) for lc in fx.locators]
    contacts.append((cl.point, cl.normal, cl.link - 1))
    W = np.array([_wrench(np.asarray(p), np.asarray(n), lk, H, c, rho) for p, n, lk in contacts])
    assert _lp_margin(W) > 1e-9  # force closure
    q, u = _facet_q1(W)
    assert q == pytest.approx(fx.q1, rel=1e-4)
    assert _in_hull(W, 0.999 * q * u) and not _in_hull(W, 1.001 * q * u)


def verify(part, design: GridDesign) -> None:
    """Every reported design (the best and the alternatives) passes the checks."""
    assert design.best is not None
    for fx in (design.best, *design.alternatives):
        verify_fixture(part, design, fx)
    qs = [design.best.q1, *(a.q1 for a in design.alternatives)]
    assert qs == sorted(qs, reverse=True)


def _triangle() -> Part:
    return Part((Link("LINK-T", polygon_loop([(0, 0), (60, 0), (15, 45)])),), name="triangle")


@pytest.fixture(scope="module")
def rigid():
    part = _triangle()
    result = solve(part, FAST)
    return part, result, design_grid(result, GridOptions())


def test_rigid_enumeration_is_complete_and_beats_the_seeded_search(rigid):
    """n = 1: the enumeration covers the window, so no design the seeded search
    finds (verified independently) is better than its best."""
    part, result, design = rigid
    assert design.complete
    seeded = design_grid(result, GridOptions(), method="seeded")
    assert not seeded.complete
    verify(part, seeded)
    assert design.best.q1 >= seeded.best.q1 * (1 - 1e-6)


@pytest.fixture(scope="module")
def hinged():
    part = bar_chain(2)
    result = solve(part, FAST)
    return part, result, design_grid(result, GridOptions(max_joint_change_deg=10.0))


def test_rigid_part_gets_a_verified_grid_fixture(rigid):
    part, result, design = rigid
    verify(part, design)
    assert design.best.q1 <= result.quality_final * 1.5  # grid pins constrain the free optimum
    assert design.best.joint_angles_deg == ()


def test_hinged_part_gets_a_verified_grid_fixture_within_the_limit(hinged):
    part, _, design = hinged
    verify(part, design)
    assert all(abs(a) <= 10.0 + 1e-9 for fx in (design.best, *design.alternatives)
               for a in fx.joint_angles_deg)


def test_json_follows_the_contract(hinged):
    part, _, design = hinged
    doc = json.loads(json.dumps(design.to_json()))
    assert {"pitch", "hole_diameter", "pin_diameter", "link_transforms", "joint_angles_deg",
            "locators", "clamp", "q1", "alternatives"} <= set(doc)
    assert len(doc["link_transforms"]) == part.n
    assert all(np.asarray(M).shape == (2, 3) for M in doc["link_transforms"])
    for lc in doc["locators"]:
        i, j = lc["grid"]
        assert lc["center"] == [i * doc["pitch"], j * doc["pitch"]]
        assert {"id", "link", "point", "normal"} <= set(lc)
    assert set(doc["clamp"]) == {"link", "point", "normal", "set_force", "preload_per_newton"}
    assert doc["clamp"]["set_force"] > 0


def test_the_grid_clamp_set_force_is_newtons_by_the_plates_rule(hinged):
    """set_force = max(seating, safety x preload per newton x disturbance), as the
    plate's clamp; the per-newton preload is kept beside it."""
    from fixturegen.options import PlateOptions

    _, result, design = hinged
    o = PlateOptions()
    for fx in (design.best, *design.alternatives):
        cl = fx.clamp
        assert cl.preload_per_newton is not None and cl.preload_per_newton > 0
        want = max(o.seating_force, o.safety * cl.preload_per_newton * o.disturbance)
        assert cl.set_force == pytest.approx(want, rel=1e-12)
    doc = json.loads(json.dumps(design.to_json(), allow_nan=False))  # never NaN
    assert doc["clamp"]["set_force"] == pytest.approx(design.best.clamp.set_force, abs=0.051)


def test_the_grid_clamp_holds_a_configured_load_on_the_posed_part(hinged):
    """With solver.load, the set force over the safety factor presses every pin
    with a force >= 0 against that load on the posed part (solved here)."""
    import dataclasses

    from fixturegen.options import LoadSpec, PlateOptions

    part, result, _ = hinged
    load = LoadSpec(force=(400.0, -150.0), moment=2000.0, hinge_moments=(300.0,))
    loaded = dataclasses.replace(result, options=result.options.with_changes(load=load))
    design = design_grid(loaded, GridOptions(max_joint_change_deg=10.0))
    fx = design.best
    o = PlateOptions()
    assert fx.clamp.set_force >= o.safety * fx.clamp.preload_per_newton * o.disturbance - 1e-9
    Ms = [np.asarray(M, float) for M in fx.transforms]
    posed = [_posed(lk.polygon, M) for lk, M in zip(part.links, Ms, strict=True)]
    areas = np.array([q.area for q in posed])
    c = areas @ np.array([q.centroid.coords[0] for q in posed]) / areas.sum()
    rho = fx.torque_scale
    H = [_apply(Ms[j], h.point) for j, h in enumerate(part.hinges)]
    W = np.array([_wrench(np.asarray(lc.point), np.asarray(lc.normal), lc.link - 1, H, c, rho)
                  for lc in fx.locators])
    cl = fx.clamp
    wc = _wrench(np.asarray(cl.point), np.asarray(cl.normal), cl.link - 1, H, c, rho)
    R = Ms[0][:, :2]  # the load's force turns with link 1
    v = np.array([*(R @ np.array(load.force)), load.moment / rho, load.hinge_moments[0] / rho])
    f = np.linalg.solve(W.T, -(cl.set_force / o.safety) * wc - v)
    assert np.all(f >= -1e-6), f


def test_a_clamp_place_without_a_preload_is_passed_over(hinged, monkeypatch):
    """A place whose clamp cannot press the part on the pins has no force: it is
    rejected (no NaN set force), and with none left there is no design."""
    import fixturegen.grid.clamp as grid_clamp

    _, result, _ = hinged
    monkeypatch.setattr(grid_clamp, "preload", lambda *a: None)
    design = design_grid(result, GridOptions(max_joint_change_deg=10.0))
    assert design.best is None and "no clamp place with force closure" in design.reason


@pytest.fixture()
def counted(monkeypatch):
    """A clock that ticks once per deadline check: deadlines in units of work."""
    import itertools

    from fixturegen.grid import budget

    def install():
        ticks = itertools.count()
        monkeypatch.setattr(budget, "clock", lambda: next(ticks))
        return ticks

    return install


@pytest.mark.parametrize("which", ["rigid", "hinged"])
def test_a_passed_deadline_stops_the_search_with_a_reason(which, request):
    """No work once the deadline has passed: an incomplete search and a reason,
    not a part that times out."""
    from fixturegen.grid import budget

    part, result, design = request.getfixturevalue(which)
    opts = GridOptions(max_joint_change_deg=design.max_joint_change_deg)
    late = design_grid(result, opts, deadline=budget.clock())
    assert late.best is None and not late.complete
    assert late.stats["assignments"] == late.stats["seeds"] == late.stats["solved"] == 0
    assert late.stats.get("hole_triples", 0) == 0
    assert "deadline" in late.reason and "deadline" in late.stopped
    doc = late.to_json()
    assert doc["q1"] is None and doc["search"]["stopped"] == late.stopped


@pytest.mark.parametrize("which", ["rigid", "hinged"])
def test_a_deadline_midway_keeps_the_best_design_found_so_far(which, request, counted):
    """Stopped after a third of the checks a whole search makes: less work, a
    verified design no better than the whole search's, marked incomplete."""
    import math

    part, result, design = request.getfixturevalue(which)
    opts = GridOptions(max_joint_change_deg=design.max_joint_change_deg)
    ticks = counted()
    whole = design_grid(result, opts, deadline=math.inf)
    checks = next(ticks)
    counted()
    part_way = design_grid(result, opts, deadline=checks // 3)
    assert not part_way.complete and part_way.stopped and "best design" in part_way.stopped
    assert part_way.stats["solved"] < whole.stats["solved"]
    assert part_way.stats.get("hole_triples", 0) <= whole.stats.get("hole_triples", 0)
    verify(part, part_way)
    if whole.complete:  # the whole window: nothing found part way is better
        assert part_way.best.q1 <= whole.best.q1 * (1 + 1e-9)
    assert part_way.to_json()["search"]["stopped"] == part_way.stopped


def test_the_grid_deadline_leaves_the_reports_their_room():
    from fixturegen.grid.budget import grid_deadline
    from fixturegen.limits import finish_room

    assert grid_deadline(100.0, None) is None
    assert grid_deadline(100.0, 300.0) == 100.0 + 300.0 - finish_room(300.0)
    assert grid_deadline(0.0, 2.0) == 2.0 - finish_room(2.0)


def test_a_run_hands_the_part_its_timeout(tmp_path):
    """The worker takes the grid deadline from the job's timeout (the config's)."""
    from fixturegen.batch.jobs import plan
    from fixturegen.config import load_config

    (tmp_path / "a.dxf").write_bytes((Path(__file__).resolve().parents[1] / "samples"
                                      / "pliers.dxf").read_bytes())
    (tmp_path / "run.yaml").write_text("inputs: [a.dxf]\ntimeout: 123\nfixture: grid\n",
                                       encoding="utf-8")
    assert [j.timeout for j in plan(load_config(tmp_path / "run.yaml"))] == [123.0]


def test_a_plate_too_small_gives_a_reason_not_a_failure(rigid):
    part, result, _ = rigid
    design = design_grid(result, GridOptions(size=(2, 2)))
    assert design.best is None and design.q1 is None
    assert "outside the grid plate" in design.reason
    doc = design.to_json()
    assert doc["q1"] is None and doc["reason"] == design.reason


def test_a_grid_plate_of_given_size_holds_the_design(rigid):
    part, result, _ = rigid
    design = design_grid(result, GridOptions(size=(4, 4)))
    verify(part, design)
    for fx in (design.best, *design.alternatives):
        assert all(0 <= lc.hole[0] < 4 and 0 <= lc.hole[1] < 4 for lc in fx.locators)


def test_the_checks_catch_a_moved_pin(rigid):
    """The verifier is not blind: a design with one pin a hole further fails it."""
    import dataclasses

    part, _, design = rigid
    fx = design.best
    lc = fx.locators[0]
    moved = dataclasses.replace(lc, hole=(lc.hole[0] + 1, lc.hole[1]),
                                center=(lc.center[0] + design.pitch, lc.center[1]))
    bad = dataclasses.replace(fx, locators=(moved, *fx.locators[1:]))
    with pytest.raises(AssertionError):
        verify_fixture(part, design, bad)


def test_the_overlap_check_catches_a_folded_link(hinged):
    """The link-link check is not blind: link 2 folded back onto link 1 about
    their hinge (transforms that still agree there) overlaps far more than drawn."""
    part, _, design = hinged
    Ms = [np.asarray(M, float) for M in design.best.transforms]
    assert overlap_excess(part, Ms) <= OVERLAP_TOL * part.links[0].polygon.area + 1e-6
    h = np.asarray(part.hinges[0].point, float)
    fold = np.array([[-1.0, 0.0], [0.0, -1.0]])  # half a turn about the hinge
    R2 = Ms[0][:, :2] @ fold
    t2 = _apply(Ms[0], h) - R2 @ h
    folded = [Ms[0], np.column_stack([R2, t2])]
    assert np.allclose(_apply(folded[0], h), _apply(folded[1], h))
    assert overlap_excess(part, folded) > 0.01 * min(lk.polygon.area for lk in part.links)


def _run(tmp_path, extra: str):
    from fixturegen.batch import run_batch
    from fixturegen.config import load_config

    samples = Path(__file__).resolve().parents[1] / "samples"
    (tmp_path / "laptop.dxf").write_bytes((samples / "laptop.dxf").read_bytes())
    (tmp_path / "run.yaml").write_text(
        "inputs: [laptop.dxf]\nexecutor: serial\nreport: {formats: [json, pdf], "
        "summary_pdf: false}\nsolver: {candidates: 500, restarts: 2, kicks: 2, "
        "tolerances: false}\n" + extra, encoding="utf-8")
    return run_batch(load_config(tmp_path / "run.yaml"), quiet=True)


def test_a_grid_run_writes_the_grid_key_the_grid_dxf_and_the_setup_sheet(tmp_path):
    import ezdxf
    from pypdf import PdfReader

    from fixturegen.importers import ImportSettings, load_part
    from fixturegen.reporters.grid import LAYERS

    report = _run(tmp_path, "fixture: grid\ngrid: {pitch: 20, hole_diameter: 6}\n")
    assert report.exit_status == 0
    out = tmp_path / "out"
    doc = json.loads((out / "laptop.result.json").read_text())
    g = doc["grid"]
    assert g["pitch"] == 20.0 and g["pin_diameter"] == 6.0
    assert g["q1"] > 0 and g["q1"] != doc["quality"]["final"]
    part = load_part(tmp_path / "laptop.dxf", ImportSettings())
    from fixturegen.grid.design import GridClamp, GridLocator

    fx = GridFixture(
        tuple(tuple(tuple(r) for r in M) for M in g["link_transforms"]),
        tuple(g["joint_angles_deg"]),
        tuple(GridLocator(lc["id"], lc["link"], tuple(lc["grid"]), tuple(lc["center"]),
                          tuple(lc["point"]), tuple(lc["normal"])) for lc in g["locators"]),
        GridClamp(g["clamp"]["link"], tuple(g["clamp"]["point"]), tuple(g["clamp"]["normal"]),
                  g["clamp"]["set_force"]), g["q1"], tuple(g["reference_point"]),
        g["torque_scale"], ())
    design = GridDesign(20.0, 6.0, 6.0, 15.0, fx, (), None, False, {}, 0.0)
    verify_fixture(part, design, fx)  # the file alone: rounded to 9 digits, still verified
    dxf = ezdxf.readfile(out / "laptop.grid.dxf")
    assert dxf.header["$INSUNITS"] == 4
    assert set(LAYERS) <= {layer.dxf.name for layer in dxf.layers}
    pins = [e for e in dxf.modelspace() if e.dxftype() == "CIRCLE"
            and e.dxf.layer == "GRID-PINS"]
    assert sorted((round(e.dxf.center.x, 6), round(e.dxf.center.y, 6)) for e in pins) == sorted(
        (lc["center"][0], lc["center"][1]) for lc in g["locators"])
    labels = " ".join(e.dxf.text for e in dxf.modelspace().query("TEXT"))
    for lc in g["locators"]:
        assert f"({lc['grid'][0]}, {lc['grid'][1]})" in labels
    force = f"{math.ceil(g['clamp']['set_force'])} N"
    assert f"SET TO {force}" in labels
    text = PdfReader(out / "laptop.report.pdf").pages[-1].extract_text()
    assert "Grid setup" in text and "J1" in text
    assert f"set the clamp to {force}" in " ".join(text.split())
    # the 1:1 template of the posed part: every pin labelled with its hole, at
    # full scale (two labels lie as far apart on paper as their holes on the grid)
    from fixturegen.reporters.template import MM

    pdf = PdfReader(out / "laptop.grid-template.pdf")
    at: dict[str, tuple[float, float]] = {}

    def seen(text, cm, tm, *_):
        if text.strip():
            at[text.strip()] = (tm[4] * cm[0] + cm[4], tm[5] * cm[3] + cm[5])

    pdf.pages[0].extract_text(visitor_text=seen)
    pins = {f"{lc['id']} ({lc['grid'][0]}, {lc['grid'][1]})": lc["center"]
            for lc in g["locators"]}
    assert set(pins) <= set(at), (set(pins), set(at))
    (a, ca), (b, cb) = list(pins.items())[:2]
    paper = math.dist(at[a], at[b]) / MM
    assert paper == pytest.approx(math.dist(ca, cb), abs=0.05)


def _strict_grid_run(tmp_path, grid: str):
    import csv
    import io

    from fixturegen.batch import run_batch
    from fixturegen.config import load_config

    samples = Path(__file__).resolve().parents[1] / "samples"
    (tmp_path / "pliers.dxf").write_bytes((samples / "pliers.dxf").read_bytes())
    (tmp_path / "run.yaml").write_text(
        "inputs: [pliers.dxf]\nexecutor: serial\nstrict: true\nfixture: grid\n"
        f"grid: {grid}\nreport: {{formats: [json, pdf], summary_pdf: true}}\n"
        "solver: {candidates: 500, restarts: 2, kicks: 2, pin_diameter: 8.0, "
        "tolerances: false}\n", encoding="utf-8")
    stream = io.StringIO()
    report = run_batch(load_config(tmp_path / "run.yaml"), stream=stream)
    out = tmp_path / "out"
    row = json.loads((out / "summary.json").read_text())["parts"][0]
    csv_row = next(csv.DictReader((out / "summary.csv").open(encoding="utf-8")))
    return report, row, csv_row, stream.getvalue(), out


def test_a_grid_run_is_judged_by_its_grid_design_not_by_drilled_plate_rules(tmp_path):
    """No tolerances (nothing is drilled) is no warning: --strict passes when the
    design is found; the grid Q1 is on the console and in every summary."""
    from pypdf import PdfReader

    report, row, csv_row, console, out = _strict_grid_run(tmp_path, "{}")
    doc = json.loads((out / "pliers.result.json").read_text())
    assert doc["grid"]["q1"] > 0 and "buildable" not in doc
    assert report.exit_status == 0, row["warnings"]
    assert row["attention"] is False and row["warnings"] == [] and row["buildable"] is None
    assert row["grid_q1"] == pytest.approx(doc["grid"]["q1"]) and row["grid_reason"] is None
    assert float(csv_row["grid_q1"]) == pytest.approx(doc["grid"]["q1"])
    assert f"grid Q1 {doc['grid']['q1']:.4g}" in console
    assert "grid Q1" in (out / "summary.html").read_text()
    assert "grid Q1" in "".join(p.extract_text() for p in PdfReader(out / "summary.pdf").pages)
    text = "".join(p.extract_text() for p in PdfReader(out / "pliers.report.pdf").pages)
    assert "Fixture plate" not in text and "NOT buildable" not in text and "Grid setup" in text


def test_a_grid_run_without_a_design_needs_attention_and_fails_strict(tmp_path):
    report, row, csv_row, console, out = _strict_grid_run(tmp_path, "{size: [2, 2]}")
    assert report.exit_status == 1
    assert row["status"] == "ok" and row["attention"] is True and row["grid_q1"] is None
    assert "outside the grid plate" in row["grid_reason"]
    assert row["warnings"] == [f"no grid fixture: {row['grid_reason']}"]
    assert csv_row["grid_q1"] == "" and "no grid fixture" in console
    html = (out / "summary.html").read_text()
    assert "no grid fixture: " in html and ">none</td>" in html


def test_the_grid_template_previews_the_grid_setup(tmp_path):
    """templates/grid.yaml asks for the preview, and the preview of a grid
    fixture is its setup: a red circle per pin, the blue clamp, grey holes."""
    import re
    from collections import Counter

    from fixturegen.config import parse_config
    from fixturegen.reporters.preview import preview_svg

    root = Path(__file__).resolve().parents[1]
    template = parse_config((root / "templates" / "grid.yaml").read_text(encoding="utf-8"),
                            require_inputs=False)
    assert "preview" in template.formats and "grid" in template.formats
    part = bar_chain(2)
    result = solve(part, FAST)
    from fixturegen.grid import with_grid

    gridded = with_grid(result, GridOptions(max_joint_change_deg=10.0))
    svg = preview_svg(gridded)
    colour = {m[1]: m[2] for m in re.finditer(r"\.(C\d+) \{stroke: (#[0-9a-f]{6})", svg)}
    drawn = Counter(colour[c] for c in re.findall(r'class="(C\d+)"', svg))
    assert drawn["#ff0000"] == len(gridded.grid.best.locators) == part.n + 2  # the pins
    assert drawn["#0000ff"] >= 1 and drawn["#808080"] > part.n + 2  # the clamp, the holes
    assert svg != preview_svg(result)  # not the drilled plate's picture


def test_a_plate_run_writes_no_grid(tmp_path):
    report = _run(tmp_path, "")
    assert report.exit_status == 0
    doc = json.loads((tmp_path / "out" / "laptop.result.json").read_text())
    assert "grid" not in doc
    assert not (tmp_path / "out" / "laptop.grid.dxf").exists()


def test_bad_grid_options_are_one_config_error():
    from fixturegen.config import parse_config
    from fixturegen.errors import ConfigError

    with pytest.raises(ConfigError, match="fixture: must be one of 'plate' or 'grid'"):
        parse_config("inputs: []\nfixture: grd\n", require_inputs=False)
    with pytest.raises(ConfigError, match=r"grid.pitch: must be > 0"):
        parse_config("inputs: []\ngrid: {pitch: 0}\n", require_inputs=False)


def test_a_singular_assignment_drops_out_instead_of_failing_the_part():
    """Four pins at one point give a singular Jacobian: the row is dropped, the
    others are solved (a NaN pose once reached shapely and failed the part)."""
    import math

    from fixturegen.grid.pose import Chain
    from fixturegen.grid.search import solve_poses

    part = bar_chain(2)
    chain = Chain(part)
    link = np.array([0, 0, 1, 1])
    q0 = np.array([[*chain.c, 0.0, 0.0]] * 2)
    same = np.full((4, 2), 30.0)
    # pins already tangent at the drawn pose: the seed's own centres
    cand = [(0, 0.3), (0, 0.7), (1, 0.2), (1, 0.6)]
    centres = []
    for lk, f in cand:
        loop = part.links[lk].outer
        p, n = loop.normals(np.array([f * loop.length]))
        centres.append(p[0] - 4.0 * n[0])
    q, ok = solve_poses(chain, link, np.array([same, centres]), 4.0, q0, math.radians(15))
    assert not ok[0] and ok[1]
    assert np.allclose(q[1], q0[1], atol=1e-6)

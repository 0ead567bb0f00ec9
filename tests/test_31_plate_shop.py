"""The plate as a shop reads it: threads it can cut, a clamp it can buy and set,
a drill list equal to the drawing, labels that never collide, the fewest
template sheets."""

from __future__ import annotations

import csv
import itertools
import math
import re
import subprocess
import sys
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from shapely.geometry import Point, box

from fixturegen import SolveOptions, solve
from fixturegen.clamps import ClampEntry, _blocked, place
from fixturegen.config import load_config
from fixturegen.config.catalog import load_catalogue
from fixturegen.errors import ConfigError
from fixturegen.options import LoadSpec, PartSpec
from fixturegen.plate import PlateOptions, _obstacles, compute_plate, preload, with_plate
from fixturegen.reporters import ReportContext
from fixturegen.reporters.holes import COLUMNS, HolesReporter
from fixturegen.reporters.plate import PlateReporter
from fixturegen.reporters.template import _window, tiles
from fixturegen.testing import bar_chain, plate_with_hole
from fixturegen.threads import parse_thread

FAST = SolveOptions(candidates=500, restarts=4, kicks=4)
CTX = ReportContext(version="9.8.7")
SAMPLES = Path(__file__).resolve().parents[1] / "samples"


@pytest.fixture(scope="module")
def chain3():
    return solve(bar_chain(3), FAST)


@pytest.fixture(scope="module", params=["chain3", "plate", "chain2_load"])
def plated(request, chain3):
    part = {"chain3": lambda: chain3,
            "plate": lambda: solve(plate_with_hole(), FAST),
            "chain2_load": lambda: solve(bar_chain(2), FAST.with_changes(
                load=LoadSpec(force=(3.0, -40.0))))}[request.param]()
    return with_plate(part, PlateOptions(rotation="auto"))


# -- threads ------------------------------------------------------------------

@pytest.mark.parametrize("text, name, drill", [
    ("M6", "M6", 5.0), ("M6X1", "M6", 5.0), ("M6x1", "M6", 5.0), ("M6-6H", "M6-6H", 5.0),
    ("M10x1.25", "M10x1.25", 8.75), ("M10x1.25-6H", "M10x1.25-6H", 8.75), ("M2.5", "M2.5", 2.05),
    ("M8x1", "M8x1", 7.0)])
def test_iso_threads_are_read(text, name, drill):
    t = parse_thread(text)
    assert t.name == name and t.tap_drill == pytest.approx(drill)
    assert t.minor < t.diameter <= 30


@pytest.mark.parametrize("text, words", [
    ("M8 (tapped)", "ISO metric thread"), ("M1e300", "ISO metric thread"),
    ("M7", "not an ISO 261 size"), ("M99", "not an ISO 261 size"), ("M6x3", "pitches"),
    ("6", "ISO metric thread"), ("", "ISO metric thread"), ("M6 x 1", "ISO metric thread")])
def test_other_thread_names_are_refused_in_one_line(text, words):
    with pytest.raises(ConfigError, match=words) as err:
        parse_thread(text, "plate.clamp_thread")
    assert "\n" not in str(err.value) and "plate.clamp_thread" in str(err.value)
    with pytest.raises(ConfigError):
        PlateOptions(clamp_thread=text)


@pytest.mark.parametrize("value", ['"M8 (tapped)"', "M1e300", "M6x3"])
def test_a_bad_thread_in_the_config_exits_2_with_one_line(tmp_path, value):
    (tmp_path / "c.yaml").write_text(f"plate: {{clamp_thread: {value}}}\n", encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "fixturegen", "solve", str(SAMPLES / "chain3.dxf"),
                          "--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    lines = [ln for ln in run.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "clamp_thread" in lines[0] and "Traceback" not in run.stderr
    assert not list(tmp_path.glob("*.plate.dxf"))


def test_a_fine_thread_reaches_the_drawing(chain3, tmp_path):
    r = with_plate(chain3, PlateOptions(mounting_thread="M10x1.25"))
    rows = _csv(r, tmp_path)
    m = [row for row in rows if row["id"].startswith("M")]
    assert m and all(row["fit_or_thread"] == "ISO 4762 - M10x1.25" for row in m)
    assert all(float(row["counterbore_diameter"]) == 18.0 for row in m)


# -- the set force and the catalogue --------------------------------------------

def test_set_force_is_the_worst_preload_per_newton_times_disturbance_and_safety(plated):
    plate = plated.plate
    cl = plate.clamp
    assert cl is not None
    W = plated.wrenches()
    c = [lc.id for lc in plated.locators].index(cl.locator)
    per_newton = preload(W, c, None)[0]
    assert cl.preload_per_newton == pytest.approx(per_newton, rel=1e-9)
    o = plate.options
    configured = cl.preload if not cl.worst_case else 0.0
    want = max(o.seating_force, o.safety * max(per_newton * o.disturbance, configured))
    assert cl.set_force == pytest.approx(want, rel=1e-9)
    assert cl.entry is not None and cl.entry.force[0] <= cl.set_force <= cl.entry.force[1]
    doc = plated.to_json()["plate"]["clamp"]
    assert doc["set_force"] == pytest.approx(cl.set_force, abs=0.06)
    assert doc["catalog_id"] == cl.entry.id and doc["set_force"] > 0
    # twice the disturbance, twice the force (above the seating force)
    twice = compute_plate(plated, o.with_changes(disturbance=2 * o.disturbance,
                                                 clamp=cl.locator)).clamp
    assert twice.set_force == pytest.approx(
        max(o.seating_force, o.safety * max(2 * per_newton * o.disturbance, configured)))
    # a tiny disturbance: the seating force, never 0
    tiny = compute_plate(plated, o.with_changes(disturbance=1e-6, clamp=cl.locator)).clamp
    assert tiny.set_force == pytest.approx(max(o.seating_force, o.safety * configured))
    assert tiny.set_force > 0


def test_the_clamp_is_the_smallest_entry_that_fits_and_covers_the_force(plated):
    """Checked against every entry of the catalogue, one by one."""
    plate = plated.plate
    cl = plate.clamp
    entries = load_catalogue()
    i = [lc.id for lc in plated.locators].index(cl.locator)
    lc = plated.locators[i]
    pins = [(o.id, np.asarray(o.pin_center, float), 0.5 * (o.pin_diameter or 6.0))
            for o in plated.locators if o.id != lc.id]
    major = {e.mounting_thread: parse_thread(e.mounting_thread).diameter for e in entries}
    ok = [e for e in entries if e.covers(cl.set_force) and _blocked(
        place(e, lc.point, lc.normal), _obstacles(plated), pins, plate.options.min_web,
        major[e.mounting_thread]) is None]
    assert ok and cl.entry == min(ok, key=lambda e: (e.area, e.force[1], e.id))
    # the body, the pad and the mounting holes keep clear of the part and the pins
    pl = place(cl.entry, lc.point, lc.normal)
    part = _obstacles(plated)[0][1]
    assert not Point(pl.pad_center).buffer(cl.entry.pad_diameter / 2 - 1e-6).intersects(part)
    for _, centre, r in pins:
        assert np.linalg.norm(centre - pl.pad_center) >= r + cl.entry.pad_diameter / 2 + 1.0
        for q in pl.holes:
            assert np.linalg.norm(centre - q) >= r + major[cl.entry.mounting_thread] / 2 + 2.0


def _entry(eid: str, size: tuple[float, float], force: tuple[float, float]) -> ClampEntry:
    return ClampEntry(eid, "test", f"clamp {eid}", size, ((size[0] * 0.7, 0.0),), "M5", 5.0,
                      6.0, 2.0, force)


def test_a_catalogue_given_in_python_is_chosen_from_smallest_first(chain3):
    plain = compute_plate(chain3)
    F = plain.clamp.set_force
    cat = (_entry("BIG", (60, 30), (1, 1e5)), _entry("WEAK", (20, 12), (1, F / 2)),
           _entry("SMALL", (24, 14), (F / 2, 2 * F)), _entry("MID", (30, 20), (1, 1e5)))
    p = compute_plate(chain3, PlateOptions(clamp=plain.clamp.locator), cat)
    assert p.clamp.entry.id == "SMALL"  # WEAK is smaller but cannot hold F
    none = compute_plate(chain3, None, (_entry("WEAK", (20, 12), (1, F / 100)),))
    if none.clamp is not None:  # another locator may need far less
        assert none.clamp.set_force <= F / 100
    else:
        assert any("no catalogue clamp" in w for w in none.warnings)


def test_a_user_catalogue_file_is_validated_and_used(chain3, tmp_path):
    good = tmp_path / "clamps.yaml"
    good.write_text("format: fixturegen.clamps/1\nclamps:\n  - id: BIGGY\n    kind: screw clamp\n"
                    "    designation: a big one\n    footprint: [30, 24]\n"
                    "    mounting_holes: [[20, -8], [20, 8]]\n    mounting_thread: M6\n"
                    "    base_thickness: 8\n    pad_diameter: 6\n    stroke: 5\n"
                    "    force: [1, 100000]\n", encoding="utf-8")
    (tmp_path / "run.yaml").write_text("inputs: [x.dxf]\nplate: {clamp_catalog: clamps.yaml}\n",
                                       encoding="utf-8")
    (tmp_path / "x.dxf").write_bytes((SAMPLES / "chain3.dxf").read_bytes())
    cfg = load_config(tmp_path / "run.yaml")
    opts = cfg.parts[(tmp_path / "x.dxf").resolve()].plate
    assert Path(opts.clamp_catalog) == good.resolve()
    assert with_plate(chain3, opts).plate.clamp.entry.id == "BIGGY"
    bad = good.read_text().replace("force: [1, 100000]", "force: [1, -3]")
    good.write_text(bad, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_config(tmp_path / "run.yaml")
    msg = str(err.value)
    with pytest.raises(ConfigError, match="clamps.yaml:12"):  # a plate built in Python too
        with_plate(chain3, opts)
    assert "\n" not in msg and "clamps.yaml:12" in msg and "clamps[0].force" in msg
    (tmp_path / "run.yaml").write_text("inputs: [x.dxf]\nplate: {clamp_catalog: nope.yaml}\n",
                                       encoding="utf-8")
    with pytest.raises(ConfigError, match="nope.yaml: plate.clamp_catalog: no such file"):
        load_config(tmp_path / "run.yaml")


def test_the_builtin_catalogue_ships_with_the_package():
    entries = load_catalogue()
    kinds = {e.kind for e in entries}
    assert {"side-thrust pin", "spring plunger", "push-type toggle clamp",
            "screw clamp"} <= kinds
    for e in entries:
        assert e.force[0] < e.force[1] and e.pad_diameter > 0 and e.stroke > 0
        parse_thread(e.mounting_thread)
    # the quick reader of the workers gives the same entries as the full validation
    from fixturegen.config.clamp_file import read_entries

    assert read_entries() == entries
    text = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    assert re.search(r'"fixturegen" = \[[^]]*"clamp_catalog.yaml"', text)


# -- the bill of materials --------------------------------------------------------

@pytest.mark.parametrize("part_t, plate_t, length", [(3.0, 15.0, 20), (10.0, 15.0, 28),
                                                     (3.0, 10.0, 16), (3.0, 30.0, 20)])
def test_pin_length_follows_plate_engagement_and_part(chain3, part_t, plate_t, length):
    p = compute_plate(chain3, PlateOptions(thickness=plate_t, part=PartSpec(thickness=part_t)))
    engage = min(plate_t, 2.5 * 6.0)
    assert p.pin_engagement == engage and p.pin_length == length
    assert p.pin_length >= engage + part_t + 2.0
    assert p.to_json()["pins"]["designation"] == f"ISO 8734 - 6 x {length} - A - St"


def test_part_thickness_is_a_top_level_yaml_section(tmp_path):
    (tmp_path / "x.dxf").write_bytes((SAMPLES / "chain3.dxf").read_bytes())
    (tmp_path / "run.yaml").write_text("inputs: [x.dxf]\npart: {thickness: 10}\n",
                                       encoding="utf-8")
    cfg = load_config(tmp_path / "run.yaml")
    assert cfg.parts[(tmp_path / "x.dxf").resolve()].plate.part.thickness == 10.0
    (tmp_path / "run.yaml").write_text("inputs: [x.dxf]\npart: {thickness: -1}\n",
                                       encoding="utf-8")
    with pytest.raises(ConfigError, match=r"run.yaml:2: part.thickness: must be > 0"):
        load_config(tmp_path / "run.yaml")


# -- the drill list -------------------------------------------------------------

def _csv(result, tmp_path) -> list[dict]:
    out = tmp_path / "p.holes.csv"
    HolesReporter().write(result, out, CTX)
    with out.open(encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames) == COLUMNS
        return list(reader)


def test_holes_csv_rows_are_the_plates_holes(plated, tmp_path):
    plate = plated.plate
    rows = _csv(plated, tmp_path)
    pins = [r for r in rows if r["operation"] == "drill and ream"]
    assert [r["id"] for r in pins] == [h.id for h in plate.holes]
    for r, h in zip(pins, plate.holes, strict=True):
        assert (float(r["x"]), float(r["y"])) == pytest.approx(h.center, abs=6e-4)
        assert float(r["diameter"]) == h.diameter and r["fit_or_thread"] == h.fit
        assert r["depth"] == "THRU"
        assert float(r["position_zone"]) == pytest.approx(2 * h.position_tolerance, abs=6e-4)
    taps = [r for r in rows if r["operation"] == "drill and tap"]
    assert len(taps) == len(plate.clamp.mounting_holes)
    for r, q in zip(taps, plate.clamp.mounting_holes, strict=True):
        assert (float(r["x"]), float(r["y"])) == pytest.approx(q, abs=6e-4)
        t = parse_thread(plate.clamp.thread)
        assert float(r["drill_diameter"]) == t.tap_drill
        if r["depth"] != "THRU":
            assert float(r["depth"]) < float(r["drill_depth"]) < plate.thickness
    cb = [r for r in rows if r["operation"] == "drill and counterbore"]
    assert [float(v) for r in cb for v in (r["x"], r["y"])] == pytest.approx(
        [float(v) for q in plate.fastening for v in q])
    assert len(rows) == len(plate.holes) + len(taps) + 4
    # every hole of the drawing is a row, at the same place
    doc = _dxf(plated, tmp_path)
    circles = [c for layer in ("PLATE-HOLES", "PLATE-TAP")
               for c in doc.modelspace().query(f'CIRCLE[layer=="{layer}"]')]
    assert len(circles) == len(pins) + len(taps)
    for c in circles:
        # the drill list rounds to 0.001 mm on each axis: at most 0.0005 * sqrt(2) off
        assert any(math.hypot(c.dxf.center.x - float(r["x"]), c.dxf.center.y - float(r["y"]))
                   < 7.1e-4 for r in rows)


def test_corner_holes_keep_clear_and_can_be_left_off(plated):
    plate = plated.plate
    W, H = plate.size
    taken = [Point(h.center).buffer(h.diameter / 2) for h in plate.holes]
    for q in plate.fastening:
        cb = Point(q).buffer(7.5)
        assert box(0, 0, W, H).contains(cb)
        assert all(cb.distance(t) >= plate.options.min_web for t in taken)
    assert compute_plate(plated, plate.options.with_changes(mounting="none")).fastening == ()


# -- the drawing: labels never collide ---------------------------------------------

def _dxf(result, tmp_path):
    out = tmp_path / "p.plate.dxf"
    PlateReporter().write(result, out, CTX)
    return ezdxf.readfile(out)


def _text_boxes(msp) -> list[tuple[str, object]]:
    """Each TEXT's box from an independent measure: DejaVu Sans advance widths."""
    from ezdxf.fonts import fonts

    out = []
    for t in msp.query("TEXT"):
        h = t.dxf.height
        w = fonts.make_font("DejaVuSans.ttf", h).text_width(t.dxf.text)
        align = t.get_align_enum().name
        x, y = (t.dxf.align_point if align != "LEFT" else t.dxf.insert).vec2
        x0 = x - w / 2 if "CENTER" in align else x - w if "RIGHT" in align else x
        y0 = y - h / 2 if align.startswith("MIDDLE") else y
        out.append((t.dxf.text, box(x0, y0 - 0.25 * h, x0 + w, y0 + h)))
    return out


def test_labels_never_overlap_a_hole_a_dimension_or_each_other(plated, tmp_path):
    doc = _dxf(plated, tmp_path)
    msp = doc.modelspace()
    texts = _text_boxes(msp)
    assert len(texts) > 40
    for (s1, b1), (s2, b2) in itertools.combinations(texts, 2):
        assert b1.intersection(b2).area < 1e-9, (s1, s2)
    holes = [Point(c.dxf.center.x, c.dxf.center.y).buffer(c.dxf.radius)
             for layer in ("PLATE-HOLES", "PLATE-TAP", "PLATE-CBORE")
             for c in msp.query(f'CIRCLE[layer=="{layer}"]')]
    for s, b in texts:
        assert not any(b.intersects(h) for h in holes), s
    from shapely.geometry import LineString

    for dim in msp.query("DIMENSION"):
        for e in dim.virtual_entities():
            geom = (LineString([e.dxf.start.vec2, e.dxf.end.vec2]) if e.dxftype() == "LINE"
                    else None)
            if e.dxftype() == "MTEXT":
                from ezdxf import bbox

                ext = bbox.extents([e], fast=True)
                geom = box(ext.extmin.x, ext.extmin.y, ext.extmax.x, ext.extmax.y)
            if geom is not None:
                for s, b in texts:
                    assert not b.intersects(geom), (s, e.dxftype())


@pytest.mark.parametrize("sample", ["pliers", "bracket"])
def test_sample_plates_label_cleanly(sample, tmp_path):
    result = with_plate(solve(_import(sample), FAST))
    doc = _dxf(result, tmp_path)
    texts = _text_boxes(doc.modelspace())
    for (s1, b1), (s2, b2) in itertools.combinations(texts, 2):
        assert b1.intersection(b2).area < 1e-9, (s1, s2)
    joined = "\n".join(s for s, _ in texts)
    for phrase in ("\u23006 H7 THRU", "ISO 2768-mK", "ISO 8734 - 6 x 20 - A - St",
                   "SET THE CLAMP TO"):
        assert phrase in joined


def _import(name: str):
    from fixturegen.importers.dxf import DxfImporter

    return DxfImporter().load(SAMPLES / f"{name}.dxf")


def test_the_fixture_dxf_has_its_extents(chain3, tmp_path):
    from fixturegen.reporters.dxf import DxfReporter

    out = tmp_path / "f.fixture.dxf"
    DxfReporter().write(chain3, out, CTX)
    doc = ezdxf.readfile(out)
    lo, hi = np.array(doc.header["$EXTMIN"])[:2], np.array(doc.header["$EXTMAX"])[:2]
    assert np.all(hi > lo)
    # they hold the drawing and reach little past it: ezdxf's own bounding box of
    # every entity (glyphs rendered) against the header, within 10 % of the size
    from ezdxf import bbox

    full = bbox.extents(doc.modelspace())
    f_lo, f_hi = np.array(full.extmin)[:2], np.array(full.extmax)[:2]
    slack = 0.1 * (f_hi - f_lo)
    assert np.all(lo <= f_lo + slack) and np.all(hi >= f_hi - slack)
    assert np.all(lo >= f_lo - slack) and np.all(hi <= f_hi + slack)


# -- the template: fewest sheets ----------------------------------------------------

def _fewest(size) -> int:
    best = math.inf
    for land in (False, True):
        _, _, ww, wh = _window(land)
        n = [next(k for k in range(1, 100) if k * win - (k - 1) * 10.0 >= s + 10.0)
             for s, win in zip(size, (ww, wh), strict=True)]
        best = min(best, n[0] * n[1])
    return int(best)


@pytest.mark.parametrize("size", [(186, 162), (100, 60), (196, 283), (197, 170), (290, 190),
                                  (400, 180), (600, 420), (283, 196), (150, 400)])
def test_template_uses_the_fewest_a4_sheets(size):
    _, origins, ww, wh = tiles(size)
    assert len(origins) == _fewest(size)
    # and they cover the plate with its 5 mm border
    xs = sorted({o[0] for o in origins})
    ys = sorted({o[1] for o in origins})
    assert xs[0] <= -5 + 1e-9 or len(origins) == 1
    assert xs[-1] + ww >= size[0] + 5 - 1e-9 and ys[-1] + wh >= size[1] + 5 - 1e-9


def test_a_186_by_162_plate_is_one_sheet():
    assert len(tiles((186, 162))[1]) == 1  # it spilled an 11 mm sliver onto a second


def test_template_check_lines_both_ways_and_labels_in_the_window(plated, tmp_path):
    from pypdf import PdfReader

    from fixturegen.reporters.template import TemplateReporter

    out = tmp_path / "t.template.pdf"
    TemplateReporter().write(plated, out, CTX)
    sys.path.insert(0, str(Path(__file__).parent))
    from test_30_reporters_plate import _segments

    target = 100.0 * 72.0 / 25.4
    pages = PdfReader(out).pages
    for page in pages:
        segs = _segments(page)
        across = [b - a for a, b in segs if abs(a[1] - b[1]) < 1e-6]
        up = [b - a for a, b in segs if abs(a[0] - b[0]) < 1e-6]
        assert any(abs(np.linalg.norm(v) - target) < 0.01 for v in across)
        assert any(abs(np.linalg.norm(v) - target) < 0.01 for v in up)
    text = "\n".join(p.extract_text() for p in pages)
    assert "clamp" in text  # the clamp label, not clipped away
    for h in plated.plate.holes:
        assert f"{h.id} ({h.center[0]:.2f}, {h.center[1]:.2f})" in text


def test_tiled_template_labels_only_where_their_hole_is(chain3, tmp_path):
    """A label is moved into the window, never onto a sheet that does not show its hole."""
    from pypdf import PdfReader

    from fixturegen.reporters.template import TemplateReporter

    big = with_plate(chain3, PlateOptions(margin=120.0))
    out = tmp_path / "t.template.pdf"
    TemplateReporter().write(big, out, CTX)
    _, origins, ww, wh = tiles(big.plate.size)
    pages = PdfReader(out).pages
    assert len(pages) == len(origins) > 1
    for page, (ox, oy) in zip(pages, origins, strict=True):
        text = page.extract_text()
        for h in big.plate.holes:
            shown = ox + 1 <= h.center[0] <= ox + ww - 1 and oy + 1 <= h.center[1] <= oy + wh - 1
            assert (f"{h.id} ({h.center[0]:.2f}" in text) == shown, (h.id, shown)


def test_a_load_that_needs_no_preload_prints_no_zero_force(tmp_path):
    """A load pressing the part onto the pins needs preload 0: the report says so,
    and the clamp is still set to a real force."""
    from pypdf import PdfReader

    from fixturegen.reporters.pdf import PdfReporter

    for force in ((0.0, -30.0), (0.0, 30.0), (30.0, 0.0), (-30.0, 0.0)):
        res = with_plate(solve(bar_chain(2), FAST.with_changes(load=LoadSpec(force=force))))
        if res.plate.clamp is not None and res.plate.clamp.preload == 0.0:
            break
    else:
        pytest.skip("no load direction needs zero preload for this part")
    cl = res.plate.clamp
    assert cl.set_force >= res.plate.options.seating_force > 0
    out = tmp_path / "r.report.pdf"
    PdfReporter().write(res, out, CTX)
    text = "\n".join(p.extract_text() for p in PdfReader(out).pages)
    assert "needs no preload" in text and "Preload 0.000" not in text
    assert f"Set the clamp to {math.ceil(cl.set_force)} N" in text


def test_report_plate_sheet_ids_never_overlap(plated):
    """The report's plate drawing: no hole id over another id or over a hole."""
    from reportlab.graphics.shapes import Circle, String
    from reportlab.pdfbase.pdfmetrics import stringWidth

    from fixturegen.reporters.pdf import plate_sheet

    drawing, _ = plate_sheet(plated, 480.0, 300.0)
    ids = {h.id for h in plated.plate.holes}
    labels = [s for s in drawing.contents if isinstance(s, String) and s.text in ids]
    assert len(labels) == len(ids)
    boxes = [box(s.x, s.y - 1.5, s.x + stringWidth(s.text, s.fontName, s.fontSize),
                 s.y + 0.72 * s.fontSize) for s in labels]
    for a, b in itertools.combinations(boxes, 2):
        assert not a.intersects(b)
    holes = [Point(c.cx, c.cy).buffer(c.r) for c in drawing.contents if isinstance(c, Circle)
             and c.strokeColor is not None and c.strokeColor.hexval() == "0xcc0000"]
    assert len(holes) == len(ids)
    for b in boxes:
        assert not any(b.intersects(h) for h in holes)


@pytest.mark.parametrize("opts", [PlateOptions(clamp="none", mounting="none"),
                                  PlateOptions(clamp_thread="M10"),
                                  PlateOptions(clamp_thread="M6X1", mounting_thread="M6-6H")])
def test_every_output_without_a_clamp_or_corner_holes(chain3, tmp_path, opts):
    from fixturegen.reporters.pdf import PdfReporter
    from fixturegen.reporters.template import TemplateReporter

    res = with_plate(chain3, opts)
    plate = res.plate
    if opts.clamp_thread == "M10":  # no built-in clamp mounts with M10: no clamp, said so
        assert plate.clamp is None
        assert any("no catalogue entry (plate.clamp_thread" in w for w in plate.warnings)
        assert not any(" 0 N" in w for w in plate.warnings)
    elif opts.clamp_thread == "M6X1":
        assert plate.clamp is not None and plate.clamp.thread == "M6"
    doc = _dxf(res, tmp_path)
    texts = "\n".join(t.dxf.text for t in doc.modelspace().query("TEXT"))
    assert ("SET THE CLAMP TO" in texts) == (plate.clamp is not None)
    assert bool(doc.modelspace().query('CIRCLE[layer=="PLATE-CBORE"]')) == bool(plate.fastening)
    rows = _csv(res, tmp_path)
    assert len(rows) == len(plate.holes) + len(plate.fastening) + (
        len(plate.clamp.mounting_holes) if plate.clamp else 0)
    PdfReporter().write(res, tmp_path / "r.report.pdf", CTX)
    TemplateReporter().write(res, tmp_path / "r.template.pdf", CTX)


def test_an_old_clamp_designation_still_names_the_clamp(chain3):
    """Configs written before the catalogue keep working: the text goes to the BOM."""
    from fixturegen.reporters.plate import bom_rows

    res = with_plate(chain3, PlateOptions(clamp_designation="push clamp, body 40 x 20 mm"))
    rows = bom_rows(res.plate)
    assert any("push clamp, body 40 x 20 mm" in r[3] and r[2] == "clamp" for r in rows)
    assert res.to_json()["plate"]["clamp"]["designation"] == "push clamp, body 40 x 20 mm"

"""The annotated DXF: originals untouched, pins where the result says, in the
drawing's units, and readable by an independent CAD program (LibreCAD)."""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from common import QUICK

from fixturegen import solve
from fixturegen.reporters import ReportContext
from fixturegen.reporters.dxf import LAYERS, DxfReporter
from fixturegen.testing import bar_chain, plate_with_hole


def write_part_dxf(part, path: Path, insunits: int = 4) -> None:
    """A drawing of ``part`` the way a user would draw it: one LWPOLYLINE per
    loop on the link's layer, a POINT per hinge, lengths in drawing units."""
    k = 1.0 / part.unit_scale
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = insunits
    msp = doc.modelspace()
    for lk in part.links:
        doc.layers.add(lk.name)
        for loop in lk.loops:
            msp.add_lwpolyline(loop.flatten(0.01) * k, close=True,
                               dxfattribs={"layer": lk.name})
    doc.layers.add("HINGE")
    for h in part.hinges:
        msp.add_point(tuple(h.point * k), dxfattribs={"layer": "HINGE"})
    msp.add_text("not part of the part", dxfattribs={"layer": "NOTES", "height": 3})
    doc.saveas(path)


def _case(tmp: Path, part, insunits=4):
    src = tmp / f"{part.name}.dxf"
    write_part_dxf(part, src, insunits)
    part = dataclasses.replace(part, source=src.name)
    result = solve(part, QUICK)
    out = tmp / f"{part.name}.fixture.dxf"
    DxfReporter().write(result, out, ReportContext(source_path=src, version="test"))
    return src, out, result


@pytest.fixture(scope="module")
def chain_mm(tmp_path_factory):
    # moved into the first quadrant: LibreCAD prints from the origin
    part = bar_chain(3).transformed(np.eye(2), (30.0, 30.0))
    return _case(tmp_path_factory.mktemp("mm"), part)


@pytest.fixture(scope="module")
def plate_inch(tmp_path_factory):
    part = dataclasses.replace(plate_with_hole(), unit_scale=25.4, source_units="inch",
                               name="plate_in")
    return _case(tmp_path_factory.mktemp("inch"), part, insunits=1)


def _fixture_entities(doc):
    return [e for e in doc.modelspace() if e.dxf.layer.upper().startswith("FIXTURE-")]


@pytest.mark.parametrize("case", ["chain_mm", "plate_inch"])
def test_originals_kept_and_audit_clean(case, request):
    src, out, _ = request.getfixturevalue(case)
    before, after = ezdxf.readfile(src), ezdxf.readfile(out)
    kept = {e.dxf.handle: (e.dxftype(), e.dxf.layer) for e in after.modelspace()}
    originals = list(before.modelspace())
    assert len(after.modelspace()) - len(_fixture_entities(after)) == len(originals)
    for e in originals:
        assert kept[e.dxf.handle] == (e.dxftype(), e.dxf.layer)
    assert after.header["$INSUNITS"] == before.header["$INSUNITS"]
    assert set(LAYERS) <= {layer.dxf.name for layer in after.layers}
    assert {after.layers.get(n).color for n in LAYERS} == set(LAYERS.values())
    auditor = after.audit()
    assert not auditor.has_errors, [str(e) for e in auditor.errors]


@pytest.mark.parametrize("case", ["chain_mm", "plate_inch"])
def test_one_pin_circle_per_locator_in_drawing_units(case, request):
    _, out, result = request.getfixturevalue(case)
    k = 1.0 / result.part.unit_scale
    circles = [e for e in ezdxf.readfile(out).modelspace().query(
        'CIRCLE[layer=="FIXTURE-LOCATORS"]')]
    assert len(circles) == len(result.locators)
    for lc in result.locators:
        centre = np.array(lc.pin_center) * k
        hits = [c for c in circles if np.hypot(*(np.array(c.dxf.center)[:2] - centre)) < 1e-6]
        assert len(hits) == 1, lc.id
        assert hits[0].dxf.radius == pytest.approx(lc.pin_diameter / 2 * k, rel=1e-9)


def test_inch_drawing_is_not_written_in_mm(plate_inch):
    _, out, result = plate_inch
    # a pin centre in mm would lie ~25x outside the drawing's extent
    pts = [np.array(e.dxf.center)[:2] for e in ezdxf.readfile(out).modelspace().query(
        'CIRCLE[layer=="FIXTURE-LOCATORS"]')]
    assert max(np.abs(p).max() for p in pts) < 5.0  # the plate is 80 mm = 3.1 in wide


def test_labels_and_title_block(chain_mm):
    _, out, result = chain_mm
    doc = ezdxf.readfile(out)
    texts = [e.dxf.text for e in doc.modelspace().query('TEXT[layer=="FIXTURE-LABELS"]')]
    for lc in result.locators:
        assert lc.id in texts
    info = " ".join(e.dxf.text for e in doc.modelspace().query('TEXT[layer=="FIXTURE-INFO"]'))
    q = result.to_json()["quality"]
    assert f"{q['final']:.4g}" in info and "force closure: yes" in info
    tol = doc.modelspace().query('LWPOLYLINE[layer=="FIXTURE-TOLERANCE"]')
    assert len(tol) == sum(lc.tolerance_mm is not None for lc in result.locators)


def test_part_built_in_code_gets_a_new_drawing(tmp_path):
    result = solve(bar_chain(2), QUICK)
    out = tmp_path / "chain2.fixture.dxf"
    DxfReporter().write(result, out, ReportContext())
    doc = ezdxf.readfile(out)
    assert not doc.audit().has_errors
    for lk in result.part.links:
        assert len(doc.modelspace().query(f'LWPOLYLINE[layer=="{lk.name}"]')) == len(lk.loops)
    assert len(doc.modelspace().query('POINT[layer=="HINGE"]')) == 1
    assert not list(tmp_path.glob(".*.tmp"))


# -- an independent reader: LibreCAD's headless dxf2pdf ----------------------

DPI = 50


def _librecad_png(dxf: Path, work: Path) -> np.ndarray:
    """Render at scale 1, no margins, origin at the sheet's lower left corner."""
    work.mkdir(exist_ok=True)
    local = work / dxf.name
    shutil.copy(dxf, local)
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    subprocess.run(["librecad", "dxf2pdf", "-s", "1", "-f", "0,0,0,0", "-t", str(work),
                    str(local)], check=True, env=env, capture_output=True, timeout=120)
    pdf = local.with_suffix(".pdf")
    subprocess.run(["pdftoppm", "-png", "-r", str(DPI), "-singlefile", str(pdf),
                    str(local.with_suffix(""))], check=True, timeout=60)
    from PIL import Image

    return np.asarray(Image.open(local.with_suffix(".png")).convert("L"))


@pytest.fixture(scope="module")
def librecad_renders(chain_mm, tmp_path_factory):
    if shutil.which("librecad") is None or shutil.which("pdftoppm") is None:
        pytest.skip("librecad (dxf2pdf) or pdftoppm not installed; CI installs both")
    pytest.importorskip("PIL", reason="Pillow reads the rendered page")
    src, out, result = chain_mm
    work = tmp_path_factory.mktemp("librecad")
    return _librecad_png(src, work / "src"), _librecad_png(out, work / "out"), result


def _ink(img: np.ndarray, xy_mm, radius_px: int = 2) -> bool:
    x = int(round(xy_mm[0] / 25.4 * DPI))
    y = img.shape[0] - 1 - int(round(xy_mm[1] / 25.4 * DPI))
    win = img[max(0, y - radius_px): y + radius_px + 1, max(0, x - radius_px): x + radius_px + 1]
    return bool((win < 200).any())


@pytest.mark.slow
def test_librecad_renders_the_fixture_layers(librecad_renders):
    original, annotated, result = librecad_renders
    assert original.shape == annotated.shape
    assert (annotated < 200).mean() > (original < 200).mean() > 0  # not blank, and more ink
    for lc in result.locators:
        far = np.array(lc.pin_center) - lc.pin_diameter / 2 * np.array(lc.normal)
        assert _ink(annotated, far), f"no pin drawn at {lc.id}"
        assert not _ink(original, far), f"{lc.id}: the original already has ink there"

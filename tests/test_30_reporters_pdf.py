"""The PDF report: numbers exactly as in result.json, a drawing with ink where
the part is, and the footer that ties the paper to its inputs."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from common import QUICK, SAMPLES
from pypdf import PdfReader

from fixturegen import solve
from fixturegen.reporters import ReportContext
from fixturegen.reporters.json import JsonReporter
from fixturegen.reporters.pdf import PdfReporter
from fixturegen.testing import bar_chain, plate_with_hole

PARTS = {"plate": plate_with_hole, "chain3": lambda: bar_chain(3),
         "chain5": lambda: bar_chain(5)}


@pytest.fixture(scope="module", params=sorted(PARTS))
def report(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(request.param)
    result = solve(PARTS[request.param](), QUICK)
    src = tmp / f"{request.param}.dxf"
    src.write_bytes(b"a stand-in source drawing\n")
    ctx = ReportContext(source_path=src, config_hash="cfg-0123abcd", version="9.8.7")
    pdf = tmp / f"{request.param}.report.pdf"
    PdfReporter().write(result, pdf, ctx)
    JsonReporter().write(result, tmp / f"{request.param}.result.json", ctx)
    doc = json.loads((tmp / f"{request.param}.result.json").read_text())
    return pdf, doc, src, result


def _text(pdf: Path) -> str:
    return "\n".join(page.extract_text() for page in PdfReader(pdf).pages)


def _has_number(text: str, value) -> bool:
    """``value`` printed as JSON prints it, as a whole token (not a prefix)."""
    return re.search(rf"(?<![\d.]){re.escape(json.dumps(value))}(?![\d])", text) is not None


def test_json_reporter_writes_to_json(report):
    _, doc, _, result = report
    assert doc == json.loads(json.dumps(result.to_json()))


def _has_printed(text: str, printed: str) -> bool:
    """``printed`` as a whole token (not a prefix, not a digit of a longer number)."""
    return re.search(rf"(?<![\d.]){re.escape(printed)}(?![\d])", text) is not None


def test_every_locator_coordinate_and_quality_as_in_json(report):
    """Every number of result.json in the report, in the reports' one format:
    mm to 3 decimals, Q1 to 4 significant digits."""
    pdf, doc, _, _ = report
    text = _text(pdf)
    for lc in doc["locators"]:
        assert lc["id"] in text
        for v in lc["point"]:
            assert _has_printed(text, f"{v:.3f}"), (lc["id"], v)
        for v in lc["pin_center"]:
            assert _has_printed(text, f"{v:.3f}"), (lc["id"], v)
    assert _has_printed(text, f"{doc['quality']['final']:.4g}")
    assert _has_printed(text, f"{doc['quality']['initial']:.4g}")
    assert _has_printed(text, f"{doc['torque_scale']:.3f}")
    assert not re.search(r"\d\.0*[1-9]\d{4,}", text)  # no 9-decimal numbers left


def test_metrics_and_footer(report):
    pdf, doc, src, _ = report
    reader = PdfReader(pdf)
    assert len(reader.pages) >= 2
    digest = hashlib.sha256(src.read_bytes()).hexdigest()
    for page in reader.pages:
        t = page.extract_text()
        assert digest in t and "cfg-0123abcd" in t and "9.8.7" in t and src.name in t
    text = _text(pdf)
    assert "recomputed with Qhull" in text and "force closure" in text
    assert re.search(r"scale (1|2|5|10):1|scale 1:(2|5|10|20|50|100)\b", text)
    assert "Convergence" in text and "Locators" in text


def _render(pdf: Path, page: int, dpi: int = 40) -> np.ndarray:
    from PIL import Image

    stem = pdf.with_name(f"{pdf.stem}-p{page}")
    subprocess.run(["pdftoppm", "-png", "-r", str(dpi), "-f", str(page), "-l", str(page),
                    "-singlefile", str(pdf), str(stem)], check=True, timeout=60)
    return np.asarray(Image.open(f"{stem}.png").convert("RGB")).astype(int)


@pytest.mark.skipif(shutil.which("pdftoppm") is None, reason="pdftoppm (poppler) not installed")
def test_drawing_page_has_ink_in_the_frame(report):
    pytest.importorskip("PIL", reason="Pillow reads the rendered page")
    pdf, *_ = report
    img = _render(pdf, 1)
    h, w, _ = img.shape
    inner = img[int(0.2 * h): int(0.8 * h), int(0.15 * w): int(0.85 * w)]
    ink = (inner.sum(axis=2) < 600).mean()
    assert 0.01 < ink < 0.9, ink  # the part is drawn, the page is not a black box
    red = (img[..., 0] > 150) & (img[..., 1] < 90) & (img[..., 2] < 90)
    assert red.sum() > 20  # the pin outlines


def test_report_of_a_sample_drawing(tmp_path):
    """A real drawing from the samples, when the importer has produced them."""
    sample = SAMPLES / "pliers.dxf"
    if not sample.exists():
        pytest.skip("samples/pliers.dxf not generated")
    from fixturegen.importers import load_part

    result = solve(load_part(sample), QUICK)
    out = tmp_path / "pliers.report.pdf"
    PdfReporter().write(result, out, ReportContext(source_path=sample))
    text = _text(out)
    for lc in result.to_json()["locators"]:
        assert all(_has_printed(text, f"{v:.3f}") for v in lc["point"])


def _fonts_of(pdf: Path) -> set[str]:
    names = set()
    for page in PdfReader(pdf).pages:
        fonts = page["/Resources"].get_object()["/Font"].get_object()
        names |= {str(f.get_object().get("/BaseFont")) for f in fonts.values()}
    return names


def test_a_20_link_part_with_long_and_foreign_texts_makes_a_whole_report(tmp_path):
    """Tables taller than a page split (the links table of 20 links, the hole
    table), a 12 000-character material and a 2 000-character link name wrap,
    and names in Greek, Cyrillic, CJK and emoji print as letters or code points,
    not black boxes: the part is not lost to a LayoutError."""
    import dataclasses

    from fixturegen.options import PartSpec, PlateOptions, SolveOptions
    from fixturegen.plate import with_plate

    # the drawing alone: 20 overlapping bars leave no grasp 0.2 mm clear of the others
    result = solve(bar_chain(20), SolveOptions(candidates=2000, restarts=1, kicks=2,
                                                tolerances=False),
                   PlateOptions(part=PartSpec(profile_tolerance=0.0)))
    links = list(result.part.links)
    links[0] = dataclasses.replace(links[0], name="中文 😀 Ωμέγα Жук")
    links[1] = dataclasses.replace(links[1], name="y" * 2000)
    part = dataclasses.replace(result.part, links=tuple(links))
    result = with_plate(dataclasses.replace(result, part=part, plate=None),
                        PlateOptions(material="tool steel " * 1100))
    out = tmp_path / "chain20.report.pdf"
    PdfReporter().write(result, out, ReportContext())
    reader = PdfReader(out)
    assert len(reader.pages) >= 6
    text = _text(out)
    assert "Ωμέγα Жук" in text and "[U+4E2D][U+6587]" in text and "[U+1F600]" in text
    assert text.count("tool steel") >= 1100  # the material in full, below the table
    assert re.sub(r"\s+", "", text).count("y" * 1500) == 1  # the long name in full once
    assert "L23" in text and "LINK-20" in text
    assert any("DejaVuSans" in f or "Vera" in f for f in _fonts_of(out))  # has the glyphs


def test_a_latin_1_report_keeps_the_standard_fonts(report):
    pdf, _, _, _ = report
    assert _fonts_of(pdf) and all("Helvetica" in f for f in _fonts_of(pdf))


def test_the_grid_setup_sheet_and_grid_dxf_print_mm_to_3_decimals(tmp_path):
    """The grid pages follow the reports' one format: mm to 3 decimals (marks,
    distances, pin centres, the clamp pad), joint angles to 3 decimals."""
    from fixturegen.grid import with_grid
    from fixturegen.grid.setup import joint_settings
    from fixturegen.options import GridOptions
    from fixturegen.reporters.grid import grid_drawing

    part = bar_chain(3)
    result = with_grid(solve(part, QUICK.with_changes(tolerances=False)), GridOptions())
    fx = result.grid.best
    assert fx is not None
    pdf = tmp_path / "grid.report.pdf"
    PdfReporter().write(result, pdf, ReportContext())
    text = " ".join(PdfReader(pdf).pages[-1].extract_text().split())
    assert "Grid setup" in text
    settings = joint_settings(part, fx)
    assert len(settings) == part.n - 1
    for js in settings:
        printed = [f"{js.angle_deg:+.3f}", f"{js.distance:.3f}", f"{js.drawn:.3f}",
                   *(f"{v:.3f}" for v in (*js.a, *js.b))]
        for p in printed:
            assert _has_printed(text, p), (js.index, p)
    for lc in fx.locators:
        assert all(_has_printed(text, f"{v:.3f}") for v in lc.center)
    assert all(_has_printed(text, f"{v:.3f}") for v in fx.clamp.point)
    labels = [e.dxf.text for e in grid_drawing(result).modelspace().query("TEXT")]
    joints = [t for t in labels if t.startswith("J")]
    assert len(joints) == part.n - 1
    assert all(re.fullmatch(r"J\d+ [+-]\d+\.\d{3} deg: \d+\.\d{3} mm", t) for t in joints), joints

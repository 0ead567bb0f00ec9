"""The production-run summary PDF names every part and keeps failures' errors."""

from __future__ import annotations

import re

from common import QUICK
from pypdf import PdfReader

from fixturegen import solve
from fixturegen.reporters.summary_pdf import write_summary_pdf
from fixturegen.testing import bar_chain, plate_with_hole


def _flat(s: str) -> str:
    return re.sub(r"\s+", " ", s)


def test_summary_lists_parts_and_errors(tmp_path):
    rows = []
    for part in (plate_with_hole(), bar_chain(3)):
        r = solve(part, QUICK)
        rows.append({"source": f"drawings/{part.name}.dxf", "status": "ok", "links": part.n,
                     "quality_initial": round(r.quality_initial, 9),
                     "quality": round(r.quality_final, 9), "seconds": 0.1, "error": None,
                     "clamp": "L3", "preload": 12.345 * part.n, "result": r})
    error = ("open outline on layer LINK-2: gap of 0.50 mm at (12.0, 40.5); the pieces "
             "of this outline do not meet within the join tolerance of 0.01 mm")
    rows.append({"source": "drawings/broken.dxf", "status": "failed", "links": None,
                 "quality_initial": None, "quality": None, "seconds": 0.02, "error": error})
    rows.append({"source": "drawings/later.dxf", "status": "ok", "links": 2,
                 "quality_initial": 0.05, "quality": 0.1, "seconds": 1.5, "error": None,
                 "resumed": True, "warnings": ["hole H2 (L3): position tolerance 0.004 mm is "
                                               "below plate.min_tolerance"]})
    out = tmp_path / "summary.pdf"
    write_summary_pdf(rows, out, title="Run 42", thumbnails=True)
    text = _flat(" ".join(p.extract_text() for p in PdfReader(out).pages))
    for row in rows:
        assert row["source"] in text
    assert _flat(error) in text
    assert f"{rows[1]['quality']:.4g}" in text and f"{rows[1]['quality']}" not in text
    assert "force (N)" in text and "L3" in text
    assert f" {12.345:.1f} " in text and f" {12.345 * 3:.1f} " in text  # each part's own force
    assert "position tolerance 0.004 mm" in text  # the warnings column
    assert "4 parts: 2 ok, 1 need attention, 1 failed, 1 resumed." in text and "Run 42" in text
    assert text.count("resumed") == 2 and "skipped" not in text
    assert not list(tmp_path.glob(".*.tmp"))


def test_summary_without_thumbnails(tmp_path):
    out = tmp_path / "s.pdf"
    write_summary_pdf([{"source": "a.dxf", "status": "failed", "links": None,
                        "quality_initial": None, "quality": None, "seconds": None,
                        "error": "boom"}], out, title="t", thumbnails=False)
    assert "boom" in PdfReader(out).pages[0].extract_text()


def test_summary_of_many_parts_with_long_texts_splits_across_pages(tmp_path):
    """A table taller than a page, and rows with long errors and many warnings,
    make pages, not a LayoutError."""
    rows = [{"source": f"drawings/part-{i:03d}.dxf", "status": "failed" if i % 7 == 0 else "ok",
             "links": 3, "quality_initial": 0.01, "quality": 0.02, "seconds": 0.5,
             "error": ("x" * 3000) if i % 7 == 0 else None,
             "warnings": [f"warning {k} " + "long text " * 60 for k in range(30)]}
            for i in range(60)]
    out = tmp_path / "summary.pdf"
    write_summary_pdf(rows, out, title="many", thumbnails=False)
    reader = PdfReader(out)
    assert len(reader.pages) > 3
    text = _flat(" ".join(p.extract_text() for p in reader.pages))
    assert "drawings/part-059.dxf" in text and "more (summary.json)" in text
    assert reader.pages[2].extract_text().count("Q1 final") == 1  # the header on every page

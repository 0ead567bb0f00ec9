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
                 "resumed": True})
    out = tmp_path / "summary.pdf"
    write_summary_pdf(rows, out, title="Run 42", thumbnails=True)
    text = _flat(" ".join(p.extract_text() for p in PdfReader(out).pages))
    for row in rows:
        assert row["source"] in text
    assert _flat(error) in text
    assert f"{rows[1]['quality']}" in text
    assert "preload" in text and "L3" in text
    assert f"{12.345:.1f} N" in text and f"{12.345 * 3:.1f} N" in text  # each part's own preload
    assert "4 parts: 3 ok, 1 failed, 1 resumed." in text and "Run 42" in text
    assert text.count("resumed") == 2 and "skipped" not in text
    assert not list(tmp_path.glob(".*.tmp"))


def test_summary_without_thumbnails(tmp_path):
    out = tmp_path / "s.pdf"
    write_summary_pdf([{"source": "a.dxf", "status": "failed", "links": None,
                        "quality_initial": None, "quality": None, "seconds": None,
                        "error": "boom"}], out, title="t", thumbnails=False)
    assert "boom" in PdfReader(out).pages[0].extract_text()

"""The production-run summary PDF: one row per part, thumbnails, errors in full.

Called by the batch runner after every part has been tried; failed parts keep
their whole error message (wrapped), so the sheet alone says what to fix.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

from ..atomic import atomic_path
from ._draw import report_date, scene
from ._fonts import fonts, fonts_for, pdf_escape
from .pdf import MM, footer_painter, sheet_drawing

__all__ = ["write_summary_pdf"]

_STATUS_COLOURS = {"ok": "#1e7b1e", "failed": "#c00000"}


def _num(v: Any, spec: str) -> str:
    """A number as the reports print it (``.4g`` for Q1, ``.3f`` for mm); blank for None."""
    return "" if v is None else format(v, spec)


_MAX_NOTES, _MAX_CHARS = 8, 400  # per row: a row must fit on a page


def _notes(r: Mapping[str, Any]) -> list[str]:
    """The error of a failed part, else its warnings; shortened so one row stays
    shorter than a page (the summary.json has them in full)."""
    notes = [str(r["error"])] if r.get("error") else [str(w) for w in r.get("warnings") or ()]
    notes = [n if len(n) <= _MAX_CHARS else n[:_MAX_CHARS] + " ..." for n in notes]
    if len(notes) > _MAX_NOTES:
        notes = notes[:_MAX_NOTES - 1] + [f"... and {len(notes) - _MAX_NOTES + 1} more "
                                          "(summary.json)"]
    return notes


def _grid_q1(r: Mapping[str, Any]) -> str:
    """The grid design's Q1, "none" when none was found, blank off the grid."""
    if r.get("grid_q1") is not None:
        return _num(r["grid_q1"], ".4g")
    return "none" if r.get("grid_reason") is not None else ""


def write_summary_pdf(rows: Iterable[Mapping[str, Any]], out_path, *, title: str,
                      thumbnails: bool = True) -> None:
    """Write the summary of a production run.

    rows: one mapping per part with ``source``, ``status`` (ok / failed),
        ``links``, ``quality_initial``, ``quality``, ``seconds``, ``error`` and
        optionally ``clamp`` and ``set_force`` or ``preload`` (the plate's clamp
        locator and its force, N), ``warnings`` (what needs attention),
        ``resumed`` (true: done by an earlier run, kept by ``--resume``),
        ``result`` (a Result, for the thumbnail) and, for a grid fixture,
        ``grid_q1`` or ``grid_reason`` (a "grid Q1" column then follows Q1).
    thumbnails: draw each solved part with its pins in the first column.
    """
    rows = list(rows)
    texts = [title, *(str(v) for r in rows for k, v in r.items() if k != "result")]
    with fonts_for(*texts):
        _write(rows, Path(out_path), title, thumbnails)


def _write(rows: list[Mapping[str, Any]], out_path: Path, title: str, thumbnails: bool
           ) -> None:
    from reportlab.lib.pagesizes import A4, landscape
    from reportlab.lib.styles import ParagraphStyle, getSampleStyleSheet
    from reportlab.platypus import Paragraph, SimpleDocTemplate, Spacer, Table, TableStyle

    base = getSampleStyleSheet()
    regular, bold, _ = fonts()
    cell = ParagraphStyle("c", parent=base["BodyText"], fontSize=8, leading=10,
                          fontName=regular)
    err = ParagraphStyle("e", parent=cell, textColor="#900000", fontSize=7.5, leading=9)
    warn = ParagraphStyle("w", parent=err, textColor="#7a4f00")
    attention = sum(1 for r in rows if r.get("status") == "ok" and r.get("warnings"))
    counts = {s: sum(1 for r in rows if r.get("status") == s) for s in _STATUS_COLOURS}
    resumed = sum(1 for r in rows if r.get("resumed"))
    thumb_w, thumb_h = 34 * MM, 22 * MM
    header = ["part", "status", "links", "Q1 initial", "Q1 final", "clamp", "force (N)",
              "seconds", "error / warnings"]
    widths = [m * MM for m in (45, 16, 10, 17, 17, 12, 17, 15, 92 if thumbnails else 128)]
    grid = any(r.get("grid_q1") is not None or r.get("grid_reason") is not None for r in rows)
    if grid:  # taken from the notes column, which wraps
        header.insert(5, "grid Q1")
        widths.insert(5, 15 * MM)
        widths[-1] -= 15 * MM
    if thumbnails:
        header.insert(0, "")
        widths.insert(0, thumb_w + 2 * MM)
    table_rows: list[list[Any]] = [header]
    style = [("FONT", (0, 0), (-1, 0), bold, 8),
             ("FONT", (0, 1), (-1, -1), regular, 8),
             ("BACKGROUND", (0, 0), (-1, 0), "#e6e6e6"),
             ("GRID", (0, 0), (-1, -1), 0.3, "#999999"),
             ("VALIGN", (0, 0), (-1, -1), "MIDDLE")]
    for i, r in enumerate(rows, start=1):
        status = str(r.get("status", ""))
        force = r.get("set_force") if r.get("set_force") is not None else r.get("preload")
        line: list[Any] = [
            Paragraph(pdf_escape(str(r.get("source", ""))), cell),
            Paragraph(f'<font color="{_STATUS_COLOURS.get(status, "#000000")}"><b>'
                      f"{escape(status)}</b></font>"
                      + ('<br/><font size="6">resumed</font>' if r.get("resumed") else ""),
                      cell),
            _num(r.get("links"), "d"), _num(r.get("quality_initial"), ".4g"),
            _num(r.get("quality"), ".4g"),
            *([_grid_q1(r)] if grid else []), str(r.get("clamp") or ""), _num(force, ".1f"),
            _num(r.get("seconds"), ".2f"),
            [Paragraph(pdf_escape(n), err if status == "failed" else warn)
             for n in _notes(r)],
        ]
        if thumbnails:
            result = r.get("result")
            line.insert(0, sheet_drawing(scene(result, chord=2e-3), thumb_w, thumb_h, pad=1 * MM,
                                         detail=False)[0] if result is not None else "")
        table_rows.append(line)
        if status == "failed":
            style.append(("BACKGROUND", (0, i), (-1, i), "#fbeaea"))
        elif r.get("warnings"):
            style.append(("BACKGROUND", (0, i), (-1, i), "#fff6dc"))
    table = Table(table_rows, colWidths=widths, repeatRows=1, hAlign="LEFT")
    table.setStyle(TableStyle(style))
    n = len(rows)
    summary = (f"{n} part{'' if n == 1 else 's'}: {counts['ok'] - attention} ok, "
               f"{attention} need attention, {counts['failed']} failed"
               f"{f', {resumed} resumed' if resumed else ''}. {report_date()}.")
    out_path = Path(out_path)
    with atomic_path(out_path) as tmp:
        doc = SimpleDocTemplate(str(tmp), pagesize=landscape(A4), leftMargin=10 * MM,
                                rightMargin=10 * MM, topMargin=12 * MM,
                                bottomMargin=18 * MM, title=title, author="fixturegen")
        paint = footer_painter(f"{title}   {out_path.name}")
        doc.build([Paragraph(pdf_escape(title), ParagraphStyle("t", parent=base["Title"],
                                                               fontName=bold)),
                   Paragraph(pdf_escape(summary), cell), Spacer(1, 4 * MM), table],
                  onFirstPage=paint, onLaterPages=paint)

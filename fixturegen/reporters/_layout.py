"""Platypus layout helpers of the PDF report: what keeps a long part on paper.

A table inside a table cannot split across pages, and a table row cannot be
taller than a page: blocks side by side stack when they are too tall, and a
text longer than a cell can hold is cut there (the report prints it in full
below the table).
"""

from __future__ import annotations

__all__ = ["CELL_CHARS", "short", "label", "side_by_side"]

_MM = 72.0 / 25.4  # points per paper millimetre
CELL_CHARS = 300  # a table row must stay shorter than a page: longer texts go below


def short(text: str, limit: int = CELL_CHARS) -> str:
    """``text``, cut to ``limit`` characters with a mark when longer."""
    return text if len(text) <= limit else text[:limit] + " ... (in full below)"


def label(name: str, limit: int = 40) -> str:
    """A link name as a drawing label: a long one would run off the sheet."""
    return name if len(name) <= limit else name[:limit - 3] + "..."


def side_by_side(left, right, width: float, height: float) -> list:
    """Two columns side by side when both fit on a page, else one after the
    other: a table inside a table cannot split across pages (a 16-link part's
    tables, a long bill of materials would stop the report with LayoutError)."""
    from reportlab.platypus import Table, TableStyle

    lefts, rights = (f if isinstance(f, list) else [f] for f in (left, right))
    if max(sum(f.wrap(width, height)[1] for f in fs) for fs in (lefts, rights)) > 0.8 * height:
        return [*lefts, *rights]
    t = Table([[left, right]], hAlign="LEFT")
    t.setStyle(TableStyle([("VALIGN", (0, 0), (-1, -1), "TOP"),
                           ("LEFTPADDING", (0, 0), (-1, -1), 0),
                           ("RIGHTPADDING", (0, 0), (0, -1), 8 * _MM)]))
    return [t]

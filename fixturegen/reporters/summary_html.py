"""``summary.html``: one page that lists a run, to open from the output folder.

Plain HTML with its style inline and a few lines of JavaScript that sort the
table when a column head is clicked; no framework and nothing fetched, so it
opens from a file anywhere. Each row links to the part's files beside it and
shows its ``PART.preview.svg`` as a thumbnail; a failed part shows its
one-line reason, a part that needs attention its warnings.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from html import escape
from pathlib import Path
from typing import Any
from urllib.parse import quote

from ..atomic import write_text
from ._draw import report_date

__all__ = ["write_summary_html", "summary_page", "STATES"]

#: Row state -> (label, sort rank): what needs a look sorts first.
STATES = {"failed": ("failed", 0), "attention": ("needs attention", 1), "ok": ("ok", 2)}

_STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em;margin:0 0 .2em}
table{border-collapse:collapse;margin-top:1em}
th,td{border:1px solid #bbb;padding:.3em .5em;vertical-align:middle;text-align:left}
th{background:#eee;cursor:pointer;user-select:none;white-space:nowrap}
th[aria-sort=ascending]::after{content:" \\25B2"}
th[aria-sort=descending]::after{content:" \\25BC"}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr.failed{background:#fbeaea}
tr.attention{background:#fff6dc}
.state-failed{color:#b00000;font-weight:bold}
.state-attention{color:#8a5a00;font-weight:bold}
.state-ok{color:#1e7b1e;font-weight:bold}
td.why{min-width:24em;max-width:40em;font-size:.92em}
td.why ul{margin:0;padding-left:1.1em}
td.files a{display:block;white-space:nowrap;font-size:.9em}
img.thumb{width:150px;height:auto;border:1px solid #ddd;background:#fff;display:block}
"""

# Sorts the rows by the clicked column: numbers by value, text by locale; a
# second click reverses. Blank cells go last either way.
_SCRIPT = """
document.querySelectorAll("th[data-type]").forEach(function (th) {
  th.addEventListener("click", function () {
    var body = document.querySelector("tbody"), col = th.cellIndex;
    var up = th.getAttribute("aria-sort") !== "ascending";
    document.querySelectorAll("th").forEach(function (h) { h.removeAttribute("aria-sort"); });
    th.setAttribute("aria-sort", up ? "ascending" : "descending");
    var num = th.dataset.type === "num";
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = a.cells[col].dataset.sort, y = b.cells[col].dataset.sort;
      if (x === "" || y === "") { return (x === "") - (y === ""); }
      var d = num ? parseFloat(x) - parseFloat(y) : x.localeCompare(y);
      return up ? d : -d;
    });
    rows.forEach(function (r) { body.appendChild(r); });
  });
});
"""

_COLUMNS = (("preview", None), ("part", "text"), ("status", "num"), ("n", "num"),
            ("Q1", "num"), ("smallest hole zone (mm)", "num"), ("buildable", "text"),
            ("clamp", "text"), ("set force (N)", "num"), ("warnings / reason", "text"),
            ("seconds", "num"), ("files", None))
#: The column a run with grid fixtures adds after Q1 (the grid design's Q1).
_GRID_COLUMN = ("grid Q1", "num")


def _columns(grid: bool) -> tuple[tuple[str, str | None], ...]:
    if not grid:
        return _COLUMNS
    at = [c for c, _ in _COLUMNS].index("Q1") + 1
    return _COLUMNS[:at] + (_GRID_COLUMN,) + _COLUMNS[at:]


def _is_grid(row: Mapping[str, Any]) -> bool:
    return row.get("grid_q1") is not None or row.get("grid_reason") is not None


def _fmt(v: Any, spec: str) -> tuple[str, str]:
    """(shown text, sort key) of a number; blanks for None."""
    if v is None:
        return "", ""
    return format(v, spec), repr(float(v))


def _cell(text: str, sort: str | None = None, cls: str = "", html: bool = False) -> str:
    attrs = f' class="{cls}"' if cls else ""
    if sort is not None:
        attrs += f' data-sort="{escape(sort)}"'
    return f"<td{attrs}>{text if html else escape(text)}</td>"


def _state(row: Mapping[str, Any]) -> str:
    if row.get("status") != "ok":
        return "failed"
    return "attention" if row.get("attention") else "ok"


def _grid_cell(r: Mapping[str, Any]) -> str:
    """The grid design's Q1; "none" when the search found none (the reason is
    among the warnings); blank for a part that is not a grid fixture."""
    if r.get("grid_q1") is not None:
        return _cell(*_fmt(r["grid_q1"], ".4g"), "num")
    return _cell("none", "-1", "num") if _is_grid(r) else _cell("", "", "num")


def _row(r: Mapping[str, Any], grid: bool = False) -> str:
    state = _state(r)
    label, rank = STATES[state]
    files = [str(f) for f in r.get("outputs") or ()]
    preview = next((f for f in files if f.endswith(".preview.svg")), None)
    thumb = (f'<a href="{quote(preview)}"><img class="thumb" src="{quote(preview)}" '
             f'alt="preview of {escape(str(r.get("name", "")))}"></a>' if preview else "")
    q1, q1_sort = _fmt(r.get("quality"), ".4g")
    zone, zone_sort = _fmt(r.get("hole_zone"), ".3f")
    force, force_sort = _fmt(r.get("set_force"), ".1f")
    secs, secs_sort = _fmt(r.get("seconds"), ".2f")
    buildable = {True: "yes", False: "no", None: ""}[r.get("buildable")]
    if state == "failed":
        why = f"<b>{escape(str(r.get('error') or 'failed'))}</b>"
        n_why = 1
    else:
        items = [*(str(w) for w in r.get("warnings") or ()),
                 *(f"not buildable: {w}" for w in r.get("buildable_reasons") or ()
                   if r.get("buildable") is False)]
        why = ("<ul>" + "".join(f"<li>{escape(w)}</li>" for w in items) + "</ul>"
               if items else "")
        n_why = len(items)
    links = "".join(f'<a href="{quote(f)}">{escape(f)}</a>' for f in files)
    return (f'<tr class="{state}">' + _cell(thumb, html=True)
            + _cell(str(r.get("name", "")), str(r.get("name", "")))
            + _cell(label, str(rank), f"state-{state}")
            + _cell("" if r.get("links") is None else str(r["links"]),
                    "" if r.get("links") is None else str(r["links"]), "num")
            + _cell(q1, q1_sort, "num") + (_grid_cell(r) if grid else "")
            + _cell(zone, zone_sort, "num")
            + _cell(buildable, buildable) + _cell(str(r.get("clamp") or ""),
                                                  str(r.get("clamp") or ""))
            + _cell(force, force_sort, "num")
            + _cell(why, str(n_why) if n_why else "", "why", html=True)
            + _cell(secs, secs_sort, "num") + _cell(links, None, "files", html=True)
            + "</tr>")


def summary_page(rows: Iterable[Mapping[str, Any]], *, title: str) -> str:
    """The page's HTML text.

    rows: one mapping per part with ``name`` (the source, and the part of a
        sheet), ``status`` (ok / failed), ``attention`` (bool), ``links``,
        ``quality``, ``hole_zone`` (mm), ``buildable`` (bool or None),
        ``buildable_reasons``, ``clamp``, ``set_force`` (N), ``warnings``,
        ``error``, ``seconds`` and ``outputs`` (file names beside the page);
        for a grid fixture ``grid_q1`` or ``grid_reason`` (a "grid Q1" column
        then follows Q1).
    """
    rows = list(rows)
    grid = any(_is_grid(r) for r in rows)
    counts = {s: sum(_state(r) == s for r in rows) for s in STATES}
    n = len(rows)
    line = (f"{n} part{'' if n == 1 else 's'}: {counts['ok']} ok, {counts['attention']} "
            f"need attention, {counts['failed']} failed. {report_date()}.")
    head = "".join(f'<th data-type="{t}">{escape(c)}</th>' if t else f"<th>{escape(c)}</th>"
                   for c, t in _columns(grid))
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{escape(title)}</title><style>{_STYLE}</style></head>\n<body>"
            f"<h1>{escape(title)}</h1><p id=\"counts\">{escape(line)}</p>"
            "<p>Click a column head to sort. Thumbnails and file names open the part's "
            "files.</p>\n<table><thead><tr>" + head + "</tr></thead>\n<tbody>\n"
            + "\n".join(_row(r, grid) for r in rows) + "\n</tbody></table>\n"
            f"<script>{_SCRIPT}</script>\n</body></html>\n")


def write_summary_html(rows: Iterable[Mapping[str, Any]], out_path, *, title: str) -> None:
    """Write :func:`summary_page` to ``out_path`` atomically."""
    write_text(Path(out_path), summary_page(rows, title=title))

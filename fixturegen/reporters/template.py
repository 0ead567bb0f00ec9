"""``PART.template.pdf``: the plate at full scale, to lay the part on.

Printed at 100 % (no "fit to page"), every page shows the plate 1:1: outline,
the part's outlines, pin holes with centre crosses, the clamp body and its
pressure pad, the tapped and corner holes. A plate larger than the printable
window is tiled on the fewest A4 sheets (the plate plus a 5 mm border, in the
orientation with fewer sheets); neighbouring tiles overlap by :data:`OVERLAP` mm
and carry the same alignment crosses (at plate coordinates on the tile grid,
labelled), so the sheets can be taped together by laying cross on cross. Each
page has a scale bar and two 100 mm check lines, across and up the page:
measure both before trusting the print (printers scale the two directions
apart). Labels are kept inside the page's window.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import limits
from ..atomic import atomic_path
from ..plate_model import Plate
from ..result import Result
from ..threads import parse_thread
from . import ReportContext
from ._fonts import fonts, fonts_for, pdf_text

__all__ = ["TemplateReporter", "MM", "CHECK_LINE_MM", "OVERLAP", "tiles"]

MM = 72.0 / 25.4  # points per mm
CHECK_LINE_MM = 100.0
OVERLAP = 10.0  # mm shared by neighbouring tiles
_MARGIN = 7.0  # mm of paper round the window (printers do not print to the edge)
_STRIP = 14.0  # mm at the foot of each page for the check line, scale bar and notes
BORDER = 5.0  # mm of paper round the plate
_A4 = (210.0, 297.0)


def _window(landscape: bool) -> tuple[float, float, float, float]:
    """Drawing window ``(x, y, w, h)`` in page mm."""
    pw, ph = (_A4[1], _A4[0]) if landscape else _A4
    return (_MARGIN, _MARGIN + _STRIP, pw - 2 * _MARGIN, ph - 2 * _MARGIN - _STRIP)


def tiles(size: tuple[float, float]) -> tuple[bool, list[tuple[float, float]], float, float]:
    """Orientation, tile origins (plate mm) and the window size for a plate.

    The plate plus a 5 mm border is cut into windows that overlap by
    :data:`OVERLAP`; the orientation with fewer pages wins (portrait on a tie).
    """
    best = None
    for landscape in (False, True):
        _, _, ww, wh = _window(landscape)
        lo = np.array([-BORDER, -BORDER])
        span = np.array(size) + 2 * BORDER
        step = np.array([ww, wh]) - OVERLAP
        nx = max(1, math.ceil((span[0] - OVERLAP) / step[0] - 1e-9))
        ny = max(1, math.ceil((span[1] - OVERLAP) / step[1] - 1e-9))
        if span[0] <= ww:
            nx = 1
        if span[1] <= wh:
            ny = 1
        if best is None or nx * ny < best[0]:
            # a single tile centres the plate in the window
            if nx == 1 and ny == 1:
                origins = [(size[0] / 2 - ww / 2, size[1] / 2 - wh / 2)]
            else:
                origins = [(lo[0] + i * step[0], lo[1] + j * step[1])
                           for j in reversed(range(ny)) for i in range(nx)]
            best = (nx * ny, landscape, origins, ww, wh)
    assert best is not None
    return best[1], best[2], best[3], best[4]


class TemplateReporter:
    """The full-scale template."""

    name = "template"
    suffix = ".template.pdf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        with fonts_for(result.part.source or result.part.name):
            self._write(result, out_path, context)

    def _write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        from reportlab.lib.pagesizes import A4, landscape
        from reportlab.pdfgen.canvas import Canvas

        plate = result.plate
        name = pdf_text(result.part.source or result.part.name)
        if plate is None:  # say why, keep the part's other outputs
            return note_page(out_path, [f"No plate: the locators of {name} are not in force "
                                        "closure."])
        is_land, origins, ww, wh = tiles(plate.size)
        if len(origins) > limits.MAX_TEMPLATE_PAGES:  # read when used: callers may change it
            return note_page(out_path, [
                f"No 1:1 template: the plate of {name} is {plate.size[0]:g} x "
                f"{plate.size[1]:g} mm,", f"{len(origins)} A4 pages at full scale, more than "
                f"{limits.MAX_TEMPLATE_PAGES} (limit MAX_TEMPLATE_PAGES). Use PART.plate.dxf."])
        page = landscape(A4) if is_land else A4
        with atomic_path(out_path) as tmp:
            c = Canvas(str(tmp), pagesize=page, pageCompression=0)
            c.setTitle(f"Plate template 1:1: {name}")
            c.setAuthor("fixturegen")
            wx, wy = _window(is_land)[:2]
            rings = _rings(result, plate)
            for n, org in enumerate(origins):
                _page(c, result, plate, rings, org, (wx, wy, ww, wh), n + 1, len(origins),
                      name, context)
                c.showPage()
            c.save()


def note_page(out_path: Path, lines: list[str]) -> None:
    """A one-page PDF that says why there is no template, a line every 6 mm
    (the part's other outputs are kept)."""
    from reportlab.lib.pagesizes import A4
    from reportlab.pdfgen.canvas import Canvas

    with atomic_path(out_path) as tmp:
        c = Canvas(str(tmp), pagesize=A4)
        for k, line in enumerate(lines):
            c.drawString(20 * MM, (270 - 6 * k) * MM, line)
        c.showPage()
        c.save()


def _rings(result: Result, plate: Plate) -> list[list[list[float]]]:
    """The part's outlines in plate mm, once for all the pages that show them."""
    return [plate.to_plate(loop.flatten(max(lk.flatten_tol, 0.02))).tolist()
            for lk in result.part.links for loop in lk.loops]


def _page(c, result: Result, plate: Plate, rings: list[list[list[float]]], org, window,
          number: int, total: int, name: str, context: ReportContext) -> None:
    wx, wy, ww, wh = window
    c.saveState()
    clip = c.beginPath()
    clip.rect(wx * MM, wy * MM, ww * MM, wh * MM)
    c.clipPath(clip, stroke=1, fill=0)
    # plate mm -> page points: one mm is one mm
    c.translate((wx - org[0]) * MM, (wy - org[1]) * MM)
    c.scale(MM, MM)
    c.setLineWidth(0.25)
    W, H = plate.size
    c.rect(0, 0, W, H, stroke=1, fill=0)
    c.setStrokeColorRGB(0.45, 0.45, 0.45)
    c.setLineWidth(0.2)
    for ring in rings:
        p = c.beginPath()
        p.moveTo(*ring[0])
        for x, y in ring[1:]:
            p.lineTo(x, y)
        p.close()
        c.drawPath(p, stroke=1, fill=0)
    win = (org[0] + 1.0, org[1] + 1.0, org[0] + ww - 1.0, org[1] + wh - 1.0)
    c.setStrokeColorRGB(0.8, 0.0, 0.0)
    c.setLineWidth(0.2)
    for h in plate.holes:
        x, y = h.center
        c.circle(x, y, h.diameter / 2, stroke=1, fill=0)
        arm = h.diameter / 2 + 2.0
        c.line(x - arm, y, x + arm, y)
        c.line(x, y - arm, x, y + arm)
        c.setFillColorRGB(0.8, 0.0, 0.0)
        _label(c, f"{h.id} ({x:.2f}, {y:.2f})", (x, y), h.diameter / 2 + 0.8, plate, win)
    c.setStrokeColorRGB(0.3, 0.3, 0.3)
    for q in plate.fastening:  # corner holes: through hole and counterbore
        c.circle(q[0], q[1], 4.5, stroke=1, fill=0)
        c.circle(q[0], q[1], 7.5, stroke=1, fill=0)
    if plate.clamp is not None:
        cl = plate.clamp
        c.setStrokeColorRGB(0.1, 0.3, 0.75)
        p = c.beginPath()
        p.moveTo(*cl.envelope[0])
        for q in cl.envelope[1:]:
            p.lineTo(*q)
        p.close()
        c.drawPath(p, stroke=1, fill=0)
        major = parse_thread(cl.thread).diameter
        for q in cl.mounting_holes:
            c.circle(q[0], q[1], major / 2, stroke=1, fill=0)
        pad_r = cl.entry.pad_diameter / 2
        c.setDash(1.2, 0.8)
        c.circle(cl.pad_center[0], cl.pad_center[1], pad_r, stroke=1, fill=0)  # the pad
        c.setDash()
        mid = np.mean(np.asarray(cl.envelope), axis=0)
        c.setFillColorRGB(0.1, 0.3, 0.75)
        entry = cl.entry.id
        _label(c, f"clamp {entry} at {cl.locator}", tuple(mid), 0.0, plate, win)
    _alignment_marks(c, org, ww, wh, total)
    c.restoreState()
    _strip(c, wx, number, total, name, plate, context)


def _label(c, text: str, at, gap: float, plate: Plate, win) -> None:
    """A 2.5 mm label beside ``at``, on the side towards the plate's middle, moved
    into the page's window so no print clips it; only on the pages that show ``at``."""
    x, y = float(at[0]), float(at[1])
    if not (win[0] <= x <= win[2] and win[1] <= y <= win[3]):
        return
    c.setFont(fonts()[0], 2.5)
    w = c.stringWidth(text, fonts()[0], 2.5)
    W, H = plate.size
    x0 = x + gap if x <= W / 2 else x - gap - w
    y0 = y + gap if y <= H / 2 else y - gap - 2.5
    x0 = min(max(x0, win[0]), win[2] - w)
    y0 = min(max(y0, win[1]), win[3] - 2.5)
    c.drawString(x0, y0, text)


def _alignment_marks(c, org, ww: float, wh: float, total: int) -> None:
    """Crosses every (window - overlap) mm of plate coordinates: the same cross
    appears on both tiles of an overlap."""
    if total == 1:
        return
    step = (ww - OVERLAP, wh - OVERLAP)
    c.setStrokeColorRGB(0, 0, 0)
    c.setFillColorRGB(0, 0, 0)
    c.setLineWidth(0.2)
    c.setFont(fonts()[0], 2.2)
    i0 = math.floor((org[0] + 5.0) / step[0])
    j0 = math.floor((org[1] + 5.0) / step[1])
    for i in range(i0 - 1, i0 + 3):
        for j in range(j0 - 1, j0 + 3):
            x, y = -5.0 + i * step[0] + OVERLAP / 2, -5.0 + j * step[1] + OVERLAP / 2
            c.line(x - 4, y, x + 4, y)
            c.line(x, y - 4, x, y + 4)
            c.circle(x, y, 2, stroke=1, fill=0)
            c.drawString(x + 1, y + 1, f"A{i}.{j}")


def _strip(c, wx: float, number: int, total: int, name: str, plate: Plate,
           context: ReportContext, what: str = "plate template") -> None:
    """Foot of the page in page coordinates: check lines, scale bar, notes; the
    upright check line stands in the window's first 5 mm (the plate's border, or a
    tile overlap that the neighbouring sheet shows too)."""
    x0 = wx * MM
    y = (_MARGIN + 10.5) * MM
    c.setStrokeColorRGB(0, 0, 0)
    c.setFillColorRGB(0, 0, 0)
    c.setLineWidth(0.6)
    c.line(x0, y, x0 + CHECK_LINE_MM * MM, y)  # the 100 mm check line across
    for t in (0.0, CHECK_LINE_MM):
        c.line(x0 + t * MM, y - 1.5 * MM, x0 + t * MM, y + 1.5 * MM)
    xv, yv = x0 + 2.5 * MM, (_MARGIN + _STRIP + 5.0) * MM
    c.line(xv, yv, xv, yv + CHECK_LINE_MM * MM)  # and up the page
    for t in (0.0, CHECK_LINE_MM):
        c.line(xv, yv + t * MM, xv + 2.0 * MM, yv + t * MM)
    c.saveState()
    c.translate(xv - 0.5 * MM, yv + 8 * MM)
    c.rotate(90)
    c.setFont(fonts()[0], 5)
    c.drawString(0, 0, f"check: {CHECK_LINE_MM:g} mm")
    c.restoreState()
    c.setFont(fonts()[0], 7)
    c.drawString(x0 + (CHECK_LINE_MM + 3) * MM, y - 1 * MM,
                 f"check: this line and the upright one must measure {CHECK_LINE_MM:g} mm")
    yb = (_MARGIN + 5.0) * MM
    for i in range(5):  # scale bar: 50 mm in 10 mm blocks
        c.setFillColorRGB(*((0, 0, 0) if i % 2 == 0 else (1, 1, 1)))
        c.rect(x0 + i * 10 * MM, yb, 10 * MM, 2 * MM, stroke=1, fill=1)
    c.setFillColorRGB(0, 0, 0)
    c.setFont(fonts()[0], 6.5)
    c.drawString(x0 + 52 * MM, yb + 0.3 * MM, "50 mm   scale 1:1, print at 100 % (no fit "
                                              "to page)")
    c.drawString(x0, _MARGIN * MM + 1, f"{what} {name}  {plate.size[0]:g} x "
                                       f"{plate.size[1]:g} mm   page {number} of {total}"
                                       + (f", tiles overlap {OVERLAP:g} mm: lay the A-crosses "
                                          "on each other" if total > 1 else "")
                                       + f"   fixturegen {context.version or '-'}")

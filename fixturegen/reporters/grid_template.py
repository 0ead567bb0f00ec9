"""``PART.grid-template.pdf``: the grid design at full scale, to lay on the grid.

The posed part's outlines, the grid's holes (the ones in use red, with their
pin and their (i, j)), the clamp body and where it pushes, all 1:1 in grid
coordinates, on the fewest A4 sheets (tiled and checked as the plate
template is: :mod:`fixturegen.reporters.template`). Laid on the grid plate
with its hole crosses on the holes, it shows where each pin goes and how the
part sits in its pose, the joints opened or closed to the drawn outline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import limits
from ..atomic import atomic_path
from ..result import Result
from . import ReportContext
from ._fonts import fonts, fonts_for, pdf_text
from .template import MM, _alignment_marks, _strip, _window, note_page, tiles

__all__ = ["GridTemplateReporter"]


@dataclass(frozen=True)
class _Frame:
    """The drawn window in grid mm: its lower-left corner and size."""

    origin: tuple[float, float]
    size: tuple[float, float]


class GridTemplateReporter:
    """The full-scale template of a ``fixture: grid`` design."""

    name = "grid_template"
    suffix = ".grid-template.pdf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        with fonts_for(result.part.source or result.part.name):
            self._write(result, out_path, context)

    def _write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        from reportlab.lib.pagesizes import A4, landscape
        from reportlab.pdfgen.canvas import Canvas

        from ..grid.setup import posed_rings

        name = pdf_text(result.part.source or result.part.name)
        g = result.grid
        fx = None if g is None else g.best
        if g is None or fx is None:
            why = ("no grid design was asked for (fixture: grid)" if g is None
                   else f"no grid fixture: {g.reason}")
            return note_page(out_path, [f"No grid template for {name}: {why}."])
        rings = [ring for _, ring in posed_rings(result.part, fx)]
        frame = _frame(rings, [lc.center for lc in fx.locators], g.pitch)
        is_land, origins, ww, wh = tiles(frame.size)
        if len(origins) > limits.MAX_TEMPLATE_PAGES:
            return note_page(out_path, [
                f"No 1:1 grid template: the setup of {name} spans {frame.size[0]:g} x "
                f"{frame.size[1]:g} mm,", f"{len(origins)} A4 pages at full scale, more than "
                f"{limits.MAX_TEMPLATE_PAGES} (limit MAX_TEMPLATE_PAGES). Use PART.grid.dxf."])
        page = landscape(A4) if is_land else A4
        with atomic_path(out_path) as tmp:
            c = Canvas(str(tmp), pagesize=page, pageCompression=0)
            c.setTitle(f"Grid template 1:1: {name}")
            c.setAuthor("fixturegen")
            wx, wy = _window(is_land)[:2]
            for n, org in enumerate(origins):
                _page(c, result, frame, rings, org, (wx, wy, ww, wh), len(origins))
                _strip(c, wx, n + 1, len(origins), name, frame,  # type: ignore[arg-type]
                       context, what="grid template (hole crosses on the grid's holes)")
                c.showPage()
            c.save()


def _frame(rings: list[np.ndarray], centres, pitch: float) -> _Frame:
    """The grid cells round the posed part and its pins, half a pitch beyond."""
    pts = np.vstack([*rings, np.asarray(centres, float).reshape(-1, 2)])
    lo = np.floor((pts.min(axis=0) - 0.5 * pitch) / pitch) * pitch
    hi = np.ceil((pts.max(axis=0) + 0.5 * pitch) / pitch) * pitch
    return _Frame((float(lo[0]), float(lo[1])), (float(hi[0] - lo[0]), float(hi[1] - lo[1])))


def _page(c, result: Result, frame: _Frame, rings: list[np.ndarray], org, window,
          total: int) -> None:
    """One tile: window coordinates are frame coordinates (grid mm less the
    frame's origin), one mm to one mm."""
    g = result.grid
    assert g is not None and g.best is not None
    fx = g.best
    wx, wy, ww, wh = window
    ox, oy = frame.origin
    c.saveState()
    clip = c.beginPath()
    clip.rect(wx * MM, wy * MM, ww * MM, wh * MM)
    c.clipPath(clip, stroke=1, fill=0)
    c.translate((wx - org[0]) * MM, (wy - org[1]) * MM)
    c.scale(MM, MM)
    _alignment_marks(c, org, ww, wh, total)  # in frame mm, as the plate template's
    c.translate(-ox, -oy)  # grid mm from here on
    c.setLineWidth(0.2)
    c.setStrokeColorRGB(0.6, 0.6, 0.6)
    used = {tuple(lc.hole) for lc in fx.locators}
    r_hole = g.hole_diameter / 2
    i0, j0 = math.ceil(ox / g.pitch), math.ceil(oy / g.pitch)
    i1 = math.floor((ox + frame.size[0]) / g.pitch)
    j1 = math.floor((oy + frame.size[1]) / g.pitch)
    for i in range(i0, i1 + 1):  # the grid's holes, with crosses to lay on them
        for j in range(j0, j1 + 1):
            if (i, j) in used:
                continue
            x, y = i * g.pitch, j * g.pitch
            c.circle(x, y, r_hole, stroke=1, fill=0)
            c.line(x - r_hole - 1.5, y, x + r_hole + 1.5, y)
            c.line(x, y - r_hole - 1.5, x, y + r_hole + 1.5)
    c.setStrokeColorRGB(0.2, 0.2, 0.2)
    c.setLineWidth(0.25)
    for ring in rings:
        p = c.beginPath()
        p.moveTo(*ring[0])
        for x, y in ring[1:]:
            p.lineTo(float(x), float(y))
        p.close()
        c.drawPath(p, stroke=1, fill=0)
    c.setStrokeColorRGB(0.8, 0.0, 0.0)
    c.setFillColorRGB(0.8, 0.0, 0.0)
    c.setFont(fonts()[0], 2.5)
    for lc in fx.locators:  # the pins in use, each labelled with its hole
        x, y = lc.center
        c.circle(x, y, r_hole, stroke=1, fill=0)
        c.circle(x, y, g.pin_diameter / 2, stroke=1, fill=0)
        c.line(x - r_hole - 2, y, x + r_hole + 2, y)
        c.line(x, y - r_hole - 2, x, y + r_hole + 2)
        c.drawString(x + r_hole + 0.8, y + 0.8, f"{lc.id} ({lc.hole[0]}, {lc.hole[1]})")
    from ..grid.setup import clamp_outline

    body = clamp_outline(fx, g.pin_diameter / 2, g.clamp_envelope)
    c.setStrokeColorRGB(0.1, 0.3, 0.75)
    c.setFillColorRGB(0.1, 0.3, 0.75)
    p = c.beginPath()
    p.moveTo(*body[0])
    for q in body[1:]:
        p.lineTo(float(q[0]), float(q[1]))
    p.close()
    c.drawPath(p, stroke=1, fill=0)
    px, py = fx.clamp.point
    nx, ny = fx.clamp.normal
    c.line(px - 8 * nx, py - 8 * ny, px, py)  # the push, into the part
    c.drawString(px - 8 * nx + 1, py - 8 * ny + 1, f"clamp, set to {fx.clamp.set_force:.0f} N")
    c.restoreState()

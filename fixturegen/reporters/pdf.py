"""``PART.report.pdf``: a two-page fixture report a shop can build from.

Page 1: the part to a standard scale with a scale bar, links shaded and named,
hinges, holes, keep-outs (hatched red), pins to scale, normals and labels, and
the metrics box. Page 2: the locator table, links and hinges, and the
convergence plot. Every number is printed from the value ``result.json``
holds, so a text search for a coordinate finds it in both files.
"""

from __future__ import annotations

import functools
import hashlib
import math
from pathlib import Path

import numpy as np
from shapely.geometry import Point as ShapelyPoint
from shapely.geometry import box as shapely_box
from shapely.ops import polylabel

from ..atomic import atomic_path
from ..result import Result
from ..threads import parse_thread
from . import ReportContext
from ._buildable_page import buildable_page
from ._draw import (
    Scene,
    arrow,
    facts,
    hatch,
    leader,
    place_labels,
    scale_label,
    scene,
    standard_scale,
    ticks,
)
from ._fonts import fonts, fonts_for, pdf_escape, pdf_text
from ._labels import Space
from ._layout import CELL_CHARS, label, short, side_by_side
from ._plot import convergence_plot

__all__ = ["PdfReporter", "sheet_drawing", "footer_painter", "MM", "LINK_FILLS"]

MM = 72.0 / 25.4  # points per paper millimetre
#: Light fills, one per link in chain order (repeats after eight).
LINK_FILLS = ("#cfe2f3", "#d9ead3", "#fff2cc", "#f4cccc", "#d9d2e9", "#fce5cd", "#d0e0e3",
              "#ead1dc")
PIN, NORMAL, TOLERANCE, KEEPOUT = "#cc0000", "#1c4fb8", "#2e8b2e", "#d01010"


class PdfReporter:
    """The fixture report."""

    name = "pdf"
    suffix = ".report.pdf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        from reportlab.lib.pagesizes import A4, landscape
        from reportlab.platypus import PageBreak, SimpleDocTemplate

        page = landscape(A4)
        margin = 12 * MM
        source = _source_name(result, context)
        with fonts_for(*_texts(result, context)), atomic_path(out_path) as tmp:
            doc = SimpleDocTemplate(str(tmp), pagesize=page, leftMargin=margin,
                                    rightMargin=margin, topMargin=margin,
                                    bottomMargin=margin + 6 * MM,
                                    title=f"Fixture report: {source}", author="fixturegen",
                                    subject="force-closure fixture", creator="fixturegen")
            story = _first_page(result, context, doc.width, doc.height)
            story += [PageBreak()] + _second_page(result, context, doc.width, doc.height)
            if result.plate is not None and result.grid is None:  # grid: nothing drilled
                story += [PageBreak()] + plate_page(result, doc.width, doc.height)
            extra = buildable_page(result, doc.width)
            if extra:
                story += [PageBreak()] + extra
            if result.grid is not None:
                from .grid_sheet import grid_page

                story += [PageBreak()] + grid_page(result, doc.width, doc.height)
            paint = footer_painter(_footer_text(result, context))
            doc.build(story, onFirstPage=paint, onLaterPages=paint)


def _texts(result: Result, context: ReportContext) -> list[str]:
    """Every text of a report that a user or a drawing gave (for the font choice)."""
    import json

    plate = result.plate
    return [_source_name(result, context), json.dumps(result.to_json(), ensure_ascii=False),
            *(() if plate is None else (json.dumps(plate.to_json(), ensure_ascii=False),
                                        plate.options.material, plate.options.pin,
                                        plate.options.clamp_designation, plate.options.fit))]


def _source_name(result: Result, context: ReportContext) -> str:
    name = (Path(context.source_path).name if context.source_path is not None
            else result.part.source or result.part.name)
    if result.part.index is not None:  # one part of a sheet
        name += f", part {result.part.index}"
    return name


def _footer_text(result: Result, context: ReportContext) -> str:
    """Source, its SHA-256, config hash and version: ties the paper to the inputs."""
    digest = "no source drawing"
    if context.source_path is not None and Path(context.source_path).is_file():
        digest = hashlib.sha256(Path(context.source_path).read_bytes()).hexdigest()
    return (f"{_source_name(result, context)}   sha256 {digest}   config "
            f"{context.config_hash or '-'}   fixturegen {context.version or '-'}")


def footer_painter(text: str):
    """A platypus page callback drawing ``text`` and the page number at the foot."""

    def paint(canvas, doc) -> None:
        canvas.saveState()
        canvas.setFont(fonts()[0], 6.5)
        canvas.setFillColorRGB(0.3, 0.3, 0.3)
        y = doc.bottomMargin - 6 * MM
        canvas.drawString(doc.leftMargin, y, pdf_text(text))
        canvas.drawRightString(doc.leftMargin + doc.width, y, f"page {doc.page}")
        canvas.setStrokeColorRGB(0.6, 0.6, 0.6)
        canvas.setLineWidth(0.4)
        canvas.line(doc.leftMargin, y + 8, doc.leftMargin + doc.width, y + 8)
        canvas.restoreState()

    return paint


def _styles():
    """Paragraph styles in the document's fonts."""
    return _styles_in(fonts())


@functools.cache
def _styles_in(names: tuple[str, str, str]):
    """Paragraph styles, made once per process and font set (building reads them,
    never changes them)."""
    from reportlab.lib.styles import ParagraphStyle, getSampleStyleSheet

    base = getSampleStyleSheet()
    regular, bold, _ = names
    return {
        "title": ParagraphStyle("t", parent=base["Title"], fontSize=15, leading=18, fontName=bold,
                                alignment=0, spaceAfter=2),
        "h": ParagraphStyle("h", parent=base["Heading3"], fontSize=10.5, leading=13, fontName=bold,
                            spaceBefore=6, spaceAfter=3, keepWithNext=1),
        "cell": ParagraphStyle("c", parent=base["BodyText"], fontSize=8, leading=10,
                               fontName=regular),
        "key": ParagraphStyle("k", parent=base["BodyText"], fontSize=8, leading=10,
                              fontName=bold),
        "small": ParagraphStyle("s", parent=base["BodyText"], fontSize=7, leading=8.5,
                                fontName=regular,
                                textColor="#444444"),
    }


def _first_page(result: Result, context: ReportContext, width: float, height: float) -> list:
    """Title and the drawing to scale over the whole sheet, with its legend."""
    from reportlab.platypus import Paragraph

    st = _styles()
    title = Paragraph(pdf_escape(f"Fixture report: {_source_name(result, context)}"), st["title"])
    drawing, scale = sheet_drawing(scene(result), width, height - 22 * MM, pad=10 * MM)
    legend = Paragraph(
        f"Scale {scale_label(scale)} on A4, print at 100 %; lengths in mm. "
        f'<font color="{PIN}">Red circles</font>: locator pins to scale, tangent at the '
        f'contact; <font color="{NORMAL}">blue arrows</font>: contact normals into the part; '
        f'<font color="{TOLERANCE}">green</font>: tolerance stretch along the outline; '
        f'<font color="{KEEPOUT}">red hatch</font>: keep-out; crossed circles: hinges; '
        f"c: reference point. Coordinates and metrics: page 2.", st["small"])
    return [title, drawing, legend]


def _metrics(result: Result, context: ReportContext, width: float):
    """The metrics box: every fact of the result, from its JSON values."""
    from reportlab.platypus import Paragraph, Table, TableStyle

    st = _styles()
    rows = [[Paragraph(pdf_escape(f.label), st["key"]), Paragraph(pdf_escape(f.value), st["cell"])]
            for f in facts(result, context.version)]
    metrics = Table(rows, colWidths=[34 * MM, width - 34 * MM], hAlign="LEFT")
    metrics.setStyle(TableStyle([
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("BOX", (0, 0), (-1, -1), 0.6, "#555555"),
        ("LINEBELOW", (0, 0), (-1, -2), 0.25, "#bbbbbb"),
        ("BACKGROUND", (0, 0), (0, -1), "#f2f2f2"),
        ("TOPPADDING", (0, 0), (-1, -1), 1.5), ("BOTTOMPADDING", (0, 0), (-1, -1), 1.5),
    ]))
    return metrics


def _table(rows: list[list], widths: list[float], text_cols: tuple[int, ...] = (0,)):
    """A compact ruled table; numbers stay one token each (no wrapping)."""
    from reportlab.platypus import Table, TableStyle

    t = Table(rows, colWidths=widths, repeatRows=1, hAlign="LEFT")
    t.setStyle(TableStyle([
        ("FONT", (0, 0), (-1, 0), fonts()[1], 8),
        ("FONT", (0, 1), (-1, -1), fonts()[0], 8),
        ("BACKGROUND", (0, 0), (-1, 0), "#e6e6e6"),
        ("GRID", (0, 0), (-1, -1), 0.3, "#999999"),
        ("ALIGN", (0, 1), (-1, -1), "RIGHT"),
        *[("ALIGN", (c, 1), (c, -1), "LEFT") for c in text_cols],
        ("TOPPADDING", (0, 0), (-1, -1), 1.5), ("BOTTOMPADDING", (0, 0), (-1, -1), 2),
    ]))
    return t


def _second_page(result: Result, context: ReportContext, width: float, height: float
                 ) -> list:
    """Metrics and convergence plot, locator table, links and hinges."""
    from reportlab.platypus import Paragraph, Spacer

    st = _styles()
    doc = result.to_json()
    rows = [["id", "link", "x (mm)", "y (mm)", "normal (deg)", "pin centre (mm)",
             "pin dia. (mm)", "tolerance -/+ (mm)", "force (N)"]]
    for lc in doc["locators"]:
        x, y = lc["point"]
        nx, ny = lc["normal"]
        pc = lc.get("pin_center")
        tol = lc.get("tolerance_mm")
        rows.append([lc["id"], f"{lc['link']}", f"{x:.3f}", f"{y:.3f}",
                     f"{math.degrees(math.atan2(ny, nx)):.3f}",
                     f"({pc[0]:.3f}, {pc[1]:.3f})" if pc else "",
                     f"{lc['pin_diameter']:.3f}" if "pin_diameter" in lc else "",
                     f"-{tol[0]:.3f} / +{tol[1]:.3f}" if tol else "",
                     f"{lc['force']:.3f}" if "force" in lc else ""])
    widths = [m * MM for m in (12, 12, 33, 33, 24, 58, 16, 38, 28)]
    metrics_w = 125 * MM
    story: list = [
        *side_by_side([Paragraph("Metrics", st["h"]), _metrics(result, context, metrics_w)],
                       [Paragraph("Convergence", st["h"]),
                        convergence_plot(result.history, width - metrics_w - 8 * MM, 58 * MM)],
                       width, height),
        Paragraph("Locators", st["h"]), _table(rows, widths)]
    notes = ("Point: contact on the outline; normal: direction into the material; the pin "
             "centre sits one pin radius outside along the normal. Tolerance: how far the "
             "contact may move back (-) and forward (+, counter-clockwise round an outer "
             "outline) along the outline")
    if result.tolerance_alpha is not None:
        notes += f" while Q1 stays at least {result.tolerance_alpha} x the final Q1"
    notes += ". Force: locator force for the load of the load check (metrics)."
    story += [Paragraph(pdf_escape(notes), st["small"]), Spacer(1, 3 * MM)]
    long_names = [lk for lk in doc["links"] if len(lk["name"]) > CELL_CHARS]
    links = [["link", "name", "area (mm2)", "centroid (mm)", "holes"]]
    links += [[f"{lk['index']}", Paragraph(pdf_escape(short(lk["name"])), st["cell"]),
               f"{lk['area']:.3f}", f"({lk['centroid'][0]:.3f}, {lk['centroid'][1]:.3f})",
               f"{lk['holes']}"]
              for lk in doc["links"]]
    hinges = [["hinge", "links", "point (mm)"]]
    hinges += [[f"{h['index']}", f"{h['links'][0]} - {h['links'][1]}",
                f"({h['point'][0]:.3f}, {h['point'][1]:.3f})"] for h in doc["hinges"]]
    story += [Paragraph("Links and hinges", st["h"]),
              *side_by_side(_table(links, [m * MM for m in (12, 40, 28, 58, 14)], (0, 1)),
                             _table(hinges, [m * MM for m in (14, 16, 58)])
                             if doc["hinges"] else Spacer(1, 1), width, height)]
    story += [Paragraph(pdf_escape(f"link {lk['index']}: {lk['name']}"), st["small"])
              for lk in long_names]
    warns = doc.get("import", {}).get("warnings", [])
    if warns:  # what the import repaired or left out: the shop should know
        story += [Paragraph("Import warnings", st["h"])]
        story += [Paragraph(pdf_escape(f"- {w}"), st["small"]) for w in warns[:40]]
        if len(warns) > 40:
            story.append(Paragraph(pdf_escape(f"... and {len(warns) - 40} more "
                                          "(result.json)"), st["small"]))
    return story


def sheet_drawing(sc: Scene, width: float, height: float, *, pad: float = 0.0,
                  detail: bool = True):
    """The part and fixture as a reportlab Drawing of ``width x height`` points.

    With ``detail`` the drawing uses a standard scale (returned, paper mm per
    part mm) and adds normals, tolerances, labels, names and a scale bar;
    without it (a thumbnail) it just fits the box. ``pad`` keeps room for labels.
    """
    from reportlab.graphics.shapes import Drawing

    x0, y0, x1, y1 = sc.bounds
    room = ((width - 2 * pad) / MM, (height - 2 * pad) / MM)
    extent = (x1 - x0, y1 - y0)
    if detail:
        scale = standard_scale(extent, room)
    else:
        scale = min(room[0] / max(extent[0], 1e-9), room[1] / max(extent[1], 1e-9))
    k = scale * MM  # points per part mm
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2

    def to_pt(p) -> tuple[float, float]:
        return ((float(p[0]) - cx) * k + width / 2, (float(p[1]) - cy) * k + height / 2)

    d = Drawing(width, height)
    _Sheet(d, sc, k, to_pt, detail).draw(width, height, scale)
    return d, scale


class _Sheet:
    """Draws one scene into a reportlab Drawing through ``to_pt``."""

    def __init__(self, d, sc: Scene, k: float, to_pt, detail: bool) -> None:
        self.d, self.sc, self.k, self.to_pt, self.detail = d, sc, k, to_pt, detail

    def path(self, rings, **kw):
        from reportlab.graphics.shapes import Path

        p = Path(fillMode=0, **kw)  # even-odd: holes stay open
        for ring in rings:
            pts = [self.to_pt(q) for q in ring]
            p.moveTo(*pts[0])
            for q in pts[1:]:
                p.lineTo(*q)
            if len(ring) > 2 and kw.get("fillColor") is not None:
                p.closePath()
        self.d.add(p)

    def draw(self, width: float, height: float, scale: float) -> None:
        from reportlab.graphics.shapes import Circle, Line, Polygon, Rect
        from reportlab.lib import colors

        sc, d, to_pt = self.sc, self.d, self.to_pt
        thin = 0.6 if self.detail else 0.35
        if self.detail:
            d.add(Rect(0, 0, width, height, strokeColor=colors.HexColor("#888888"),
                       strokeWidth=0.5, fillColor=None))
        for lk in sc.links:
            fill = colors.HexColor(LINK_FILLS[(lk.index - 1) % len(LINK_FILLS)])
            self.path([lk.outer, *lk.holes], fillColor=fill, strokeColor=colors.black,
                      strokeWidth=thin)
        red = colors.HexColor(KEEPOUT)
        for ring in sc.keepouts:
            self.path([ring], fillColor=None, strokeColor=red, strokeWidth=thin)
            for seg in hatch(ring, 2.0 * MM / self.k):
                self.path([seg], fillColor=None, strokeColor=red, strokeWidth=0.4)
        r_mark = (1.6 if self.detail else 0.7) * MM
        for h in sc.hinges:
            x, y = to_pt(h)
            d.add(Circle(x, y, r_mark, strokeColor=colors.black, strokeWidth=0.6,
                         fillColor=colors.white))
            d.add(Line(x - r_mark, y, x + r_mark, y, strokeWidth=0.5))
            d.add(Line(x, y - r_mark, x, y + r_mark, strokeWidth=0.5))
        pin = colors.HexColor(PIN)
        pin_fill = colors.Color(0.8, 0.0, 0.0, alpha=0.18)
        for m in sc.locators:
            x, y = to_pt(m.pin_center)
            d.add(Circle(x, y, max(m.pin_radius * self.k, 0.8), strokeColor=pin,
                         strokeWidth=0.8 if self.detail else 0.5, fillColor=pin_fill))
        if not self.detail:
            return
        blue, green = colors.HexColor(NORMAL), colors.HexColor(TOLERANCE)
        for m in sc.locators:
            if m.tolerance is not None:
                self.path([m.tolerance], fillColor=None, strokeColor=green, strokeWidth=1.8)
                for t in ticks(m, 1.2 * MM / self.k):
                    self.path([t], fillColor=None, strokeColor=green, strokeWidth=0.8)
            shaft, head = arrow(m.point, m.normal, 7 * MM / self.k, 2 * MM / self.k)
            self.path([shaft], fillColor=None, strokeColor=blue, strokeWidth=0.8)
            d.add(Polygon([c for q in head for c in to_pt(q)], fillColor=blue,
                          strokeColor=blue, strokeWidth=0.3))
            px, py = to_pt(m.point)
            d.add(Circle(px, py, 0.9, fillColor=colors.black, strokeColor=None))
        self._reference_mark()
        self._link_names()
        self._labels(width, height)
        self._scale_bar(scale)

    def _reference_mark(self) -> None:
        """The reference point c of docs/mechanics.md, as a small cross."""
        from reportlab.graphics.shapes import Line, String

        x, y = self.to_pt(self.sc.reference)
        s = 2.2 * MM
        self.d.add(Line(x - s, y, x + s, y, strokeWidth=0.5))
        self.d.add(Line(x, y - s, x, y + s, strokeWidth=0.5))
        self.d.add(String(x + 1.2 * MM, y + 1.0 * MM, "c", fontSize=7))

    def _link_names(self) -> None:
        """Each link's name at its pole of inaccessibility (always inside)."""
        from reportlab.graphics.shapes import String

        for lk, poly in zip(self.sc.links, self.sc.polygons(), strict=True):
            p = polylabel(poly, tolerance=max(poly.length * 1e-3, 1e-6))
            x, y = self.to_pt((p.x, p.y))
            self.d.add(String(x, y - 3, pdf_text(label(lk.name)), fontSize=7, fontName=fonts()[2],
                              textAnchor="middle", fillColor="#333333"))

    def _labels(self, width: float, height: float) -> None:
        """``L1``.. placed clear of each other, the part and the pins."""
        from reportlab.graphics.shapes import Line, String
        from reportlab.pdfbase.pdfmetrics import stringWidth

        sc, k = self.sc, self.k
        font, size = fonts()[1], 8.5
        sizes = [((stringWidth(m.id, font, size) + 3) / k, (size + 2) / k)
                 for m in sc.locators]
        obstacles = sc.polygons() + [ShapelyPoint(m.pin_center).buffer(m.pin_radius)
                                     for m in sc.locators]
        # the drawing box in part mm, so labels are kept on the sheet
        lo = self._inverse(2, 2)
        hi = self._inverse(width - 2, height - 2)
        sheet = shapely_box(lo[0], lo[1], hi[0], hi[1])
        centres = place_labels([m.pin_center for m in sc.locators],
                               [-m.normal for m in sc.locators], sizes,
                               gap=max(m.pin_radius for m in sc.locators) + 0.8 * MM / k,
                               obstacles=obstacles, keep=sheet.contains)
        for m, c, sz in zip(sc.locators, centres, sizes, strict=True):
            a, b = leader(m.pin_center, m.pin_radius, c, sz)
            if np.linalg.norm(b - a) * k > 2.5:
                (ax, ay), (bx, by) = self.to_pt(a), self.to_pt(b)
                self.d.add(Line(ax, ay, bx, by, strokeWidth=0.4, strokeColor="#666666"))
            x, y = self.to_pt(c)
            self.d.add(String(x, y - size * 0.35, m.id, fontName=font, fontSize=size,
                              textAnchor="middle", fillColor="#000000"))

    def _inverse(self, x: float, y: float) -> tuple[float, float]:
        ox, oy = self.to_pt((0.0, 0.0))
        return ((x - ox) / self.k, (y - oy) / self.k)

    def _scale_bar(self, scale: float) -> None:
        """A bar of a round length in part mm, with the scale stated beside it."""
        from reportlab.graphics.shapes import Rect, String
        from reportlab.lib import colors

        target = 35.0 / scale  # about 35 paper mm
        exp = 10 ** math.floor(math.log10(target))
        length = max(m * exp for m in (1, 2, 5, 10) if m * exp <= target)
        x, y = 4 * MM, 4 * MM
        seg = length * self.k / 4
        for i in range(4):
            self.d.add(Rect(x + i * seg, y, seg, 1.6 * MM, strokeColor=colors.black,
                            strokeWidth=0.4,
                            fillColor=colors.black if i % 2 == 0 else colors.white))
        self.d.add(String(x, y + 2.4 * MM, "0", fontSize=7))
        self.d.add(String(x + 4 * seg, y + 2.4 * MM, f"{length:g} mm", fontSize=7,
                          textAnchor="middle"))
        self.d.add(String(x + 4 * seg + 6 * MM, y + 0.3 * MM, f"scale {scale_label(scale)}",
                          fontSize=8, fontName=fonts()[1]))


def plate_page(result: Result, width: float, height: float) -> list:
    """The plate to scale over the page width, then the hole table and the clamp
    beside the bill of materials."""
    from reportlab.platypus import Paragraph

    from ._plate_text import set_text
    from .plate import bom_rows, hole_rows

    plate = result.plate
    assert plate is not None
    st = _styles()
    drawing, scale = plate_sheet(result, width, 0.55 * height)
    cl = plate.clamp
    left: list = [Paragraph("Holes (mm; X from datum C, the left edge, Y from datum B, the "
                            "lower edge; position zones are diameters, datums A B C)", st["h"]),
                  _table([[Paragraph(pdf_escape(c.replace("\u2300", "\u00d8")), st["cell"])
                           for c in r] for r in hole_rows(plate)],
                         [width * m for m in (0.06, 0.1, 0.1, 0.4, 0.14, 0.2)], (0, 3, 4, 5))]
    if cl is not None:
        kind = "the worst-case unit load" if cl.worst_case else "the configured load"
        e = cl.entry
        what = f"{e.id} ({e.kind}, {e.force[0]:g} to {e.force[1]:g} N)" if e is not None \
            else "clamp"
        left += [Paragraph(pdf_escape(f"Clamp {what} at {cl.locator}"), st["h"]),
                 Paragraph(pdf_escape(f"{set_text(plate)[0].upper()}{set_text(plate)[1:]}. "
                                  + _preload_words(cl, kind)
                                  + f" Pushes along ({cl.direction[0]:.4f}, "
                                  f"{cl.direction[1]:.4f}) through ({cl.center[0]:.3f}, "
                                  f"{cl.center[1]:.3f})."), st["cell"]),
                 _table([["pin", f"reaction at the preload ({'N/N' if cl.worst_case else 'N'})"]]
                        + [[k, f"{v:.3f}" if v > 0 else "none (the pin that lifts first)"]
                           for k, v in cl.reactions], [20 * MM, 60 * MM])]
    else:
        left += [Paragraph("No clamp: every locator is a fixed pin.", st["cell"])]
    right: list = [Paragraph("Bill of materials", st["h"]),
                   _table([[Paragraph(pdf_escape(short(c)), st["cell"]) for c in r]
                           for r in bom_rows(plate)],
                          [width * m for m in (0.07, 0.07, 0.12, 0.74)],
                          (0, 1, 2, 3))]
    right += [Paragraph(pdf_escape(f"{r[0]} {r[2]}: {r[3]}"), st["small"])
              for r in bom_rows(plate)[1:] if len(r[3]) > CELL_CHARS]
    for w in plate.warnings:
        right.append(Paragraph(pdf_escape(f"Warning: {w}"), st["small"]))
    W, H = plate.size
    title = Paragraph(pdf_escape(f"Fixture plate: {W:g} x {H:g} x {plate.thickness:g} mm"),
                      st["title"])
    legend = Paragraph(
        f"Scale {scale_label(scale)}, lengths in mm, datum at the lower-left corner. "
        f'<font color="{PIN}">Red</font>: reamed pin holes {pdf_escape(plate.options.fit)}; '
        f'<font color="{NORMAL}">blue</font>: clamp body, pressure pad and tapped mounting '
        "holes; grey: the part and the counterbored corner holes. Position zone: the "
        "DIAMETER of the circle the hole centre must lie in (ISO 1101). The 1:1 template "
        "(PART.template.pdf) checks the pins on paper.", st["small"])
    return [title, drawing, legend, *left, *right]  # stacked: long tables split by page


def _preload_words(cl, kind: str) -> str:
    """The preload in words; a configured load that needs none is said so, not "0 N"."""
    if cl.preload <= 0:
        return ("The configured load needs no preload: it presses the part onto the pins "
                f"by itself; worst case {cl.preload_per_newton:.3f} N/N of disturbance.")
    unit = "N/N" if cl.worst_case else "N"
    return (f"Preload {cl.preload:.3f} {unit}: the least clamp force that keeps every pin "
            f"pressing under {kind}; worst case {cl.preload_per_newton:.3f} N/N of "
            "disturbance.")


def plate_sheet(result: Result, width: float, height: float):
    """The plate to a standard scale as a reportlab Drawing (and the scale)."""
    from reportlab.graphics.shapes import Circle, Drawing, Line, Path, Polygon, Rect, String
    from reportlab.lib import colors

    plate = result.plate
    assert plate is not None
    W, H = plate.size
    pad = 12 * MM
    scale = standard_scale((W, H), ((width - 2 * pad) / MM, (height - 2 * pad) / MM))
    k = scale * MM
    height = H * k + 2 * pad  # no empty band above a wide plate

    def pt(q) -> tuple[float, float]:
        return (pad + float(q[0]) * k, pad + float(q[1]) * k)

    d = Drawing(width, height)
    d.add(Rect(pad, pad, W * k, H * k, strokeColor=colors.black, strokeWidth=0.9,
               fillColor=colors.HexColor("#f4f4f4")))
    grey = colors.HexColor("#777777")
    for lk in result.part.links:
        for loop in lk.loops:
            ring = plate.to_plate(loop.flatten(max(lk.flatten_tol, 0.05 / max(scale, 1e-9))))
            path = Path(strokeColor=grey, strokeWidth=0.5, fillColor=None)
            path.moveTo(*pt(ring[0]))
            for q in ring[1:]:
                path.lineTo(*pt(q))
            path.closePath()
            d.add(path)
    red, blue = colors.HexColor(PIN), colors.HexColor(NORMAL)
    from reportlab.pdfbase.pdfmetrics import stringWidth

    space = Space()  # the hole ids go where no other id and no hole is
    for h in plate.holes:
        x, y = pt(h.center)
        space.take_circle((x, y), h.diameter / 2 * k + 2.5)
    for h in plate.holes:
        x, y = pt(h.center)
        d.add(Circle(x, y, max(h.diameter / 2 * k, 1.0), strokeColor=red, strokeWidth=0.8,
                     fillColor=colors.white))
        arm = h.diameter / 2 * k + 2.5
        d.add(Line(x - arm, y, x + arm, y, strokeColor=red, strokeWidth=0.3))
        d.add(Line(x, y - arm, x, y + arm, strokeColor=red, strokeWidth=0.3))
        size = (stringWidth(h.id, fonts()[1], 7.5) + 1.0, 7.5)
        got = space.place((x, y), arm + 0.5, size, shapely_box(0, 0, width, height), rings=6,
                          step=4.0, leader=False)
        (lx, ly) = got[0] if got is not None else (x + arm, y + 2)
        space.take(shapely_box(lx, ly, lx + size[0], ly + size[1]))
        d.add(String(lx + 0.5, ly + 1.5, h.id, fontSize=7.5, fontName=fonts()[1],
                     fillColor=red))
    if plate.clamp is not None:
        cl = plate.clamp
        d.add(Polygon([c for q in cl.envelope for c in pt(q)], strokeColor=blue,
                      strokeWidth=0.8, fillColor=colors.Color(0.1, 0.3, 0.75, alpha=0.12)))
        major = parse_thread(cl.thread).diameter
        for q in cl.mounting_holes:
            x, y = pt(q)
            d.add(Circle(x, y, max(major / 2 * k, 1.0), strokeColor=blue, strokeWidth=0.5,
                         fillColor=None))
        pad_r = cl.entry.pad_diameter / 2
        x, y = pt(cl.pad_center)
        d.add(Circle(x, y, max(pad_r * k, 1.0), strokeColor=blue, strokeWidth=0.5,
                     strokeDashArray=[2, 1.5], fillColor=None))
    for q in plate.fastening:  # counterbored corner holes
        x, y = pt(q)
        for r in (4.5, 7.5):
            d.add(Circle(x, y, max(r * k, 1.0), strokeColor=grey, strokeWidth=0.5,
                         fillColor=None))
    if plate.clamp is not None:
        cl = plate.clamp
        shaft, head = arrow(np.asarray(cl.center) - 12 * MM / k * np.asarray(cl.direction),
                            np.asarray(cl.direction), 10 * MM / k, 2.2 * MM / k)
        (ax, ay), (bx, by) = pt(shaft[0]), pt(shaft[1])
        d.add(Line(ax, ay, bx, by, strokeColor=blue, strokeWidth=1.0))
        d.add(Polygon([c for q in head for c in pt(q)], fillColor=blue, strokeColor=blue))
        mid = pt(np.mean(np.asarray(cl.envelope), axis=0))
        d.add(String(mid[0], mid[1] - 3, f"clamp {cl.locator}", fontSize=7,
                     textAnchor="middle", fillColor=blue))
    # datum mark and plate size
    d.add(Line(pad - 6, pad, pad + 10, pad, strokeWidth=0.8))
    d.add(Line(pad, pad - 6, pad, pad + 10, strokeWidth=0.8))
    d.add(String(pad - 2, pad - 9, "datum (0, 0)", fontSize=7, textAnchor="end"))
    d.add(String(pad + W * k / 2, pad + H * k + 4, f"{W:g} mm", fontSize=7.5,
                 textAnchor="middle"))
    d.add(String(pad + W * k + 4, pad + H * k / 2, f"{H:g} mm", fontSize=7.5))
    return d, scale

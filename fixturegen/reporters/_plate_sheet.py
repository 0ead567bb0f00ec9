"""The drawing side of ``PART.plate.dxf``: dimension style and header,
dimensions from the datums, datum feature symbols, labels with feature
control frames, the hole table, notes, bill of materials and the ISO 7200
title block. Everything written is also taken in a :class:`~._labels.Space`,
so later texts go where nothing is.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import box

from ..plate_model import Plate
from ..result import Result
from . import ReportContext
from ._labels import Space, text_box, text_width

__all__ = ["Sheet", "draw_tables"]

_PITCH = 1.8  # line pitch, in text heights (a text's box spans 1.7)


class Sheet:
    """One plate drawing being written: its modelspace, text sizes, taken space."""

    def __init__(self, doc, plate: Plate) -> None:
        self.doc, self.plate, self.msp = doc, plate, doc.modelspace()
        W, H = plate.size
        k = max(1.0, max(W, H) / 300.0)  # large plates are plotted smaller: bigger text
        self.label_h = round(2.5 * k, 2)
        self.dim_h = round(2.5 * k, 2)
        self.head_h = round(3.5 * k, 2)
        self.space = Space()
        self.low = 0.0  # lowest y written below the plate so far
        self.right = W  # largest x written right of the plate so far
        self._style()

    # ------------------------------------------------------------ primitives
    def _style(self) -> None:
        """The dimension style PLATE, and the header pointing at it with its values,
        so programs that recompute dimension text (LibreCAD) show the table's numbers."""
        h = self.dim_h
        values = {"dimtxt": h, "dimasz": 0.8 * h, "dimdec": 3, "dimexe": 0.6 * h,
                  "dimexo": 0.4 * h, "dimgap": 0.3 * h, "dimtad": 1, "dimzin": 0,
                  "dimlfac": 1.0, "dimscale": 1.0, "dimdsep": 46, "dimtih": 0, "dimtoh": 0}
        style = self.doc.dimstyles.duplicate_entry("EZDXF", "PLATE")
        for key, value in values.items():
            style.dxf.set(key, value)
        hd = self.doc.header
        hd["$INSUNITS"] = 4
        hd["$MEASUREMENT"] = 1
        hd["$DIMSTYLE"] = "PLATE"
        for key, value in values.items():
            hd[f"${key.upper()}"] = value

    def text(self, s: str, at, h: float, align: str = "LEFT", rotation: float = 0.0,
             take: bool = True) -> None:
        from ezdxf.enums import TextEntityAlignment

        t = self.msp.add_text(s, height=h, rotation=rotation, dxfattribs={"layer": "PLATE-TEXT"})
        t.set_placement((float(at[0]), float(at[1])), align=TextEntityAlignment[align])
        if take:
            self.space.take(text_box(s, float(at[0]), float(at[1]), h, align))

    def line(self, a, b, layer: str = "PLATE-TEXT", take: bool = True) -> None:
        self.msp.add_line(tuple(map(float, a)), tuple(map(float, b)), dxfattribs={"layer": layer})
        if take:
            self.space.take_line(a, b)

    def rect(self, x0: float, y0: float, x1: float, y1: float) -> None:
        self.msp.add_lwpolyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], close=True,
                                dxfattribs={"layer": "PLATE-TEXT"})

    # ------------------------------------------------------------ labels
    def label(self, centre, clearance: float, lines: list[str], region, frame: str | None = None,
              force: bool = False, leader: bool = True):
        """A block of text lines (and a position frame ``⌖ ⌀frame A B C``) placed free
        near ``centre``, with a leader when it had to move away; None when no room."""
        h = self.label_h
        air = 0.2 * h
        widths = [text_width(s, h) for s in lines]
        fh = 1.9 * h
        fw = self._frame_width(frame) if frame is not None else 0.0
        w = max(max(widths, default=0.0), fw) + 2 * air
        bh = len(lines) * _PITCH * h + (fh + 0.4 * h if frame is not None else 0.0)
        got = self.space.place(centre, clearance, (w, bh), region, leader=leader)
        if got is None and force:
            W, H = self.plate.size
            # left of the plate or above it: the tables go right of it and below
            got = self.space.place(centre, clearance, (w, bh),
                                   box(-0.5 * W - 50, 0.0, W, 1.5 * H + 50), rings=60,
                                   leader=leader)
        if got is None:
            return None
        (x0, y0), leader = got
        self.space.take(box(x0, y0, x0 + w, y0 + bh))
        y = y0 + bh - 1.2 * h - air
        for s in lines:
            self.text(s, (x0 + air, y), h, take=False)
            y -= _PITCH * h
        if frame is not None:
            self._frame(x0 + air, y0 + 0.2 * h, frame)
        if leader:
            cx, cy = float(centre[0]), float(centre[1])
            tx, ty = min(max(cx, x0), x0 + w), min(max(cy, y0), y0 + bh)
            d = math.hypot(tx - cx, ty - cy) or 1.0
            start = (cx + (tx - cx) / d * (clearance - 1.5), cy + (ty - cy) / d * (clearance - 1.5))
            self.line(start, (tx, ty))
        return x0, y0

    def _frame_width(self, zone: str) -> float:
        h = self.label_h
        fh = 1.9 * h
        return fh + text_width(f"\u2300{zone}", h) + 1.0 * h + 3 * fh

    def _frame(self, x: float, y: float, zone: str) -> None:
        """ISO 1101 feature control frame: position symbol (drawn: circle and cross),
        the zone diameter, datums A, B, C."""
        h = self.label_h
        fh = 1.9 * h
        zw = text_width(f"\u2300{zone}", h) + 1.0 * h
        cells = [fh, zw, fh, fh, fh]
        x1 = x + sum(cells)
        self.rect(x, y, x1, y + fh)
        cx = x
        for wcell in cells[:-1]:
            cx += wcell
            self.msp.add_line((cx, y), (cx, y + fh), dxfattribs={"layer": "PLATE-TEXT"})
        sx, sy = x + fh / 2, y + fh / 2
        self.msp.add_circle((sx, sy), 0.28 * fh, dxfattribs={"layer": "PLATE-TEXT"})
        for dx, dy in ((1, 0), (0, 1)):
            self.msp.add_line((sx - dx * 0.42 * fh, sy - dy * 0.42 * fh),
                              (sx + dx * 0.42 * fh, sy + dy * 0.42 * fh),
                              dxfattribs={"layer": "PLATE-TEXT"})
        mid = y + fh / 2
        self.text(f"\u2300{zone}", (x + fh + zw / 2, mid), h, "MIDDLE_CENTER", take=False)
        for i, letter in enumerate("ABC"):
            self.text(letter, (x + fh + zw + (i + 0.5) * fh, mid), h, "MIDDLE_CENTER",
                      take=False)

    # ------------------------------------------------------------ dimensions
    def dimensions(self) -> None:
        """Baseline dimensions of the pin holes from datum C (x, stacked above the
        plate) and datum B (y, stacked right of it), then the plate size outside."""
        plate = self.plate
        W, H = plate.size
        pitch = 3.0 * self.dim_h
        xs = sorted({round(h.center[0], 3) for h in plate.holes})
        ys = sorted({round(h.center[1], 3) for h in plate.holes})
        for i, x in enumerate(xs):
            hole = next(h for h in plate.holes if round(h.center[0], 3) == x)
            self._dim((0.0, H + pitch * (i + 1)), (0.0, 0.0), hole.center, 0)
        for i, y in enumerate(ys):
            hole = next(h for h in plate.holes if round(h.center[1], 3) == y)
            self._dim((W + pitch * (i + 1), 0.0), (0.0, 0.0), hole.center, 90)
        self._dim((0.0, H + pitch * (len(xs) + 1.3)), (0.0, H), (W, H), 0)
        self._dim((W + pitch * (len(ys) + 1.3), 0.0), (W, 0.0), (W, H), 90)
        self.right = W + pitch * (len(ys) + 2.3)

    def _dim(self, base, p1, p2, angle: float) -> None:
        dim = self.msp.add_linear_dim(base=base, p1=p1, p2=tuple(map(float, p2)), angle=angle,
                                      dimstyle="PLATE", dxfattribs={"layer": "PLATE-DIM"})
        dim.render()
        for e in dim.dimension.virtual_entities():
            if e.dxftype() == "LINE":
                self.space.take_line(e.dxf.start.vec2, e.dxf.end.vec2, 0.3)
            elif e.dxftype() == "MTEXT":  # the measurement, centred on its point
                h = float(e.dxf.char_height)
                w = text_width(e.plain_text(), h)
                p = e.dxf.insert
                rot = angle % 180 == 90
                hw, hh = (0.7 * h, w / 2) if rot else (w / 2, 0.7 * h)
                self.space.take(box(p.x - hw - 0.5, p.y - hh - 0.5, p.x + hw + 0.5,
                                    p.y + hh + 0.5))
            elif e.dxftype() != "POINT":  # arrow heads
                self.space.take_circle(_first_point(e), 0.9 * self.dim_h)

    # ------------------------------------------------------------ datums
    def datums(self) -> None:
        """Datum feature symbols: B on the lower edge, C on the left edge, A on the
        locating face (a leader ending in a dot on it)."""
        W, H = self.plate.size
        a = 2.2 * self.label_h
        self._datum("B", (W / 2, 0.0), (0.0, -1.0), a)
        self._datum("C", (0.0, H / 2), (-1.0, 0.0), a)
        self.low = -(2.2 * a + a)
        region = box(0.5, 0.5, W - 0.5, H - 0.5)
        got = self.space.place((0.2 * W, H - 2 * a), a, (a, 3.0 * a), region, rings=40,
                               step=a, leader=False)
        if got is None:
            got = ((-4 * a, H + a), False)  # outside, top left: the face is still pointed at
        (x0, y0), _ = got
        self.space.take(box(x0, y0, x0 + a, y0 + 3.0 * a))
        cx = x0 + a / 2
        self._box_letter("A", x0, y0 + 2.0 * a, a)
        t = 0.45 * a
        self.msp.add_solid([(cx - t, y0 + 1.2 * a), (cx + t, y0 + 1.2 * a), (cx, y0 + 2.0 * a)],
                           dxfattribs={"layer": "PLATE-TEXT"})
        self.msp.add_line((cx, y0 + 1.2 * a), (cx, y0 + 0.2 * a),
                          dxfattribs={"layer": "PLATE-TEXT"})
        self.msp.add_circle((cx, y0 + 0.2 * a), 0.15 * a, dxfattribs={"layer": "PLATE-TEXT"})

    def _box_letter(self, letter: str, x0: float, y0: float, a: float) -> None:
        self.rect(x0, y0, x0 + a, y0 + a)
        self.text(letter, (x0 + a / 2, y0 + a / 2), self.label_h, "MIDDLE_CENTER", take=False)

    def _datum(self, letter: str, at, out, a: float) -> None:
        """Filled triangle on the edge at ``at``, a line ``out``wards, the lettered frame."""
        p = np.asarray(at, float)
        u = np.asarray(out, float)
        v = np.array([-u[1], u[0]])
        t = 0.45 * a
        self.msp.add_solid([tuple(p + v * t), tuple(p - v * t), tuple(p + u * 0.8 * a)],
                           dxfattribs={"layer": "PLATE-TEXT"})
        end = p + u * 1.6 * a
        self.msp.add_line(tuple(p + u * 0.8 * a), tuple(end), dxfattribs={"layer": "PLATE-TEXT"})
        c = end + u * a / 2
        self._box_letter(letter, c[0] - a / 2, c[1] - a / 2, a)
        lo = np.minimum(p - v * t, c - a / 2)
        hi = np.maximum(p + v * t, c + a / 2)
        self.space.take(box(lo[0], lo[1], hi[0], hi[1]))


def _first_point(e) -> tuple[float, float]:
    for key in ("insert", "start", "center", "vtx0"):
        q = e.dxf.get(key) if e.dxf.is_supported(key) else None
        if q is not None:
            return (float(q.x), float(q.y))
    return (0.0, 0.0)


def _table(sheet: Sheet, rows: list[list[str]], x0: float, y_top: float, h: float,
           max_width: float | None = None) -> float:
    """A ruled table, header first, columns as wide as their text; returns its bottom."""
    pad = 0.6 * h
    widths = [max(text_width(r[i], h) for r in rows) + 2 * pad for i in range(len(rows[0]))]
    rh = 2.0 * h
    y = y_top
    total = sum(widths)
    for n, row in enumerate(rows):
        sheet.rect(x0, y - rh, x0 + total, y)
        x = x0
        for cell, w in zip(row, widths, strict=True):
            sheet.text(cell, (x + pad, y - rh + 0.55 * h), h)
            x += w
            if x < x0 + total - 1e-9:
                sheet.msp.add_line((x, y - rh), (x, y), dxfattribs={"layer": "PLATE-TEXT"})
        y -= rh
        if n == 0:
            sheet.msp.add_line((x0, y + 0.05), (x0 + total, y + 0.05),
                               dxfattribs={"layer": "PLATE-TEXT"})
    return y


def draw_tables(sheet: Sheet, result: Result, plate: Plate, context: ReportContext,
                holes: list[list[str]]) -> None:
    """Hole table right of the plate; notes, bill of materials, warnings and the
    title block below it."""
    from ._plate_text import bom_rows, general_notes

    W, H = plate.size
    h = sheet.label_h
    x0 = sheet.right + 3 * h
    sheet.text("HOLE TABLE (mm; X from datum C, Y from datum B, on face A)", (x0, H + h),
               sheet.head_h * 0.8)
    _table(sheet, holes, x0, H, h)
    y = sheet.low - 3 * h
    sheet.text("NOTES", (0.0, y), sheet.head_h)
    for note in general_notes(plate):
        y -= _PITCH * h
        sheet.text(note, (0.0, y), h)
    y -= 3 * h
    sheet.text("BILL OF MATERIALS", (0.0, y), sheet.head_h)
    y = _table(sheet, bom_rows(plate), 0.0, y - h, h)
    for warning in plate.warnings:
        y -= _PITCH * h
        sheet.text(f"WARNING: {warning}", (0.0, y), h)
    _title_block(sheet, result, plate, context, y - 3 * h)


def _title_block(sheet: Sheet, result: Result, plate: Plate, context: ReportContext,
                 y_top: float) -> None:
    """ISO 7200 title block: 190 mm wide (scaled with the text), cells with a small
    field name over the value, the first-angle projection symbol."""
    from ._plate_text import title_fields

    f = dict(title_fields(result, plate, context.version))
    h = sheet.label_h
    k = h / 2.5
    col = 63.0 * k
    rh = 9.0 * k
    rows: list[list[tuple[str, int]]] = [
        [("Title", 3)], [("Drawing number", 1), ("Revision", 1), ("Sheet", 1)],
        [("Scale", 1), ("Units", 1), ("Projection", 1)],
        [("Material", 2), ("Finished size", 1)], [("Stock", 2), ("Document type", 1)],
        [("Drawn by", 1), ("Checked", 1), ("Date", 1)], [("Created by", 3)]]
    y = y_top
    for row in rows:
        x = 0.0
        for name, span in row:
            w = col * span
            sheet.rect(x, y - rh, x + w, y)
            sheet.text(name.upper(), (x + 0.8 * k, y - 2.6 * k), 0.7 * h)
            value = f[name]
            vh = h if text_width(value, h) <= w - 2 * k else h * (w - 2 * k) / text_width(value, h)
            sheet.text(value, (x + 0.8 * k, y - rh + 1.5 * k), max(vh, 1.0))
            if name == "Projection":
                _projection_symbol(sheet, x + w - 8 * k, y - rh + 1.0 * k, k)
            x += w
        y -= rh


def _projection_symbol(sheet: Sheet, x: float, y: float, k: float) -> None:
    """First-angle projection symbol (ISO 128-30): the cone's end view right of its side."""
    s = 3.0 * k
    msp = sheet.msp
    at = {"layer": "PLATE-TEXT"}
    # side view: a truncated cone, large end at the right... end view at the right
    msp.add_lwpolyline([(x - 6 * k, y + 0.5 * s), (x - 1 * k, y), (x - 1 * k, y + 2 * s),
                        (x - 6 * k, y + 1.5 * s)], close=True, dxfattribs=at)
    msp.add_circle((x + 3 * k, y + s), s, dxfattribs=at)
    msp.add_circle((x + 3 * k, y + s), 0.5 * s, dxfattribs=at)

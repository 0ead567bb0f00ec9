"""The grid setup sheet of ``PART.report.pdf`` (with ``fixture: grid``).

The grid to a standard scale with the holes in use marked by their (i, j)
labels, the posed part, the clamp and its push, and for each joint the two
marks whose distance sets it; then the pin table, the joint settings and the
clamp. The numbers are those of ``result.json["grid"]``: mm to 3 decimals,
angles in degrees to 3 decimals, Q1 to 4 significant digits.
"""

from __future__ import annotations

import numpy as np

from ..grid.setup import clamp_outline, joint_settings, posed_rings
from ..result import Result
from ._draw import arrow, scale_label, standard_scale
from ._fonts import pdf_escape

__all__ = ["grid_page"]

MM = 72.0 / 25.4
PIN, CLAMP, MARK = "#cc0000", "#1c4fb8", "#8e24aa"
FILLS = ("#cfe2f3", "#d9ead3", "#fff2cc", "#f4cccc", "#d9d2e9", "#fce5cd", "#d0e0e3", "#ead1dc")


def grid_page(result: Result, width: float, height: float) -> list:
    """The setup sheet as reportlab flowables (a note with the reason when the
    search found no grid fixture)."""
    from reportlab.platypus import Paragraph

    from ._layout import side_by_side
    from .pdf import _styles, _table

    g = result.grid
    assert g is not None
    st = _styles()
    title = Paragraph(pdf_escape(f"Grid setup: {g.pitch:g} mm grid, holes {g.hole_diameter:g} mm, "
                             f"pins {g.pin_diameter:g} mm"), st["title"])
    if g.best is None:
        return [title, Paragraph(pdf_escape(f"No grid fixture: {g.reason}"), st["cell"])]
    fx = g.best
    drawing, scale = _sheet(result, 0.52 * width, height - 20 * MM)
    legend = Paragraph(
        f"Scale {scale_label(scale)}, lengths in mm, hole (i, j) at (i·{g.pitch:g}, "
        f"j·{g.pitch:g}). <font color=\"{PIN}\">Red</font>: pins in their holes; "
        f"<font color=\"{CLAMP}\">blue</font>: the sliding clamp and its push; "
        f"<font color=\"{MARK}\">violet</font>: the marks that set each joint. Grid Q1 "
        f"{fx.q1:.4g} (the free-pin optimum {result.quality_final:.4g}). PART.grid.dxf is "
        "this setup at 1:1.", st["small"])
    pins = [["pin", "link", "hole (i, j)", "centre x", "centre y"]]
    pins += [[lc.id, f"{lc.link}", f"({lc.hole[0]}, {lc.hole[1]})", f"{lc.center[0]:.3f}",
              f"{lc.center[1]:.3f}"] for lc in fx.locators]
    right: list = [legend, Paragraph("Pins", st["h"]),
                   _table(pins, [m * MM for m in (12, 12, 22, 22, 22)], (0, 2))]
    joints = [["joint", "change (deg)", "mark A", "mark B", "set A-B (mm)", "drawn (mm)"]]
    joints += [[f"J{js.index}", f"{js.angle_deg:+.3f}", f"({js.a[0]:.3f}, {js.a[1]:.3f})",
                f"({js.b[0]:.3f}, {js.b[1]:.3f})", f"{js.distance:.3f}", f"{js.drawn:.3f}"]
               for js in joint_settings(result.part, fx)]
    cl = fx.clamp
    if len(joints) > 1:
        right += [Paragraph("Joints: open or close until marks A and B are the set distance "
                            "apart (A: the outline corner of the lower link farthest from the "
                            "hinge, B: that of the upper link)", st["h"]),
                  _table(joints, [m * MM for m in (9, 21, 28, 28, 21, 18)], (0, 2, 3))]
    right += [Paragraph("Clamp", st["h"]),
              Paragraph(pdf_escape(f"{g.clamp_envelope[0]:g} x {g.clamp_envelope[1]:g} mm body on "
                               f"link {cl.link}, pad at ({cl.point[0]:.3f}, {cl.point[1]:.3f}), "
                               f"pushing along ({cl.normal[0]:.4f}, {cl.normal[1]:.4f}); "
                               f"{grid_set_text(result)}."),
                        st["cell"])]
    return [title, *side_by_side([drawing], right, width, height)]


def grid_set_text(result: Result) -> str:
    """``set the clamp to X N`` with the rule that gave X (the plate's rule)."""
    from ..grid.clamp import ClampRule
    from ._plate_text import force_text

    g = result.grid
    assert g is not None and g.best is not None
    cl, rule = g.best.clamp, ClampRule.of(result)
    per_n = "" if cl.preload_per_newton is None else f"{cl.preload_per_newton:.3g} N/N x "
    load = "" if rule.load is None else ", and safety x the preload of solver.load"
    return (f"set the clamp to {force_text(cl.set_force)} ({per_n}{rule.disturbance:g} N "
            f"disturbance x safety {rule.safety:g}, at least {rule.seating:g} N{load})")


def _sheet(result: Result, width: float, height: float):
    """The grid, the posed part, pins, clamp and joint marks to a standard scale."""
    from reportlab.graphics.shapes import Circle, Drawing, Line, Polygon, String
    from reportlab.lib import colors

    g = result.grid
    assert g is not None and g.best is not None
    fx, p = g.best, g.pitch
    rings = posed_rings(result.part, fx)
    body = clamp_outline(fx, g.pin_diameter / 2, g.clamp_envelope)
    pts = np.vstack([r for _, r in rings] + [body])
    lo = np.floor(pts.min(0) / p) * p - p / 2
    hi = np.ceil(pts.max(0) / p) * p + p / 2
    pad = 8 * MM
    scale = standard_scale(tuple(hi - lo), ((width - 2 * pad) / MM, (height - 2 * pad) / MM))
    k = scale * MM
    height = float((hi - lo)[1] * k + 2 * pad)

    def pt(q) -> tuple[float, float]:
        return (pad + float(q[0] - lo[0]) * k, pad + float(q[1] - lo[1]) * k)

    d = Drawing(width, height)
    used = {lc.hole for lc in fx.locators}
    for i in range(int(round((lo[0] + p / 2) / p)), int(round((hi[0] - p / 2) / p)) + 1):
        for j in range(int(round((lo[1] + p / 2) / p)), int(round((hi[1] - p / 2) / p)) + 1):
            if (i, j) not in used:
                x, y = pt((i * p, j * p))
                d.add(Circle(x, y, g.hole_diameter / 2 * k, strokeColor=colors.HexColor("#bbbbbb"),
                             strokeWidth=0.4, fillColor=None))
    for li, ring in rings:
        d.add(Polygon([c for q in ring for c in pt(q)], strokeColor=colors.black,
                      strokeWidth=0.6, fillColor=colors.HexColor(FILLS[li % len(FILLS)])
                      if not _is_hole(ring) else colors.white))
    red, blue, violet = colors.HexColor(PIN), colors.HexColor(CLAMP), colors.HexColor(MARK)
    for lc in fx.locators:
        x, y = pt(lc.center)
        d.add(Circle(x, y, g.pin_diameter / 2 * k, strokeColor=red, strokeWidth=0.9,
                     fillColor=colors.Color(0.8, 0, 0, alpha=0.25)))
        d.add(String(x + g.pin_diameter / 2 * k + 2, y - g.pin_diameter / 2 * k - 7,
                     f"{lc.id} ({lc.hole[0]}, {lc.hole[1]})", fontSize=7,
                     fontName="Helvetica-Bold", fillColor=red))
    d.add(Polygon([c for q in body for c in pt(q)], strokeColor=blue, strokeWidth=0.8,
                  fillColor=colors.Color(0.1, 0.3, 0.75, alpha=0.15)))
    n = np.asarray(fx.clamp.normal)
    shaft, head = arrow(np.asarray(fx.clamp.point) - 14 * MM / k * n, n, 12 * MM / k,
                        2.2 * MM / k)
    (ax, ay), (bx, by) = pt(shaft[0]), pt(shaft[1])
    d.add(Line(ax, ay, bx, by, strokeColor=blue, strokeWidth=1.0))
    d.add(Polygon([c for q in head for c in pt(q)], fillColor=blue, strokeColor=blue))
    for js in joint_settings(result.part, fx):
        (ax, ay), (bx, by) = pt(js.a), pt(js.b)
        d.add(Line(ax, ay, bx, by, strokeColor=violet, strokeWidth=0.6, strokeDashArray=[3, 2]))
        for x, y, name in ((ax, ay, "A"), (bx, by, "B")):
            d.add(Circle(x, y, 1.6, fillColor=violet, strokeColor=violet))
            d.add(String(x + 3, y + 3, f"{name}{js.index}", fontSize=6.5, fillColor=violet))
        d.add(String((ax + bx) / 2 + 3, (ay + by) / 2, f"J{js.index}: {js.distance:.3f} mm",
                     fontSize=7, fillColor=violet))
    return d, scale


def _is_hole(ring: np.ndarray) -> bool:
    """Holes run clockwise (negative area)."""
    x, y = ring[:, 0], ring[:, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) < 0

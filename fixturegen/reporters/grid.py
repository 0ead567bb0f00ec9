"""``PART.grid.dxf``: the grid fixture at 1:1, to lay on the grid plate.

Grid coordinates in millimetres, hole (0, 0) at the origin, ``$INSUNITS`` = 4.
Layers: ``GRID-HOLES`` (every hole of the plate window), ``GRID-PINS`` (the
pins in use, their diameter), ``GRID-PART`` (the posed outlines),
``GRID-CLAMP`` (the clamp body and its push direction), ``GRID-MARKS`` (the
joint-setting marks and the distance between them) and ``GRID-TEXT`` (hole
labels (i, j), joint angles, title). Written with ``fixture: grid`` only.
Texts give mm to 3 decimals and angles in degrees to 3 decimals.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..grid.setup import clamp_outline, joint_settings, posed_rings
from ..result import Result
from . import ReportContext
from ._dxfsave import new_drawing, save_deterministic
from ._plate_text import force_text

__all__ = ["GridReporter", "LAYERS"]

LAYERS = {"GRID-HOLES": 8, "GRID-PINS": 1, "GRID-PART": 7, "GRID-CLAMP": 5, "GRID-MARKS": 6,
          "GRID-TEXT": 3}


class GridReporter:
    """The grid fixture drawing."""

    name = "grid"
    suffix = ".grid.dxf"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        save_deterministic(grid_drawing(result), out_path)


def grid_drawing(result: Result):
    """The ezdxf document (a note when there is no grid design)."""
    from ezdxf.enums import TextEntityAlignment

    doc = new_drawing("R2010")
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    for name, colour in LAYERS.items():
        doc.layers.add(name, color=colour)
    msp = doc.modelspace()
    g = result.grid
    if g is None or g.best is None:
        why = "no grid design was asked for" if g is None else g.reason
        msp.add_text(f"NO GRID FIXTURE: {why}", height=5.0, dxfattribs={"layer": "GRID-TEXT"})
        return doc
    fx = g.best
    p = g.pitch
    th = max(2.0, round(p / 8.0, 1))

    def text(s: str, at, height: float = th, align: str = "LEFT") -> None:
        t = msp.add_text(s, height=height, dxfattribs={"layer": "GRID-TEXT"})
        t.set_placement((float(at[0]), float(at[1])), align=TextEntityAlignment[align])

    rings = posed_rings(result.part, fx)
    pts = np.vstack([r for _, r in rings] + [np.array([lc.center for lc in fx.locators])])
    lo = np.floor(pts.min(0) / p).astype(int) - 1
    hi = np.ceil(pts.max(0) / p).astype(int) + 1
    if g.size is not None:
        lo, hi = np.array([0, 0]), np.array(g.size) - 1
    for i in range(int(lo[0]), int(hi[0]) + 1):
        for j in range(int(lo[1]), int(hi[1]) + 1):
            msp.add_circle((i * p, j * p), g.hole_diameter / 2, dxfattribs={"layer": "GRID-HOLES"})
    for _, ring in rings:
        msp.add_lwpolyline(ring.tolist(), close=True, dxfattribs={"layer": "GRID-PART"})
    for lc in fx.locators:
        msp.add_circle(lc.center, g.pin_diameter / 2, dxfattribs={"layer": "GRID-PINS"})
        text(f"{lc.id} ({lc.hole[0]}, {lc.hole[1]})",
             (lc.center[0] + 0.6 * g.pin_diameter, lc.center[1] - 0.6 * g.pin_diameter - th),
             0.8 * th)
    env = g.clamp_envelope
    body = clamp_outline(fx, g.pin_diameter / 2, env)
    msp.add_lwpolyline(body.tolist(), close=True, dxfattribs={"layer": "GRID-CLAMP"})
    tip = np.asarray(fx.clamp.point)
    tail = tip - np.asarray(fx.clamp.normal) * (env[0] + g.pin_diameter)
    msp.add_line(tuple(tail), tuple(tip), dxfattribs={"layer": "GRID-CLAMP"})
    text(f"CLAMP link {fx.clamp.link} SET TO {force_text(fx.clamp.set_force)}", tail, 0.8 * th)
    for js in joint_settings(result.part, fx):
        for q in (js.a, js.b):
            msp.add_circle(q, 0.4 * th, dxfattribs={"layer": "GRID-MARKS"})
        msp.add_line(js.a, js.b, dxfattribs={"layer": "GRID-MARKS"})
        mid = 0.5 * (np.asarray(js.a) + np.asarray(js.b))
        text(f"J{js.index} {js.angle_deg:+.3f} deg: {js.distance:.3f} mm", mid, 0.8 * th)
    text(f"{result.part.source or result.part.name}: grid {p:g} mm, holes {g.hole_diameter:g}, "
         f"pins {g.pin_diameter:g}, Q1 {fx.q1:.4g} (free pins {result.quality_final:.4g})",
         (lo[0] * p, (lo[1] - 1.5) * p), th)
    return doc

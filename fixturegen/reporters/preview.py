"""``PART.preview.svg``: a small picture of the fixture for people without CAD.

Drawn by ezdxf's drawing add-on (svg backend) from the same document the
``dxf`` reporter writes, with the plate outline, its holes and the clamp body
added on ``PREVIEW-*`` layers. Texts (labels, title block, the drawing's own
notes) are left out and the view is cut to the plate (else to the part): a
thumbnail in summary.html must stay a few kilobytes, and a sheet of many
parts must show only this one. A grid fixture's preview is its setup
(``PART.grid.dxf``'s drawing, cut to the posed part, pins and clamp).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import write_text
from ..result import Result
from . import ReportContext
from ._draw import scene
from .dxf import _new_drawing, _open, _Pen

__all__ = ["PreviewReporter", "LAYERS", "preview_svg"]

#: Layer name -> ACI colour of what the preview adds to the fixture drawing.
LAYERS = {"PREVIEW-PLATE": 8, "PREVIEW-HOLES": 1, "PREVIEW-CLAMP": 5}
#: Layers of the fixture drawing that the preview leaves out (texts, title block).
_HIDDEN_LAYERS = frozenset({"FIXTURE-LABELS", "FIXTURE-INFO"})
_HIDDEN_TYPES = frozenset({"TEXT", "MTEXT", "ATTRIB", "ATTDEF", "DIMENSION", "LEADER",
                           "MULTILEADER", "HATCH", "IMAGE", "WIPEOUT", "POINT"})
_WIDTH_MM = 120.0  # the page width; the height follows the picture


class PreviewReporter:
    """The fixture as an SVG picture."""

    name = "preview"
    suffix = ".preview.svg"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        write_text(Path(out_path), preview_svg(result, context))


def preview_svg(result: Result, context: ReportContext | None = None) -> str:
    """The SVG text of the preview: the fixture drawing with plate and clamp, or
    for a grid fixture its setup (the posed part, the pins in their grid holes,
    the holes round them and the clamp) from ``PART.grid.dxf``'s drawing."""
    from ezdxf.math import BoundingBox2d

    if result.grid is not None and result.grid.best is not None:
        return _grid_preview(result)
    context = context or ReportContext()
    doc = _open(context.source_path) if context.source_path else _new_drawing(result)
    k = 1.0 / result.part.unit_scale
    pen = _Pen(doc, k)
    pen.annotate(result, context)
    for layer in {e.dxf.get("layer", "0") for e in doc.modelspace()}:
        pen.layer(layer, 7)  # an undeclared layer would be drawn white on white
    box = _add_plate(pen, result) if result.plate is not None else None
    if box is None:
        x0, y0, x1, y1 = scene(result, chord=2e-3).bounds
        box = np.array([[x0, y0], [x1, y1]])
    pad = 0.04 * float(np.max(box[1] - box[0]))
    render_box = BoundingBox2d([tuple((box[0] - pad) * k), tuple((box[1] + pad) * k)])
    return _svg(doc, render_box)


def _grid_preview(result: Result) -> str:
    """The grid setup, cut to the posed part, its pins and the clamp with half a
    pitch round them (so the nearest holes show the grid)."""
    from ezdxf.math import BoundingBox2d

    from ..grid.setup import clamp_outline, posed_rings
    from .grid import grid_drawing

    g = result.grid
    assert g is not None and g.best is not None
    fx = g.best
    pts = np.vstack([r for _, r in posed_rings(result.part, fx)]
                    + [clamp_outline(fx, g.pin_diameter / 2, g.clamp_envelope)]
                    + [np.array([lc.center for lc in fx.locators])])
    pad = 0.5 * g.pitch
    box = BoundingBox2d([tuple(pts.min(axis=0) - pad), tuple(pts.max(axis=0) + pad)])
    return _svg(grid_drawing(result), box)


def _svg(doc, render_box) -> str:
    """``doc``'s modelspace as SVG within ``render_box`` (drawing units), texts left out."""
    from ezdxf.addons.drawing import Frontend, RenderContext, config, layout, svg

    def shown(entity) -> bool:
        return (entity.dxftype() not in _HIDDEN_TYPES
                and entity.dxf.get("layer", "0").upper() not in _HIDDEN_LAYERS)

    backend = svg.SVGBackend()
    cfg = config.Configuration(background_policy=config.BackgroundPolicy.WHITE,
                               color_policy=config.ColorPolicy.COLOR,
                               lineweight_policy=config.LineweightPolicy.RELATIVE_FIXED,
                               lineweight_scaling=1.0)
    Frontend(RenderContext(doc), backend, config=cfg).draw_layout(doc.modelspace(),
                                                                    filter_func=shown)
    w, h = render_box.size.x, render_box.size.y
    page = layout.Page(_WIDTH_MM, _WIDTH_MM * h / w if w > 0 else _WIDTH_MM,
                       layout.Units.mm)
    settings = layout.Settings(fit_page=True, output_coordinate_space=4000,
                               fixed_stroke_width=0.35, max_stroke_width=0.004)
    return backend.get_string(page, settings=settings, render_box=render_box)


def _add_plate(pen: _Pen, result: Result) -> np.ndarray:
    """Draw the plate, its holes and the clamp body (mm in the part's frame);
    returns the plate's ``[[xmin, ymin], [xmax, ymax]]`` there, mm."""
    plate = result.plate
    assert plate is not None
    for name, colour in LAYERS.items():
        pen.layer(name, colour)
    w, h = plate.size
    corners = plate_to_part(plate, [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)])
    pen.polyline(corners, "PREVIEW-PLATE", closed=True)
    for hole in plate.holes:
        c = plate_to_part(plate, [hole.center])[0]
        pen.msp.add_circle(pen.u(c), 0.5 * hole.diameter * pen.k,
                           dxfattribs={"layer": "PREVIEW-HOLES"})
    if plate.clamp is not None:
        env = plate_to_part(plate, plate.clamp.envelope)
        pen.polyline(env, "PREVIEW-CLAMP", closed=True)
        corners = np.concatenate([corners, env])
    return np.array([corners.min(axis=0), corners.max(axis=0)])


def plate_to_part(plate, pts) -> np.ndarray:
    """Plate points ``(n, 2)`` back in the part's frame (the inverse of
    :meth:`fixturegen.plate.Plate.to_plate`: the rotation is orthogonal)."""
    from ..plate_model import rotation_matrix

    return np.asarray(pts, float) @ rotation_matrix(plate.rotation_deg) + np.asarray(
        plate.origin, float)

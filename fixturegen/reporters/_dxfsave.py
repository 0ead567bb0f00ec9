"""Write a DXF document atomically and byte for byte the same for the same
input and settings.

ezdxf stamps every save with the time ($TDCREATE/$TDUPDATE), random GUIDs
($FINGERPRINTGUID/$VERSIONGUID) and its own marker, and a new document with
the time it was made; its fixed-metadata option writes constants instead.
The option is process-global, so it is set under a lock and restored, and
two reporters saving at once in threads cannot undo each other's setting.
ezdxf also adds the CLASS definitions a version needs in the order of a
Python set, which changes with the hash seed: they are written sorted.
"""

from __future__ import annotations

import contextlib
import math
import re
import threading
from pathlib import Path

from ..atomic import atomic_path

__all__ = ["new_drawing", "save_deterministic", "set_extents", "dxf_text"]

#: Characters a one-line TEXT cannot hold as they are: C0/C1 controls and DEL.
_CONTROLS = re.compile("[\x00-\x1f\x7f-\x9f]")

_LOCK = threading.Lock()


@contextlib.contextmanager
def _fixed_metadata():
    """ezdxf's fixed-metadata option on, under the lock, restored after."""
    import ezdxf

    with _LOCK:
        old = ezdxf.options.write_fixed_meta_data_for_testing
        ezdxf.options.write_fixed_meta_data_for_testing = True
        try:
            yield
        finally:
            ezdxf.options.write_fixed_meta_data_for_testing = old


def new_drawing(dxfversion: str = "R2010", setup: bool = False):
    """``ezdxf.new`` with the constant creation marker instead of the time."""
    import ezdxf

    with _fixed_metadata():
        return ezdxf.new(dxfversion, setup=setup)


def set_extents(doc) -> None:
    """``$EXTMIN``/``$EXTMAX`` from the modelspace (ezdxf leaves them at +-1e20,
    and programs that zoom to them show an empty sheet). Texts and dimensions are
    bounded from their insertion and definition points (a text by its height and
    length either way), the rest measured: rendering every glyph would be slow."""
    from ezdxf import bbox

    msp = doc.modelspace()
    pts: list[tuple[float, float]] = []
    other = []
    for e in msp:
        kind = e.dxftype()
        if kind == "TEXT":
            pts += _text_box(e)
        elif kind == "DIMENSION":  # its text stands above the dimension line
            h = 2.0 * float(e.get_dim_style().dxf.get("dimtxt", 2.5) or 2.5)
            pts += [(q.x + dx, q.y + dy)
                    for key in ("defpoint", "defpoint2", "defpoint3", "text_midpoint")
                    if (q := e.dxf.get(key)) is not None
                    for dx, dy in ((-h, -h), (h, h))]
        elif kind == "LWPOLYLINE" and not e.has_arc and not e.dxf.hasattr("extrusion"):
            pts += [(float(x), float(y)) for x, y in e.get_points("xy")]
        elif kind == "LINE" and not e.dxf.hasattr("extrusion"):
            pts += [(e.dxf.start.x, e.dxf.start.y), (e.dxf.end.x, e.dxf.end.y)]
        elif kind in ("CIRCLE", "ARC") and not e.dxf.hasattr("extrusion"):
            c, r = e.dxf.center, float(e.dxf.radius)  # an arc within its circle's box
            pts += [(c.x - r, c.y - r), (c.x + r, c.y + r)]
        else:
            other.append(e)
    ext = bbox.extents(other, fast=True)
    if ext.has_data:
        pts += [(ext.extmin.x, ext.extmin.y), (ext.extmax.x, ext.extmax.y)]
    if pts:
        arr = [float(v) for p in pts for v in p]
        xs, ys = arr[0::2], arr[1::2]
        lo, hi = (min(xs), min(ys), 0.0), (max(xs), max(ys), 0.0)
        msp.dxf.extmin, msp.dxf.extmax = lo, hi  # what ezdxf copies to the header on save
        doc.header["$EXTMIN"], doc.header["$EXTMAX"] = lo, hi


def dxf_text(text: str) -> str:
    """``text`` as a DXF TEXT value that reads back as written: a TAB or a line
    break becomes a space, other control characters (NUL, ESC) show as
    ``\\xNN``, and a percent sign of a text holding ``%%`` is written ``%%%``
    (else ``%%c``, ``%%d``, ``%%p`` in a name or a BOM line become the
    diameter, degree and plus-minus signs)."""
    text = _CONTROLS.sub(lambda m: " " if m.group() in "\t\n\r" else
                         f"\\x{ord(m.group()):02x}", text)
    return text.replace("%", "%%%") if "%%" in text else text


def _escape_texts(doc) -> None:
    """Every TEXT (and attribute) of ``doc`` through :func:`dxf_text`, so no
    reporter can write a raw control character or an unintended %% code."""
    for entity in doc.entitydb.values():
        if entity.dxftype() in ("TEXT", "ATTRIB", "ATTDEF") and entity.dxf.hasattr("text"):
            entity.dxf.text = dxf_text(entity.dxf.text)


#: Where a TEXT's box starts left of its alignment point, in text widths, by
#: ``halign`` (left, center, right, aligned, middle, fit), and below it, in
#: heights, by ``valign`` (baseline, bottom, middle, top).
_HALIGN = {0: 0.0, 1: 0.5, 2: 1.0, 3: 0.0, 4: 0.5, 5: 0.0}
_VALIGN = {0: 0.0, 1: 0.0, 2: 0.5, 3: 1.0}


def _text_box(e) -> list[tuple[float, float]]:
    """The corners of a TEXT's box from its alignment, height and rotation; a
    glyph's advance taken as the height (wider than any of our fonts' glyphs),
    so the extents hold the text but do not reach far past it."""
    h = float(e.dxf.height)
    halign, valign = int(e.dxf.get("halign", 0)), int(e.dxf.get("valign", 0))
    aligned = (halign or valign) and e.dxf.hasattr("align_point")
    p = e.dxf.align_point if aligned else e.dxf.insert
    w = len(e.dxf.text) * h
    if halign in (3, 5) and aligned:  # spans insert -> align point
        p, w = e.dxf.insert, max(w, abs(e.dxf.align_point.x - e.dxf.insert.x))
    x0 = -_HALIGN.get(halign, 0.0) * w
    y0 = -_VALIGN.get(valign, 0.0) * h - 0.3 * h  # descenders below the baseline
    a = math.radians(float(e.dxf.get("rotation", 0.0)))
    c, s = math.cos(a), math.sin(a)
    return [(p.x + c * x - s * y, p.y + s * x + c * y)
            for x in (x0, x0 + w) for y in (y0, y0 + 1.3 * h)]


def save_deterministic(doc, out_path: Path) -> None:
    """Save ``doc`` to ``out_path`` (temporary file + rename) with fixed metadata,
    every TEXT escaped (:func:`dxf_text`) and the drawing's extents in the header."""
    _escape_texts(doc)
    set_extents(doc)
    doc.classes.add_required_classes(doc.dxfversion)  # what saveas adds, added first
    classes = doc.classes.classes  # their order does not matter to a reader; bytes do
    ordered = sorted(classes.items())
    classes.clear()
    classes.update(ordered)
    with atomic_path(out_path) as tmp, _fixed_metadata():
        doc.saveas(tmp)

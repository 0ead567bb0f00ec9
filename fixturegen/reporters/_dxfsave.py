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
import threading
from pathlib import Path

from ..atomic import atomic_path

__all__ = ["new_drawing", "save_deterministic", "set_extents"]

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
    and programs that zoom to them show an empty sheet)."""
    from ezdxf import bbox

    msp = doc.modelspace()
    ext = bbox.extents(msp, fast=True)
    if ext.has_data:
        lo, hi = (ext.extmin.x, ext.extmin.y, 0.0), (ext.extmax.x, ext.extmax.y, 0.0)
        msp.dxf.extmin, msp.dxf.extmax = lo, hi  # what ezdxf copies to the header on save
        doc.header["$EXTMIN"], doc.header["$EXTMAX"] = lo, hi


def save_deterministic(doc, out_path: Path) -> None:
    """Save ``doc`` to ``out_path`` (temporary file + rename) with fixed metadata and
    the drawing's extents in the header."""
    set_extents(doc)
    doc.classes.add_required_classes(doc.dxfversion)  # what saveas adds, added first
    classes = doc.classes.classes  # their order does not matter to a reader; bytes do
    ordered = sorted(classes.items())
    classes.clear()
    classes.update(ordered)
    with atomic_path(out_path) as tmp, _fixed_metadata():
        doc.saveas(tmp)

"""Write a DXF document atomically and byte for byte the same for the same
input and settings.

ezdxf stamps every save with the time ($TDCREATE/$TDUPDATE), random GUIDs
($FINGERPRINTGUID/$VERSIONGUID) and its own marker, and a new document with
the time it was made; its fixed-metadata option writes constants instead.
The option is process-global, so it is set under a lock and restored, and
two reporters saving at once in threads cannot undo each other's setting.
ezdxf also adds the CLASS definitions a version needs in the order of a
Python set, which changes with the hash seed: they are written sorted.
Vertices are written by a faster tag writer that gives ezdxf's own text.
"""

from __future__ import annotations

import contextlib
import functools
import threading
from pathlib import Path

from ..atomic import atomic_path

__all__ = ["new_drawing", "save_deterministic"]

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


def save_deterministic(doc, out_path: Path) -> None:
    """Save ``doc`` to ``out_path`` (temporary file + rename) with fixed metadata."""
    doc.classes.add_required_classes(doc.dxfversion)  # what saveas adds, added first
    classes = doc.classes.classes  # their order does not matter to a reader; bytes do
    ordered = sorted(classes.items())
    classes.clear()
    classes.update(ordered)
    with atomic_path(out_path) as tmp, _fixed_metadata():
        _save(doc, tmp)


def _save(doc, path: Path) -> None:
    """``doc.saveas(path)`` as ezdxf does it (ASCII), with :class:`_VertexWriter`."""
    from ezdxf.lldxf.const import DXF12

    doc.filename = str(path)
    with open(path, "w", encoding=doc.output_encoding, errors="dxfreplace") as fp:
        doc.commit_pending_changes()
        handles = bool(doc.header.get("$HANDLING", 0)) if doc.dxfversion == DXF12 else True
        doc.update_all()  # adds the required classes, as saveas does
        doc.export_sections(_vertex_writer()(fp, write_handles=handles,
                                              dxfversion=doc.dxfversion))


@functools.cache
def _vertex_writer():
    """ezdxf's text tag writer, with vertices written in one step: a vertex
    tag otherwise makes one tag object per coordinate to format it, which is
    most of the time a drawing of long outlines takes to save. Same text."""
    from ezdxf.lldxf.tagwriter import TagWriter
    from ezdxf.lldxf.types import TAG_STRING_FORMAT, DXFVertex

    formats = {n: "".join([TAG_STRING_FORMAT] * n) for n in (2, 3)}

    class VertexWriter(TagWriter):
        def write_tags(self, tags) -> None:
            write = self._stream.write
            for tag in tags:
                if type(tag) is DXFVertex:
                    c, v = tag.code, tag._value
                    if len(v) == 2:
                        write(formats[2] % (c, v[0], c + 10, v[1]))
                    else:
                        write(formats[3] % (c, v[0], c + 10, v[1], c + 20, v[2]))
                else:
                    write(tag.dxfstr())

    return VertexWriter

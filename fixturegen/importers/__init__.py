"""Importers: a drawing file in, a :class:`fixturegen.model.Part` out.

An importer is any object with

- ``suffixes``: file suffixes it reads, e.g. ``(".dxf",)``;
- ``load(path, settings: ImportSettings) -> Part``: raises an
  :class:`fixturegen.errors.ImportFailure` subclass for a drawing it refuses.

Registered under the entry-point group ``fixturegen.importers``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from ..model import Part
from ..options import ImportSettings

__all__ = ["Importer", "ImportSettings", "load_part", "load_parts"]


class Importer(Protocol):
    suffixes: tuple[str, ...]

    def load(self, path: Path, settings: ImportSettings) -> Part: ...


def load_part(path, settings: ImportSettings | None = None) -> Part:
    """Read a drawing with the importer registered for its suffix."""
    from ..plugins import importer_for

    path = Path(path)
    return importer_for(path).load(path, settings or ImportSettings())


def load_parts(path, settings: ImportSettings | None = None) -> list[Part]:
    """Every part of a drawing: ``[load_part(...)]``, or each hinge-joined group
    of a sheet with ``parts: each`` (importers that offer ``load_parts``)."""
    from ..plugins import importer_for

    path = Path(path)
    imp = importer_for(path)
    settings = settings or ImportSettings()
    if hasattr(imp, "load_parts"):
        return list(imp.load_parts(path, settings))
    return [imp.load(path, settings)]

"""Importers: a drawing file in, a :class:`fixturegen.model.Part` out.

An importer is any object with

- ``suffixes``: file suffixes it reads, e.g. ``(".dxf",)``;
- ``load(path, settings: ImportSettings) -> Part``: raises an
  :class:`fixturegen.errors.ImportFailure` subclass for a drawing it refuses.

Registered under the entry-point group ``fixturegen.importers``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from ..model import Part

__all__ = ["Importer", "ImportSettings", "load_part", "load_parts"]


@dataclass(frozen=True)
class ImportSettings:
    """How to read a drawing (docs/dxf-convention.md, docs/config.md).

    links, hinges, keepout: layer name patterns (fnmatch, case-insensitive).
    hinge_source: ``layer`` (marks on hinge layers) or ``holes`` (coincident
        round pin holes of two links).
    join_tol: largest gap, mm, closed when chaining open pieces; None: 1e-4 of
        the drawing's extent, at least 0.01 mm (drafting slop grows with size).
    hole_tol: largest distance, mm, between pin-hole centres that make a hinge.
    flatten_rel: curve flattening error relative to the drawing's size.
    units: override of the drawing's $INSUNITS (e.g. "mm", "inch"), or None.
    base_link: name of the link to make link 1 (a chain end), or None.
    parts: ``one`` (the drawing is one part) or ``each`` (every group of
        hinge-joined links is a part: a sheet of parts).
    include_hidden: read frozen and switched-off layers too.
    """

    links: str = "LINK*"
    hinges: str = "HINGE*"
    keepout: str = "KEEPOUT*"
    hinge_source: str = "layer"
    join_tol: float | None = None
    hole_tol: float = 0.05
    flatten_rel: float = 1e-5
    units: str | None = None
    base_link: str | None = None
    parts: str = "one"
    include_hidden: bool = False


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

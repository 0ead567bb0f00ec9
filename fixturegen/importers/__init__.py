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

__all__ = ["Importer", "ImportSettings", "load_part"]


@dataclass(frozen=True)
class ImportSettings:
    """How to read a drawing (docs/dxf-convention.md, docs/config.md).

    links, hinges, keepout: layer name patterns (fnmatch, case-insensitive).
    hinge_source: ``layer`` (marks on hinge layers) or ``holes`` (coincident
        round pin holes of two links).
    join_tol: largest gap, mm, closed when chaining open pieces.
    hole_tol: largest distance, mm, between pin-hole centres that make a hinge.
    flatten_rel: curve flattening error relative to the drawing's size.
    units: override of the drawing's $INSUNITS (e.g. "mm", "inch"), or None.
    base_link: name of the link to make link 1 (a chain end), or None.
    """

    links: str = "LINK*"
    hinges: str = "HINGE*"
    keepout: str = "KEEPOUT*"
    hinge_source: str = "layer"
    join_tol: float = 0.01
    hole_tol: float = 0.05
    flatten_rel: float = 1e-5
    units: str | None = None
    base_link: str | None = None


class Importer(Protocol):
    suffixes: tuple[str, ...]

    def load(self, path: Path, settings: ImportSettings) -> Part: ...


def load_part(path, settings: ImportSettings | None = None) -> Part:
    """Read a drawing with the importer registered for its suffix."""
    from ..plugins import importer_for

    path = Path(path)
    return importer_for(path).load(path, settings or ImportSettings())

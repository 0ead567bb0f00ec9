"""Importers: a drawing file in, a :class:`fixturegen.model.Part` out.

An importer is any object with

- ``suffixes``: file suffixes it reads, e.g. ``(".dxf",)``;
- ``load(path, settings: ImportSettings) -> Part``: raises an
  :class:`fixturegen.errors.ImportFailure` subclass for a drawing it refuses;

and, if it can, the optional methods of :class:`Importer` (a report for
``fixturegen check``, every part of a sheet); an importer that lacks one gets
the protocol's default for it (:func:`complete`), so no caller asks which it has.

Registered under the entry-point group ``fixturegen.importers``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from ..model import Part
from ..options import ImportSettings

__all__ = ["Importer", "ImportSettings", "complete", "load_part", "load_parts"]

#: The methods an importer may leave out (the protocol's defaults stand in).
OPTIONAL = ("load_with_report", "load_parts", "load_parts_with_report")


@runtime_checkable
class Importer(Protocol):
    """What reads a drawing. Subclass it to inherit the optional methods' defaults;
    the report of a ``*_with_report`` method is the importer's own (what
    ``fixturegen check`` describes), or None."""

    suffixes: tuple[str, ...]

    def load(self, path: Path, settings: ImportSettings) -> Part: ...

    def load_with_report(self, path: Path, settings: ImportSettings) -> tuple[Part, Any]:
        """The part and what ``check`` shows about its import (default: no report)."""
        return self.load(path, settings), None

    def load_parts(self, path: Path, settings: ImportSettings) -> list[Part]:
        """Every part of the drawing (default: the one part ``load`` reads)."""
        return [self.load(path, settings)]

    def load_parts_with_report(self, path: Path, settings: ImportSettings
                               ) -> list[tuple[Part, Any]]:
        """Every part with its report (default: the one of ``load_with_report``)."""
        return [self.load_with_report(path, settings)]


class _Completed(Importer):
    """A plugin object that has only some of the optional methods: its own
    ``load`` and methods, the protocol's defaults for the rest."""

    def __init__(self, plugin: Any) -> None:
        self.plugin = plugin
        self.suffixes = tuple(plugin.suffixes)
        for name in OPTIONAL:
            own = getattr(plugin, name, None)
            if own is not None:
                self.__dict__[name] = own  # shadows the default

    def load(self, path: Path, settings: ImportSettings) -> Part:
        return self.plugin.load(path, settings)


def complete(plugin: Any) -> Importer:
    """The importer with every method of :class:`Importer`: the plugin itself
    when it has them all, else the plugin with the defaults filling the gaps."""
    return plugin if isinstance(plugin, Importer) else _Completed(plugin)


def load_part(path, settings: ImportSettings | None = None) -> Part:
    """Read a drawing with the importer registered for its suffix."""
    from ..plugins import importer_for

    path = Path(path)
    return importer_for(path).load(path, settings or ImportSettings())


def load_parts(path, settings: ImportSettings | None = None) -> list[Part]:
    """Every part of a drawing: ``[load_part(...)]``, or each hinge-joined group
    of a sheet with ``parts: each`` (importers that read sheets)."""
    from ..plugins import importer_for

    path = Path(path)
    return list(importer_for(path).load_parts(path, settings or ImportSettings()))

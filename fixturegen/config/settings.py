"""The effective settings of one part, with no YAML and no schema behind them.

``fixturegen solve`` without ``--config`` needs only these (the defaults and
their hash), so they live apart from the pydantic schema and the YAML reader.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass

from ..options import Fixture, GridOptions, ImportSettings, PlateOptions, SolveOptions
from ..plugins import DEFAULT_FORMATS

__all__ = ["PartSettings", "DEFAULT_FORMATS", "default_part_settings", "settings_hash"]


@dataclass(frozen=True)
class PartSettings:
    """The effective settings of one part: what the importer and solver get."""

    import_settings: ImportSettings
    solve_options: SolveOptions
    plate: PlateOptions = PlateOptions()
    grid: GridOptions = GridOptions()
    fixture: Fixture = Fixture.PLATE  # or GRID: pins on a modular grid (docs/grid.md)


def default_part_settings() -> PartSettings:
    """The settings of a part when no config is given."""
    return PartSettings(ImportSettings(), SolveOptions())


#: The libraries whose numbers a result is made of: an upgrade can change it.
NUMERICS = ("numpy", "scipy", "highspy", "shapely")


@functools.cache
def numerics_versions() -> dict[str, str]:
    """Installed version of each of :data:`NUMERICS` (resume redoes a part
    solved with other versions)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in NUMERICS:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "none"
    return out


def settings_hash(settings: PartSettings, formats: Sequence[str], version: str) -> str:
    """SHA-256 of everything that decides a part's outputs (resume compares it).

    Run-level settings (executor, workers, timeout) are left out: they do not
    change what a part's files contain. The versions of fixturegen and of the
    numerics libraries (:data:`NUMERICS`) are in: they can.
    """
    doc = {"import": dataclasses.asdict(settings.import_settings),
           "solve": dataclasses.asdict(settings.solve_options),
           "plate": dataclasses.asdict(settings.plate),
           "formats": list(formats), "version": version, "numerics": numerics_versions()}
    if settings.fixture != Fixture.PLATE:  # a plate run's hash stays what it was before grids
        doc.update(grid=dataclasses.asdict(settings.grid), fixture=settings.fixture)
    text = json.dumps(doc, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()

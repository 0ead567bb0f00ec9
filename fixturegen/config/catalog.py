"""Clamp catalogues: the built-in one (package data) and ``plate.clamp_catalog``.

Read with the config's own YAML reader and checked with a pydantic schema, so
a bad catalogue is one line naming the file, the line and the key
(``my-clamps.yaml:14: clamps[2].force: the lower bound is above the upper``),
exit status 2, before any part runs. Loaded catalogues are kept per file
(path, size and modification time), so a run reads each once per process.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, StrictStr, model_validator

from .. import limits
from ..clamps import ClampEntry
from ..errors import ConfigError
from ..threads import parse_thread
from .reading import Problems, PydanticError, read_yaml
from .schema import Num, _Model

__all__ = ["load_catalogue", "BUILTIN", "CatalogueSchema"]

BUILTIN = "clamp_catalog.yaml"
Length = Annotated[Num, Field(gt=0, le=1000)]
Offset = Annotated[Num, Field(ge=-1000, le=1000)]
Force = Annotated[Num, Field(gt=0, le=1e6)]


def _thread(value: str) -> str:
    try:
        parse_thread(value, "mounting_thread")
    except ConfigError as exc:
        raise ValueError(str(exc).split(": ", 1)[1]) from None
    return value


class ClampSchema(_Model):
    """One catalogue entry (docs/plate.md)."""

    id: Annotated[StrictStr, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,39}$")] = Field(
        description="catalogue id, e.g. SP-M10-B")
    kind: Annotated[StrictStr, Field(min_length=1, max_length=60)] = Field(
        description="side-thrust pin, spring plunger, push-type toggle clamp, screw clamp...")
    designation: Annotated[StrictStr, Field(min_length=1, max_length=200)] = Field(
        description="what the bill of materials orders")
    footprint: tuple[Length, Length] = Field(description="[length, width] from the pad centre")
    mounting_holes: Annotated[list[tuple[Offset, Offset]], Field(min_length=1, max_length=8)]
    mounting_thread: Annotated[StrictStr, AfterValidator(_thread)]
    base_thickness: Length
    pad_diameter: Length
    stroke: Length
    force: tuple[Force, Force]

    @model_validator(mode="after")
    def _consistent(self) -> ClampSchema:
        if self.force[0] > self.force[1]:
            raise ValueError(f"force: the lower bound {self.force[0]:g} N is above the upper "
                             f"{self.force[1]:g} N")
        length, width = self.footprint
        for a, c in self.mounting_holes:
            if not (0 <= a <= length and abs(c) <= width / 2):
                raise ValueError(f"mounting hole [{a:g}, {c:g}] lies outside the footprint "
                                 f"[{length:g}, {width:g}]")
        if self.pad_diameter / 2 > length:
            raise ValueError("pad_diameter: the pad is longer than the footprint")
        return self


class CatalogueSchema(_Model):
    """A clamp catalogue file."""

    format: Literal["fixturegen.clamps/1"] = Field(description="the catalogue format")
    clamps: Annotated[list[ClampSchema], Field(min_length=1, max_length=200)]


_CACHE: dict[tuple, tuple[ClampEntry, ...]] = {}


def load_catalogue(path: str | os.PathLike | None = None) -> tuple[ClampEntry, ...]:
    """The entries of a catalogue file (None: the built-in catalogue)."""
    if path is None:
        key: tuple = (BUILTIN,)
        if key not in _CACHE:
            text = resources.files("fixturegen").joinpath(BUILTIN).read_text("utf-8")
            _CACHE[key] = _parse(text, f"fixturegen/{BUILTIN}")
        return _CACHE[key]
    p = Path(path)
    try:
        st = p.stat()
        if not p.is_file():
            raise ConfigError(f"{p}: plate.clamp_catalog: not a file")
        key = (str(p.resolve()), st.st_size, st.st_mtime_ns)
        if key not in _CACHE:
            if st.st_size > limits.MAX_CONFIG_BYTES:
                raise ConfigError(f"{p}: plate.clamp_catalog: larger than "
                                  f"{limits.MAX_CONFIG_BYTES / 1e6:g} MB, not a catalogue")
            _CACHE[key] = _parse(p.read_text("utf-8"), str(p))
    except FileNotFoundError:
        raise ConfigError(f"{p}: plate.clamp_catalog: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: plate.clamp_catalog: cannot read it ({exc})") from None
    return _CACHE[key]


def _parse(text: str, name: str) -> tuple[ClampEntry, ...]:
    data, lines, dups = read_yaml(text, name)
    problems = Problems(name, lines)
    for loc, line in dups:
        problems.add(loc, "key given twice (the later one would silently win)", line)
    if not isinstance(data, dict):
        raise ConfigError(f"{name}:1: a clamp catalogue is a mapping with 'format: "
                          "fixturegen.clamps/1' and 'clamps:'")
    try:
        doc = CatalogueSchema.model_validate(data)
    except PydanticError as exc:
        problems.add_pydantic(exc, model=CatalogueSchema)
        doc = None
    ids = [c.get("id") for c in data.get("clamps") or [] if isinstance(c, dict)]
    for i, cid in enumerate(ids):
        if cid is not None and ids.index(cid) != i:
            problems.add(("clamps", i, "id"), f"{cid!r} is given twice")
    if problems.items:
        first = sorted(problems.items)[0][1]
        more = len(problems.items) - 1
        raise ConfigError(first + (f" (and {more} more problem{'s' * (more > 1)})"
                                   if more else ""))
    assert doc is not None
    return tuple(ClampEntry(id=c.id, kind=c.kind, designation=c.designation,
                            footprint=(float(c.footprint[0]), float(c.footprint[1])),
                            mounting_holes=tuple((float(a), float(b))
                                                 for a, b in c.mounting_holes),
                            mounting_thread=c.mounting_thread,
                            base_thickness=float(c.base_thickness),
                            pad_diameter=float(c.pad_diameter), stroke=float(c.stroke),
                            force=(float(c.force[0]), float(c.force[1])))
                 for c in doc.clamps)

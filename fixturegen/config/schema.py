"""The YAML schema: pydantic models built from the option declarations.

The part sections (``layers``, ``solver``, ``solver.load``, ``plate``, ``grid`` and the
part keys of the top level) are generated from the :func:`~fixturegen.declare.option`
fields of :mod:`fixturegen.options`, so a key, its default, bounds and
description exist once. Only what is about a run, not a part (inputs, output,
naming, report, executor, timeout, resume, overrides), is written here.
Unknown keys are refused; numbers must be finite.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import string
import types
import typing
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    AllowInfNan,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    create_model,
    field_validator,
)

from .. import limits
from ..declare import (
    SIMPLE_POLYGON,
    OptionSpec,
    _Bad,
    _convert,
    hints_of,
    plain_polygon,
    spec_of,
)
from ..options import EXECUTOR_KINDS as KINDS
from ..options import FIXTURES, GridOptions, ImportSettings, PlateOptions, SolveOptions
from .settings import DEFAULT_FORMATS

__all__ = ["PartFields", "RunSchema", "ReportSection", "Executor", "Override", "PART_KEYS",
           "DEFAULT_FORMATS", "check_naming", "plain_name", "NAMING_FIELDS"]

# scheme://host:port, host:port, [ipv6]:port, inproc://host/pid/n (dask's own forms)
_ADDRESS = re.compile(r"^([a-z][a-z0-9+.-]*://)?(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+)(:\d{1,5})?"
                      r"(/[^\s]*)?$")

# accepts ints too (1 == 1.0), refuses strings, booleans, NaN and infinities
Num = Annotated[StrictFloat, AllowInfNan(False)]
Point = tuple[Num, Num]
PolygonPoints = Annotated[list[Point], Field(min_length=3), AfterValidator(plain_polygon)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# ---------------------------------------------------------------- generated sections

def _is_union(hint: Any) -> bool:
    return typing.get_origin(hint) in (typing.Union, types.UnionType)


def _yaml_type(hint: Any, spec: OptionSpec) -> Any:
    """The pydantic type of a declared field type; bounds and choices go on the
    value itself, or on each number of a list."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is Annotated and SIMPLE_POLYGON in args[1:]:
        return PolygonPoints
    if _is_union(hint):
        (inner,) = [a for a in args if a is not type(None)]
        return _yaml_type(inner, spec) | None
    if dataclasses.is_dataclass(hint):
        return section_model(hint)  # type: ignore[arg-type]
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            items: Any = list.__class_getitem__(_yaml_type(args[0], spec))
            return items if spec.min_items is None else Annotated[
                items, Field(min_length=spec.min_items)]
        return tuple.__class_getitem__(tuple(_yaml_type(a, spec) for a in args))
    if spec.choices is not None:
        spelled = {stored: key for key, stored in spec.spellings.items()}
        choice = Literal[tuple(spelled.get(c, c) for c in spec.choices)]  # type: ignore[misc,valid-type]
        return Annotated[choice, BeforeValidator(_declared(hint, spec))]
    base = {bool: StrictBool, int: StrictInt, float: Num, str: StrictStr}[hint]
    # the declaration checks the value (type, bounds, pattern, its own check)
    # in its own words, so YAML, the CLI and the API refuse it alike
    return Annotated[base, BeforeValidator(_declared(hint, spec))]


def _declared(hint: type, spec: OptionSpec):
    """A pydantic before-validator that runs the option's own check
    (:func:`fixturegen.declare._convert`: type, finiteness, bounds), so YAML,
    the CLI and the Python API refuse a value with the same words."""

    def check(value: Any) -> Any:
        try:
            _convert(value, hint, spec)
        except _Bad as exc:
            raise ValueError(str(exc)) from None
        return value

    return check


def _field(cls: type, f: dataclasses.Field) -> tuple[Any, Any]:
    """(type, FieldInfo) of one declared field, as YAML spells it."""
    spec = spec_of(f)
    default = f.default
    spelled = {stored: key for key, stored in spec.spellings.items()}
    if isinstance(default, typing.Hashable) and default in spelled:
        default = spelled[default]
    typ = _yaml_type(hints_of(cls)[f.name], spec)
    if typing.get_origin(typ) is list or typing.get_origin(typing.get_args(typ)[0]
                                                            if typing.get_args(typ) else
                                                            None) is list:
        default = _lists(default)  # a YAML list (a fixed tuple stays a tuple)
    extra: dict[str, Any] | None = {"bounds": spec.bounds()} if spec.bounds() else None
    return typ, Field(default, description=spec.doc,  # type: ignore[arg-type]
                      json_schema_extra=extra)


def _lists(value: Any) -> Any:
    return [_lists(v) for v in value] if isinstance(value, tuple) else value


_MODELS: dict[type, type[BaseModel]] = {}
_SECTION_NAMES = {SolveOptions: "SolverSection", PlateOptions: "PlateSection",
                  GridOptions: "GridSection"}


def section_model(cls: type) -> type[BaseModel]:
    """The YAML mapping of an option dataclass: same keys, defaults, bounds."""
    if cls not in _MODELS:
        # a field with a ``section`` of its own sits elsewhere in the YAML
        fields = {f.name: _field(cls, f) for f in dataclasses.fields(cls)
                  if spec_of(f).section is None or cls is ImportSettings}
        name = _SECTION_NAMES.get(cls, cls.__name__.replace("Spec", "") + "Section")
        _MODELS[cls] = create_model(name, __base__=_Model, __doc__=cls.__doc__,
                                    **fields)  # type: ignore[call-overload]
    return _MODELS[cls]


def _part_fields() -> type[BaseModel]:
    """What may differ from part to part: ImportSettings (its ``section`` fields
    grouped, e.g. ``layers``), then ``solver``, ``plate`` and the sections of plate
    fields kept apart (``part``)."""
    keys: dict[str, Any] = {}
    groups: dict[str, dict[str, Any]] = {}
    for f in dataclasses.fields(ImportSettings):
        section = spec_of(f).section
        if section is None:
            keys[f.name] = _field(ImportSettings, f)
        else:
            if section not in groups:
                groups[section] = {}
                keys[section] = None  # placeholder keeps the order of first appearance
            groups[section][f.name] = _field(ImportSettings, f)
    layers = create_model("LayersSection", __base__=_Model,
                          __doc__="Layer name patterns (fnmatch, case-insensitive).",
                          **groups.pop("layers"))  # type: ignore[call-overload]
    assert not groups, f"no YAML section for {sorted(groups)}"
    keys["layers"] = (layers, Field(layers(), description="layer name patterns"))
    solver, plate = section_model(SolveOptions), section_model(PlateOptions)
    keys["solver"] = (solver, Field(solver(), description="search options"))
    keys["plate"] = (plate, Field(plate(), description="fixture plate (docs/plate.md)"))
    for f in dataclasses.fields(PlateOptions):  # plate fields kept in a section of their own
        if (section := spec_of(f).section) is not None:
            model = section_model(hints_of(PlateOptions)[f.name])
            keys[section] = (model, Field(model(), description=spec_of(f).doc))
    grid = section_model(GridOptions)
    keys["fixture"] = (Literal[FIXTURES], Field(FIXTURES[0], description=(  # type: ignore[valid-type]
        "plate (a drilled plate) or grid (pins on a modular grid, docs/grid.md)")))
    keys["grid"] = (grid, Field(grid(), description="modular grid fixture (docs/grid.md)"))
    return create_model("PartFields", __base__=_Model,  # type: ignore[call-overload]
                        __doc__="What may differ from part to part (the top level and each "
                                "override).", **keys)


PartFields = _part_fields()
PART_KEYS = frozenset(PartFields.model_fields)


# ---------------------------------------------------------------- the run

class ReportSection(_Model):
    """Which files a run writes."""

    formats: list[StrictStr] = Field(list(DEFAULT_FORMATS), min_length=1,
                                     description="reporters per part (entry points "
                                                 "fixturegen.reporters)")
    summary_pdf: StrictBool = Field(True, description="write summary.pdf")
    summary_html: StrictBool = Field(True, description="write summary.html (a page that "
                                                       "lists the run, with previews)")
    thumbnails: StrictBool = Field(True, description="part thumbnails in summary.pdf")


_KIND_WORDS = [f"{kind} ({what})" for kind, what in KINDS.items()]
_EXECUTOR_KINDS = ", ".join(_KIND_WORDS[:-1]) + " or " + _KIND_WORDS[-1]


class Executor(_Model):
    """Where the parts are solved."""

    kind: Literal[tuple(KINDS)] = Field(  # type: ignore[valid-type]
        "process", description=_EXECUTOR_KINDS)
    workers: Annotated[StrictInt, Field(ge=1)] | None = Field(
        None, description="worker processes (null: CPU cores); dask: LocalCluster workers")
    address: StrictStr | None = Field(None, description="dask scheduler address, e.g. "
                                                        "tcp://10.0.0.5:8786 (null: a "
                                                        "LocalCluster)")
    memory_mb: Annotated[StrictInt, Field(ge=limits.MIN_MEMORY_MB)] | None = Field(
        None, description="memory limit of each worker, MB; a part over it fails with "
                          "error_kind memory (null: physical memory / workers)")

    @field_validator("address")
    @classmethod
    def _address(cls, value: str | None) -> str | None:
        if value is not None and not _ADDRESS.match(value):
            raise ValueError(f"not a scheduler address like tcp://10.0.0.5:8786 (got {value!r})")
        return value


class Override(_Model):
    """Settings for the inputs that ``match`` (checked after merging)."""

    model_config = ConfigDict(extra="allow", frozen=True)
    match: StrictStr | list[StrictStr] = Field(description="glob(s) on the input's path "
                                                           "relative to the config, or its name")


class RunSchema(PartFields):  # type: ignore[misc,valid-type]
    """A whole config document: the part keys plus the run's own."""

    inputs: list[StrictStr] = Field(min_length=1, description="globs, folders or files, "
                                                              "relative to the config")
    output: StrictStr = Field("out", description="folder for every output of the run")
    naming: StrictStr = Field("{stem}", description="output name per part; fields {stem}, "
                                                    "{name}, {parent}")
    report: ReportSection = Field(ReportSection(), description="output files")
    executor: Executor = Field(
        Executor(), description=f"{' | '.join(KINDS)}, or a mapping {{kind, workers, address}}")
    timeout: StrictFloat | None = Field(300.0, gt=0, description="seconds per part before "
                                                                 "it is stopped and recorded "
                                                                 "as failed (null or .inf: "
                                                                 "no limit)")
    resume: StrictBool = Field(False, description="skip parts whose input and settings "
                                                  "match their existing result")
    strict: StrictBool = Field(False, description="exit 1 when any part has a warning or "
                                                  "a plate that cannot be built")
    overrides: list[Override] = Field([], description="per-input settings: [{match, ...}]")

    @field_validator("timeout")
    @classmethod
    def _timeout(cls, value: float | None) -> float | None:
        if value is None or math.isinf(value):
            return None  # .inf: no limit, like null
        if value > limits.MAX_TIMEOUT:
            raise ValueError(f"must be at most {limits.MAX_TIMEOUT:g} s, or .inf or null for "
                             f"no limit (got {value:g})")
        return value

    @field_validator("naming")
    @classmethod
    def _naming(cls, value: str) -> str:
        check_naming(value)
        return value

    @field_validator("executor", mode="before")
    @classmethod
    def _executor_shorthand(cls, value: Any) -> Any:
        return {"kind": value} if isinstance(value, str) else value


# ---------------------------------------------------------------- output names

NAMING_FIELDS = ("stem", "name", "parent")
_MAX_STEM_BYTES = 200


def check_naming(naming: str) -> None:
    """Refuse a ``naming`` that could write anything but a plain file name into the
    output folder: separators, ``..``, attribute or index access in its fields."""
    fields = "{" + "}, {".join(NAMING_FIELDS) + "}"
    try:
        parsed = list(string.Formatter().parse(naming))
    except ValueError as exc:
        raise ValueError(f"not a name pattern ({exc}); fields: {fields}") from None
    for literal, fname, spec, _conv in parsed:
        if fname is not None and fname not in NAMING_FIELDS:
            raise ValueError(f"unknown field {fname!r} (fields: {fields}; no attribute or "
                             "index access)")
        if spec and "{" in spec:
            raise ValueError("nested fields are not allowed")
        bad = [c for c in ("/", "\\", "\0") if c in literal]
        if bad:
            raise ValueError(f"must make a plain file name, without {bad[0]!r} (outputs "
                             "are written into the output folder only)")
    plain_name(naming.format(stem="s", name="s.dxf", parent="p") if parsed else naming)


def plain_name(name: str) -> str:
    """``name`` when it is a plain file name (no folder, not empty, not '.' or '..')."""
    if not name.strip():
        raise ValueError("makes an empty file name")
    if name in (".", "..") or "/" in name or "\\" in name or "\0" in name or (
            os.sep in name) or (os.altsep and os.altsep in name):
        raise ValueError(f"makes {name!r}, not a plain file name (outputs are written into "
                         "the output folder only)")
    if len(os.fsencode(name)) > _MAX_STEM_BYTES:
        raise ValueError(f"makes a name of {len(os.fsencode(name))} bytes; at most "
                         f"{_MAX_STEM_BYTES} leave room for the longest output suffix in the "
                         "255 bytes file systems allow")
    return name

"""The production-run config: YAML in, a validated :class:`RunConfig` out.

The YAML is read with ``yaml.safe_load`` only (no tags that build Python
objects) and checked against a pydantic schema that forbids unknown keys.
Every problem is collected and reported together, each with the line it is on
(``production.yaml:7: solver.restarts: must be >= 1 (got 0)``), the way mkdocs
reports a config: one look at the error list fixes the whole file.

Defaults of the solver and import options are not repeated here: they are read
from :class:`~fixturegen.options.SolveOptions`, :class:`~fixturegen.options.LoadSpec`
and :class:`~fixturegen.importers.ImportSettings`, so the YAML default and the
Python default cannot drift apart.
"""

from __future__ import annotations

import dataclasses
import difflib
import fnmatch
import glob
import hashlib
import json
import math
import os
import re
import string
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    AfterValidator,
    AllowInfNan,
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    field_validator,
)
from pydantic import ValidationError as _PydanticError
from pydantic_core import ErrorDetails

from . import limits
from .errors import ConfigError
from .importers import ImportSettings
from .options import STRATEGIES, LoadSpec, SolveOptions
from .plate import PlateOptions

__all__ = ["RunConfig", "PartSettings", "Executor", "Report", "load_config", "parse_config",
           "part_settings_from", "settings_hash", "schema_rows", "schema_table",
           "DEFAULT_FORMATS"]

DEFAULT_FORMATS = ("json", "dxf", "pdf", "plate", "template")
# scheme://host:port, host:port, [ipv6]:port, inproc://host/pid/n (dask's own forms)
_ADDRESS = re.compile(r"^([a-z][a-z0-9+.-]*://)?(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+)(:\d{1,5})?"
                      r"(/[^\s]*)?$")
_GLOB_CHARS = set("*?[")


def _default(cls, name: str) -> Any:
    """The default of dataclass field ``name`` of ``cls`` (the single source)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            if f.default_factory is not dataclasses.MISSING:
                return f.default_factory()
    raise KeyError(f"{cls.__name__} has no field {name}")


def _s(name: str) -> Any:
    return _default(SolveOptions, name)


def _i(name: str) -> Any:
    return _default(ImportSettings, name)


def _l(name: str) -> Any:
    return _default(LoadSpec, name)


def _p(name: str) -> Any:
    return _default(PlateOptions, name)


# accepts ints too (1 == 1.0), refuses strings, booleans, NaN and infinities
Num = Annotated[StrictFloat, AllowInfNan(False)]
Point = tuple[Num, Num]


def _plain_polygon(points: list) -> list:
    """A polygon the solver can use: not self-crossing, some area (shapely's rules)."""
    from shapely import Polygon as _Poly
    from shapely.validation import explain_validity

    poly = _Poly(points)
    collinear = poly.area <= 0.0 and poly.length > 0 and all(
        abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) <= 1e-12 * (
            poly.length ** 2) for a, b, c in zip(points, points[1:], points[2:], strict=False))
    if poly.area <= 0.0 and (collinear or poly.length == 0):
        raise ValueError("encloses no area (its points are on one line)")
    if not poly.is_valid:
        reason = explain_validity(poly).replace("[", " at (").replace("]", ")")
        raise ValueError(f"crosses itself ({reason}); give the corners in order around it")
    if poly.area <= 0.0:
        raise ValueError("encloses no area")
    return points


Polygon = Annotated[list[Point], Field(min_length=3), AfterValidator(_plain_polygon)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Layers(_Model):
    """Layer name patterns (fnmatch, case-insensitive)."""

    links: StrictStr = Field(_i("links"), description="layers whose closed outlines are links")
    hinges: StrictStr = Field(_i("hinges"), description="layers whose marks are hinges")
    keepout: StrictStr = Field(_i("keepout"), description="layers whose outlines are keep-outs")
    include_hidden: StrictBool = Field(_i("include_hidden"),
                                       description="also read frozen and switched-off layers")


class Load(_Model):
    """External load for the load check."""

    force: Point = Field(_l("force"), description="force [fx, fy] at the reference point, N")
    moment: Num = Field(_l("moment"), description="moment about the reference point, N·mm")
    hinge_moments: list[Num] = Field(list(_l("hinge_moments")),
                                     description="one moment per hinge, N·mm")


class Solver(_Model):
    """Every :class:`~fixturegen.options.SolveOptions` field, same name, same default."""

    strategy: Literal[STRATEGIES] = Field(  # type: ignore[valid-type]
        _s("strategy"), description="default (restarts + refinement) or paper (Algorithm 1)")
    seed: StrictInt = Field(_s("seed"), ge=0, description="seed of every random choice")
    budget_s: Num | None = Field(_s("budget_s"), gt=0,
                                 description="anytime search: seconds per part, best grasp "
                                             "kept (null: fixed, machine-independent effort)")
    restarts: StrictInt = Field(_s("restarts"), ge=1,
                                description="grasps that climb to the end (best one kept)")
    starts: StrictInt = Field(_s("starts"), ge=1,
                              description="random starts, halved every 3 steps down to restarts")
    kicks: StrictInt = Field(_s("kicks"), ge=0,
                             description="perturbed copies of the best grasps climbed again, "
                                         "per round")
    candidates: StrictInt = Field(_s("candidates"), ge=10,
                                  description="target number of candidate contacts")
    spacing: Num | None = Field(_s("spacing"), gt=0,
                                description="candidate spacing along the outline, mm "
                                            "(null: outline length / candidates)")
    corner_angle_deg: Num = Field(_s("corner_angle_deg"), ge=0, le=180,
                                  description="tangent jump that makes a sharp corner, degrees")
    corner_clearance: Num | None = Field(_s("corner_clearance"), ge=0,
                                         description="no contact this close to a sharp corner, "
                                                     "mm (null: 0.5 % of the part size)")
    use_holes: StrictBool = Field(_s("use_holes"),
                                  description="allow contacts on holes other than pin holes")
    reference_point: Point | None = Field(_s("reference_point"),
                                          description="override of c [x, y], mm "
                                                      "(null: area-weighted centroid)")
    torque_scale: Num | None = Field(_s("torque_scale"), gt=0,
                                     description="override of rho, mm (null: farthest "
                                                 "outline point from c)")
    max_iterations: StrictInt = Field(_s("max_iterations"), ge=1,
                                      description="cap on improvement steps per start")
    refine: StrictBool = Field(_s("refine"), description="continuous refinement of contacts")
    pin_diameter: Num = Field(_s("pin_diameter"), ge=0, description="locator pin diameter, mm")
    pin_clearance: Num = Field(_s("pin_clearance"), ge=0,
                               description="gap a pin keeps from the other links, mm")
    check_pins: StrictBool = Field(_s("check_pins"),
                                   description="drop contacts whose pin would overlap the part")
    allowed_links: Annotated[list[Annotated[StrictInt, Field(ge=1)]],
                             Field(min_length=1)] | None = Field(
        _s("allowed_links"), description="1-based links locators may touch (null: all)")
    reachable: list[Polygon] | None = Field(
        _s("reachable"), description="polygons [[x, y], ...] a contact must lie in "
                                     "(null: anywhere)")
    keepouts: list[Polygon] = Field(list(_s("keepouts")),
                                    description="extra keep-out polygons besides the drawing's")
    min_pin_gap: Num = Field(_s("min_pin_gap"), ge=0, description="minimum gap between pins, mm")
    tolerances: StrictBool = Field(_s("tolerances"),
                                   description="compute locator tolerance intervals")
    tolerance_alpha: Num = Field(_s("tolerance_alpha"), gt=0, lt=1,
                                 description="intervals keep Q1 >= alpha * Q1_opt")
    load: Load | None = Field(_s("load"), description="external load {force, moment, "
                                                      "hinge_moments} (null: worst case only)")


Positive = Annotated[StrictFloat, Field(gt=0)]


class PlateSection(_Model):
    """The fixture plate: clamp, layout, holes and the bill of materials."""

    clamp: StrictStr = Field(_p("clamp"), pattern=r"^(auto|none|L[1-9][0-9]*)$",
                             description="auto (the locator with room for the clamp body "
                                         "and the smallest preload), none, or a locator L<k>")
    clamp_envelope: tuple[Positive, Positive] = Field(
        _p("clamp_envelope"), description="[length, width] of the clamp body, mm, from the "
                                          "clamp's pin centre outwards along the normal")
    clamp_thread: StrictStr = Field(_p("clamp_thread"),
                                    description="thread of the clamp's two mounting holes")
    clamp_designation: StrictStr = Field(_p("clamp_designation"),
                                         description="clamp in the bill of materials")
    margin: Num = Field(_p("margin"), ge=0, description="plate material round the part, "
                                                         "pins and clamp, mm")
    rotation: Literal[0, "auto"] = Field(0, description="0 (plate axes = drawing axes) or "
                                                        "auto (the smallest plate)")
    thickness: Num = Field(_p("thickness"), gt=0, description="plate thickness, mm")
    material: StrictStr = Field(_p("material"), description="plate material (bill of "
                                                            "materials)")
    fit: StrictStr = Field(_p("fit"), description="ISO fit of the pin holes")
    fit_play: Num = Field(_p("fit_play"), ge=0,
                          description="pin displacement in its hole besides position error "
                                      "(fit play + pin radius deviation), mm")
    min_tolerance: Num = Field(_p("min_tolerance"), ge=0,
                               description="warn when a hole position tolerance is below "
                                           "this, mm")
    pin: StrictStr = Field(_p("pin"), description="dowel pin designation (bill of materials)")


class PartFields(_Model):
    """What may differ from part to part (the top level and each override)."""

    layers: Layers = Field(Layers(), description="layer name patterns")
    hinge_source: Literal["layer", "holes"] = Field(
        _i("hinge_source"), description="layer (hinge marks) or holes (coincident pin holes)")
    units: Literal["mm", "cm", "m", "inch", "in", "ft", "um"] | None = Field(
        _i("units"), description="override of the drawing's $INSUNITS (null: honour it)")
    join_tol: Num | None = Field(_i("join_tol"), gt=0,
                                 description="largest gap closed when chaining open pieces, mm "
                                             "(null: 1e-4 of the drawing's extent, at least "
                                             "0.01)")
    parts: Literal["one", "each"] = Field(
        _i("parts"), description="one (the drawing is one part) or each (every group of "
                                 "hinge-joined links is a part of its own)")
    hole_tol: Num = Field(_i("hole_tol"), gt=0, description="largest distance between pin-hole "
                                                            "centres that make a hinge, mm")
    flatten_rel: Num = Field(_i("flatten_rel"), gt=0, lt=0.1,
                             description="curve flattening error relative to the part size")
    base_link: StrictStr | None = Field(_i("base_link"),
                                        description="name of the link to make link 1 "
                                                    "(null: the documented chain end)")
    solver: Solver = Field(Solver(), description="search options")
    plate: PlateSection = Field(PlateSection(), description="fixture plate (docs/plate.md)")


class Report(_Model):
    """Which files a run writes."""

    formats: list[StrictStr] = Field(list(DEFAULT_FORMATS), min_length=1,
                                     description="reporters per part (entry points "
                                                 "fixturegen.reporters)")
    summary_pdf: StrictBool = Field(True, description="write summary.pdf")
    thumbnails: StrictBool = Field(True, description="part thumbnails in summary.pdf")


class Executor(_Model):
    """Where the parts are solved."""

    kind: Literal["serial", "process", "dask"] = Field(
        "process", description="serial (in this process), process (a pool of worker "
                               "processes) or dask (a dask.distributed cluster)")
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


class Schema(PartFields):
    inputs: list[StrictStr] = Field(min_length=1, description="globs, folders or files, "
                                                              "relative to the config")
    output: StrictStr = Field("out", description="folder for every output of the run")
    naming: StrictStr = Field("{stem}", description="output name per part; fields {stem}, "
                                                    "{name}, {parent}")
    report: Report = Field(Report(), description="output files")
    executor: Executor = Field(
        Executor(), description="serial | process | dask, or a mapping {kind, workers, address}")
    timeout: StrictFloat | None = Field(300.0, gt=0, description="seconds per part before "
                                                                 "it is stopped and recorded "
                                                                 "as failed (null or .inf: "
                                                                 "no limit)")
    resume: StrictBool = Field(False, description="skip parts whose input and settings "
                                                  "match their existing result")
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


_PART_KEYS = frozenset(PartFields.model_fields)
NAMING_FIELDS = ("stem", "name", "parent")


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


_MAX_STEM_BYTES = 200


@dataclass(frozen=True)
class PartSettings:
    """The effective settings of one part: what the importer and solver get."""

    import_settings: ImportSettings
    solve_options: SolveOptions
    plate: PlateOptions = PlateOptions()


@dataclass(frozen=True)
class RunConfig:
    """A validated production run. Paths are absolute; ``inputs`` sorted."""

    path: Path | None
    base_dir: Path
    inputs: tuple[Path, ...]
    output: Path
    naming: str
    formats: tuple[str, ...]
    summary_pdf: bool
    thumbnails: bool
    executor: Executor
    timeout: float | None
    resume: bool
    parts: dict[Path, PartSettings]  # input -> its effective settings
    base_fields: dict = dataclasses.field(default_factory=dict, repr=False)
    overrides: tuple[tuple[tuple[str, ...], dict], ...] = ()

    def settings_for(self, path: Path) -> PartSettings:
        """The effective settings of any drawing (overrides matched against it)."""
        path = Path(path).resolve()
        if path in self.parts:
            return self.parts[path]
        return _resolve(self.base_fields, self.overrides, path, self.base_dir)


# ---------------------------------------------------------------- line numbers

def _line_map(node, path=(), out=None) -> dict[tuple, int]:
    """Key path -> 1-based line of the key (of the item, for sequences)."""
    out = {} if out is None else out
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            k = key.value if isinstance(key, yaml.ScalarNode) else str(key.value)
            out.setdefault(path + (k,), key.start_mark.line + 1)
            _line_map(value, path + (k,), out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out[path + (i,)] = item.start_mark.line + 1
            _line_map(item, path + (i,), out)
    return out


def _duplicates(node, path=()) -> Iterable[tuple[tuple, int]]:
    """Keys given twice in one mapping (YAML keeps the last one silently)."""
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for key, value in node.value:
            if isinstance(key, yaml.ScalarNode):
                if key.value in seen:
                    yield path + (key.value,), key.start_mark.line + 1
                seen.add(key.value)
            yield from _duplicates(value, path + (key.value,))
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            yield from _duplicates(item, path + (i,))


def _line_of(lines: dict[tuple, int], loc: Sequence) -> int:
    loc = tuple(loc)
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return 1


# ---------------------------------------------------------------- messages

def _dotted(loc: Sequence) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _got(value: Any) -> str:
    text = json.dumps(value, default=str) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _known_keys(model: type[BaseModel], loc: Sequence) -> list[str]:
    """Field names of the model found at ``loc`` (for 'did you mean')."""
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return []
        ann = field.annotation
        sub = [a for a in getattr(ann, "__args__", (ann,)) if isinstance(a, type)
               and issubclass(a, BaseModel)]
        if not sub:
            return []
        model = sub[0]
    return list(model.model_fields)


def _message(err: ErrorDetails, model: type[BaseModel]) -> tuple[tuple, str]:
    """(location, human message) for one pydantic error."""
    loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and (
        p.startswith(("function-", "literal[")) or p in ("str", "list[str]"))))
    kind, ctx, value = err["type"], err.get("ctx") or {}, err.get("input")
    if kind == "extra_forbidden":
        known = _known_keys(model, loc[:-1])
        near = difflib.get_close_matches(str(loc[-1]), known, n=1)
        hint = f"did you mean '{near[0]}'?" if near else f"known keys: {', '.join(known)}"
        return loc, f"unknown key ({hint})"
    if kind == "missing":
        if loc and isinstance(loc[-1], int):
            return loc[:-1], "expected a point [x, y] (two numbers)"
        return loc, "required key is missing"
    if kind == "too_long":
        return loc, f"expected a point [x, y] (two numbers) (got {_got(value)})"
    if kind == "value_error":
        return loc, str(ctx.get("error", err["msg"]))
    if kind == "finite_number":
        return loc, f"must be a finite number (got {_got(value)})"
    simple = {
        "int_type": "expected an integer", "float_type": "expected a number",
        "bool_type": "expected true or false", "string_type": "expected a string",
        "list_type": "expected a list", "tuple_type": "expected a list",
        "model_type": "expected a mapping of keys", "dict_type": "expected a mapping of keys",
        "model_attributes_type": "expected a mapping of keys",
        "int_from_float": "expected an integer",
    }
    if kind in simple:
        return loc, f"{simple[kind]} (got {_got(value)})"
    bounds = {"greater_than_equal": (">=", "ge"), "greater_than": (">", "gt"),
              "less_than_equal": ("<=", "le"), "less_than": ("<", "lt")}
    if kind in bounds:
        op, key = bounds[kind]
        return loc, f"must be {op} {ctx.get(key)} (got {_got(value)})"
    if kind == "literal_error":
        return loc, f"must be one of {ctx.get('expected')} (got {_got(value)})"
    if kind == "too_short":
        n = ctx.get("min_length")
        what = "item" if n == 1 else "items"
        return loc, f"needs at least {n} {what} (got {ctx.get('actual_length')})"
    return loc, f"{err['msg'][0].lower()}{err['msg'][1:]} (got {_got(value)})"


class _Problems:
    """Collects ``file:line: key: message`` lines, in file order."""

    def __init__(self, name: str, lines: dict[tuple, int]) -> None:
        self.name, self.lines = name, lines
        self.items: list[tuple[int, str]] = []

    def add(self, loc: Sequence, message: str, line: int | None = None) -> None:
        line = line if line is not None else _line_of(self.lines, loc)
        entry = (line, f"{self.name}:{line}: {_dotted(loc)}: {message}")
        if entry not in self.items:
            self.items.append(entry)

    def add_pydantic(self, exc: _PydanticError, prefix: tuple = (),
                     model: type[BaseModel] = Schema) -> None:
        for err in exc.errors():
            loc, msg = _message(err, model)
            self.add(prefix + loc, msg)

    def raise_if_any(self) -> None:
        if not self.items:
            return
        lines = [text for _, text in sorted(self.items, key=lambda t: t[0])]
        n = len(lines)
        head = lines[0] if n == 1 else f"{self.name}: {n} problems in the config"
        raise ConfigError("\n".join([head] + (lines if n > 1 else [])))


# ---------------------------------------------------------------- loading

class _Aliases(yaml.composer.ComposerError):
    """An alias that refers to itself or expands to too many values."""


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` (same tags, same objects) that

    - refuses an alias inside the node it names (a recursive structure) and
      aliases that add more than ``limits.MAX_ALIAS_VALUES`` values in all (an
      alias bomb: a few hundred bytes that expand to billions of values), while
      composing, before anything walks the expanded tree;
    - reads every float form YAML users write (``1e-05``, ``1E5``, ``.5``), not
      only YAML 1.1's, which needs a dot.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._sizes: dict[int, int] = {}  # id(node) -> values in it, aliases expanded
        self._open: set[str] = set()  # anchors of the nodes being composed
        self._added = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            anchor = event.anchor
            if anchor in self._open:
                raise _Aliases(None, None, f"recursive alias *{anchor} (it is inside the "
                                           f"value &{anchor} it names)", event.start_mark)
            node = self.anchors.get(anchor)
            self._added += self._sizes.get(id(node), 1)
            if self._added > limits.MAX_ALIAS_VALUES:
                raise _Aliases(None, None, "aliases expand to more than "
                                           f"{limits.MAX_ALIAS_VALUES:,} values (an alias "
                                           "bomb?)", event.start_mark)
            return super().compose_node(parent, index)
        event = self.peek_event()
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self._open.add(anchor)
        try:
            node = super().compose_node(parent, index)
        finally:
            if anchor is not None:
                self._open.discard(anchor)
        if isinstance(node, yaml.SequenceNode):
            size = 1 + sum(self._sizes.get(id(c), 1) for c in node.value)
        elif isinstance(node, yaml.MappingNode):
            size = 1 + sum(self._sizes.get(id(k), 1) + self._sizes.get(id(v), 1)
                           for k, v in node.value)
        else:
            size = 1
        self._sizes[id(node)] = min(size, limits.MAX_ALIAS_VALUES + 1)
        return node


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+
                   |\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?)$""", re.X),
    list("-+0123456789."))


def _read_yaml(text: str, name: str) -> tuple[Any, dict[tuple, int], list]:
    """Safe-load the document and map its keys to lines; YAML errors -> ConfigError."""
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except _Aliases as exc:
        line = exc.problem_mark.line + 1 if exc.problem_mark else 1
        raise ConfigError(f"{name}:{line}: YAML: {exc.problem}") from None
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 1
        tag = ""
        if exc.problem and "tag" in exc.problem:
            tag = exc.problem.split("tag", 1)[1].strip().strip("'")
        what = f"unsupported YAML tag {tag}" if tag else f"YAML: {exc.problem}"
        raise ConfigError(f"{name}:{line}: {what} (only plain YAML values are allowed: "
                          "mappings, lists, strings, numbers, booleans, null)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else 1
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        context = getattr(exc, "context", None)
        more = f" ({context})" if context else ""
        raise ConfigError(f"{name}:{line}: YAML syntax error: {problem}{more}") from None
    return data, (_line_map(node) if node is not None else {}), list(
        _duplicates(node) if node is not None else ())


def _merge(base: dict, extra: dict) -> dict:
    """Deep merge of plain mappings (``extra`` wins)."""
    out = dict(base)
    for k, v in extra.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _tuples(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def part_settings_from(fields: PartFields) -> PartSettings:
    """Map the validated YAML onto the importer's and the solver's dataclasses."""
    imp = ImportSettings(links=fields.layers.links, hinges=fields.layers.hinges,
                         keepout=fields.layers.keepout, hinge_source=fields.hinge_source,
                         join_tol=None if fields.join_tol is None else float(fields.join_tol),
                         hole_tol=float(fields.hole_tol),
                         flatten_rel=float(fields.flatten_rel), units=fields.units,
                         base_link=fields.base_link, parts=fields.parts,
                         include_hidden=fields.layers.include_hidden)
    raw = fields.solver.model_dump()
    load = raw.pop("load")
    kwargs = {k: _tuples(v) for k, v in raw.items()}
    for k in ("spacing", "corner_clearance", "torque_scale"):
        if kwargs[k] is not None:
            kwargs[k] = float(kwargs[k])
    for k in ("corner_angle_deg", "pin_diameter", "pin_clearance", "min_pin_gap",
              "tolerance_alpha"):
        kwargs[k] = float(kwargs[k])
    if load is not None:
        kwargs["load"] = LoadSpec(force=(float(load["force"][0]), float(load["force"][1])),
                                  moment=float(load["moment"]),
                                  hinge_moments=tuple(float(m) for m in load["hinge_moments"]))
    pl = fields.plate.model_dump()
    plate = PlateOptions(**{**pl, "rotation": str(pl["rotation"]),
                            "clamp_envelope": tuple(map(float, pl["clamp_envelope"])),
                            **{k: float(pl[k]) for k in ("margin", "thickness", "fit_play",
                                                         "min_tolerance")}})
    return PartSettings(imp, SolveOptions(**kwargs), plate)


def _expand(entry: str, base: Path, suffixes: Sequence[str]) -> list[Path]:
    p = Path(os.path.expanduser(entry))
    p = p if p.is_absolute() else base / p
    if _GLOB_CHARS & set(entry):
        found = [Path(f) for f in glob.glob(str(p), recursive=True)]
        return [f for f in found if f.is_file()]
    if p.is_dir():
        return sorted(f for f in p.iterdir() if f.is_file() and f.suffix.lower() in suffixes)
    return [p] if p.is_file() else []


def _importer_suffixes() -> tuple[str, ...]:
    try:
        from .plugins import IMPORTERS, load_group

        return tuple(s for imp in load_group(IMPORTERS).values() for s in imp.suffixes)
    except Exception:  # noqa: BLE001 - a broken plugin must not hide the config problems
        return (".dxf",)


def _reporter_names() -> set[str]:
    from importlib.metadata import entry_points

    from .plugins import REPORTERS

    return {ep.name for ep in entry_points(group=REPORTERS)}


def printable(text: str) -> str:
    """``text`` as valid Unicode: a file name that is not valid UTF-8 (held by
    Python with surrogate escapes) shows its bad bytes as ``\\xNN``, so it can be
    printed and written into UTF-8 summaries."""
    return os.fsencode(text).decode("utf-8", "backslashreplace") if any(
        "\udc80" <= c <= "\udcff" for c in text) else text


def display_path(path: Path, base: Path) -> str:
    """A path as the user wrote it: relative to the config's folder when inside it."""
    try:
        return path.relative_to(base).as_posix()
    except ValueError:
        return path.as_posix()


def _matches(patterns: Sequence[str], path: Path, base: Path) -> bool:
    rel = display_path(path, base).lower()
    return any(fnmatch.fnmatchcase(rel, pat.lower()) or
               fnmatch.fnmatchcase(path.name.lower(), pat.lower()) for pat in patterns)


def _drop_own_outputs(found_by, out_dir: Path, formats: Sequence[str],
                      problems: _Problems) -> list[Path]:
    """The inputs without the run's own outputs (``out/PART.fixture.dxf`` found by a
    recursive glob, or by ``output: .``). Nothing else is dropped: a file named
    explicitly that is an output, or a glob that finds only outputs, is an error."""
    from .batch import _suffixes

    summaries = ("summary.json", "summary.csv", "summary.pdf")

    try:
        own = tuple(s for s in _suffixes(formats).values() if s)
    except Exception:  # noqa: BLE001 - an unknown reporter is reported on its own
        own = ()

    def is_output(p: Path) -> bool:
        return p.is_relative_to(out_dir) and (
            p.name in summaries or any(p.name.lower().endswith(s.lower()) for s in own))

    inputs: list[Path] = []
    for i, entry, found in found_by:
        keep = [p for p in found if not is_output(p)]
        if found and not keep:
            what = ("finds only outputs" if _GLOB_CHARS & set(entry) or len(found) > 1
                    else "is an output")
            problems.add(("inputs", i), f"{entry!r} {what} of this run (in the output "
                                        f"folder {out_dir})")
        inputs.extend(keep)
    return inputs


def parse_config(text: str, *, name: str = "config.yaml", base_dir: Path | None = None,
                 require_inputs: bool = True, path: Path | None = None) -> RunConfig:
    """Validate a config document; raise one :class:`ConfigError` listing every problem."""
    base = (base_dir or Path.cwd()).resolve()
    data, lines, dups = _read_yaml(text, name)
    problems = _Problems(name, lines)
    if data is None and not require_inputs:
        data = {}
    if not isinstance(data, dict):
        got = "nothing (empty file)" if data is None else f"a {type(data).__name__}"
        raise ConfigError(f"{name}:1: the config must be a mapping of keys like "
                          f"'inputs:' and 'output:' (got {got})")
    for loc, line in dups:
        problems.add(loc, "key given twice (the later one would silently win)", line)
    if not require_inputs:  # solve/check: the drawing comes from the command line
        data = {**data, "inputs": ["-"]}
    schema = None
    try:
        schema = Schema.model_validate(data)
    except _PydanticError as exc:
        problems.add_pydantic(exc)
    report = data.get("report")
    formats = report.get("formats") if isinstance(report, dict) else None
    known = _reporter_names()
    if isinstance(formats, list) and known:
        for i, fmt in enumerate(formats):
            if isinstance(fmt, str) and fmt not in known:
                problems.add(("report", "formats", i),
                             f"unknown reporter {fmt!r} (known: {', '.join(sorted(known))})")
    # Each override is merged onto the top level and validated as a whole.
    base_part = {k: v for k, v in data.items() if k in _PART_KEYS}
    for i, ov in enumerate(data.get("overrides") or []):
        if not isinstance(ov, dict):
            continue
        own = {k: v for k, v in ov.items() if k != "match"}
        merged = _merge(base_part, own)
        try:
            PartFields.model_validate(merged)
        except _PydanticError as exc:
            for err in exc.errors():
                loc, msg = _message(err, PartFields)
                node = own
                from_override = True
                for part in loc:
                    if isinstance(node, dict) and part in node:
                        node = node[part]
                    elif isinstance(node, list) and isinstance(part, int) and part < len(node):
                        node = node[part]
                    else:
                        from_override = False
                        break
                if from_override:
                    problems.add(("overrides", i) + loc, msg)
    found_by: list[tuple[int, str, list[Path]]] = []
    entries = data.get("inputs") if require_inputs else None
    if isinstance(entries, list):
        suffixes = _importer_suffixes()
        for i, entry in enumerate(entries):
            if not isinstance(entry, str):
                continue
            found = _expand(entry, base, suffixes)
            if not found:
                what = "no file matches" if _GLOB_CHARS & set(entry) else "no such file or folder"
                problems.add(("inputs", i), f"{what}: {entry!r} (relative to {base})")
            found_by.append((i, entry, [f.resolve() for f in found]))
    if schema is None:
        problems.raise_if_any()
        raise AssertionError("unreachable")  # pragma: no cover
    out_dir = Path(os.path.expanduser(schema.output))
    out_dir = (out_dir if out_dir.is_absolute() else base / out_dir).resolve()
    inputs = _drop_own_outputs(found_by, out_dir, schema.report.formats, problems)
    inputs = sorted(set(inputs), key=lambda p: (display_path(p, base).lower(), str(p)))
    overrides = tuple(
        (tuple([ov.match] if isinstance(ov.match, str) else ov.match),
         {k: v for k, v in data["overrides"][i].items() if k in _PART_KEYS})
        for i, ov in enumerate(schema.overrides))
    parts: dict[Path, PartSettings] = {}
    problems.raise_if_any()
    try:
        _resolve(base_part, (), base, base)  # the top level alone
        for p in inputs:
            parts[p] = _resolve(base_part, overrides, p, base)
    except ConfigError as exc:
        problems.add((), str(exc))
    problems.raise_if_any()
    executor = schema.executor
    return RunConfig(
        path=path, base_dir=base, inputs=tuple(parts), output=out_dir, naming=schema.naming,
        formats=tuple(schema.report.formats),
        summary_pdf=schema.report.summary_pdf, thumbnails=schema.report.thumbnails,
        executor=executor, timeout=None if schema.timeout is None else float(schema.timeout),
        resume=schema.resume, parts=parts, base_fields=base_part, overrides=overrides)


def _resolve(base_part: dict, overrides, path: Path, base_dir: Path) -> PartSettings:
    """Merge the overrides that match ``path`` (in order) onto the top level."""
    merged = base_part
    for patterns, own in overrides:
        if _matches(patterns, path, base_dir):
            merged = _merge(merged, own)
    try:
        return part_settings_from(PartFields.model_validate(merged))
    except _PydanticError as exc:  # checked per override already; kept for safety
        raise ConfigError(f"settings for {path.name}: {exc.errors()[0]['msg']}") from None


def load_config(path: str | os.PathLike, *, require_inputs: bool = True) -> RunConfig:
    """Read and validate a config file (paths inside are relative to it)."""
    path = Path(path)
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{name}: no such config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{name}: cannot read config ({exc})") from None
    return parse_config(text, name=name, base_dir=path.resolve().parent,
                        require_inputs=require_inputs, path=path.resolve())


def default_part_settings() -> PartSettings:
    """The settings of a part when no config is given."""
    return PartSettings(ImportSettings(), SolveOptions())


def settings_hash(settings: PartSettings, formats: Sequence[str], version: str) -> str:
    """SHA-256 of everything that decides a part's outputs (resume compares it).

    Run-level settings (executor, workers, timeout) are left out: they do not
    change what a part's files contain.
    """
    doc = {"import": dataclasses.asdict(settings.import_settings),
           "solve": dataclasses.asdict(settings.solve_options),
           "plate": dataclasses.asdict(settings.plate),
           "formats": list(formats), "version": version}
    text = json.dumps(doc, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


# ---------------------------------------------------------------- docs

def _fmt_default(value: Any) -> str:
    if isinstance(value, BaseModel):
        return ""
    if isinstance(value, tuple):
        value = list(value)
    return json.dumps(value)


def schema_rows(model: type[BaseModel] = Schema, prefix: str = "") -> list[tuple[str, str, str]]:
    """(key, default, description) for every option, sections flattened."""
    rows = []
    for name, field in model.model_fields.items():
        key = f"{prefix}{name}"
        ann = field.annotation
        sub = [a for a in getattr(ann, "__args__", (ann,))
               if isinstance(a, type) and issubclass(a, BaseModel)]
        default = "(required)" if field.is_required() else _fmt_default(field.default)
        if sub and sub[0] is not Override:
            rows.append((key, "" if isinstance(field.default, BaseModel) else default,
                         field.description or ""))
            rows.extend(schema_rows(sub[0], key + "."))
        else:
            rows.append((key, default, field.description or ""))
    return rows


def schema_table() -> str:
    """The markdown option table of docs/config.md (a test keeps the docs equal to it)."""
    out = ["| key | default | meaning |", "|---|---|---|"]
    for key, default, desc in schema_rows():
        d = f"`{default}`" if default and default != "(required)" else default
        out.append(f"| `{key}` | {d} | {desc.replace('|', '/')} |")
    return "\n".join(out) + "\n"

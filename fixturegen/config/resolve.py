"""Resolution: a validated document becomes a :class:`RunConfig` of real files.

Globs, folders and files become sorted inputs (the run's own outputs left
out); each input gets its effective settings, the overrides that match it
merged onto the top level, as the option dataclasses the importer, solver and
plate get. Kept apart from the schema and the YAML reading so each can be
read (and changed) alone.
"""

from __future__ import annotations

import dataclasses
import os
import stat
import typing
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import limits
from ..declare import hints_of, spec_of
from ..errors import ConfigError
from ..options import Fixture, GridOptions, ImportSettings, PlateOptions, SolveOptions
from .inputs import display_path, drop_own_outputs, find_inputs, matches
from .reading import Problems, PydanticError, message, read_yaml
from .schema import PART_KEYS, Executor, PartFields, RunSchema
from .settings import PartSettings

__all__ = ["RunConfig", "load_config", "parse_config", "part_settings_from"]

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
    summary_html: bool = True
    strict: bool = False

    def settings_for(self, path: Path) -> PartSettings:
        """The effective settings of any drawing (overrides matched against it)."""
        path = Path(path).resolve()
        if path in self.parts:
            return self.parts[path]
        return _resolve(self.base_fields, self.overrides, path, self.base_dir)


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


def _build(cls: type, values: dict) -> Any:
    """An option dataclass from its validated YAML mapping (nested ones too);
    the dataclass casts numbers to their declared type."""
    hints = hints_of(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        value = values[f.name]
        inner = [a for a in typing.get_args(hints[f.name]) or (hints[f.name],)
                 if dataclasses.is_dataclass(a)]
        if inner and isinstance(value, dict):
            value = _build(inner[0], value)  # type: ignore[arg-type]
        kwargs[f.name] = _tuples(value)
    return cls(**kwargs)


def part_settings_from(fields: Any) -> PartSettings:
    """Map the validated YAML (a ``PartFields``) onto the importer's, the solver's
    and the plate's dataclasses."""
    raw = fields.model_dump()
    flat = {f.name: raw[spec.section][f.name] if (spec := spec_of(f)).section else raw[f.name]
            for f in dataclasses.fields(ImportSettings)}
    plate = dict(raw["plate"])
    for f in dataclasses.fields(PlateOptions):  # top-level sections of plate fields (part:)
        if (section := spec_of(f).section) is not None:
            plate[f.name] = raw[section]
    return PartSettings(_build(ImportSettings, flat), _build(SolveOptions, raw["solver"]),
                        _build(PlateOptions, plate), _build(GridOptions, raw["grid"]),
                        Fixture(raw["fixture"]))


def parse_config(text: str, *, name: str = "config.yaml", base_dir: Path | None = None,
                 require_inputs: bool = True, path: Path | None = None) -> RunConfig:
    """Validate a config document; raise one :class:`ConfigError` listing every problem."""
    base = (base_dir or Path.cwd()).resolve()
    data, lines, dups = read_yaml(text, name)
    problems = Problems(name, lines)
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
        schema = RunSchema.model_validate(data)
    except PydanticError as exc:
        problems.add_pydantic(exc)
    _check_reporters(data.get("report"), problems)
    base_part = {k: v for k, v in data.items() if k in PART_KEYS}
    _check_overrides(data.get("overrides"), base_part, problems)
    found_by = find_inputs(data.get("inputs") if require_inputs else None, base, problems)
    if schema is None:
        problems.raise_if_any()
        raise AssertionError("unreachable")  # pragma: no cover
    out_dir = Path(os.path.expanduser(schema.output))
    out_dir = (out_dir if out_dir.is_absolute() else base / out_dir).resolve()
    inputs = drop_own_outputs(found_by, out_dir, schema.report.formats, problems)
    inputs = sorted(set(inputs), key=lambda p: (display_path(p, base).lower(), str(p)))
    overrides = tuple(
        (tuple([ov.match] if isinstance(ov.match, str) else ov.match),
         {k: v for k, v in data["overrides"][i].items() if k in PART_KEYS})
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
        resume=schema.resume, parts=parts, base_fields=base_part, overrides=overrides,
        summary_html=schema.report.summary_html, strict=schema.strict)


def _check_reporters(report: Any, problems: Problems) -> None:
    """Every format names an installed reporter."""
    formats = report.get("formats") if isinstance(report, dict) else None
    known = _reporter_names()
    if isinstance(formats, list) and known:
        for i, fmt in enumerate(formats):
            if isinstance(fmt, str) and fmt not in known:
                problems.add(("report", "formats", i),
                             f"unknown reporter {fmt!r} (known: {', '.join(sorted(known))})")


def _reporter_names() -> set[str]:
    from ..plugins import REPORTERS, plugin_names

    return set(plugin_names(REPORTERS))


def _check_overrides(overrides: Any, base_part: dict, problems: Problems) -> None:
    """Each override merged onto the top level is valid; a problem is reported at
    the override's own key (one the top level has is reported there)."""
    for i, ov in enumerate(overrides or []):
        if not isinstance(ov, dict):
            continue
        own = {k: v for k, v in ov.items() if k != "match"}
        try:
            PartFields.model_validate(_merge(base_part, own))
        except PydanticError as exc:
            for err in exc.errors():
                loc, msg = message(err, PartFields)
                if _has(own, loc):
                    problems.add(("overrides", i) + loc, msg)


def _has(node: Any, loc: Sequence) -> bool:
    """``loc`` leads to a value given in ``node``."""
    for part in loc:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            return False
    return True


def _resolve(base_part: dict, overrides, path: Path, base_dir: Path) -> PartSettings:
    """Merge the overrides that match ``path`` (in order) onto the top level."""
    merged = base_part
    for patterns, own in overrides:
        if matches(patterns, path, base_dir):
            merged = _merge(merged, own)
    try:
        settings = part_settings_from(PartFields.model_validate(merged))
    except PydanticError as exc:  # checked per override already; kept for safety
        raise ConfigError(f"settings for {path.name}: {exc.errors()[0]['msg']}") from None
    return _with_catalogue(settings, base_dir)


def _with_catalogue(settings: PartSettings, base_dir: Path) -> PartSettings:
    """``plate.clamp_catalog`` made absolute (relative to the config) and read once
    here, so a bad catalogue stops the run before any part (exit 2)."""
    name = settings.plate.clamp_catalog
    if name is None:
        return settings
    from .catalog import load_catalogue

    path = Path(os.path.expanduser(name))
    path = path if path.is_absolute() else base_dir / path
    load_catalogue(path)
    return dataclasses.replace(settings, plate=settings.plate.with_changes(
        clamp_catalog=str(path.resolve())))


def _open_config(path: Path):
    """The config file for reading. A named pipe is opened without waiting: a
    plain ``open`` blocks until some program writes to it, forever if none
    does (one that is writing, as ``--config /dev/stdin`` does, is read as usual;
    with no writer the config reads as empty)."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def load_config(path: str | os.PathLike, *, require_inputs: bool = True) -> RunConfig:
    """Read and validate a config file (paths inside are relative to it)."""
    path = Path(path)
    name = str(path)
    if path.is_dir():
        raise ConfigError(f"{name}: is a folder, not a config file")
    try:
        with _open_config(path) as fh:  # bounded: /dev/zero or a huge file never ends
            data = fh.read(limits.MAX_CONFIG_BYTES + 1)
        if not data and stat.S_ISFIFO(path.stat().st_mode):
            raise ConfigError(f"{name}: a named pipe that nothing writes to, not a "
                              "config file")
        if len(data) > limits.MAX_CONFIG_BYTES:
            raise ConfigError(f"{name}: the config is larger than "
                              f"{limits.MAX_CONFIG_BYTES / 1e6:g} MB (limit "
                              "MAX_CONFIG_BYTES); is it a config file?")
        text = data.decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{name}: no such config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{name}: cannot read config ({exc})") from None
    return parse_config(text, name=name, base_dir=path.resolve().parent,
                        require_inputs=require_inputs, path=path.resolve())

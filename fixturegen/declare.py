"""``option()``: each setting declared once — type, default, bounds, choices, doc.

The frozen dataclasses of :mod:`fixturegen.options` declare every field with
:func:`option`. The same metadata checks a value built in Python
(:meth:`Options.__post_init__`) and, in :mod:`fixturegen.config`, builds the
YAML schema and the docs table; so Python and YAML accept the same values and
refuse the others with the same words (``kicks: must be >= 0 (got -5)``).
Plain dataclasses only: the core reads no YAML and imports no pydantic.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import numbers
import re
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Annotated, Any

from .errors import ConfigError

__all__ = ["OptionSpec", "option", "spec_of", "hints_of", "Options", "SimplePolygon",
           "SIMPLE_POLYGON", "got", "one_of", "plain_polygon", "pattern_message"]

_META = "fixturegen.option"
SIMPLE_POLYGON = "simple polygon"  # marker of a polygon the solver can use


@dataclass(frozen=True)
class OptionSpec:
    """What one field accepts. Bounds of a tuple field apply to each of its numbers.

    section: the YAML mapping the key sits in, when it is not the one that
        mirrors the dataclass (``links`` of ImportSettings is ``layers.links``).
    spellings: YAML/Python spelling -> stored value (``0`` -> ``"0"``).
    """

    doc: str
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple | None = None
    pattern: str | None = None
    min_items: int | None = None
    section: str | None = None
    pattern_words: str | None = None
    spellings: Mapping[Any, Any] = field(default_factory=dict)
    check: Callable[[Any], Any] | None = None  # raises ValueError(message) on a bad value

    def bounds(self) -> dict[str, float]:
        return {k: v for k in ("ge", "gt", "le", "lt") if (v := getattr(self, k)) is not None}


def option(default: Any, *, doc: str, ge: float | None = None, gt: float | None = None,
           le: float | None = None, lt: float | None = None, choices: tuple | None = None,
           pattern: str | None = None, pattern_words: str | None = None,
           min_items: int | None = None, section: str | None = None,
           spellings: Mapping[Any, Any] | None = None,
           check: Callable[[Any], Any] | None = None) -> Any:
    """A dataclass field with its default and :class:`OptionSpec` metadata.

    ``pattern_words`` says in words what ``pattern`` accepts, for the messages;
    ``check`` is a last test of a string that passed the rest (it raises
    ValueError with the message), run by Python and YAML alike."""
    spec = OptionSpec(doc=doc, ge=ge, gt=gt, le=le, lt=lt, choices=choices, pattern=pattern,
                      min_items=min_items, section=section, pattern_words=pattern_words,
                      spellings=dict(spellings or {}), check=check)
    if pattern is not None:
        _PATTERN_WORDS[pattern] = pattern_words or f"a string matching {pattern!r}"
    return field(default=default, metadata={_META: spec})


_PATTERN_WORDS: dict[str, str] = {}


def pattern_message(pattern: str, value: Any) -> str:
    """What a string refused by a declared ``pattern`` should have been."""
    return f"must be {_PATTERN_WORDS.get(pattern, repr(pattern))} (got {got(value)})"


def spec_of(f: dataclasses.Field) -> OptionSpec:
    """The declaration of a field made with :func:`option`."""
    return f.metadata[_META]


def hints_of(cls: type) -> dict[str, Any]:
    """Resolved field types of ``cls`` (``Annotated`` markers kept), worked out once."""
    if cls not in _HINTS:
        _HINTS[cls] = typing.get_type_hints(cls, include_extras=True)
    return _HINTS[cls]


_HINTS: dict[type, dict[str, Any]] = {}


def got(value: Any) -> str:
    """A value as the user wrote it, short enough for a one-line message."""
    text = json.dumps(value, default=str) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def one_of(choices: tuple) -> str:
    """``'a', 'b' or 'c'`` (the words of the YAML messages)."""
    items = [repr(c) for c in choices]
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def plain_polygon(points: list) -> list:
    """``points`` when they make a polygon the solver can use: not self-crossing, some
    area (shapely's rules); else ValueError saying what is wrong."""
    from shapely import Polygon as ShapelyPolygon
    from shapely.validation import explain_validity

    poly = ShapelyPolygon(points)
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


SimplePolygon = Annotated[tuple[tuple[float, float], ...], SIMPLE_POLYGON]

_OPS = {"ge": (">=", lambda v, b: v >= b), "gt": (">", lambda v, b: v > b),
        "le": ("<=", lambda v, b: v <= b), "lt": ("<", lambda v, b: v < b)}


class _Bad(Exception):
    """One refused value (its message; the field name is added by the caller)."""


def _convert(value: Any, hint: Any, spec: OptionSpec) -> Any:
    """``value`` checked against ``hint`` and ``spec``, in its stored form."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is Annotated:
        out = _convert(value, args[0], spec)
        if SIMPLE_POLYGON in args[1:]:
            if len(out) < 3:
                raise _Bad(f"needs at least 3 items (got {len(out)})")
            try:
                plain_polygon([list(p) for p in out])
            except ValueError as exc:
                raise _Bad(str(exc)) from None
        return out
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _convert(value, inner, spec)
    for key, stored in spec.spellings.items():
        if type(value) is type(key) and value == key:
            value = stored
    original = value
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        if not isinstance(value, hint):
            raise _Bad(f"expected a {hint.__name__} (got {got(value)})")
        return value
    if origin is tuple:
        if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__iter__"):
            raise _Bad(f"expected a list (got {got(value)})")
        items = list(value)
        if len(args) == 2 and args[1] is Ellipsis:
            if spec.min_items is not None and len(items) < spec.min_items:
                what = "item" if spec.min_items == 1 else "items"
                raise _Bad(f"needs at least {spec.min_items} {what} (got {len(items)})")
            return tuple(_convert(v, args[0], spec) for v in items)
        if len(items) != len(args):
            raise _Bad(f"expected a point [x, y] (two numbers) (got {got(value)})"
                       if len(args) == 2 else f"expected {len(args)} items (got {got(value)})")
        return tuple(_convert(v, a, spec) for v, a in zip(items, args, strict=True))
    if hint is bool:
        if not isinstance(value, bool):
            raise _Bad(f"expected true or false (got {got(value)})")
        return value
    if spec.choices is not None and not (isinstance(value, typing.Hashable)
                                         and value in spec.choices):
        shown = tuple(next((k for k, s in spec.spellings.items() if s == c), c)
                      for c in spec.choices)
        raise _Bad(f"must be one of {one_of(shown)} (got {got(original)})")
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        return hint(value)  # a policy: checked here once, compared as a member after
    if hint is str:
        if not isinstance(value, str):
            raise _Bad(f"expected a string (got {got(value)})")
        if spec.pattern is not None and not re.match(spec.pattern, value):
            raise _Bad(pattern_message(spec.pattern, value))
        if spec.check is not None:
            try:
                spec.check(value)
            except ValueError as exc:
                raise _Bad(str(exc)) from None
    elif hint is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise _Bad(f"expected an integer (got {got(value)})")
        value = int(value)
    elif hint is float:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise _Bad(f"expected a number (got {got(value)})")
        value = float(value)
        if not math.isfinite(value):
            raise _Bad(f"must be a finite number (got {got(original)})")
    if hint in (int, float):
        for key, bound in spec.bounds().items():
            op, ok = _OPS[key]
            if not ok(value, bound):
                bound = float(bound) if hint is float else bound  # as YAML says it
                raise _Bad(f"must be {op} {bound} (got {got(original)})")
    return value


class Options:
    """Base of the option dataclasses: validation and ``with_changes`` from the
    :func:`option` declarations. Numbers are stored as the declared type
    (``pin_diameter=6`` keeps ``6.0``), sequences as tuples."""

    def __post_init__(self) -> None:
        problems = []
        hints = hints_of(type(self))
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            try:
                new = _convert(value, hints[f.name], spec_of(f))
            except _Bad as exc:
                problems.append(f"{f.name}: {exc}")
                continue
            if new is not value:
                object.__setattr__(self, f.name, new)
        if problems:
            raise ConfigError(f"{type(self).__name__}: " + "; ".join(problems))

    def with_changes(self, **changes: Any) -> Any:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

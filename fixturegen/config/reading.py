"""Reading the YAML: safe loading, line numbers, and one message per problem.

``yaml.safe_load``'s tags only, through a loader that refuses alias bombs and
recursive aliases while composing and reads every float form users write.
Every key is mapped to its line, so each problem is reported the way mkdocs
reports a config (``production.yaml:7: solver.restarts: must be >= 1 (got 0)``),
all of them together: one look at the list fixes the whole file.
"""

from __future__ import annotations

import difflib
import re
import sys
from collections.abc import Iterable, Sequence
from typing import Any

import yaml
from pydantic import BaseModel
from pydantic import ValidationError as PydanticError
from pydantic_core import ErrorDetails

from .. import limits
from ..declare import got as _got
from ..declare import pattern_message
from ..errors import ConfigError
from .schema import RunSchema

__all__ = ["Problems", "read_yaml", "message", "PydanticError", "run_value"]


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


def message(err: ErrorDetails, model: type[BaseModel]) -> tuple[tuple, str]:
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
    if kind == "string_pattern_mismatch":
        return loc, pattern_message(str(ctx.get("pattern")), value)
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


def run_value(key: str, value: Any) -> Any:
    """A run key given outside a config (``--timeout``, ``--workers``),
    checked by the run schema's own field and refused in its words
    (:class:`ConfigError` with the message a config gets, without the key):
    one check for the YAML and the command line. ``workers`` is the
    executor's; ``timeout`` comes back None for no limit (inf)."""
    from .schema import Executor

    try:
        if key == "workers":
            return Executor.model_validate({"workers": value}).workers
        return getattr(RunSchema.model_validate({"inputs": ["-"], key: value}), key)
    except PydanticError as exc:
        err = exc.errors()[0]
        raise ConfigError(message(err, RunSchema)[1]) from None


class Problems:
    """Collects ``file:line: key: message`` lines, in file order."""

    def __init__(self, name: str, lines: dict[tuple, int]) -> None:
        self.name, self.lines = name, lines
        self.items: list[tuple[int, str]] = []

    def add(self, loc: Sequence, message: str, line: int | None = None) -> None:
        line = line if line is not None else _line_of(self.lines, loc)
        entry = (line, f"{self.name}:{line}: {_dotted(loc)}: {message}")
        if entry not in self.items:
            self.items.append(entry)

    def add_pydantic(self, exc: PydanticError, prefix: tuple = (),
                     model: type[BaseModel] = RunSchema) -> None:
        for err in exc.errors():
            loc, msg = message(err, model)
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


class _LongInt(yaml.constructor.ConstructorError):
    """An integer Python cannot turn into a string (json, messages, hashes)."""


class _TooDeep(yaml.composer.ComposerError):
    """Values nested deeper than ``limits.MAX_YAML_DEPTH`` (every walk of the
    tree, YAML's own included, would run out of stack)."""


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` (same tags, same objects) that

    - refuses an alias inside the node it names (a recursive structure) and
      aliases that add more than ``limits.MAX_ALIAS_VALUES`` values in all (an
      alias bomb: a few hundred bytes that expand to billions of values), while
      composing, before anything walks the expanded tree;
    - refuses values nested deeper than ``limits.MAX_YAML_DEPTH``;
    - reads every float form YAML users write (``1e-05``, ``1E5``, ``.5``), not
      only YAML 1.1's, which needs a dot;
    - reports an integer too long for Python to read (4,300 digits) at its line.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._sizes: dict[int, int] = {}  # id(node) -> values in it, aliases expanded
        self._open: set[str] = set()  # anchors of the nodes being composed
        self._added = 0
        self._depth = 0

    def construct_yaml_int(self, node):
        try:
            value = super().construct_yaml_int(node)
            str(value)  # hex, octal and binary forms are read, but could not be written
        except ValueError:  # more digits than sys.get_int_max_str_digits()
            raise _LongInt(None, None, f"an integer of {len(node.value):,} characters "
                           f"is too long (more than {sys.get_int_max_str_digits():,} "
                           "decimal digits)", node.start_mark) from None
        return value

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
        if self._depth >= limits.MAX_YAML_DEPTH:
            raise _TooDeep(None, None, f"values nested more than {limits.MAX_YAML_DEPTH} "
                                       "levels deep", event.start_mark)
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self._open.add(anchor)
        self._depth += 1
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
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


_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+
                   |\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?)$""", re.X),
    list("-+0123456789."))


def read_yaml(text: str, name: str) -> tuple[Any, dict[tuple, int], list]:
    """Safe-load the document and map its keys to lines; YAML errors -> ConfigError."""
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except (_Aliases, _TooDeep, _LongInt) as exc:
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



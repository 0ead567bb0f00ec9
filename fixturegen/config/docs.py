"""The option table of docs/config.md, read off the schema (a test keeps them equal).

Regenerate the docs with ``python -c 'from fixturegen.config import schema_table;
print(schema_table())'`` when an option changes.
"""

from __future__ import annotations

import json
import typing
from typing import Any

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from .schema import Override, RunSchema

__all__ = ["schema_rows", "schema_table"]


def _fmt_default(value: Any) -> str:
    if isinstance(value, BaseModel):
        return ""
    if isinstance(value, tuple):
        value = list(value)
    return json.dumps(value)


def schema_rows(model: type[BaseModel] = RunSchema, prefix: str = "") -> list[tuple[str, str, str]]:
    """(key, default, description) for every option, sections flattened."""
    return [row[:3] for row in _rows(model, prefix)]


def _rows(model: type[BaseModel], prefix: str) -> list[tuple[str, str, str, str]]:
    """(key, default, description, allowed numbers) for every option."""
    rows = []
    for name, field in model.model_fields.items():
        key = f"{prefix}{name}"
        ann = field.annotation
        sub = [a for a in getattr(ann, "__args__", (ann,))
               if isinstance(a, type) and issubclass(a, BaseModel)]
        default = "(required)" if field.is_required() else _fmt_default(field.default)
        if sub and sub[0] is not Override:
            rows.append((key, "" if isinstance(field.default, BaseModel) else default,
                         field.description or "", ""))
            rows.extend(_rows(sub[0], key + "."))
        else:
            rows.append((key, default, field.description or "", _allowed(field)))
    return rows


def _allowed(field: FieldInfo) -> str:
    """The range a number must lie in, from the option's declaration or the
    schema's own bounds (``>= 1``, ``> 0, <= 1e+06``); "" when unbounded."""
    extra = field.json_schema_extra
    bounds = dict(extra.get("bounds") or {}) if isinstance(extra, dict) else {}  # type: ignore[arg-type]
    for meta in _metadata(field):
        for key in ("ge", "gt", "le", "lt"):
            value = getattr(meta, key, None)
            if value is not None:
                bounds.setdefault(key, value)
    lo = f">= {bounds['ge']:g}" if "ge" in bounds else f"> {bounds['gt']:g}" \
        if "gt" in bounds else ""
    hi = f"<= {bounds['le']:g}" if "le" in bounds else f"< {bounds['lt']:g}" \
        if "lt" in bounds else ""
    return ", ".join(x for x in (lo, hi) if x)


def _metadata(field: FieldInfo) -> list[Any]:
    """The constraint objects of a field, those inside ``Annotated[...] | None`` too
    (every argument of its type, nested; a FieldInfo gives its own metadata)."""
    out = list(field.metadata)
    stack = [field.annotation]
    while stack:
        for arg in typing.get_args(stack.pop()):
            if isinstance(arg, FieldInfo):
                out.extend(arg.metadata)
            else:
                out.append(arg)
                stack.append(arg)
    return out


def schema_table() -> str:
    """The markdown option table of docs/config.md (a test keeps the docs equal to it)."""
    out = ["| key | default | allowed | meaning |", "|---|---|---|---|"]
    for key, default, desc, allowed in _rows(RunSchema, ""):
        d = f"`{default}`" if default and default != "(required)" else default
        out.append(f"| `{key}` | {d} | {allowed} | {desc.replace('|', '/')} |")
    return "\n".join(out) + "\n"

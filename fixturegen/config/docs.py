"""The option table of docs/config.md, read off the schema (a test keeps them equal).

Regenerate the docs with ``python -c 'from fixturegen.config import schema_table;
print(schema_table())'`` when an option changes.
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel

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

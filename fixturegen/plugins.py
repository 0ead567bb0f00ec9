"""Plugin discovery: importers and reporters are Python entry points.

The built-ins are registered the same way in ``pyproject.toml``, so a third
party adds a format by publishing a package with an entry point in the group
``fixturegen.importers`` or ``fixturegen.reporters``; nothing here changes.
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points
from typing import Any

from .errors import FixturegenError

IMPORTERS = "fixturegen.importers"
REPORTERS = "fixturegen.reporters"

#: What the built-in reporters append to a part's stem (known without loading them).
BUILTIN_SUFFIXES = {"json": ".result.json", "dxf": ".fixture.dxf", "pdf": ".report.pdf",
                    "plate": ".plate.dxf", "template": ".template.pdf"}


@cache
def load_group(group: str) -> dict[str, Any]:
    """Name -> plugin object (the entry point's class instantiated)."""
    found: dict[str, Any] = {}
    for ep in entry_points(group=group):
        obj = ep.load()
        found[ep.name] = obj() if isinstance(obj, type) else obj
    return found


def importer_for(path) -> Any:
    """The importer whose ``suffixes`` contain the file's suffix."""
    suffix = str(path).lower().rsplit(".", 1)[-1] if "." in str(path) else ""
    for imp in load_group(IMPORTERS).values():
        if f".{suffix}" in getattr(imp, "suffixes", ()):
            return imp
    known = sorted(s for imp in load_group(IMPORTERS).values() for s in imp.suffixes)
    raise FixturegenError(f"{path}: no importer for '.{suffix}' files (known: "
                          f"{', '.join(known)})")


def reporters(names=None) -> list[Any]:
    """Reporter plugins, in the given order (default: every registered one)."""
    group = load_group(REPORTERS)
    if names is None:
        return list(group.values())
    missing = [n for n in names if n not in group]
    if missing:
        raise FixturegenError(f"unknown reporter(s): {', '.join(missing)} "
                              f"(known: {', '.join(sorted(group))})")
    return [group[n] for n in names]


def output_suffixes(formats) -> dict[str, str]:
    """Reporter name -> output suffix; the reporters are loaded only for names
    that are not built in (a run's plan and its input globs need no PDF code)."""
    out = {}
    unknown = [f for f in formats if f not in BUILTIN_SUFFIXES]
    if unknown:
        for rep in reporters(unknown):
            out[rep.name] = rep.suffix
    for f in formats:
        out.setdefault(f, BUILTIN_SUFFIXES.get(f, ""))
    return out

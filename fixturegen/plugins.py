"""Plugin discovery: importers and reporters are Python entry points.

The built-ins are registered the same way in ``pyproject.toml``, so a third
party adds a format by publishing a package with an entry point in the group
``fixturegen.importers`` or ``fixturegen.reporters``; nothing here changes.

The installed metadata is scanned once per process (both groups at once) and
a plugin's module is imported only when that plugin is asked for, so writing
``result.json`` alone never imports the PDF code.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from importlib.metadata import EntryPoint

    from .importers import Importer

from .errors import FixturegenError

IMPORTERS = "fixturegen.importers"
REPORTERS = "fixturegen.reporters"



@dataclass(frozen=True)
class Builtin:
    """A built-in reporter, known without importing it: what a run plans, the help
    lists and the default formats are read from here (a test holds pyproject's
    entry points and each class's ``name`` and ``suffix`` to it)."""

    name: str
    suffix: str
    entry_point: str  # module:class, as registered in pyproject.toml
    default: bool = True  # in report.formats unless a config says otherwise
    fixture: str | None = None  # written for every part with this fixture, asked for or not
    record: bool = False  # its file is the part's record (below)


#: The built-in reporters, in the order they are registered and written.
BUILTIN_REPORTERS = (
    Builtin("json", ".result.json", "fixturegen.reporters.json:JsonReporter", record=True),
    Builtin("dxf", ".fixture.dxf", "fixturegen.reporters.dxf:DxfReporter"),
    Builtin("pdf", ".report.pdf", "fixturegen.reporters.pdf:PdfReporter"),
    Builtin("plate", ".plate.dxf", "fixturegen.reporters.plate:PlateReporter"),
    Builtin("template", ".template.pdf", "fixturegen.reporters.template:TemplateReporter"),
    Builtin("holes", ".holes.csv", "fixturegen.reporters.holes:HolesReporter"),
    Builtin("preview", ".preview.svg", "fixturegen.reporters.preview:PreviewReporter"),
    Builtin("grid", ".grid.dxf", "fixturegen.reporters.grid:GridReporter", default=False,
            fixture="grid"),
    Builtin("grid_template", ".grid-template.pdf",
            "fixturegen.reporters.grid_template:GridTemplateReporter", default=False,
            fixture="grid"),
)

#: What the built-in reporters append to a part's stem.
BUILTIN_SUFFIXES = {r.name: r.suffix for r in BUILTIN_REPORTERS}

#: The reporters a run writes when its config names none.
DEFAULT_FORMATS = tuple(r.name for r in BUILTIN_REPORTERS if r.default)

#: The reporter whose file is a part's record: a run stamps the drawing's and
#: settings' hashes into it, writes it after the part's other files (so its
#: presence says they are all there) and removes it before them; resume reads it.
RECORD = next(r.name for r in BUILTIN_REPORTERS if r.record)


@cache
def _registered() -> dict[str, dict[str, EntryPoint]]:
    """Group -> name -> entry point, for our groups, from one scan of the metadata."""
    from importlib.metadata import entry_points

    every = entry_points()
    return {group: {ep.name: ep for ep in every.select(group=group)}
            for group in (IMPORTERS, REPORTERS)}


def plugin_names(group: str) -> list[str]:
    """The registered plugin names of a group, without importing any plugin."""
    return list(_registered()[group])


@cache
def _load(group: str, name: str) -> Any:
    """The plugin object (the entry point's class instantiated)."""
    obj = _registered()[group][name].load()
    return obj() if isinstance(obj, type) else obj


def load_group(group: str) -> dict[str, Any]:
    """Name -> plugin object, every plugin of the group."""
    return {name: _load(group, name) for name in plugin_names(group)}


def importer_for(path) -> Importer:
    """The importer whose ``suffixes`` contain the file's suffix, with every method
    of the protocol (:func:`fixturegen.importers.complete`)."""
    from .importers import complete

    suffix = str(path).lower().rsplit(".", 1)[-1] if "." in str(path) else ""
    for imp in load_group(IMPORTERS).values():
        if f".{suffix}" in getattr(imp, "suffixes", ()):
            return complete(imp)
    known = sorted(s for imp in load_group(IMPORTERS).values() for s in imp.suffixes)
    raise FixturegenError(f"{path}: no importer for '.{suffix}' files (known: "
                          f"{', '.join(known)})")


def reporters(names=None) -> list[Any]:
    """Reporter plugins, in the given order (default: every registered one)."""
    known = _registered()[REPORTERS]
    if names is None:
        return list(load_group(REPORTERS).values())
    missing = [n for n in names if n not in known]
    if missing:
        raise FixturegenError(f"unknown reporter(s): {', '.join(missing)} "
                              f"(known: {', '.join(sorted(known))})")
    return [_load(REPORTERS, n) for n in names]


def part_formats(formats, fixture: str) -> list[str]:
    """The reporters of one part: those asked for, then those its fixture brings."""
    return [*formats, *(r.name for r in BUILTIN_REPORTERS
                        if r.fixture == fixture and r.name not in formats)]


def fixture_formats() -> list[str]:
    """The reporters some fixture brings along (a run may write them unasked)."""
    return [r.name for r in BUILTIN_REPORTERS if r.fixture is not None]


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

"""The production-run templates that ``fixturegen init`` writes.

A template is a YAML file in the top-level ``templates/`` folder, installed
with the package as ``fixturegen/templates/``. Its name is the file's stem and
its first line a comment, ``# `` and the one-line description that
``fixturegen init --list`` prints; adding a template is dropping such a file
there, nothing else changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import ConfigError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

__all__ = ["DEFAULT", "Template", "template", "templates", "template_folder",
           "sample_folder", "with_sample_overrides"]

#: The template ``fixturegen init`` writes when none is named.
DEFAULT = "plain"


@dataclass(frozen=True)
class Template:
    """One template: its name, its one-line description and its text."""

    name: str
    description: str
    text: str


def template_folder() -> Traversable:
    """Where the templates are: inside the installed package, or the
    ``templates/`` folder of a source checkout (an editable install)."""
    from importlib.resources import files  # not at import: --version and --help need none

    installed = files("fixturegen") / "templates"
    if installed.is_dir():
        return installed
    return Path(__file__).resolve().parents[1] / "templates"


def sample_folder() -> Traversable:
    """The sample drawings (``samples/*.dxf``, installed as ``fixturegen/samples/``)
    that ``init --samples`` copies, from the package or a source checkout."""
    from importlib.resources import files

    installed = files("fixturegen") / "samples"
    if installed.is_dir() and any(f.name.endswith(".dxf") for f in installed.iterdir()):
        return installed
    return Path(__file__).resolve().parents[1] / "samples"


#: What the samples need beyond the defaults (as samples/production.yaml says).
SAMPLE_OVERRIDES = """overrides:
  # caliper_holes.dxf is drawn without a hinge layer: its hinges are the
  # coincident round pin holes of its two legs
  - match: "caliper_holes.dxf"
    hinge_source: holes
"""


def with_sample_overrides(text: str) -> str:
    """A template's text with the samples' overrides in place of an empty
    ``overrides: []`` (or added at the end when it has no overrides key)."""
    import re

    if re.search(r"^overrides: \[\]\s*$", text, flags=re.M):
        return re.sub(r"^overrides: \[\]\s*$\n?", SAMPLE_OVERRIDES, text, count=1, flags=re.M)
    if re.search(r"^overrides:", text, flags=re.M):
        return text  # a template with overrides of its own: left as it is
    return text.rstrip("\n") + "\n\n" + SAMPLE_OVERRIDES


def _describe(text: str) -> str:
    first = text.split("\n", 1)[0]
    return first[1:].strip() if first.startswith("#") else ""


def templates() -> dict[str, Template]:
    """Every template by name, sorted by name."""
    found: dict[str, Template] = {}
    folder = template_folder()
    if not folder.is_dir():  # a broken installation: init then names no template
        return found
    for entry in folder.iterdir():
        if entry.is_file() and entry.name.endswith(".yaml") and not entry.name.startswith("."):
            text = entry.read_text(encoding="utf-8")
            name = entry.name[: -len(".yaml")]
            found[name] = Template(name, _describe(text), text)
    return dict(sorted(found.items()))


def template(name: str = DEFAULT) -> Template:
    """The template called ``name``; ConfigError naming the known ones otherwise."""
    known = templates()
    if name not in known:
        raise ConfigError(f"unknown template {name!r} (known: {', '.join(known) or 'none'}; "
                          "see fixturegen init --list)")
    return known[name]

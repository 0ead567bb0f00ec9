"""The inputs of a run: globs, folders and files made real, its own outputs left out.

Also how a path is shown to the user (relative to the config, printable even
when its name is not valid UTF-8) and how an override's globs match it.
"""

from __future__ import annotations

import fnmatch
import glob
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..plugins import fixture_formats, output_suffixes

if TYPE_CHECKING:
    from .reading import Problems

__all__ = ["find_inputs", "drop_own_outputs", "matches", "display_path", "printable"]

_GLOB_CHARS = set("*?[")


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
        from ..plugins import IMPORTERS, load_group

        return tuple(s for imp in load_group(IMPORTERS).values() for s in imp.suffixes)
    except Exception:  # noqa: BLE001 - a broken plugin must not hide the config problems
        return (".dxf",)


#: Characters that would act on a terminal or break a line instead of showing:
#: C0/C1 controls (ESC of an ANSI sequence, newline, TAB, NUL, DEL) and the
#: bidirectional overrides that reorder what follows them.
_CONTROLS = re.compile("[\x00-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(m: re.Match) -> str:
    c = m.group()
    return _NAMED.get(c) or (f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}")


def printable(text: str) -> str:
    """``text`` as one line of valid Unicode that shows as it is: a file name
    that is not valid UTF-8 (held by Python with surrogate escapes) shows its
    bad bytes as ``\\xNN``, and control characters (an ANSI escape in a layer
    name, a newline in a file name) show escaped (``\\x1b``, ``\\n``), so it can
    be printed, one line per problem, and written into UTF-8 summaries."""
    if any("\udc80" <= c <= "\udcff" for c in text):
        text = os.fsencode(text).decode("utf-8", "backslashreplace")
    return _CONTROLS.sub(_escape, text)


def display_path(path: Path, base: Path) -> str:
    """A path as the user wrote it: relative to the config's folder when inside it."""
    try:
        return path.relative_to(base).as_posix()
    except ValueError:
        return path.as_posix()


def matches(patterns: Sequence[str], path: Path, base: Path) -> bool:
    rel = display_path(path, base).lower()
    return any(fnmatch.fnmatchcase(rel, pat.lower()) or
               fnmatch.fnmatchcase(path.name.lower(), pat.lower()) for pat in patterns)


def find_inputs(entries: Any, base: Path, problems: Problems) -> list[tuple[int, str, list[Path]]]:
    """(index, entry, files found) of each ``inputs`` entry; one that finds nothing
    is a problem (a run of nothing is a mistake, not a success)."""
    found_by: list[tuple[int, str, list[Path]]] = []
    if not isinstance(entries, list):
        return found_by
    suffixes = _importer_suffixes()
    for i, entry in enumerate(entries):
        if not isinstance(entry, str):
            continue
        found = _expand(entry, base, suffixes)
        if not found:
            what = "no file matches" if _GLOB_CHARS & set(entry) else "no such file or folder"
            problems.add(("inputs", i), f"{what}: {entry!r} (relative to {base})")
        found_by.append((i, entry, [f.resolve() for f in found]))
    return found_by


def drop_own_outputs(found_by, out_dir: Path, formats: Sequence[str],
                      problems: Problems) -> list[Path]:
    """The inputs without the run's own outputs (``out/PART.fixture.dxf`` found by a
    recursive glob, or by ``output: .``). Nothing else is dropped: a file named
    explicitly that is an output, or a glob that finds only outputs, is an error."""
    summaries = ("summary.json", "summary.csv", "summary.pdf")

    try:
        # PART.grid.dxf goes with every fixture: grid part, listed in formats or not
        own = tuple(s for s in output_suffixes([*formats, *fixture_formats()]).values() if s)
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

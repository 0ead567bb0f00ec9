"""A clamp catalogue read for a plate, without the schema machinery.

The config checks a catalogue once, with :mod:`.catalog` (pydantic, one line
per problem), before any part runs; a worker that builds a plate only needs
the entries, so it reads the file with ``yaml.safe_load`` and a few checks of
its own and pays neither for pydantic nor for the schema. Anything these
checks do not accept goes through the full validation, which says what is wrong.
"""

from __future__ import annotations

import math
import os
from importlib import resources
from pathlib import Path
from typing import Any

from ..clamps import ClampEntry
from ..threads import parse_thread

__all__ = ["read_entries"]

_CACHE: dict[tuple, tuple[ClampEntry, ...]] = {}


def _num(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise ValueError(v)
    return float(v)


def _pair(v: Any) -> tuple[float, float]:
    a, b = v
    return (float(a), float(b)) if all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                       and math.isfinite(x) for x in (a, b)) else _bad(v)


def _bad(v: Any):
    raise ValueError(v)


def _entry(c: dict) -> ClampEntry:
    e = ClampEntry(id=str(c["id"]), kind=str(c["kind"]), designation=str(c["designation"]),
                   footprint=(_num(c["footprint"][0]), _num(c["footprint"][1])),
                   mounting_holes=tuple(_pair(q) for q in c["mounting_holes"]),
                   mounting_thread=str(c["mounting_thread"]),
                   base_thickness=_num(c["base_thickness"]), pad_diameter=_num(c["pad_diameter"]),
                   stroke=_num(c["stroke"]), force=(_num(c["force"][0]), _num(c["force"][1])))
    parse_thread(e.mounting_thread)
    if not (0 < e.force[0] <= e.force[1] and min(e.footprint) > 0 and e.pad_diameter > 0
            and e.mounting_holes and len(c) == 10):
        raise ValueError(e.id)
    return e


def read_entries(path: str | os.PathLike | None = None) -> tuple[ClampEntry, ...]:
    """The entries of a catalogue (None: the built-in one), read quickly."""
    if path is None:
        key: tuple = ("builtin",)
        if key not in _CACHE:
            text = resources.files("fixturegen").joinpath("clamp_catalog.yaml").read_text("utf-8")
            _CACHE[key] = _light(text, None)
        return _CACHE[key]
    p = Path(path)
    try:
        st = p.stat()
        key = (str(p), st.st_size, st.st_mtime_ns)
        if key not in _CACHE:
            _CACHE[key] = _light(p.read_text("utf-8"), p)
        return _CACHE[key]
    except (OSError, UnicodeDecodeError):
        from .catalog import load_catalogue

        return load_catalogue(p)  # says what is wrong


def _light(text: str, path: Path | None) -> tuple[ClampEntry, ...]:
    import yaml

    try:
        data = yaml.safe_load(text)
        if data.get("format") != "fixturegen.clamps/1" or set(data) != {"format", "clamps"}:
            raise ValueError("format")
        entries = tuple(_entry(c) for c in data["clamps"])
        if not entries or len({e.id for e in entries}) != len(entries):
            raise ValueError("ids")
        return entries
    except Exception:  # noqa: BLE001 - the full validation names the problem
        from .catalog import load_catalogue

        return load_catalogue(path)

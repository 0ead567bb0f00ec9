"""Resume: a part already done with the same drawing and settings is not redone.

A finished part's ``result.json`` carries ``input_sha256`` and
``config_hash``; the part is skipped when both still match and all its other
outputs exist. Failed parts are always run again. Without the ``json``
report there is nothing to compare, so resume is refused before any part runs.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..config import RunConfig
from ..errors import ConfigError
from .jobs import Job, read_drawing, sha256
from .summary import Row


def check_resumable(config: RunConfig) -> None:
    """Resume reads each part's ``result.json``: refuse it (exit 2) when the run
    does not write one, rather than silently redoing every part."""
    if "json" not in config.formats:
        raise ConfigError(f"{config.path or 'config'}: resume needs the json report, and "
                          f"report.formats is {list(config.formats)}: add json to it, or "
                          "run without --resume / resume: true")


def resumable(job: Job, output: Path, suffixes: dict[str, str]) -> Row | None:
    """The row of a part already done with the same drawing and settings, else None."""
    if "json" not in suffixes:
        return None
    result_name = job.stem + suffixes["json"]
    try:
        doc = json.loads((output / result_name).read_text(encoding="utf-8"))
        if doc.get("config_hash") != job.config_hash:
            return None
        if doc.get("input_sha256") != sha256(read_drawing(job.path)):
            return None
        names = [job.stem + s for s in suffixes.values()]
        if not all((output / n).is_file() and (output / n).stat().st_size > 0 for n in names):
            return None
        return Row(source=job.source, status="ok", result=result_name,
                   quality=doc["quality"]["final"], seconds=float(doc.get("part_seconds", 0.0)),
                   error=None, links=len(doc["links"]),
                   quality_initial=doc["quality"]["initial"], outputs=tuple(names),
                   input_sha256=doc["input_sha256"], config_hash=job.config_hash, resumed=True,
                   **_clamp_of(doc))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _clamp_of(doc: dict) -> dict[str, Any]:
    clamp = (doc.get("plate") or {}).get("clamp") or {}
    return {"clamp": clamp.get("locator"), "preload": clamp.get("preload")}


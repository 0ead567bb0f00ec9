"""Resume: a part already done with the same drawing and settings is not redone.

A finished part's record (:data:`fixturegen.plugins.RECORD`, the
``result.json`` document) carries ``input_sha256`` and ``config_hash``; the
part is skipped when both still match and all its other outputs exist. Failed
parts are always run again. Without the record there is nothing to compare,
so resume is refused before any part runs.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

from ..config import RunConfig
from ..errors import ConfigError
from ..options import Parts
from ..plugins import RECORD
from .facts import facts_fields, part_facts
from .jobs import Job, read_drawing, sha256
from .summary import Row


def check_resumable(config: RunConfig) -> None:
    """Resume reads each part's record: refuse it (exit 2) when the run does not
    write one, rather than silently redoing every part."""
    if RECORD not in config.formats:
        raise ConfigError(f"{config.path or 'config'}: resume needs the {RECORD} report, and "
                          f"report.formats is {list(config.formats)}: add {RECORD} to it, or "
                          "run without --resume / resume: true")


def resumable(job: Job, output: Path, suffixes: dict[str, str]) -> tuple[Row, ...] | None:
    """The rows of a drawing already done with the same drawing and settings
    (one, or one per part of a sheet read with ``parts: each``), else None.

    A sheet resumes only when every one of its parts is done: each part's
    record says how many the sheet has (``sheet_parts``)."""
    if RECORD not in suffixes:
        return None
    if job.settings.import_settings.parts != Parts.EACH:
        one = part_done(job, output, suffixes)
        return None if one is None else (one[0],)
    first = part_done(job.sheet_part(1), output, suffixes)
    count = first[1] if first is not None else None
    if count is None:
        return None
    rows = []
    for k in range(1, count + 1):
        got = first if k == 1 else part_done(job.sheet_part(k), output, suffixes)
        if got is None or got[1] != count:
            return None
        rows.append(dataclasses.replace(got[0], part=k))
    return tuple(rows)


def part_done(job: Job, output: Path, suffixes: dict[str, str]) -> tuple[Row, int | None] | None:
    """The row of the outputs ``{job.stem}.*`` when they were made from the same
    drawing and settings, with the sheet's part count if they are a sheet
    part's; else None."""
    result_name = job.stem + suffixes[RECORD]
    try:
        doc = json.loads((output / result_name).read_text(encoding="utf-8"))
        if not trusted(doc):
            return None
        if doc.get("config_hash") != job.config_hash:
            return None
        if doc.get("input_sha256") != sha256(read_drawing(job.path)):
            return None
        names = [job.stem + s for s in suffixes.values()]
        if not all((output / n).is_file() and (output / n).stat().st_size > 0 for n in names):
            return None
        count = doc.get("sheet_parts")
        row = Row(source=job.source, status="ok", result=result_name,
                  quality=doc["quality"]["final"], seconds=float(doc.get("part_seconds", 0.0)),
                  error=None, links=len(doc["links"]),
                  quality_initial=doc["quality"]["initial"], outputs=tuple(names),
                  input_sha256=doc["input_sha256"], config_hash=job.config_hash, resumed=True,
                  **_clamp_of(doc), **facts_fields(part_facts(doc)))
        ok_count = isinstance(count, int) and not isinstance(count, bool) and count >= 1
        return row, count if ok_count else None
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError):
        return None


def _real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _point(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(_real(x) for x in v)


def trusted(doc: Any) -> bool:
    """Is ``doc`` a result.json that a finished part wrote? Its shape is checked
    and its quality recomputed from its own locators (docs/result-json.md);
    a file that was edited, truncated or made by something else is doubted,
    and the part is solved again."""
    if not isinstance(doc, dict):
        return False
    quality, links = doc.get("quality"), doc.get("links")
    hinges, locators = doc.get("hinges"), doc.get("locators")
    if not (isinstance(quality, dict) and _real(quality.get("final"))
            and _real(quality.get("initial")) and isinstance(links, list) and links
            and isinstance(hinges, list) and isinstance(locators, list) and locators
            and isinstance(doc.get("plate"), (dict, type(None)))
            and _point(doc.get("reference_point")) and _real(doc.get("torque_scale"))
            and doc["torque_scale"] > 0):
        return False
    if not all(isinstance(h, dict) and _point(h.get("point")) and _real(h.get("index"))
               for h in hinges):
        return False
    if not all(isinstance(lc, dict) and _point(lc.get("point")) and _point(lc.get("normal"))
               and _real(lc.get("link")) for lc in locators):
        return False
    return _recomputed_quality_agrees(doc)


def _recomputed_quality_agrees(doc: dict) -> bool:
    """The Ferrari-Canny quality of the file's own locators equals its
    ``quality.final`` (the recipe of docs/result-json.md)."""
    import numpy as np
    from scipy.spatial import ConvexHull, QhullError

    c, rho = np.array(doc["reference_point"], float), float(doc["torque_scale"])
    points = np.array([lc["point"] for lc in doc["locators"]], float)
    normals = np.array([lc["normal"] for lc in doc["locators"]], float)
    link = np.array([lc["link"] for lc in doc["locators"]], float)
    cross = lambda a, n: a[:, 0] * n[:, 1] - a[:, 1] * n[:, 0]  # noqa: E731
    cols = [normals[:, 0], normals[:, 1], cross(points - c, normals) / rho]
    for h in doc["hinges"]:
        beyond = link > float(h["index"])
        cols.append(np.where(beyond, cross(points - np.array(h["point"], float), normals) / rho,
                             0.0))
    W = np.column_stack(cols)
    if len(W) <= W.shape[1]:
        return False
    try:
        q = float(np.min(-ConvexHull(W).equations[:, -1]))
    except (QhullError, ValueError):
        return False
    final = float(doc["quality"]["final"])
    return math.isfinite(q) and abs(q - final) <= 1e-6 * max(1.0, abs(final))


def _clamp_of(doc: dict) -> dict[str, Any]:
    if isinstance(doc.get("grid"), dict):  # the grid's clamp is in the facts
        return {"clamp": None, "preload": None}
    clamp = (doc.get("plate") or {}).get("clamp") or {}
    return {"clamp": clamp.get("locator"), "preload": clamp.get("preload")}


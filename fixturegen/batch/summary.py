"""What a run reports: one row per part, written as summary.json, .csv and .pdf.

Also the timing fields (the only values that differ between two runs of the
same inputs and settings) and :func:`strip_timing` to compare runs without them.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from ..config import RunConfig, printable
from ..plugins import RECORD
from .facts import facts_fields
from .jobs import Job, Outcome

SUMMARY_SCHEMA = "fixturegen.summary/1"
#: The status of a part an interrupted run never got to (Ctrl-C, SIGTERM).
NOT_RUN = "not run"
CSV_COLUMNS = ("source", "status", "links", "quality_initial", "quality", "seconds", "error",
               "clamp", "preload", "part", "warnings", "buildable", "hole_zone", "set_force",
               "grid_q1")
#: Fields that measure time and differ from run to run (everything else is
#: deterministic for the same inputs, settings and seeds): ``search.seconds`` and
#: ``part_seconds`` in result.json, ``seconds`` in summary.json (top level and
#: ``parts[].seconds``) and the ``seconds`` column of summary.csv. Paths from the
#: document root; lists are transparent.
TIMING_FIELDS = (("search", "seconds"), ("part_seconds",), ("seconds",), ("parts", "seconds"))


@dataclass(frozen=True)
class Row:
    """One line of summary.json / summary.csv."""

    source: str
    status: str
    result: str | None
    quality: float | None
    seconds: float
    error: str | None
    links: int | None
    quality_initial: float | None
    outputs: tuple[str, ...] = ()
    error_kind: str | None = None
    input_sha256: str = ""
    config_hash: str = ""
    part: int | None = None
    resumed: bool = field(default=False, compare=False)
    result_obj: Any = field(default=None, compare=False, repr=False)
    trace: str | None = field(default=None, compare=False, repr=False)
    clamp: str | None = None
    preload: float | None = None
    warnings: tuple[str, ...] = ()
    buildable: bool | None = None  # None: the result does not say
    buildable_reasons: tuple[str, ...] = ()
    hole_zone: float | None = None  # the smallest hole position zone (diameter, mm)
    set_force: float | None = None  # the clamp's set force, N (else its preload)
    grid_q1: float | None = None  # fixture: grid: the grid design's Q1
    grid_reason: str | None = None  # fixture: grid: why no design was found

    @property
    def grid(self) -> bool:
        """A ``fixture: grid`` part (with a design or the reason there is none)."""
        return self.grid_q1 is not None or self.grid_reason is not None

    @property
    def attention(self) -> bool:
        """Solved, but with a warning or a plate that cannot be built as drawn."""
        return self.status == "ok" and (bool(self.warnings) or self.buildable is False)

    def file(self, suffix: str) -> str | None:
        """The name of this part's output that ends with ``suffix``, if written."""
        return next((n for n in self.outputs if n.endswith(suffix)), None)

    def to_json(self) -> dict[str, Any]:
        doc = {"source": self.source, "status": self.status, "result": self.result,
               "quality": self.quality, "seconds": round(self.seconds, 4),
               "error": self.error, "links": self.links,
               "quality_initial": self.quality_initial, "outputs": list(self.outputs),
               "error_kind": self.error_kind, "input_sha256": self.input_sha256,
               "config_hash": self.config_hash, "clamp": self.clamp, "preload": self.preload,
               "set_force": self.set_force, "hole_zone": self.hole_zone,
               "buildable": self.buildable, "buildable_reasons": list(self.buildable_reasons),
               "warnings": list(self.warnings), "attention": self.attention}
        if self.grid:
            doc.update(grid_q1=self.grid_q1, grid_reason=self.grid_reason)
        if self.part is not None:
            doc["part"] = self.part
        return doc


def row_of(job: Job, out: Outcome, suffixes: dict[str, str]) -> Row:
    names = tuple(printable(job.stem + s) for s in suffixes.values()) if out.ok else ()
    result_name = (printable(job.stem + suffixes[RECORD]) if out.ok and RECORD in suffixes
                   else None)
    return Row(source=job.source, status="ok" if out.ok else "failed", result=result_name,
               quality=None if out.quality is None else round(out.quality, 9),
               seconds=out.seconds, error=None if out.error is None else printable(out.error),
               links=out.links,
               quality_initial=None if out.quality_initial is None
               else round(out.quality_initial, 9),
               outputs=names, error_kind=out.kind, input_sha256=out.input_sha256,
               config_hash=job.config_hash, result_obj=out.result, trace=out.trace,
               clamp=out.clamp, preload=out.preload, **facts_fields(out.facts))



def not_run(job: Job) -> Row:
    """The row of a part the run was stopped before (its outputs, if any, are
    an earlier run's)."""
    return Row(source=job.source, status=NOT_RUN, result=None, quality=None, seconds=0.0,
               error="the run was interrupted before this part", links=None, quality_initial=None,
               error_kind="not_run", config_hash=job.config_hash, part=job.part)


def _num(v: float | None) -> str:
    return "" if v is None else repr(v) if not isinstance(v, float) else f"{v:.9g}"


def summary_json(rows: Sequence[Row], seconds: float, config: RunConfig) -> str:
    counts = {"parts": len(rows), "ok": sum(r.status == "ok" for r in rows),
              "attention": sum(r.attention for r in rows),
              "failed": sum(r.status not in ("ok", NOT_RUN) for r in rows)}
    if any(r.status == NOT_RUN for r in rows):  # an interrupted run
        counts["not_run"] = sum(r.status == NOT_RUN for r in rows)
    doc = {"schema": SUMMARY_SCHEMA, "version": __version__,
           "config": printable(config.path.name) if config.path else None,
           "counts": counts,
           "seconds": round(seconds, 3), "parts": [r.to_json() for r in rows]}
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def summary_csv(rows: Sequence[Row]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in rows:
        w.writerow([r.source, r.status, "" if r.links is None else r.links,
                    _num(r.quality_initial), _num(r.quality), f"{r.seconds:.4f}",
                    r.error or "", r.clamp or "", _num(r.preload),
                    "" if r.part is None else r.part, "; ".join(r.warnings),
                    "" if r.buildable is None else str(r.buildable).lower(),
                    _num(r.hole_zone), _num(r.set_force), _num(r.grid_q1)])
    return buf.getvalue()


def summary_pdf(rows: Sequence[Row], target: Path, config: RunConfig) -> None:
    from ..reporters.summary_pdf import write_summary_pdf

    dict_rows = []
    for r in rows:
        d = {"source": r.source if r.part is None else f"{r.source} part {r.part}",
             "status": r.status, "links": r.links,
             "quality_initial": r.quality_initial, "quality": r.quality,
             "seconds": r.seconds, "error": r.error, "resumed": r.resumed,
             "clamp": r.clamp, "preload": r.preload, "set_force": r.set_force,
             "warnings": list(r.warnings) + [f"not buildable: {why}" for why in
                                             r.buildable_reasons if r.buildable is False],
             "buildable": r.buildable}
        if r.grid:
            d.update(grid_q1=r.grid_q1, grid_reason=r.grid_reason)
        if r.result_obj is not None:
            d["result"] = r.result_obj
        dict_rows.append(d)
    title = f"fixturegen run: {printable(config.path.name) if config.path else 'batch'}"
    write_summary_pdf(dict_rows, target, title=title, thumbnails=config.thumbnails)


def summary_html(rows: Sequence[Row], target: Path, config: RunConfig) -> None:
    from ..reporters.summary_html import write_summary_html

    dict_rows = [{**r.to_json(), "name": r.source if r.part is None
                  else f"{r.source} part {r.part}"} for r in rows]
    title = f"fixturegen run: {printable(config.path.name) if config.path else 'batch'}"
    write_summary_html(dict_rows, target, title=title)


def strip_timing(doc: Any, fields: Iterable[tuple[str, ...]] = TIMING_FIELDS) -> Any:
    """A copy of a result.json / summary.json document without its timing fields
    (:data:`TIMING_FIELDS`), for comparing runs."""
    fields = [tuple(f) for f in fields]
    if isinstance(doc, dict):
        return {k: strip_timing(v, [f[1:] for f in fields if f[0] == k and len(f) > 1])
                for k, v in doc.items() if (k,) not in fields}
    if isinstance(doc, list):
        return [strip_timing(v, fields) for v in doc]
    return doc


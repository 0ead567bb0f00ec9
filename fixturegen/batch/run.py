"""The driver of a production run: plan, resume, hand the jobs to an executor,
write what comes back, summarise.

It is the only code that writes into the output folder, and it does not know
how or where the parts run (:mod:`.executors`). It returns a report; printing
the final line is the caller's business (the CLI does).
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from ..atomic import write_bytes, write_text
from ..config import RunConfig, printable
from ..plugins import output_suffixes as suffixes
from .executors import EXECUTORS, Resources
from .jobs import Job, Outcome, Work, failed, plan
from .output import (
    check_output_folder,
    output_lock,
    remove_stale,
    remove_stale_sheet_parts,
    sweep_temporaries,
)
from .progress import Progress
from .resume import check_resumable, resumable
from .summary import Row, row_of, summary_csv, summary_html, summary_json, summary_pdf
from .worker import run_part


@dataclass(frozen=True)
class BatchReport:
    """How a run went: rows in input order, and the summary files written.

    Every count is of parts (a sheet read with ``parts: each`` is one drawing
    and several parts); ``strict`` makes a part that needs attention fail the run.
    """

    rows: tuple[Row, ...]
    output: Path
    seconds: float
    resumed: int = 0  # inputs done by an earlier run and kept (``--resume``)
    ran: int = 0  # inputs processed by this run
    strict: bool = False
    summary: str = "summary.json"  # the summary the last line names (summary.html if written)

    @property
    def failed(self) -> tuple[Row, ...]:
        return tuple(r for r in self.rows if r.status != "ok")

    @property
    def attention(self) -> tuple[Row, ...]:
        """Solved parts with a warning or a plate that cannot be built as drawn."""
        return tuple(r for r in self.rows if r.attention)

    @property
    def exit_status(self) -> int:
        return 1 if self.failed or (self.strict and self.attention) else 0

    def final_line(self) -> str:
        """The one line that ends a run: counts of parts, time, rate, the summary."""
        n_fail, n_att = len(self.failed), len(self.attention)
        n_resumed = sum(r.resumed for r in self.rows)
        n_ran = len(self.rows) - n_resumed
        rate = n_ran / self.seconds if self.seconds > 0 else math.inf
        n = len(self.rows)
        return (f"{n} part{'' if n == 1 else 's'}: {n - n_fail - n_att} ok, {n_att} need "
                f"attention, {n_fail} failed"
                f"{f', {n_resumed} resumed' if n_resumed else ''}"
                f" in {self.seconds:.1f} s ({rate:.1f} parts/s); summary: "
                f"{self.output / self.summary}")


def run_batch(config: RunConfig, *, resume: bool | None = None, workers: int | None = None,
              executor: str | None = None, stream: TextIO | None = None, quiet: bool = False,
              verbose: bool = False, debug: bool = False, work: Work = run_part) -> BatchReport:
    """Run every input of ``config``; write the per-part outputs and the summaries.

    ``resume``, ``workers`` and ``executor`` override the config. ``work`` is the
    per-part function (tests swap in one that crashes or hangs). ``stream``
    gets the progress (standard error by default).
    """
    t0 = time.perf_counter()
    stream = stream or sys.stderr
    resume = config.resume if resume is None else resume
    if resume:
        check_resumable(config)
    kind = executor or config.executor.kind
    resources = Resources(workers=workers or config.executor.workers,
                          memory_mb=config.executor.memory_mb,
                          address=config.executor.address)
    jobs = plan(config)
    output = config.output
    check_output_folder(output)
    with output_lock(output):
        return _run_locked(config, jobs, output, resume=resume, kind=kind,
                           resources=resources, progress=Progress(len(jobs), stream, quiet,
                                                                  verbose),
                           debug=debug, work=work, t0=t0)


def _run_locked(config: RunConfig, jobs: list[Job], output: Path, *, resume: bool, kind: str,
                resources: Resources, progress: Progress, debug: bool, work: Work,
                t0: float) -> BatchReport:
    sweep_temporaries(output)
    by_name = suffixes(config.formats)
    scratch_root = Path(tempfile.mkdtemp(prefix="fixturegen-run-"))
    jobs = [dataclasses.replace(j, scratch=str(scratch_root / f"part-{j.index}"))
            for j in jobs]
    rows: dict[int, tuple[Row, ...]] = {}
    todo = []
    for job in jobs:
        done_rows = resumable(job, output, by_name) if resume else None
        if done_rows is not None:
            rows[job.index] = done_rows
            for k, row in enumerate(done_rows):
                progress.part(row, last=k == len(done_rows) - 1)
        else:
            todo.append(job)
    by_index = {j.index: j for j in jobs}

    def done(out: Outcome) -> None:
        job = by_index[out.index]
        if job.scratch:  # a killed worker cannot remove its own
            shutil.rmtree(job.scratch, ignore_errors=True)
        got = []
        subs = out.parts or (out,)
        for k, sub in enumerate(subs):  # a sheet (parts: each): one row per part
            row = _write_part(output, job if sub.part is None else job.sheet_part(sub.part),
                              sub, by_name)
            got.append(row)
            progress.part(row, last=k == len(subs) - 1)
            if debug and row.trace:
                progress.log(row.trace.rstrip())
        if job.settings.import_settings.parts == "each":
            remove_stale_sheet_parts(output, job, by_name, len(out.parts))
        rows[job.index] = tuple(got)

    try:
        EXECUTORS[kind](todo, work, config.timeout, done, resources)
    finally:
        progress.close()
        shutil.rmtree(scratch_root, ignore_errors=True)
    ordered = tuple(r for j in jobs for r in rows[j.index])
    seconds = time.perf_counter() - t0
    write_text(output / "summary.json", summary_json(ordered, seconds, config))
    write_text(output / "summary.csv", summary_csv(ordered))
    written = "summary.json"
    for name, wanted, write in (("summary.html", config.summary_html, summary_html),
                                ("summary.pdf", config.summary_pdf, summary_pdf)):
        if wanted:
            try:
                write(ordered, output / name, config)
                written = "summary.html" if name == "summary.html" else written
            except Exception as exc:  # noqa: BLE001 - the per-part outputs are what matter
                progress.log(f"{name} not written: {type(exc).__name__}: {exc}")
    return BatchReport(ordered, output, seconds, resumed=len(jobs) - len(todo),
                       ran=len(todo), strict=config.strict, summary=written)


def _write_part(output: Path, job: Job, sub: Outcome, by_name: dict[str, str]) -> Row:
    """Write one part's files (``result.json`` last) and return its row; a part
    that failed, or whose files cannot be written, keeps no stale outputs."""
    row = dataclasses.replace(row_of(job, sub, by_name), part=sub.part)
    if sub.ok:
        try:
            for name, content in sub.files:  # result.json comes last
                write_bytes(output / name, content)
        except OSError as exc:  # disk full, a name the file system refuses, ...
            sub = dataclasses.replace(
                failed(job, "output", f"cannot write {printable(name)}: "
                       f"{exc.strerror or type(exc).__name__}", sub.seconds),
                part=sub.part)
            row = dataclasses.replace(row_of(job, sub, by_name), part=sub.part)
    if not sub.ok:
        remove_stale(output, job, by_name)
    return row

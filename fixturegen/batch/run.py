"""The driver of a production run: plan, resume, hand the jobs to an executor,
write what comes back, summarise.

It is the only code that writes into the output folder, and it does not know
how or where the parts run (:mod:`.executors`). It returns a report; printing
the final line is the caller's business (the CLI does).
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from ..atomic import write_text
from ..config import RunConfig, printable
from ..errors import LimitExceeded
from ..plugins import output_suffixes as suffixes
from .executors import EXECUTORS, Resources
from .executors.process import sweep_dead_temp_dirs
from .jobs import Job, Outcome, Work, failed, pieces_of, plan, read_drawing, sha256
from .output import (
    OutputWriteError,
    check_output_folder,
    output_lock,
    remove_stale,
    remove_stale_sheet_parts,
    remove_unwritten,
    sweep_temporaries,
    write_outputs,
)
from .progress import Progress
from .resume import check_resumable, part_done, resumable
from .summary import (
    NOT_RUN,
    Row,
    not_run,
    row_of,
    summary_csv,
    summary_html,
    summary_json,
    summary_pdf,
)
from .worker import run_part

#: Prefix of a run's scratch folder in $TMPDIR (the run's pid follows it).
RUN_PREFIX = "fixturegen-run-"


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
              verbose: bool = False, debug: bool = False, work: Work | None = None
              ) -> BatchReport:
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
                           debug=debug, work=work or run_part, t0=t0)


def _run_locked(config: RunConfig, jobs: list[Job], output: Path, *, resume: bool, kind: str,
                resources: Resources, progress: Progress, debug: bool, work: Work,
                t0: float) -> BatchReport:
    sweep_temporaries(output)
    by_name = suffixes(config.formats)
    sweep_dead_temp_dirs(RUN_PREFIX)  # a run killed with -9 could not remove its own
    scratch_root = Path(tempfile.mkdtemp(prefix=f"{RUN_PREFIX}{os.getpid()}-"))
    jobs = [dataclasses.replace(j, scratch=str(scratch_root / f"part-{j.index}"))
            for j in jobs]
    book = _Book(output, by_name, progress, debug, resume)
    todo = []
    for job in jobs:
        done_rows = resumable(job, output, by_name) if resume else None
        if done_rows is not None:
            book.resumed(job, done_rows)
        else:
            todo.append(job)
    book.by_index = {j.index: j for j in jobs}
    interrupted = False
    try:
        EXECUTORS[kind](todo, work, config.timeout, book.done, resources)
    except KeyboardInterrupt:  # Ctrl-C, SIGTERM: summarise what was done, then stop
        interrupted = True
    finally:
        progress.close()
        shutil.rmtree(scratch_root, ignore_errors=True)
    ordered = book.ordered(jobs)
    seconds = time.perf_counter() - t0
    written = _write_summaries(output, ordered, seconds, config, progress)
    if interrupted:
        left = sum(r.status == NOT_RUN for r in ordered)
        progress.log(f"interrupted: {left} part{'s' if left != 1 else ''} not run; summary: "
                     f"{output / 'summary.json'}")
        raise KeyboardInterrupt
    return BatchReport(ordered, output, seconds, resumed=len(jobs) - len(todo),
                       ran=len(todo), strict=config.strict, summary=written)


def _write_summaries(output: Path, rows: tuple[Row, ...], seconds: float, config: RunConfig,
                     progress: Progress) -> str:
    """summary.json, .csv, .html and .pdf; one that cannot be written (disk
    full) is named in one line, and the others are still tried. Returns the
    name of the summary to point the reader at (summary.html when written)."""
    for name, text in (("summary.json", lambda: summary_json(rows, seconds, config)),
                       ("summary.csv", lambda: summary_csv(rows))):
        try:
            write_text(output / name, text())
        except OSError as exc:
            progress.log(f"{output / name}: cannot write "
                         f"({exc.strerror or type(exc).__name__})")
    written = "summary.json"
    for name, wanted, write in (("summary.html", config.summary_html, summary_html),
                                ("summary.pdf", config.summary_pdf, summary_pdf)):
        if wanted:
            try:
                write(rows, output / name, config)
                written = "summary.html" if name == "summary.html" else written
            except Exception as exc:  # noqa: BLE001 - the per-part outputs are what matter
                progress.log(f"{name} not written: {type(exc).__name__}: {exc}")
    return written


class _Book:
    """The rows of a run as its outcomes come in, written part by part: a
    sheet (``parts: each``) is split into its parts, each a job of its own
    (its own timeout, outputs and failure)."""

    def __init__(self, output: Path, by_name: dict[str, str], progress: Progress,
                 debug: bool, resume: bool) -> None:
        self.output, self.by_name, self.progress = output, by_name, progress
        self.debug, self.resume = debug, resume
        self.by_index: dict[int, Job] = {}
        self.rows: dict[int, dict[int | None, Row]] = {}
        self.left: dict[int, int] = {}  # a sheet's parts still to come
        self.pieces: dict[int, list[Job]] = {}

    def resumed(self, job: Job, done_rows: tuple[Row, ...]) -> None:
        self.rows[job.index] = {r.part: r for r in done_rows}
        for k, row in enumerate(done_rows):
            self.progress.part(row, last=k == len(done_rows) - 1)

    def done(self, out: Outcome) -> list[Job] | None:
        job = self.by_index[out.index]
        if out.is_split:
            return self._split(job, out)
        if out.part is not None:
            piece = job.sheet_part(out.part)
            if job.scratch:
                shutil.rmtree(f"{job.scratch}-{out.part}", ignore_errors=True)
            row = _write_part(self.output, piece, out, self.by_name)
            self.rows[job.index][out.part] = row
            self.left[job.index] -= 1
            self._show(row, last=self.left[job.index] == 0)
            return None
        if job.scratch:  # a killed worker cannot remove its own
            shutil.rmtree(job.scratch, ignore_errors=True)
        row = _write_part(self.output, job, out, self.by_name)
        if job.is_sheet:  # the sheet failed as a whole (it could not be read)
            remove_stale_sheet_parts(self.output, job, self.by_name, 0)
        self.rows[job.index] = {None: row}
        self._show(row, last=True)
        return None

    def _show(self, row: Row, last: bool) -> None:
        self.progress.part(row, last=last)
        if self.debug and row.trace:
            self.progress.log(row.trace.rstrip())

    def _split(self, job: Job, out: Outcome) -> list[Job]:
        """The jobs of a sheet's parts; those done by an earlier run with the
        same drawing and settings are kept (``--resume``)."""
        if job.scratch:
            shutil.rmtree(job.scratch, ignore_errors=True)
        count = len(out.pieces)
        remove_stale_sheet_parts(self.output, job, self.by_name, count)
        try:
            data = read_drawing(job.path)
        except (OSError, LimitExceeded):
            data = None
        if data is None or sha256(data) != out.input_sha256:
            self.done(failed(job, "input", "the drawing changed or vanished while the run "
                                           "read it", out.seconds))
            return []
        pieces = pieces_of(dataclasses.replace(job, data=data), out)
        self.rows[job.index] = {}
        self.pieces[job.index] = pieces
        todo = []
        for piece in pieces:
            got = part_done(piece, self.output, self.by_name) if self.resume else None
            if got is not None and got[1] == count:
                self.rows[job.index][piece.part] = dataclasses.replace(got[0], part=piece.part)
            else:
                todo.append(piece)
        self.left[job.index] = len(todo)
        for k, row in enumerate(self.rows[job.index].values()):
            self.progress.part(row, last=not todo and k == count - 1)
        return todo

    def ordered(self, jobs: list[Job]) -> tuple[Row, ...]:
        """Every row in input order (a sheet's by part); a part that never ran
        (the run was interrupted) is ``not run``."""
        out: list[Row] = []
        for job in jobs:
            got = self.rows.get(job.index)
            if got is None:
                out.append(not_run(job))
                continue
            for piece in self.pieces.get(job.index, ()):
                if piece.part not in got:
                    got[piece.part] = dataclasses.replace(not_run(piece), part=piece.part)
            out.extend(got[k] for k in sorted(got, key=lambda k: -1 if k is None else k))
        return tuple(out)


def _write_part(output: Path, job: Job, sub: Outcome, by_name: dict[str, str]) -> Row:
    """Write one part's files, all or none (its record last), and return
    its row; a part that failed, or whose files cannot be written, keeps no
    stale outputs, and a finished one none in formats no longer written."""
    row = dataclasses.replace(row_of(job, sub, by_name), part=sub.part)
    if sub.ok:
        try:
            write_outputs(output, sub.outputs)
            remove_unwritten(output, job, by_name)
        except OutputWriteError as exc:  # disk full, a name the file system refuses, ...
            sub = dataclasses.replace(
                failed(job, "output", f"cannot write {printable(exc.name)}: "
                       f"{exc.strerror}", sub.seconds), part=sub.part)
            row = dataclasses.replace(row_of(job, sub, by_name), part=sub.part)
    if not sub.ok:
        remove_stale(output, job, by_name)
    return row

"""Production runs: many drawings, each isolated, outputs written atomically.

The pipeline of one part (import -> solve -> reporters) runs in a *worker*
(this process, a worker process or a dask task) that never touches the output
folder: it gets the drawing's bytes, writes the reports into a private scratch
folder and sends their bytes back. Only the driver writes outputs, each one
through :mod:`fixturegen.atomic`, the part's record (``Outcome.record``, the
json report's ``result.json``) last. So

- a crashed, hung or killed worker can never leave a half-written output;
- an abandoned task (a dask part past its timeout) can never write late;
- a dask cluster needs no filesystem shared with this machine.

The record of a finished part carries ``input_sha256`` and ``config_hash``;
``resume`` skips a part whose drawing and effective settings still match them.

The modules: :mod:`.jobs` (what a run is made of), :mod:`.worker` (one part),
:mod:`.executors` (where parts run), :mod:`.output` (the output folder's
guards), :mod:`.resume`, :mod:`.summary`, :mod:`.progress`, :mod:`.run` (the
driver).

The public names are imported on first use, so ``fixturegen solve`` (one job,
one worker, no run config) does not pay for the executors, the summaries and
the config schema.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_names

if TYPE_CHECKING:
    from .executors import EXECUTORS, Executor, Resources, default_memory_mb
    from .jobs import Done, Job, Outcome, Work, plan, read_drawing
    from .output import check_output_folder, output_lock
    from .run import BatchReport, run_batch
    from .summary import SUMMARY_SCHEMA, TIMING_FIELDS, Row, strip_timing
    from .worker import limit_memory, part_scratch, run_part, warm_up

_PUBLIC = {
    "EXECUTORS": "executors", "Executor": "executors", "Resources": "executors",
    "default_memory_mb": "executors",
    "Done": "jobs", "Job": "jobs", "Outcome": "jobs", "Work": "jobs", "plan": "jobs",
    "read_drawing": "jobs",
    "check_output_folder": "output", "output_lock": "output",
    "BatchReport": "run", "run_batch": "run",
    "SUMMARY_SCHEMA": "summary", "TIMING_FIELDS": "summary", "Row": "summary",
    "strip_timing": "summary",
    "limit_memory": "worker", "part_scratch": "worker", "run_part": "worker",
    "warm_up": "worker",
}

__all__ = ["Job", "Outcome", "Row", "BatchReport", "plan", "run_batch", "run_part",
           "TIMING_FIELDS", "SUMMARY_SCHEMA", "strip_timing", "part_scratch", "output_lock",
           "check_output_folder", "read_drawing", "EXECUTORS", "Executor", "Resources",
           "Work", "Done", "default_memory_mb", "limit_memory", "warm_up"]


__getattr__ = lazy_names(__name__, _PUBLIC)

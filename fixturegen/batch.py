"""Production runs: many drawings, each isolated, outputs written atomically.

The pipeline of one part (import -> solve -> reporters) runs in a *worker*
(this process, a worker process or a dask task) that never touches the output
folder: it gets the drawing's bytes, writes the reports into a private scratch
folder and sends their bytes back. Only this process writes outputs, each one
through :mod:`fixturegen.atomic`, the part's ``result.json`` last. So

- a crashed, hung or killed worker can never leave a half-written output;
- an abandoned task (a dask part past its timeout) can never write late;
- a dask cluster needs no filesystem shared with this machine.

``result.json`` of a finished part carries ``input_sha256`` and ``config_hash``;
``resume`` skips a part whose drawing and effective settings still match them.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
import traceback
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from . import __version__
from .atomic import write_bytes, write_text
from .config import PartSettings, RunConfig, display_path, plain_name, printable, settings_hash
from .errors import (
    ConfigError,
    FixturegenError,
    ImportFailure,
    LimitExceeded,
    PartTimeout,
    SetupError,
    SolverError,
)

__all__ = ["Job", "Outcome", "Row", "BatchReport", "plan", "run_batch", "run_part",
           "TIMING_FIELDS", "SUMMARY_SCHEMA", "strip_timing", "part_scratch", "output_lock",
           "check_output_folder"]

SUMMARY_SCHEMA = "fixturegen.summary/1"
CSV_COLUMNS = ("source", "status", "links", "quality_initial", "quality", "seconds", "error",
               "clamp", "preload", "part")
#: Fields that measure time and differ from run to run (everything else is
#: deterministic for the same inputs, settings and seeds): ``search.seconds`` and
#: ``part_seconds`` in result.json, ``seconds`` in summary.json (top level and
#: ``parts[].seconds``) and the ``seconds`` column of summary.csv. Paths from the
#: document root; lists are transparent.
TIMING_FIELDS = (("search", "seconds"), ("part_seconds",), ("seconds",), ("parts", "seconds"))
# Outputs the default reporters write, for sweeping stale temporary files.
_SUFFIX_BY_NAME = {"json": ".result.json", "dxf": ".fixture.dxf", "pdf": ".report.pdf",
                   "plate": ".plate.dxf", "template": ".template.pdf"}


@dataclass(frozen=True)
class Job:
    """One part to process: everything a worker needs, nothing it must look up.

    ``data`` is the drawing's bytes (filled in just before dispatch, so a
    long run does not hold every drawing in memory).
    """

    index: int
    source: str  # as shown to the user: relative to the config's folder
    path: str  # absolute path of the drawing
    stem: str  # output name stem, e.g. "pliers"
    settings: PartSettings
    formats: tuple[str, ...]
    config_hash: str
    want_result: bool = False
    data: bytes | None = None
    scratch: str | None = None  # private folder of this part, owned (and removed) by the run


@dataclass(frozen=True)
class Outcome:
    """What a worker sends back for one part.

    ``files``: (file name, bytes) per reporter, ``result.json`` last.
    ``kind``: why a part failed (docs/result-json.md lists every ``error_kind``).
    """

    index: int
    ok: bool
    seconds: float
    error: str | None = None
    kind: str | None = None
    files: tuple[tuple[str, bytes], ...] = ()
    links: int | None = None
    quality_initial: float | None = None
    quality: float | None = None
    input_sha256: str = ""
    result: Any = None  # the Result object, for summary thumbnails
    trace: str | None = None
    clamp: str | None = None  # the clamp locator and its preload (N), docs/plate.md
    preload: float | None = None
    part: int | None = None  # k of ``{stem}-{k}`` for one part of a sheet (parts: each)
    parts: tuple[Outcome, ...] = ()  # a sheet read with parts: each: one per part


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

    def to_json(self) -> dict[str, Any]:
        doc = {"source": self.source, "status": self.status, "result": self.result,
               "quality": self.quality, "seconds": round(self.seconds, 4),
               "error": self.error, "links": self.links,
               "quality_initial": self.quality_initial, "outputs": list(self.outputs),
               "error_kind": self.error_kind, "input_sha256": self.input_sha256,
               "config_hash": self.config_hash, "clamp": self.clamp, "preload": self.preload}
        if self.part is not None:
            doc["part"] = self.part
        return doc


@dataclass(frozen=True)
class BatchReport:
    """How a run went: rows in input order, and the summary files written."""

    rows: tuple[Row, ...]
    output: Path
    seconds: float
    skipped: int = 0

    @property
    def failed(self) -> tuple[Row, ...]:
        return tuple(r for r in self.rows if r.status != "ok")

    @property
    def exit_status(self) -> int:
        return 1 if self.failed else 0


# ---------------------------------------------------------------- the worker side

def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _stamp(doc_bytes: bytes, job: Job, sha: str, seconds: float) -> bytes:
    """Add the resume keys to the JSON reporter's document."""
    doc = json.loads(doc_bytes)
    doc["input_sha256"] = sha
    doc["config_hash"] = job.config_hash
    doc["part_seconds"] = round(seconds, 4)
    return (json.dumps(doc, indent=2) + "\n").encode("utf-8")


def warm_up() -> None:
    """Import the heavy modules once per worker, before the first part."""
    from . import solver  # noqa: F401
    from .plugins import IMPORTERS, REPORTERS, load_group

    load_group(IMPORTERS)
    try:
        load_group(REPORTERS)
    except Exception:  # noqa: BLE001 - reported per part, with the part's name
        pass


#: Memory limit of this worker process in MB (set by the parent's executor), for messages.
_MEMORY_LIMIT_MB: int | None = None


@contextlib.contextmanager
def part_scratch(job: Job):
    """The part's private scratch folder, removed when the part ends.

    It is ``job.scratch`` (inside a folder the run creates and removes, so the
    parent cleans up after a worker it killed) when that folder is reachable
    here, else a new temporary folder (a dask worker on another machine).
    """
    path: Path | None = None
    if job.scratch and Path(job.scratch).parent.is_dir():
        path = Path(job.scratch)
        path.mkdir(exist_ok=True)
    else:
        path = Path(tempfile.mkdtemp(prefix="fixturegen-"))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


def _check_links(job: Job, n_links: int) -> None:
    """Settings that can only be checked against the imported part."""
    allowed = job.settings.solve_options.allowed_links
    if allowed:
        missing = sorted({a for a in allowed if a > n_links})
        if missing:
            which = ", ".join(map(str, missing))
            raise ConfigError(f"solver.allowed_links: no link {which} (the part has "
                              f"{n_links} link{'s' if n_links != 1 else ''})")


def run_part(job: Job) -> Outcome:
    """Import, solve and report one part; never raises (the outcome says why)."""
    t0 = time.perf_counter()
    try:
        data = job.data if job.data is not None else read_drawing(job.path)
    except OSError as exc:
        return _failed(job, "input", _unreadable(exc), time.perf_counter() - t0)
    except LimitExceeded as exc:
        return _failed(job, "import", exc.detail, time.perf_counter() - t0)
    sha = _sha256(data)
    try:
        with part_scratch(job) as scratch:
            return _pipeline(job, data, sha, scratch, t0)
    except MemoryError:
        return _out_of_memory(job, time.perf_counter() - t0, sha)


def _out_of_memory(job: Job, seconds: float, sha: str = "") -> Outcome:
    limit = f" (worker limit {_MEMORY_LIMIT_MB} MB)" if _MEMORY_LIMIT_MB else ""
    return Outcome(index=job.index, ok=False, seconds=seconds, error=f"out of memory{limit}",
                   kind="memory", input_sha256=sha)


def _unreadable(exc: OSError) -> str:
    return f"cannot read the drawing: {exc.strerror or type(exc).__name__}"


def _pipeline(job: Job, data: bytes, sha: str, scratch: Path, t0: float) -> Outcome:
    try:
        from .importers import load_part

        # the reporters see the drawing's name as valid Unicode (undecodable bytes
        # as \xNN), so every report can show it
        src = scratch / printable(Path(job.path).name)
        src.write_bytes(data)
        if job.settings.import_settings.parts == "each":
            from .importers import load_parts

            subs: list[Outcome] = []
            for sheet_part in load_parts(src, job.settings.import_settings):
                k = sheet_part.index or len(subs) + 1
                one = dataclasses.replace(job, stem=f"{job.stem}-{k}")
                subs.append(dataclasses.replace(
                    _solve_and_report(one, sheet_part, src, scratch / str(k), sha, t0),
                    part=k))
            return Outcome(index=job.index, ok=True, seconds=time.perf_counter() - t0,
                           input_sha256=sha, parts=tuple(subs))
        part = load_part(src, job.settings.import_settings)
        return _solve_and_report(job, part, src, scratch, sha, t0)
    except MemoryError:
        raise
    except FixturegenError as exc:
        return _error(job, exc, sha, t0)
    except Exception as exc:  # noqa: BLE001 - one part's bug must not stop the run
        return Outcome(index=job.index, ok=False, seconds=time.perf_counter() - t0,
                       error=f"internal error: {type(exc).__name__}: {exc}".splitlines()[0],
                       kind="internal", input_sha256=sha, trace=traceback.format_exc())


def _error(job: Job, exc: FixturegenError, sha: str, t0: float) -> Outcome:
    kind = ("import" if isinstance(exc, ImportFailure) else "timeout"
            if isinstance(exc, PartTimeout) else "solve" if isinstance(exc, SolverError)
            else "config" if isinstance(exc, ConfigError) else "error")
    message = exc.detail if isinstance(exc, ImportFailure) else str(exc)
    return Outcome(index=job.index, ok=False, seconds=time.perf_counter() - t0,
                   error=message.splitlines()[0] if message else type(exc).__name__,
                   kind=kind, input_sha256=sha)


def _solve_and_report(job: Job, part, src: Path, scratch: Path, sha: str, t0: float
                      ) -> Outcome:
    """Solve one imported part and render its reports; never raises."""
    try:
        from .plate import with_plate
        from .plugins import reporters
        from .reporters import ReportContext
        from .solver import solve

        t_part = time.perf_counter()
        _check_links(job, part.n)
        result = with_plate(solve(part, job.settings.solve_options), job.settings.plate)
        ctx = ReportContext(source_path=src, config_hash=job.config_hash, version=__version__)
        files: list[tuple[str, bytes]] = []
        json_file: tuple[str, bytes] | None = None
        out_dir = scratch / "out"
        out_dir.mkdir(parents=True)
        for rep in reporters(list(job.formats)):
            name = job.stem + rep.suffix
            rep.write(result, out_dir / name, ctx)
            content = (out_dir / name).read_bytes()
            if rep.name == "json":
                json_file = (name, content)
            else:
                files.append((name, content))
        seconds = time.perf_counter() - (t0 if part.index is None else t_part)
        if json_file is not None:
            files.append((json_file[0], _stamp(json_file[1], job, sha, seconds)))
        clamp = result.plate.clamp if result.plate is not None else None
        return Outcome(index=job.index, ok=True, seconds=seconds, files=tuple(files),
                       links=part.n, quality_initial=float(result.quality_initial),
                       quality=float(result.quality_final), input_sha256=sha,
                       result=result if job.want_result else None,
                       clamp=clamp.locator if clamp else None,
                       preload=round(clamp.preload, 6) if clamp else None)
    except MemoryError:
        raise
    except FixturegenError as exc:
        if isinstance(exc, PartTimeout):
            raise  # the whole drawing's time is up
        return _error(job, exc, sha, t0)
    except Exception as exc:  # noqa: BLE001 - one part's bug must not stop the run
        return Outcome(index=job.index, ok=False, seconds=time.perf_counter() - t0,
                       error=f"internal error: {type(exc).__name__}: {exc}".splitlines()[0],
                       kind="internal", input_sha256=sha, trace=traceback.format_exc())


def _with_data(job: Job, done: Done) -> Job | None:
    """The job with its drawing's bytes; None (the part recorded as failed) when the
    drawing cannot be read any more (unreadable, vanished, a folder now)."""
    try:
        return dataclasses.replace(job, data=read_drawing(job.path))
    except OSError as exc:
        done(_failed(job, "input", _unreadable(exc), 0.0))
        return None
    except LimitExceeded as exc:
        done(_failed(job, "import", exc.detail, 0.0))
        return None


def read_drawing(path: str | os.PathLike) -> bytes:
    """The drawing's bytes; a file past ``limits.MAX_DRAWING_BYTES`` is refused
    before it is read (OSError when it cannot be read at all)."""
    from . import limits

    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if size > limits.MAX_DRAWING_BYTES:
            raise LimitExceeded(f"the drawing is {size / 1e6:.3g} MB, more than "
                                f"{limits.MAX_DRAWING_BYTES / 1e6:g} MB (limit "
                                "MAX_DRAWING_BYTES)")
        return fh.read(limits.MAX_DRAWING_BYTES + 1)


Work = Callable[[Job], Outcome]
Done = Callable[[Outcome], None]


def _failed(job: Job, kind: str, message: str, seconds: float) -> Outcome:
    return Outcome(index=job.index, ok=False, seconds=seconds, error=message, kind=kind)




# ---------------------------------------------------------------- executors

def _run_serial(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
                workers: int | None = None, memory_mb: int | None = None) -> None:
    """In this process, one part after another. A timeout interrupts Python code
    (SIGALRM), not a long call into C; a crash ends the run, and there is no
    memory limit: use ``process`` for isolation."""
    use_alarm = (timeout is not None and hasattr(signal, "setitimer")
                 and threading.current_thread() is threading.main_thread())

    def on_alarm(signum, frame):
        raise PartTimeout(f"timed out after {timeout:g} s")

    for queued in jobs:
        t0 = time.perf_counter()
        job = _with_data(queued, done)
        if job is None:
            continue
        old = signal.signal(signal.SIGALRM, on_alarm) if use_alarm else None
        try:
            if use_alarm:
                assert timeout is not None  # use_alarm requires a timeout
                signal.setitimer(signal.ITIMER_REAL, timeout)
            outcome = work(job)
        except PartTimeout as exc:
            outcome = _failed(job, "timeout", str(exc), time.perf_counter() - t0)
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
        done(outcome)


def _set_parent_death_signal() -> None:
    """Linux: get SIGTERM when the parent dies, so a killed run stops its workers."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except Exception:  # noqa: BLE001 - best effort; EOF on the pipe also stops a worker
        pass


def limit_memory(memory_mb: int | None) -> None:
    """Cap this process's address space (RLIMIT_AS), so a part that needs more gets
    a MemoryError (recorded as ``error_kind: memory``) instead of taking the host
    down; best effort where the platform has no such limit."""
    global _MEMORY_LIMIT_MB
    if not memory_mb:
        return
    try:
        import resource

        _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        limit = memory_mb * 2 ** 20
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
        _MEMORY_LIMIT_MB = memory_mb
    except (ImportError, ValueError, OSError):
        pass


def default_memory_mb(workers: int) -> int:
    """A fair share of the machine: physical memory (or the cgroup's limit, if
    lower) divided by the number of workers."""
    total = 0
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        pass
    for cg in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            value = int(Path(cg).read_text().strip())
        except (OSError, ValueError):
            continue
        if 0 < value < (total or value + 1):
            total = value
    if not total:
        return 0  # unknown: no limit
    from . import limits

    return max(limits.MIN_MEMORY_MB, total // 2 ** 20 // max(1, workers))


def _worker_main(conn, work: Work, memory_mb: int | None = None) -> None:
    """A worker process: take a job, send its outcome, until told to stop."""
    _set_parent_death_signal()
    limit_memory(memory_mb)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's business
    # SIGTERM unwinds (finally blocks remove scratch files) instead of dying mid-write.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    warnings.simplefilter("ignore", RuntimeWarning)  # numeric noise of a bad drawing
    warm_up()
    try:
        _serve(conn, work)
    finally:  # the parent died (SIGTERM): the last worker out removes the run's scratch
        root = _LAST_SCRATCH_ROOT
        if root:
            with contextlib.suppress(OSError):
                os.rmdir(root)


_LAST_SCRATCH_ROOT: str | None = None


def _serve(conn, work: Work) -> None:
    global _LAST_SCRATCH_ROOT
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            _LAST_SCRATCH_ROOT = None  # a normal end: the parent removes it
            return
        if job.scratch:
            _LAST_SCRATCH_ROOT = str(Path(job.scratch).parent)
        t0 = time.perf_counter()
        try:
            outcome = work(job)
        except MemoryError:  # the part took more than the limit; the worker goes on
            outcome = _out_of_memory(job, time.perf_counter() - t0)
        try:
            conn.send(outcome)
        except (BrokenPipeError, EOFError, OSError):
            return
        except Exception as exc:  # noqa: BLE001 - e.g. a result that does not pickle
            conn.send(dataclasses.replace(outcome, result=None, trace=repr(exc)))


def _mp_context():
    import multiprocessing as mp

    methods = mp.get_all_start_methods()
    if "forkserver" in methods:
        ctx = mp.get_context("forkserver")
        # Workers fork from a server that has the heavy modules imported already,
        # so starting (or replacing) one costs milliseconds, not a second.
        ctx.set_forkserver_preload(["fixturegen.batch", "fixturegen.solver",
                                    "fixturegen.importers.dxf", "fixturegen.reporters.json",
                                    "fixturegen.reporters.dxf", "fixturegen.reporters.pdf",
                                    "fixturegen.plate", "fixturegen.reporters.plate",
                                    "fixturegen.reporters.template"])
        return ctx
    return mp.get_context("spawn")


_BLAS_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _one_blas_thread():
    """Workers are the parallelism: a BLAS thread pool in each would only
    oversubscribe the cores."""
    saved = {k: os.environ.get(k) for k in _BLAS_ENV}
    for k in _BLAS_ENV:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class _Worker:
    def __init__(self, ctx, work: Work, memory_mb: int | None = None) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, work, memory_mb), daemon=True,
                                name="fixturegen-worker")
        self.proc.start()
        child.close()
        self.job: Job | None = None
        self.started = 0.0

    def stop(self, kill: bool = False) -> None:
        if kill:
            self.proc.kill()
        else:
            try:
                self.conn.send(None)
            except OSError:
                pass
        self.proc.join(timeout=None if kill else 5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


def _crash_message(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"worker process crashed ({name}) while processing this part"
    return f"worker process exited unexpectedly (exit code {exitcode}) while processing this part"


def _run_process(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
                 workers: int | None = None, memory_mb: int | None = None) -> None:
    """A pool of reused worker processes, one part per worker at a time.

    Unlike ``concurrent.futures.ProcessPoolExecutor``, one worker can be killed
    (its part timed out) or can die (segfault, ``os._exit``) without breaking
    the parts running in the others: that part is recorded as failed and a
    fresh worker takes its place.
    """
    from multiprocessing.connection import wait

    pending = deque(jobs)
    if not pending:
        return
    ctx = _mp_context()
    n = max(1, min(workers or _cores(), len(pending)))
    with _one_blas_thread():  # the forkserver (and so every worker) inherits it
        pool = [_Worker(ctx, work, memory_mb) for _ in range(n)]
    dead_at_start = 0
    try:
        while True:
            for i, w in enumerate(pool):
                if w.job is None and pending:
                    loaded = _with_data(pending[0], done)
                    if loaded is None:
                        pending.popleft()
                        continue
                    job = loaded
                    try:
                        w.conn.send(job)
                    except OSError:  # the worker died before it took any part
                        w.proc.join(timeout=5)
                        dead_at_start += 1
                        if dead_at_start > 2 * n:
                            raise FixturegenError(
                                "worker processes die at start-up ("
                                + _crash_message(w.proc.exitcode).split(" while ")[0]
                                + "); try 'executor: serial'") from None
                        w.stop(kill=True)
                        pool[i] = _Worker(ctx, work, memory_mb)
                        continue
                    pending.popleft()
                    w.job, w.started = dataclasses.replace(job, data=None), time.perf_counter()
            busy = [w for w in pool if w.job is not None]
            if not busy:
                if pending:  # every worker was replaced this round: hand out again
                    continue
                break
            wait_for = None
            if timeout is not None:
                wait_for = max(0.0, min(w.started + timeout for w in busy) - time.perf_counter())
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy],
                             timeout=wait_for))
            for i, w in enumerate(pool):
                if w.job is None:
                    continue
                job, elapsed = w.job, time.perf_counter() - w.started
                outcome = None
                if w.conn in ready:
                    try:
                        outcome = w.conn.recv()
                    except (EOFError, OSError):
                        outcome = None
                if outcome is not None:
                    w.job = None
                    done(outcome)
                    continue
                if w.conn in ready or w.proc.sentinel in ready:
                    w.proc.join(timeout=5)
                    message = _crash_message(w.proc.exitcode)
                    w.stop(kill=True)
                    pool[i] = _Worker(ctx, work, memory_mb)
                    done(_failed(job, "crash", message, elapsed))
                elif timeout is not None and elapsed >= timeout:
                    w.stop(kill=True)
                    pool[i] = _Worker(ctx, work, memory_mb)
                    done(_failed(job, "timeout", f"timed out after {timeout:g} s "
                                                 "(the worker was stopped)", elapsed))
    finally:
        for w in pool:
            w.stop(kill=w.job is not None)


def _run_dask(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
              workers: int | None = None, address: str | None = None,
              memory_mb: int | None = None) -> None:
    """The same parts as tasks on a dask.distributed cluster.

    At most one task per worker thread is in flight, so a part's timeout counts
    from about when it starts. A task past its timeout is abandoned (dask
    cannot stop a running thread; its late result is dropped, and it writes
    nothing since only this process writes outputs). A worker that dies is
    restarted by its nanny; dask retries the part, then reports KilledWorker.
    """
    from dask.distributed import Client, LocalCluster, wait

    pending = deque(jobs)
    if not pending:
        return
    cluster = None
    try:
        if address:
            client = Client(address, timeout="10s")
        else:
            per_worker = f"{memory_mb}MiB" if memory_mb else "auto"
            cluster = LocalCluster(n_workers=workers or _cores(), threads_per_worker=1,
                                   processes=True, dashboard_address=None,
                                   memory_limit=per_worker)
            client = Client(cluster)
    except (OSError, TimeoutError, ValueError) as exc:
        if cluster is not None:
            cluster.close()
        where = f"scheduler {address}" if address else "a local dask cluster"
        raise SetupError(f"cannot connect to {where}: "
                         f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                         ) from None
    try:
        client.run(warm_up)
        slots = max(1, sum(client.nthreads().values()))
        running: dict[Any, tuple[Job, float]] = {}
        while pending or running:
            while pending and len(running) < slots:
                job = pending.popleft()
                loaded = _with_data(job, done)
                if loaded is None:
                    continue
                fut = client.submit(work, loaded, pure=False,
                                    key=f"fixturegen-part-{job.index}-{os.getpid()}-"
                                        f"{time.monotonic_ns()}")
                running[fut] = (job, time.perf_counter())
            wait_for = None
            if timeout is not None:
                wait_for = max(0.01, min(t + timeout for _, t in running.values())
                               - time.perf_counter())
            try:
                wait(list(running), timeout=wait_for, return_when="FIRST_COMPLETED")
            except TimeoutError:
                pass
            for fut in list(running):
                job, t0 = running[fut]
                elapsed = time.perf_counter() - t0
                if fut.done():
                    del running[fut]
                    try:
                        done(fut.result())
                    except Exception as exc:  # noqa: BLE001 - KilledWorker and the like
                        kind = "crash" if type(exc).__name__ == "KilledWorker" else "internal"
                        msg = ("worker crashed while processing this part (dask: "
                               f"{type(exc).__name__})" if kind == "crash" else
                               f"internal error: {type(exc).__name__}: {exc}")
                        done(_failed(job, kind, msg.splitlines()[0], elapsed))
                elif timeout is not None and elapsed >= timeout:
                    del running[fut]
                    fut.cancel()
                    done(_failed(job, "timeout", f"timed out after {timeout:g} s "
                                                 "(the dask task was abandoned)", elapsed))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


# ---------------------------------------------------------------- planning

def _suffixes(formats: Sequence[str]) -> dict[str, str]:
    """Reporter name -> output suffix, without importing the reporters when the
    built-in names are used."""
    out = {}
    unknown = [f for f in formats if f not in _SUFFIX_BY_NAME]
    if unknown:
        from .plugins import reporters

        for rep in reporters(unknown):
            out[rep.name] = rep.suffix
    for f in formats:
        out.setdefault(f, _SUFFIX_BY_NAME.get(f, ""))
    return out


def plan(config: RunConfig) -> list[Job]:
    """One job per input, in sorted input order; output names checked for clashes."""
    jobs: list[Job] = []
    seen: dict[str, str] = {}
    for i, path in enumerate(config.inputs):
        source = printable(display_path(path, config.base_dir))
        stem = config.naming.format(stem=path.stem, name=path.name, parent=path.parent.name)
        try:
            plain_name(stem)
        except ValueError as exc:
            raise ConfigError(f"{config.path or 'config'}: naming: for input {source} it "
                              f"{exc}") from None
        if stem.lower() in seen:
            raise ConfigError(f"{config.path or 'config'}: inputs {seen[stem.lower()]} and "
                              f"{source} would both write {stem}.* into the output folder "
                              "(set naming: \"{parent}_{stem}\")")
        seen[stem.lower()] = source
        settings = config.settings_for(path)
        jobs.append(Job(index=i, source=source, path=str(path), stem=stem, settings=settings,
                        formats=config.formats,
                        config_hash=settings_hash(settings, config.formats, __version__),
                        want_result=config.summary_pdf and config.thumbnails))
    return jobs


def _resumable(job: Job, output: Path, suffixes: dict[str, str]) -> Row | None:
    """The row of a part already done with the same drawing and settings, else None."""
    if "json" not in suffixes:
        return None
    result_name = job.stem + suffixes["json"]
    try:
        doc = json.loads((output / result_name).read_text(encoding="utf-8"))
        if doc.get("config_hash") != job.config_hash:
            return None
        if doc.get("input_sha256") != _sha256(read_drawing(job.path)):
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


def _sweep_temporaries(output: Path) -> None:
    """Remove temporary files a killed run left behind (atomic.py's naming); only
    called while holding the output folder's lock, so no live run owns them."""
    if not output.is_dir():
        return
    for tmp in output.glob(".*.tmp"):
        try:
            tmp.unlink()
        except OSError:
            pass


@contextlib.contextmanager
def output_lock(output: Path):
    """Hold an exclusive lock on the output folder for the whole run (flock on the
    folder itself: nothing to leave behind when a run is killed), so a second
    run on it stops at once with a clear message instead of sweeping the first
    one's temporary files."""
    try:
        import fcntl
    except ImportError:  # no flock: runs are not protected from each other
        yield
        return
    try:
        fd = os.open(output, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError as exc:
        raise SetupError(f"{output}: cannot open the output folder ({exc.strerror})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise SetupError(f"{output}: the output folder is in use by another run; wait "
                             "for it to end or choose another output") from None
        yield
    finally:
        os.close(fd)


def check_output_folder(output: Path) -> None:
    """Make sure outputs can be written into ``output`` (creating it), before any
    part runs: a file, a read-only or unreachable folder is a :class:`SetupError`."""
    if output.exists() and not output.is_dir():
        raise SetupError(f"{output}: is a file, not a folder (choose another output "
                         "folder)")
    try:
        output.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".fixturegen-probe-", dir=output)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        what = "is not a folder" if isinstance(exc, (NotADirectoryError, FileExistsError)) \
            else "cannot write into it"
        raise SetupError(f"{output}: {what} ({exc.strerror or type(exc).__name__})"
                         ) from None


def _remove_stale(output: Path, job: Job, suffixes: dict[str, str]) -> None:
    """A part that failed keeps no outputs of an earlier run: result.json first
    (so nothing looks finished), then the others. Other files are left alone."""
    names = [job.stem + s for k, s in suffixes.items() if k == "json" and s]
    names += [job.stem + s for k, s in suffixes.items() if k != "json" and s]
    for name in names:
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (output / name).unlink()


def _row(job: Job, out: Outcome, suffixes: dict[str, str]) -> Row:
    names = tuple(printable(job.stem + s) for s in suffixes.values()) if out.ok else ()
    result_name = (printable(job.stem + suffixes["json"]) if out.ok and "json" in suffixes
                   else None)
    return Row(source=job.source, status="ok" if out.ok else "failed", result=result_name,
               quality=None if out.quality is None else round(out.quality, 9),
               seconds=out.seconds, error=None if out.error is None else printable(out.error),
               links=out.links,
               quality_initial=None if out.quality_initial is None
               else round(out.quality_initial, 9),
               outputs=names, error_kind=out.kind, input_sha256=out.input_sha256,
               config_hash=job.config_hash, result_obj=out.result, trace=out.trace,
               clamp=out.clamp, preload=out.preload)


# ---------------------------------------------------------------- summaries

def _num(v: float | None) -> str:
    return "" if v is None else repr(v) if not isinstance(v, float) else f"{v:.9g}"


def summary_json(rows: Sequence[Row], seconds: float, config: RunConfig) -> str:
    doc = {"schema": SUMMARY_SCHEMA, "version": __version__,
           "config": printable(config.path.name) if config.path else None,
           "counts": {"parts": len(rows), "ok": sum(r.status == "ok" for r in rows),
                      "failed": sum(r.status != "ok" for r in rows)},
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
                    "" if r.part is None else r.part])
    return buf.getvalue()


def _summary_pdf(rows: Sequence[Row], target: Path, config: RunConfig) -> None:
    from .reporters.summary_pdf import write_summary_pdf

    dict_rows = []
    for r in rows:
        d = {"source": r.source if r.part is None else f"{r.source} part {r.part}",
             "status": r.status, "links": r.links,
             "quality_initial": r.quality_initial, "quality": r.quality,
             "seconds": r.seconds, "error": r.error}
        if r.result_obj is not None:
            d["result"] = r.result_obj
        dict_rows.append(d)
    title = f"fixturegen run: {printable(config.path.name) if config.path else 'batch'}"
    write_summary_pdf(dict_rows, target, title=title, thumbnails=config.thumbnails)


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


# ---------------------------------------------------------------- the run

class _Progress:
    """tqdm on a terminal, one plain line per part otherwise (logs, CI)."""

    def __init__(self, total: int, stream: TextIO, quiet: bool, verbose: bool) -> None:
        self.total, self.stream, self.quiet, self.verbose = total, stream, quiet, verbose
        self.count = 0
        self.bar = None
        if not quiet and total and getattr(stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=stream, unit="part", dynamic_ncols=True)

    def log(self, text: str) -> None:
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def part(self, row: Row) -> None:
        self.count += 1
        if row.status == "ok":
            text = (f"[{self.count}/{self.total}] ok     {row.source}  Q1 {row.quality:.4g}"
                    f"  ({row.seconds:.2f} s{', resumed' if row.resumed else ''})")
        else:
            text = f"[{self.count}/{self.total}] FAILED {row.source}: {row.error}"
        if self.bar is not None:
            if row.status != "ok" or self.verbose:
                self.bar.write(text, file=self.stream)
            self.bar.update(1)
        elif not self.quiet:
            print(text, file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


_EXECUTORS: dict[str, Callable[..., None]] = {
    "serial": _run_serial, "process": _run_process, "dask": _run_dask}


def run_batch(config: RunConfig, *, resume: bool | None = None, workers: int | None = None,
              executor: str | None = None, stream: TextIO | None = None, quiet: bool = False,
              verbose: bool = False, debug: bool = False, work: Work = run_part) -> BatchReport:
    """Run every input of ``config``; write the per-part outputs and the summaries.

    ``resume``, ``workers`` and ``executor`` override the config. ``work`` is the
    per-part function (tests swap in one that crashes or hangs).
    """
    t0 = time.perf_counter()
    stream = stream or sys.stderr
    resume = config.resume if resume is None else resume
    kind = executor or config.executor.kind
    n_workers = workers or config.executor.workers
    jobs = plan(config)
    output = config.output
    check_output_folder(output)
    with output_lock(output):
        return _run_locked(config, jobs, output, resume=resume, kind=kind,
                           n_workers=n_workers, stream=stream, quiet=quiet, verbose=verbose,
                           debug=debug, work=work, t0=t0)


def _run_locked(config: RunConfig, jobs: list[Job], output: Path, *, resume: bool, kind: str,
                n_workers: int | None, stream: TextIO, quiet: bool, verbose: bool,
                debug: bool, work: Work, t0: float) -> BatchReport:
    _sweep_temporaries(output)
    suffixes = _suffixes(config.formats)
    scratch_root = Path(tempfile.mkdtemp(prefix="fixturegen-run-"))
    jobs = [dataclasses.replace(j, scratch=str(scratch_root / f"part-{j.index}"))
            for j in jobs]
    memory_mb = config.executor.memory_mb
    if memory_mb is None and kind != "serial":
        memory_mb = default_memory_mb(n_workers or _cores()) or None
    rows: dict[int, tuple[Row, ...]] = {}
    progress = _Progress(len(jobs), stream, quiet, verbose)
    todo = []
    for job in jobs:
        row = _resumable(job, output, suffixes) if resume else None
        if row is not None:
            rows[job.index] = (row,)
            progress.part(row)
        else:
            todo.append(job)
    by_index = {j.index: j for j in jobs}

    def done(out: Outcome) -> None:
        job = by_index[out.index]
        if job.scratch:  # a killed worker cannot remove its own
            shutil.rmtree(job.scratch, ignore_errors=True)
        got = []
        for sub in out.parts or (out,):  # a sheet (parts: each): one row per part
            one = job if sub.part is None else dataclasses.replace(
                job, stem=f"{job.stem}-{sub.part}")
            row = dataclasses.replace(_row(one, sub, suffixes), part=sub.part)
            if sub.ok:
                try:
                    for name, content in sub.files:  # result.json comes last
                        write_bytes(output / name, content)
                except OSError as exc:  # disk full, a name the file system refuses, ...
                    sub = dataclasses.replace(
                        _failed(one, "output", f"cannot write {printable(name)}: "
                                f"{exc.strerror or type(exc).__name__}", sub.seconds),
                        part=sub.part)
                    row = dataclasses.replace(_row(one, sub, suffixes), part=sub.part)
            if not sub.ok:
                _remove_stale(output, one, suffixes)
            got.append(row)
            progress.part(row)
            if debug and row.trace:
                progress.log(row.trace.rstrip())
        rows[job.index] = tuple(got)

    try:
        if kind == "dask":
            _run_dask(todo, work, config.timeout, done, n_workers, config.executor.address,
                      memory_mb=memory_mb)
        else:
            _EXECUTORS[kind](todo, work, config.timeout, done, n_workers, memory_mb=memory_mb)
    finally:
        progress.close()
        shutil.rmtree(scratch_root, ignore_errors=True)
    ordered = tuple(r for j in jobs for r in rows[j.index])
    seconds = time.perf_counter() - t0
    write_text(output / "summary.json", summary_json(ordered, seconds, config))
    write_text(output / "summary.csv", summary_csv(ordered))
    if config.summary_pdf:
        try:
            _summary_pdf(ordered, output / "summary.pdf", config)
        except Exception as exc:  # noqa: BLE001 - the per-part outputs are what matter
            progress.log(f"summary.pdf not written: {type(exc).__name__}: {exc}")
    report = BatchReport(ordered, output, seconds, skipped=len(jobs) - len(todo))
    if not quiet:
        n_fail = len(report.failed)
        rate = len(todo) / seconds if seconds > 0 else math.inf
        print(f"{len(ordered)} parts: {len(ordered) - n_fail} ok, {n_fail} failed"
              f"{f', {report.skipped} resumed' if report.skipped else ''}"
              f" in {seconds:.1f} s ({rate:.1f} parts/s); summary: "
              f"{output / 'summary.json'}", file=stream, flush=True)
    return report

"""The ``process`` executor: a pool of reused worker processes.

Unlike ``concurrent.futures.ProcessPoolExecutor``, one worker can be killed
(its part timed out) or can die (segfault, ``os._exit``) without breaking
the parts running in the others: that part is recorded as failed and a fresh
worker takes its place. Each worker has a memory limit.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import signal
import sys
import time
import warnings
from collections import deque
from collections.abc import Sequence
from pathlib import Path

from ...errors import FixturegenError
from ..jobs import Done, Job, Work, failed, with_data
from ..worker import limit_memory, out_of_memory, warm_up
from .base import Resources, cores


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
#: What a worker sends when it takes a part: the part's timeout counts from then.
STARTED = "started"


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
        try:  # the part's time starts now (not while a fresh worker warmed up)
            conn.send(STARTED)
        except (BrokenPipeError, EOFError, OSError):
            return
        t0 = time.perf_counter()
        try:
            outcome = work(job)
        except MemoryError:  # the part took more than the limit; the worker goes on
            outcome = out_of_memory(job, time.perf_counter() - t0)
        try:
            conn.send(outcome)
        except (BrokenPipeError, EOFError, OSError):
            return
        except Exception as exc:  # noqa: BLE001 - e.g. a result that does not pickle
            conn.send(dataclasses.replace(outcome, result=None, trace=repr(exc)))


#: Prefix of the folders this package's processes keep temporary files in
#: (multiprocessing's listener socket); the pid of the owner follows it.
TEMP_PREFIX = "fixturegen-mp-"


def sweep_dead_temp_dirs(prefix: str, root: str | None = None) -> None:
    """Remove ``{prefix}{pid}-*`` folders whose process is gone (killed with -9,
    it could not remove its own); a live process's folder is left alone."""
    import shutil
    import tempfile

    base = Path(root or tempfile.gettempdir())
    for entry in base.glob(f"{prefix}*-*"):
        pid = entry.name[len(prefix):].split("-", 1)[0]
        if not pid.isdigit() or not entry.is_dir() or entry.is_symlink():
            continue
        try:
            if entry.stat().st_uid != os.getuid():
                continue
            os.kill(int(pid), 0)
        except ProcessLookupError:
            shutil.rmtree(entry, ignore_errors=True)
        except OSError:  # alive (another user's) or not ours to judge
            continue


def _own_temp_dir() -> bool:
    """Give multiprocessing a temporary folder named for this process before it
    makes its own ``$TMPDIR/pymp-*`` (the forkserver's socket lives there): a
    run killed with -9 leaves a folder the next run recognises as dead and
    removes. multiprocessing keeps the choice in the process's config, where
    ``util.get_temp_dir`` looks first.

    A socket path may have at most 108 bytes (AF_UNIX), so under a long
    ``$TMPDIR`` the folder goes to /tmp or /var/tmp instead. True when the
    folder is short enough for the forkserver's socket; False when no such
    folder could be made (the workers are then spawned, which needs none)."""
    import shutil
    import tempfile
    from multiprocessing import process, util

    config = process.current_process()._config  # type: ignore[attr-defined]
    if config.get("tempdir"):
        return len(str(config["tempdir"])) <= _SOCKET_DIR_MAX
    for base in (tempfile.gettempdir(), "/tmp", "/var/tmp"):
        sweep_dead_temp_dirs(TEMP_PREFIX, base)
        try:
            path = tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-", dir=base)
        except OSError:
            continue
        if len(path) > _SOCKET_DIR_MAX:  # a socket in it would pass the 108 bytes
            os.rmdir(path)
            continue
        config["tempdir"] = path
        util.Finalize(None, shutil.rmtree, args=(path,), kwargs={"ignore_errors": True},
                      exitpriority=-100)
        return True
    return False


_SOCKET_DIR_MAX = 80  # bytes of a folder that leaves room for a socket's name in it


def _default_reporter_modules() -> list[str]:
    """The modules of the reporters a run writes by default."""
    from ...plugins import BUILTIN_REPORTERS

    return [r.entry_point.split(":")[0] for r in BUILTIN_REPORTERS if r.default]


def _mp_context():
    import multiprocessing as mp

    methods = mp.get_all_start_methods()
    if _own_temp_dir() and "forkserver" in methods:
        ctx = mp.get_context("forkserver")
        # Workers fork from a server that has the heavy modules imported already,
        # so starting (or replacing) one costs milliseconds, not a second.
        ctx.set_forkserver_preload(["fixturegen.batch.worker", "fixturegen.solver",
                                    "fixturegen.importers.dxf", "fixturegen.plate",
                                    "fixturegen.batch.facts", *_default_reporter_modules()])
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
        self.acked = False  # the worker said it took its part (STARTED)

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


#: Seconds a fresh worker may take to start up (imports) before its first part
#: is charged: its part's timeout counts from when the worker takes it.
WARM_UP_SECONDS = 60.0


def _limit(w: _Worker, timeout: float) -> float:
    """A part's time limit, counted from ``w.started``: until its worker says it
    took the part, the worker may still be starting up."""
    return timeout if w.acked else max(timeout, WARM_UP_SECONDS)


def _crash_message(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"worker process crashed ({name}) while processing this part"
    return f"worker process exited unexpectedly (exit code {exitcode}) while processing this part"


def run_process(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
                resources: Resources) -> None:
    """A pool of reused worker processes, one part per worker at a time."""
    from multiprocessing.connection import wait

    pending = deque(jobs)
    if not pending:
        return
    ctx = _mp_context()
    memory_mb = resources.memory_per_worker()
    n = resources.workers or cores()
    if not any(j.is_sheet for j in pending):  # a sheet becomes a job per part
        n = min(n, len(pending))
    n = max(1, n)
    with _one_blas_thread():  # the forkserver (and so every worker) inherits it
        pool = [_Worker(ctx, work, memory_mb) for _ in range(n)]
    dead_at_start = 0
    try:
        while True:
            for i, w in enumerate(pool):
                if w.job is None and pending:
                    loaded = with_data(pending[0], done)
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
                    w.acked = False
            busy = [w for w in pool if w.job is not None]
            if not busy:
                if pending:  # every worker was replaced this round: hand out again
                    continue
                break
            wait_for = None
            if timeout is not None:
                wait_for = max(0.0, min(w.started + _limit(w, timeout) for w in busy)
                               - time.perf_counter())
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
                if isinstance(outcome, str) and outcome == STARTED:
                    w.started, w.acked = time.perf_counter(), True
                    continue
                if outcome is not None:
                    w.job = None
                    pending.extendleft(reversed(done(outcome) or ()))
                    continue
                if w.conn in ready or w.proc.sentinel in ready:
                    w.proc.join(timeout=5)
                    message = _crash_message(w.proc.exitcode)
                    w.stop(kill=True)
                    pool[i] = _Worker(ctx, work, memory_mb)
                    done(failed(job, "crash", message, elapsed))
                elif timeout is not None and elapsed >= _limit(w, timeout):
                    w.stop(kill=True)
                    pool[i] = _Worker(ctx, work, memory_mb)
                    done(failed(job, "timeout", f"timed out after {timeout:g} s "
                                                 "(the worker was stopped)", elapsed))
    finally:
        for w in pool:
            w.stop(kill=w.job is not None)


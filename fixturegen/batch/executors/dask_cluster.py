"""The ``dask`` executor: the same parts as tasks on a dask.distributed cluster.

A local cluster (one single-threaded worker process per core, each with a
memory limit) or the scheduler at ``executor.address``. The workers need no
filesystem shared with this machine: a job carries its drawing's bytes and the
outcome the reports' bytes.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections import deque
from collections.abc import Sequence
from concurrent.futures import CancelledError
from typing import Any

from ...config.inputs import printable
from ...errors import SetupError
from ..jobs import Done, Job, Work, failed, with_data
from ..worker import warm_up
from .base import Resources, cores

#: The topic a task announces its start on, so its timeout counts from then.
_STARTED = "fixturegen-started"
#: A part that has not started this many timeouts after it was handed to the
#: cluster (every worker busy with abandoned tasks) is given up.
QUEUED_PARTS = 3


def _started_then(work: Work, job: Job):
    """Run on a dask worker: say the task started (and where), then run it."""
    try:
        from distributed import get_worker

        worker = get_worker()
        worker.log_event(_STARTED, {"index": job.index, "part": job.part,
                                    "worker": worker.address})
    except Exception:  # noqa: BLE001 - the timeout then counts from submission
        pass
    return work(job)


def probe_scheduler(address: str, seconds: float) -> None:
    """Refuse (SetupError, exit 2) an address that is no dask scheduler before
    dask reads it: one that accepts and never answers (dask would wait), one
    that answers something else (an HTTP server: dask read its bytes as a
    frame length of exabytes). A scheduler writes its handshake as soon as
    it accepts; its first 8 bytes are that message's length. Only plain TCP
    addresses are probed (TLS and other transports are left to dask)."""
    import socket
    import struct

    scheme, _, rest = address.rpartition("://")
    if scheme not in ("", "tcp"):
        return
    host, _, port = rest.rpartition(":")
    if not port.isdigit():
        return
    host = host.strip("[]") or "127.0.0.1"
    try:
        sock = socket.create_connection((host, int(port)), timeout=seconds)
    except OSError as exc:
        raise SetupError(f"cannot connect to scheduler {address}: "
                         f"{exc.strerror or type(exc).__name__}") from None
    head = b""
    try:
        sock.settimeout(seconds)
        while len(head) < 8:
            got = sock.recv(8 - len(head))
            if not got:
                break
            head += got
        if len(head) < 8 or struct.unpack("<Q", head)[0] > 2 ** 26:
            sock.settimeout(0.2)  # what it said, for the message
            with contextlib.suppress(OSError):
                head += sock.recv(72)
    except TimeoutError:
        raise SetupError(f"scheduler {address} accepted the connection but did not answer "
                         f"in {seconds:g} s (is it a dask scheduler?)") from None
    except OSError as exc:
        raise SetupError(f"cannot connect to scheduler {address}: "
                         f"{exc.strerror or type(exc).__name__}") from None
    finally:
        sock.close()
    if len(head) < 8 or struct.unpack("<Q", head[:8])[0] > 2 ** 26:
        shown = printable(head.decode("ascii", "replace").split("\n")[0].strip()[:60]
                          ) or "nothing"
        raise SetupError(f"{address} is not a dask scheduler (it answered {shown!r}; "
                         "give the scheduler's address, tcp://host:8786)")


def _connect(resources: Resources):
    """The client (and the local cluster it made, or None)."""
    from dask.distributed import Client, LocalCluster

    from ... import limits

    address, memory_mb = resources.address, resources.memory_per_worker()
    cluster = None
    if address:
        probe_scheduler(address, limits.SCHEDULER_SECONDS)
    try:
        if address:
            client = Client(address, timeout=f"{limits.SCHEDULER_SECONDS}s")
        else:
            per_worker = f"{memory_mb}MiB" if memory_mb else "auto"
            cluster = LocalCluster(n_workers=resources.workers or cores(), threads_per_worker=1,
                                   processes=True, dashboard_address=None,
                                   memory_limit=per_worker)
            client = Client(cluster)
    except (OSError, TimeoutError, ValueError, MemoryError) as exc:
        if cluster is not None:
            cluster.close()
        where = f"scheduler {address}" if address else "a local dask cluster"
        raise SetupError(f"cannot connect to {where}: "
                         f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                         ) from None
    if address:
        try:
            client.wait_for_workers(1, timeout=limits.SCHEDULER_SECONDS)
        except (TimeoutError, OSError):
            client.close()
            raise SetupError(f"scheduler {address} has no workers (waited "
                             f"{limits.SCHEDULER_SECONDS:g} s; start some with "
                             f"'dask worker {address}')") from None
    return client, cluster


def run_dask(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
             resources: Resources) -> None:
    """The same parts as tasks on a dask.distributed cluster.

    At most one task per worker thread is in flight, and a part's timeout
    counts from when its task starts on a worker (the task says so), so a
    part queued behind an abandoned one is not charged its time. A task past
    its timeout is abandoned (dask cannot stop a running thread; its late
    result is dropped, and it writes nothing since only this process writes
    outputs) and its worker restarted when it has a nanny. A worker that dies
    is restarted by its nanny; dask retries the part, then reports
    KilledWorker. A scheduler that goes away fails the parts left.
    """
    try:
        import dask.distributed  # noqa: F401 - an optional extra
    except ImportError:
        raise SetupError("executor dask: dask.distributed is not installed (pip install "
                         "'fixturegen[dask]')") from None
    pending = deque(jobs)
    if not pending:
        return
    client, cluster = _connect(resources)
    started: dict[tuple[Any, Any], tuple[float, str]] = {}

    def on_start(event) -> None:
        _, msg = event
        if isinstance(msg, dict):
            started[(msg.get("index"), msg.get("part"))] = (time.perf_counter(),
                                                          str(msg.get("worker")))

    running: dict[Any, tuple[Job, float]] = {}
    try:
        reporting = True
        try:
            client.subscribe_topic(_STARTED, on_start)
        except Exception:  # noqa: BLE001 - an old dask: timeouts count from submission
            reporting = False
        client.run(warm_up)
        _loop(client, pending, running, started, reporting, work, timeout, done)
    except (OSError, TimeoutError, CancelledError, _Gone) as exc:  # the scheduler went away
        why = str(exc) if isinstance(exc, _Gone) else \
            f"the dask scheduler went away ({type(exc).__name__})"
        for job, t0 in running.values():
            done(failed(job, "crash", why, time.perf_counter() - t0))
        running.clear()
        while pending:
            done(failed(pending.popleft(), "crash", why, 0.0))
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=5)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=10)


class _Gone(Exception):
    """The cluster can run no more parts (its scheduler or every worker is gone)."""


def _restart(client, worker: str) -> None:
    """Free the thread an abandoned task holds: restart its worker, when it has a
    nanny to restart it (a worker without one would only be closed)."""
    if not worker:
        return
    with contextlib.suppress(Exception):
        info = client.scheduler_info().get("workers", {}).get(worker, {})
        if info.get("nanny"):
            client.restart_workers([worker], timeout=30, raise_for_error=False)


def _loop(client, pending: deque, running: dict, started: dict, reporting: bool, work: Work,
          timeout: float | None, done: Done) -> None:
    from dask.distributed import wait

    from ... import limits

    slots = max(1, sum(client.nthreads().values()))
    lost = 0.0  # since when the cluster has had no worker
    while pending or running:
        while pending and len(running) < slots:
            job = pending.popleft()
            loaded = with_data(job, done)
            if loaded is None:
                continue
            fut = client.submit(_started_then, work, loaded, pure=False,
                                key=f"fixturegen-part-{job.index}-{job.part}-{os.getpid()}-"
                                    f"{time.monotonic_ns()}")
            running[fut] = (job, time.perf_counter())

        def since(job: Job, t_sub: float) -> float:
            """When the part's time began: its start on a worker; one that has not
            started (queued behind an abandoned task) gets the time of a few
            parts before it is given up, unless starts are not reported."""
            got = started.get((job.index, job.part))
            if got is not None:
                return got[0]
            if not reporting or timeout is None:
                return t_sub
            return t_sub + QUEUED_PARTS * timeout

        wait_for = 1.0  # look at the start events (and the scheduler) now and then
        if timeout is not None:
            wait_for = min(wait_for, max(0.01, min(since(j, t) + timeout for j, t in
                                                   running.values()) - time.perf_counter()))
        try:
            wait(list(running), timeout=wait_for, return_when="FIRST_COMPLETED")
        except TimeoutError:
            pass
        if client.status not in ("running", "connecting"):
            raise _Gone(f"the dask scheduler went away (client {client.status})")
        if running and not client.nthreads():
            lost = lost or time.perf_counter()
            if time.perf_counter() - lost > limits.SCHEDULER_SECONDS:
                raise _Gone(f"the dask cluster has no workers left (for "
                            f"{limits.SCHEDULER_SECONDS:g} s)")
        else:
            lost = 0.0
        for fut in list(running):
            job, t_sub = running[fut]
            elapsed = time.perf_counter() - since(job, t_sub)
            if fut.done():
                del running[fut]
                if fut.status == "cancelled":
                    raise CancelledError(f"part {job.index} cancelled")
                try:
                    outcome = fut.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker and the like
                    kind = "crash" if type(exc).__name__ == "KilledWorker" else "internal"
                    msg = ("worker crashed while processing this part (dask: "
                           f"{type(exc).__name__})" if kind == "crash" else
                           f"internal error: {type(exc).__name__}: {exc}")
                    done(failed(job, kind, msg.splitlines()[0], elapsed))
                else:
                    pending.extendleft(reversed(done(outcome) or ()))
            elif timeout is not None and elapsed >= timeout:
                del running[fut]
                fut.cancel()
                _restart(client, started.get((job.index, job.part), (0.0, ""))[1])
                done(failed(job, "timeout", f"timed out after {timeout:g} s "
                                             "(the dask task was abandoned)", elapsed))

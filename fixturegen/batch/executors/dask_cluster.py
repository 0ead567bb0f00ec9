"""The ``dask`` executor: the same parts as tasks on a dask.distributed cluster.

A local cluster (one single-threaded worker process per core, each with a
memory limit) or the scheduler at ``executor.address``. The workers need no
filesystem shared with this machine: a job carries its drawing's bytes and the
outcome the reports' bytes.
"""

from __future__ import annotations

import os
import time
from collections import deque
from collections.abc import Sequence
from typing import Any

from ...errors import SetupError
from ..jobs import Done, Job, Work, failed, with_data
from ..worker import warm_up
from .base import Resources, cores


def run_dask(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
             resources: Resources) -> None:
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
    address, memory_mb = resources.address, resources.memory_per_worker()
    try:
        if address:
            client = Client(address, timeout="10s")
        else:
            per_worker = f"{memory_mb}MiB" if memory_mb else "auto"
            cluster = LocalCluster(n_workers=resources.workers or cores(), threads_per_worker=1,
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
                loaded = with_data(job, done)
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
                        pending.extendleft(reversed(done(fut.result()) or ()))
                    except Exception as exc:  # noqa: BLE001 - KilledWorker and the like
                        kind = "crash" if type(exc).__name__ == "KilledWorker" else "internal"
                        msg = ("worker crashed while processing this part (dask: "
                               f"{type(exc).__name__})" if kind == "crash" else
                               f"internal error: {type(exc).__name__}: {exc}")
                        done(failed(job, kind, msg.splitlines()[0], elapsed))
                elif timeout is not None and elapsed >= timeout:
                    del running[fut]
                    fut.cancel()
                    done(failed(job, "timeout", f"timed out after {timeout:g} s "
                                                 "(the dask task was abandoned)", elapsed))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


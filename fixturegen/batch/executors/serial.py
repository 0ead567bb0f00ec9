"""The ``serial`` executor: every part in this process, one after another.

Simplest to debug (``--debug`` shows tracebacks). A timeout interrupts Python
code (SIGALRM), not a long call into C; a crash ends the run, and there is no
memory limit: use ``process`` for isolation.
"""

from __future__ import annotations

import signal
import threading
import time
from collections import deque
from collections.abc import Sequence

from ...errors import PartTimeout
from ..jobs import Done, Job, Work, failed, with_data
from .base import Resources


def run_serial(jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
               resources: Resources) -> None:
    """In this process, one part after another (``resources`` do not apply)."""
    use_alarm = (timeout is not None and hasattr(signal, "setitimer")
                 and threading.current_thread() is threading.main_thread())

    def on_alarm(signum, frame):
        raise PartTimeout(f"timed out after {timeout:g} s")

    pending = deque(jobs)
    while pending:
        queued = pending.popleft()
        t0 = time.perf_counter()
        job = with_data(queued, done)
        if job is None:
            continue
        old = signal.signal(signal.SIGALRM, on_alarm) if use_alarm else None
        try:
            if use_alarm:
                assert timeout is not None  # use_alarm requires a timeout
                signal.setitimer(signal.ITIMER_REAL, timeout)
            outcome = work(job)
        except PartTimeout as exc:
            outcome = failed(job, "timeout", str(exc), time.perf_counter() - t0)
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
        pending.extendleft(reversed(done(outcome) or ()))

"""The protocol every executor follows and the resources it may use, apart from
the executors so each of them imports it without importing the others."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from ..jobs import Done, Job, Work


@dataclass(frozen=True)
class Resources:
    """What an executor may use: how many workers, how much memory each (MB;
    None: a fair share of the machine), the dask scheduler's address."""

    workers: int | None = None
    memory_mb: int | None = None
    address: str | None = None

    def memory_per_worker(self) -> int | None:
        """The memory limit of one worker in MB (None: no limit)."""
        if self.memory_mb is not None:
            return self.memory_mb
        return default_memory_mb(self.workers or cores()) or None


class Executor(Protocol):
    """Runs ``work`` on every job and calls ``done`` once per job, from this
    thread, in any order; a part past ``timeout`` seconds is recorded failed.
    The jobs ``done`` returns (the parts of a sheet) are run too, first."""

    def __call__(self, jobs: Sequence[Job], work: Work, timeout: float | None, done: Done,
                 resources: Resources) -> None: ...


def cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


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
    from ... import limits

    return max(limits.MIN_MEMORY_MB, total // 2 ** 20 // max(1, workers))


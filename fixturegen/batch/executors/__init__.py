"""Where the parts run: one small protocol, one entry per executor kind.

The driver hands every executor the same arguments and knows nothing of how it
runs them; adding an executor is adding an entry to :data:`EXECUTORS`.
"""

from __future__ import annotations

from .base import Executor, Resources, cores, default_memory_mb
from .dask_cluster import run_dask
from .process import run_process
from .serial import run_serial

EXECUTORS: dict[str, Executor] = {"serial": run_serial, "process": run_process,
                                  "dask": run_dask}

__all__ = ["EXECUTORS", "Executor", "Resources", "cores", "default_memory_mb"]

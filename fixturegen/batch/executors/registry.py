"""The executor functions, by kind (the kinds and their order: :data:`KINDS`)."""

from __future__ import annotations

from ...options import EXECUTOR_KINDS as KINDS
from .base import Executor
from .dask_cluster import run_dask
from .process import run_process
from .serial import run_serial

EXECUTORS: dict[str, Executor] = dict(zip(KINDS, (run_serial, run_process, run_dask),
                                          strict=True))

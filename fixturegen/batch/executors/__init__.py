"""Where the parts run: one small protocol, one entry per executor kind.

The driver hands every executor the same arguments and knows nothing of how it
runs them; adding an executor is adding its kind to :data:`KINDS` and its
function to :data:`EXECUTORS` (``registry.py``). The config's ``executor.kind``
and the CLI's ``--executor`` take their names from :data:`KINDS`, which costs
no import: the executors themselves are imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..._lazy import lazy_names
from ...options import EXECUTOR_KINDS

if TYPE_CHECKING:
    from .base import Executor, Resources, cores, default_memory_mb
    from .registry import EXECUTORS

#: Executor kind -> what it is, in the order the docs list them (declared with
#: the options, so the config schema needs nothing of batch/).
KINDS: dict[str, str] = EXECUTOR_KINDS

_PUBLIC = {"EXECUTORS": "registry", "Executor": "base", "Resources": "base",
           "cores": "base", "default_memory_mb": "base"}

__all__ = ["KINDS", "EXECUTORS", "Executor", "Resources", "cores", "default_memory_mb"]


__getattr__ = lazy_names(__name__, _PUBLIC)

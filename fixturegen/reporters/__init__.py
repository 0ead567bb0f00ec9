"""Reporters: a :class:`fixturegen.result.Result` in, one output file out.

A reporter is any object with

- ``name``: its key in config (``json``, ``dxf``, ``pdf``);
- ``suffix``: what it appends to the part's stem (``.result.json``, ...);
- ``write(result, out_path, context: ReportContext) -> None``: writes the file
  atomically (see :func:`fixturegen.atomic.atomic_path`).

Registered under the entry-point group ``fixturegen.reporters``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from ..result import Result

__all__ = ["Reporter", "ReportContext"]


@dataclass(frozen=True)
class ReportContext:
    """What a reporter may need besides the result.

    source_path: the input drawing (the DXF reporter copies it).
    config_hash: hash of the effective configuration (report footers).
    version: fixturegen version string.
    """

    source_path: Path | None = None
    config_hash: str = ""
    version: str = ""


class Reporter(Protocol):
    name: str
    suffix: str

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None: ...

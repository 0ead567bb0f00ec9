"""``PART.result.json``: the result document of docs/result-json.md."""

from __future__ import annotations

import json
from pathlib import Path

from ..atomic import write_text
from ..result import Result
from . import ReportContext

__all__ = ["JsonReporter"]


class JsonReporter:
    """Writes :meth:`Result.to_json` as indented JSON, atomically."""

    name = "json"
    suffix = ".result.json"

    def write(self, result: Result, out_path: Path, context: ReportContext) -> None:
        write_text(out_path, json.dumps(result.to_json(), indent=2) + "\n")

"""Write a solved part's files from Python: the same reporters a run uses.

>>> from fixturegen import solve, write_outputs
>>> from fixturegen.testing import bar_chain
>>> result = solve(bar_chain(2))                        # doctest: +SKIP
>>> write_outputs(result, "out", ["json", "preview"])   # doctest: +SKIP
{'preview': PosixPath('out/chain2.preview.svg'), 'json': PosixPath('out/chain2.result.json')}
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .result import Result

__all__ = ["write_outputs"]


def write_outputs(result: Result, folder: str | os.PathLike, formats: Sequence[str] | None = None,
                  *, stem: str | None = None, source_path: str | os.PathLike | None = None
                  ) -> dict[str, Path]:
    """Write the outputs of ``result`` into ``folder`` (created if needed).

    formats: reporter names (default: every default output, as ``solve`` writes);
    stem: the file name stem (default: the part's name); source_path: the
    drawing the part was read from (the annotated DXF copies it; default: the
    part's ``source`` when that file exists). A result without a plate gets
    one with the default plate options. Returns reporter name -> file written,
    the record (``result.json``) last, as a run writes it: its presence means the
    others are done.
    """
    from . import __version__
    from .config import DEFAULT_FORMATS
    from .options import PlateOptions
    from .plate import with_plate
    from .plugins import RECORD, reporters
    from .reporters import ReportContext

    if getattr(result, "plate", None) is None:
        result = with_plate(result, PlateOptions())
    names = list(DEFAULT_FORMATS if formats is None else formats)
    names.sort(key=lambda n: n == RECORD)
    chosen = reporters(names)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stem = stem or result.part.name or "part"
    if source_path is None and result.part.source and Path(result.part.source).is_file():
        source_path = result.part.source
    ctx = ReportContext(source_path=Path(source_path) if source_path else None,
                        version=__version__)
    written: dict[str, Path] = {}
    for rep in chosen:
        path = folder / f"{stem}{rep.suffix}"
        rep.write(result, path, ctx)
        written[rep.name] = path
    return written

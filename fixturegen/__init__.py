"""fixturegen: force-closure fixture design for hinged parts.

The pipeline, one way: ``importers`` (drawing -> :class:`~fixturegen.model.Part`)
-> ``candidates`` / ``mechanics`` / ``search`` (Part -> :class:`~fixturegen.result.Result`)
-> ``reporters`` (Result -> files), driven by ``batch`` and ``cli``.

The public names are imported on first use, so ``fixturegen --version`` does
not pay for numpy, scipy and shapely. The version is a literal (pyproject.toml
reads it from here): asking the installed metadata costs importlib.metadata.
"""

from __future__ import annotations

from ._lazy import lazy_names

__version__ = "0.1.0"

_PUBLIC = {
    "solve": "solver", "write_outputs": "outputs",
    "Part": "model", "Link": "model", "Loop": "model", "Hinge": "model",
    "Segment": "model", "Arc": "model", "Curve": "model",
    "SolveOptions": "options", "LoadSpec": "options",
    "Result": "result", "Locator": "result",
    "FixturegenError": "errors", "NoForceClosure": "errors",
}

__all__ = ["__version__", *_PUBLIC]


__getattr__ = lazy_names(__name__, _PUBLIC)

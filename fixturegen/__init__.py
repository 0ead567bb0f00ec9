"""fixturegen: force-closure fixture design for hinged parts.

The pipeline, one way: ``importers`` (drawing -> :class:`~fixturegen.model.Part`)
-> ``candidates`` / ``mechanics`` / ``search`` (Part -> :class:`~fixturegen.result.Result`)
-> ``reporters`` (Result -> files), driven by ``batch`` and ``cli``.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("fixturegen")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0+src"

from .errors import FixturegenError, NoForceClosure  # noqa: E402
from .model import Arc, Curve, Hinge, Link, Loop, Part, Segment  # noqa: E402
from .options import LoadSpec, SolveOptions  # noqa: E402
from .result import Locator, Result  # noqa: E402
from .solver import solve  # noqa: E402

__all__ = [
    "__version__", "solve", "Part", "Link", "Loop", "Hinge", "Segment", "Arc", "Curve",
    "SolveOptions", "LoadSpec", "Result", "Locator", "FixturegenError", "NoForceClosure",
]

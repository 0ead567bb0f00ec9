"""One error root for everything fixturegen refuses to do.

Each subclass is also the matching builtin, so callers that only know Python's
own exceptions still catch it. ``str(error)`` is the one line the CLI prints.
"""

from __future__ import annotations


class FixturegenError(Exception):
    """Root of every error fixturegen raises on purpose."""


class ConfigError(FixturegenError, ValueError):
    """A configuration file or option is malformed or out of range."""


class SetupError(ConfigError):
    """The run cannot start where it was asked to: the output folder is a file,
    read-only or in use by another run, the cluster is unreachable (exit 2, before
    any part runs)."""


class ImportFailure(FixturegenError, ValueError):
    """A drawing could not be turned into a part (the root of importer errors)."""

    def __init__(self, message: str, *, source: str | None = None) -> None:
        self.source = source
        self.detail = message
        super().__init__(f"{source}: {message}" if source else message)


class NotADrawing(ImportFailure):
    """The file is not a readable DXF (DWG, random bytes, empty, truncated)."""


class NoLinks(ImportFailure):
    """No link layer, or no closed outline on the link layers."""


class OpenOutline(ImportFailure):
    """Pieces on a link layer do not close into a loop within the join tolerance."""


class SelfIntersection(ImportFailure):
    """A link outline crosses itself."""


class ZeroArea(ImportFailure):
    """A link outline encloses no area."""


class HingeError(ImportFailure):
    """A hinge lies in no link, one link, or three or more links."""


class ChainError(ImportFailure):
    """Links and hinges do not form one serial chain (tree, cycle, disconnected)."""


class DuplicateHinge(ChainError):
    """Two distinct hinges join the same two links."""


class LimitExceeded(ImportFailure):
    """A drawing needs more than a documented limit (:mod:`fixturegen.limits`):
    entities after block expansion, samples of one curve."""


class ModelError(FixturegenError, ValueError):
    """A part built in code is inconsistent (wrong hinge count, bad geometry)."""


class SolverError(FixturegenError, RuntimeError):
    """The search could not produce a grasp."""


class NoForceClosure(SolverError):
    """No force-closure grasp exists: the origin is not strictly inside the hull
    of all candidate wrenches (the message carries the LP certificate)."""

    def __init__(self, message: str, *, direction=None, margin: float = 0.0) -> None:
        self.direction = direction
        self.margin = margin
        super().__init__(message)


class PartTimeout(FixturegenError, TimeoutError):
    """A part of a production run exceeded its time budget."""

"""A drawing's closed outlines before any chain is checked: the data the DXF
importer's steps hand each other (read -> nest -> parts)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ImportFailure
from ._entities import Origin
from ._loops import Gap, RawLoop
from ._nest import Outline

__all__ = ["Issue", "Outlines"]


@dataclass(frozen=True)
class Issue:
    """A closed loop that cannot be a link outline."""

    kind: type[ImportFailure]
    message: str
    layer: str


@dataclass(frozen=True)
class Outlines:
    """Closed outlines of a drawing, before any chain validation (lengths in mm).

    ``loops[layer]`` holds every valid closed loop of a link or keep-out layer
    (duplicates dropped); ``outlines`` the outer loops with their holes;
    ``gaps`` the dangling ends; ``issues`` the loops that are degenerate or
    cross themselves.
    """

    source: str
    dxf_version: str
    units: str
    unit_scale: float
    layers: tuple[str, ...]
    loops: dict[str, tuple[RawLoop, ...]]
    outlines: tuple[Outline, ...]
    gaps: tuple[Gap, ...]
    issues: tuple[Issue, ...]
    marks: np.ndarray  # (K, 2) hinge marks before merging
    origins: tuple[Origin, ...]
    roles: dict[str, str]
    warnings: tuple[str, ...]
    join_tol: float = 0.01  # the tolerance used (the default scales with the extent)
    extent: float = 0.0  # diagonal of the drawing's geometry, mm
    ignored: dict[str, int] = field(default_factory=dict)  # reason -> entities
    ignored_items: dict[str, tuple[str, ...]] = field(default_factory=dict)
    skipped: tuple[str, ...] = ()  # entities that could not be read, why

    @property
    def count(self) -> int:
        """Closed loops on link layers."""
        return sum(len(v) for k, v in self.loops.items() if self.roles.get(k) == "link")

    def of_role(self, role: str) -> list[Outline]:
        return [o for o in self.outlines if self.roles.get(o.layer) == role]

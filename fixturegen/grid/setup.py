"""How a grid design is set up on the shop floor: what to mark and measure.

A joint angle is hard to set with a protractor on a part; a distance is easy.
For each hinge, the outline vertex of each of its two links farthest from the
hinge is marked, and the fixture is set when the two marks are the given
distance apart (the drawn distance is given too, to see which way to turn).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Part
from .design import GridFixture

__all__ = ["JointSetting", "joint_settings", "posed_rings", "clamp_outline"]


@dataclass(frozen=True)
class JointSetting:
    """Hinge ``index`` (1-based): change ``angle_deg``; mark ``a`` on link index and
    ``b`` on link index + 1 (grid mm); set them ``distance`` apart (drawn: ``drawn``)."""

    index: int
    angle_deg: float
    a: tuple[float, float]
    b: tuple[float, float]
    distance: float
    drawn: float


def _far_vertex(part: Part, link: int, hinge: np.ndarray) -> np.ndarray:
    lk = part.links[link]
    ring = lk.outer.flatten(lk.flatten_tol)
    return ring[int(np.argmax(np.hypot(*(ring - hinge).T)))]


def joint_settings(part: Part, fixture: GridFixture) -> list[JointSetting]:
    out = []
    for j, h in enumerate(part.hinges):
        a = _far_vertex(part, j, h.point)
        b = _far_vertex(part, j + 1, h.point)
        pa = fixture.apply(j, a[None])[0]
        pb = fixture.apply(j + 1, b[None])[0]
        out.append(JointSetting(j + 1, fixture.joint_angles_deg[j], (float(pa[0]), float(pa[1])),
                                (float(pb[0]), float(pb[1])), float(np.hypot(*(pa - pb))),
                                float(np.hypot(*(a - b)))))
    return out


def posed_rings(part: Part, fixture: GridFixture) -> list[tuple[int, np.ndarray]]:
    """``(0-based link, closed ring (N, 2))`` of every posed loop, grid mm."""
    return [(i, fixture.apply(i, loop.flatten(lk.flatten_tol)))
            for i, lk in enumerate(part.links) for loop in lk.loops]


def clamp_outline(fixture: GridFixture, radius: float, envelope: tuple[float, float]
                  ) -> np.ndarray:
    """The clamp body's outline (grid mm), as the search checked it."""
    from .clamp import clamp_body

    body = clamp_body(np.asarray(fixture.clamp.point), np.asarray(fixture.clamp.normal), radius,
                      envelope)
    return np.asarray(body.exterior.coords)[:-1]

"""Keep-outs of a drawing, given to the parts they can matter to.

On a sheet (``parts: each``) a keep-out belongs to every part it lies within
reach of, not only to those it overlaps: locator pins touch a part from
outside, so a zone drawn beside a part's edge (a clamp, a sensor) is where
its pins would go. A keep-out within reach of no part is warned of.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

#: A keep-out this close to a part's outline (mm) is the part's: more than a
#: usual locator pin's diameter plus its clearances, as a pin touching the
#: part from outside reaches at most its diameter beyond the edge.
KEEPOUT_REACH = 25.0
#: ... or this share of the part's size (the diagonal of its bounding box),
#: when that is more: large parts take large pins and clamps.
KEEPOUT_REACH_REL = 0.05


def keepout_polygons(out) -> list[Polygon]:
    """The keep-out outlines of an :class:`Outlines`, holes cut out, in mm."""
    polys = []
    for o in out.of_role("keepout"):
        loops = out.loops[o.layer]
        polys.append(Polygon(loops[o.outer].ring, [loops[h].ring for h in o.holes]))
    return polys


def reach_of(shell) -> float:
    """How far from a part (mm) a keep-out still belongs to it."""
    x0, y0, x1, y1 = shell.bounds
    return max(KEEPOUT_REACH, KEEPOUT_REACH_REL * float(np.hypot(x1 - x0, y1 - y0)))


def attach(keepouts: list[Polygon], shells: list) -> tuple[list[tuple[Polygon, ...]],
                                                           list[str]]:
    """The keep-outs of each part (its links' union in ``shells``): those
    within :func:`reach_of` it; and a warning for the keep-outs within reach
    of no part, which no part's fixture honours."""
    if not keepouts:
        return [() for _ in shells], []
    kos = np.array(keepouts, dtype=object)
    per, used = [], np.zeros(len(keepouts), bool)
    for shell in shells:
        near = shapely.dwithin(kos, shell, reach_of(shell)) if shell is not None else (
            np.zeros(len(keepouts), bool))
        used |= near
        per.append(tuple(k for k, n in zip(keepouts, near, strict=True) if n))
    lost = [k for k, u in zip(keepouts, used, strict=True) if not u]
    notes = []
    if lost:
        at = lost[0].representative_point()
        n = len(lost)
        notes.append(f"{n} keep-out{'s' if n > 1 else ''} left out: more than "
                     f"{KEEPOUT_REACH:g} mm (or {KEEPOUT_REACH_REL:.0%} of its size) from "
                     f"every part, so no part's fixture honours {'them' if n > 1 else 'it'} "
                     f"(first at ({at.x:.1f}, {at.y:.1f})); draw a keep-out beside the "
                     "part it guards")
    return per, notes

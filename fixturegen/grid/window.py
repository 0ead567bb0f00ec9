"""Where a posed design sits on the grid plate: a whole number of pitches.

Moving a design by whole pitches keeps every pin in a hole, so the search
works on an unbounded grid and each verified design is shifted afterwards:
with ``grid.size`` null to the first cell (the part's lower-left corner in
``[0, pitch)``), else to the lowest shift that puts the posed part and its
pins on a plate of ``size`` holes (which reaches half a pitch past the outer
holes); None when the design is larger than the plate.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from .pose import Chain

__all__ = ["fit_window", "extent"]


def extent(chain: Chain, q: np.ndarray, centres: np.ndarray, radius: float) -> np.ndarray:
    """``[xmin, ymin, xmax, ymax]`` of the posed part and its pins."""
    geoms = list(chain.posed_polygons(q)) + list(
        shapely.buffer(shapely.points(centres), radius, quad_segs=8))
    return np.asarray(shapely.total_bounds(np.array(geoms, dtype=object)), float)


def fit_window(chain: Chain, q: np.ndarray, holes: np.ndarray, radius: float, opts
               ) -> np.ndarray | None:
    """The integer shift ``(2,)`` in holes, or None when the plate is too small."""
    p = opts.pitch
    box = extent(chain, q, holes * p, radius)
    if opts.size is None:
        return np.array([-math.floor(box[0] / p), -math.floor(box[1] / p)], dtype=np.int64)
    out = []
    for axis, count in enumerate(opts.size):
        lo = math.ceil((-0.5 * p - box[axis]) / p)
        hi = math.floor(((count - 0.5) * p - box[axis + 2]) / p)
        if lo > hi:
            return None
        out.append(lo)
    return np.array(out, dtype=np.int64)

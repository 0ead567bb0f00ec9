"""A canonical frame for the search, so that a moved copy of a part is solved
bit for bit like the original.

Q1 is invariant under translation, rotation, mirroring and uniform scaling,
but a seeded search takes thousands of decisions on floating-point scores, and
the rounding noise of a transformed copy (1e-16) can flip a near-tie and send
the search elsewhere. So the search sees the candidates in a frame fixed by
the part itself: origin at c, lengths divided by rho, axes along the principal
axes of the candidate points, each axis oriented by the sign of the third
moment; coordinates are then rounded to 1e-10, which absorbs the noise.
(Parts with isotropic second moments or mirror symmetry have no unique frame;
for them the result is still a valid optimum, only not bit-identical.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mechanics import wrenches
from .numerics import CANONICAL_DIGITS as _DIGITS
from .numerics import CANONICAL_SIGN

__all__ = ["CanonicalFrame"]


@dataclass(frozen=True)
class CanonicalFrame:
    """``x -> R (x - c) / rho`` with R orthogonal (a reflection allowed)."""

    c: np.ndarray
    rho: float
    R: np.ndarray

    @classmethod
    def of(cls, points: np.ndarray, link: np.ndarray, c: np.ndarray,
           rho: float) -> CanonicalFrame:
        """The frame of the candidate contacts ``points (N, 2)`` on ``link (N,)``.

        Each axis points toward the higher links of the chain (first moment of
        the link index along it), which a symmetric drawing cannot flip; the
        third moment decides where the link index says nothing (one link).
        """
        rel = (points - c) / rho
        rel = rel - rel.mean(axis=0)
        _, vecs = np.linalg.eigh(rel.T @ rel / len(rel))
        R = vecs[:, ::-1].T  # major axis first
        proj = rel @ R.T
        by_link = (link - link.mean()) @ proj / len(rel)
        skew = np.sum(proj ** 3, axis=0) / len(rel)
        sign = np.where(np.abs(by_link) > CANONICAL_SIGN, np.sign(by_link), np.sign(skew))
        R = R * np.where(sign < 0, -1.0, 1.0)[:, None]
        return cls(np.asarray(c, float), float(rho), R)

    def points(self, p: np.ndarray) -> np.ndarray:
        return np.round((np.asarray(p, float) - self.c) @ self.R.T / self.rho, _DIGITS)

    def directions(self, n: np.ndarray) -> np.ndarray:
        d = np.round(np.asarray(n, float) @ self.R.T, _DIGITS)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def wrenches(self, points, normals, link, hinges) -> np.ndarray:
        """Generalized wrenches computed in this frame (c = 0, rho = 1): the
        same Q1 as in the drawing's frame, with reproducible rounding."""
        hinges = np.asarray(hinges, float).reshape(-1, 2)
        return wrenches(self.points(points), self.directions(normals), link,
                        self.points(hinges) if len(hinges) else hinges, np.zeros(2), 1.0)

    def order(self, points: np.ndarray, link: np.ndarray) -> np.ndarray:
        """A candidate order fixed by the geometry: by link, then canonical x, y."""
        p = self.points(points)
        return np.lexsort((p[:, 1], p[:, 0], link))

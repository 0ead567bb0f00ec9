"""A posed part: the chain moved rigidly and opened or closed at its hinges.

Configuration ``q = (x, y, theta, phi_1 .. phi_(n-1))``: link 1 is turned by
``theta`` about the drawn reference point ``c`` and moved so that ``c`` lands
on ``(x, y)``; hinge j turns the links beyond it by ``phi_j`` about the hinge.
Every link's map is rigid, ``T_i(p) = R(alpha_i) p + t_i``, and links j and
j+1 agree at hinge j by construction. Only numpy and shapely.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely import affinity

from ..model import Part
from ..settle import gap_jacobian, link_maps, link_maps_batch, rot, turn

__all__ = ["Chain", "rot", "link_maps"]

_J90 = np.array([[0.0, -1.0], [1.0, 0.0]])


@dataclass(frozen=True)
class Chain:
    """The drawn geometry a pose search needs, prepared once per part."""

    part: Part

    @cached_property
    def c(self) -> np.ndarray:
        return np.asarray(self.part.reference_point, float)

    @cached_property
    def hinges(self) -> np.ndarray:
        return self.part.hinge_points

    @cached_property
    def polygons(self) -> np.ndarray:
        polys = np.array([lk.polygon for lk in self.part.links], dtype=object)
        shapely.prepare(polys)
        return polys

    @cached_property
    def boundaries(self) -> np.ndarray:
        b = shapely.boundary(self.polygons)
        shapely.prepare(b)
        return b

    @cached_property
    def areas(self) -> np.ndarray:
        return np.array([lk.area for lk in self.part.links])

    @cached_property
    def centroids(self) -> np.ndarray:
        return np.array([lk.centroid for lk in self.part.links])

    def pin_zones(self, clearance: float) -> list:
        """Per link, where a pin centre would come within ``clearance`` of another
        link in the drawing (prepared for point tests)."""
        key = round(clearance, 9)
        if key not in self._zones:
            zones = []
            for i in range(len(self.polygons)):
                others = [p for j, p in enumerate(self.polygons) if j != i]
                z = shapely.union_all(others).buffer(clearance) if others else shapely.Polygon()
                shapely.prepare(z)
                zones.append(z)
            self._zones[key] = zones
        return self._zones[key]

    @cached_property
    def _zones(self) -> dict:
        return {}

    @cached_property
    def drawn_overlap(self) -> float:
        """Area where links overlap in the drawing (pairs, summed): posing may not add to it."""
        return overlap_area(list(self.polygons))

    def contacts(self, q: np.ndarray, link: np.ndarray, centres: np.ndarray, radius: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For pins of ``radius`` at grid ``centres (k, 2)`` against 0-based ``link (k,)``:
        signed gaps ``(k,)`` (distance to the outline minus radius, negative when the
        centre is inside the material), posed contact points, unit normals into the
        material and the Jacobian ``(k, m)`` of the gaps with respect to ``q``."""
        alpha, t = link_maps(q, self.c, self.hinges)
        a, tt = alpha[link], t[link]
        cs, sn = np.cos(a), np.sin(a)
        d = centres - tt
        local = np.column_stack([cs * d[:, 0] + sn * d[:, 1], -sn * d[:, 0] + cs * d[:, 1]])
        pts = shapely.points(local)
        near = shapely.get_coordinates(shapely.shortest_line(self.boundaries[link], pts)
                                       ).reshape(-1, 2, 2)[:, 0]
        inside = shapely.contains_xy(self.polygons[link], local[:, 0], local[:, 1])
        posed = np.column_stack([cs * near[:, 0] - sn * near[:, 1],
                                 sn * near[:, 0] + cs * near[:, 1]]) + tt
        gap_vec = centres - posed
        dist = np.hypot(gap_vec[:, 0], gap_vec[:, 1])
        sign = np.where(inside, -1.0, 1.0)
        u = sign[:, None] * gap_vec / np.maximum(dist, 1e-300)[:, None]  # outward
        gaps = sign * dist - radius
        H = np.array([rot(alpha[j]) @ h + t[j] for j, h in enumerate(self.hinges)]).reshape(-1, 2)
        J = self._jacobian(q, link, posed, u, H)
        return gaps, posed, -u, J

    def maps_batch(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`link_maps` for ``q (N, m)``: angles ``(N, n)``, offsets ``(N, n, 2)``."""
        return link_maps_batch(q, self.c, self.hinges)

    def contacts_batch(self, q: np.ndarray, link: np.ndarray, centres: np.ndarray,
                       radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Gaps ``(N, k)`` and their Jacobians ``(N, k, m)`` at N poses ``q (N, m)``
        at once (pins ``centres (N, k, 2)``): what :meth:`contacts` gives row by
        row, in one shapely call."""
        N, k = centres.shape[:2]
        alpha, t = self.maps_batch(q)
        a, tt = alpha[:, link], t[:, link]  # (N, k), (N, k, 2)
        cs, sn = np.cos(a), np.sin(a)
        local = turn(cs, -sn, centres - tt)
        flat = local.reshape(-1, 2)
        lk = np.broadcast_to(link, (N, k)).ravel()
        near = shapely.get_coordinates(shapely.shortest_line(self.boundaries[lk],
                                                             shapely.points(flat))
                                       ).reshape(-1, 2, 2)[:, 0].reshape(N, k, 2)
        inside = shapely.contains_xy(self.polygons[lk], flat[:, 0], flat[:, 1]).reshape(N, k)
        posed = turn(cs, sn, near) + tt
        gv = centres - posed
        dist = np.hypot(gv[..., 0], gv[..., 1])
        sign = np.where(inside, -1.0, 1.0)
        u = sign[..., None] * gv / np.maximum(dist, 1e-300)[..., None]
        return sign * dist - radius, gap_jacobian(u, posed, q, alpha, t, link, self.hinges)

    def _jacobian(self, q, link, posed, u, H) -> np.ndarray:
        """d gap / d q: the gap shrinks as the material point moves towards the pin."""
        k = len(link)
        m = len(q)
        J = np.zeros((k, m))
        J[:, :2] = -u
        J[:, 2] = -np.einsum("ij,ij->i", u, (posed - q[:2]) @ _J90.T)
        for j in range(m - 3):
            beyond = link > j
            dp = (posed - H[j]) @ _J90.T
            J[:, 3 + j] = np.where(beyond, -np.einsum("ij,ij->i", u, dp), 0.0)
        return J

    def posed_hinges(self, q: np.ndarray) -> np.ndarray:
        alpha, t = link_maps(q, self.c, self.hinges)
        return np.array([rot(alpha[j]) @ h + t[j] for j, h in enumerate(self.hinges)]
                        ).reshape(-1, 2)

    def posed_polygons(self, q: np.ndarray) -> list:
        alpha, t = link_maps(q, self.c, self.hinges)
        out = []
        for i, poly in enumerate(self.polygons):
            cs, sn = np.cos(alpha[i]), np.sin(alpha[i])
            out.append(affinity.affine_transform(poly, [cs, -sn, sn, cs, t[i, 0], t[i, 1]]))
        return out

    def frame(self, q: np.ndarray) -> tuple[np.ndarray, float]:
        """The posed part's own reference point and torque scale (docs/mechanics.md)."""
        alpha, t = link_maps(q, self.c, self.hinges)
        cents = np.einsum("nij,nj->ni", np.array([rot(a) for a in alpha]), self.centroids) + t
        c = self.areas @ cents / self.areas.sum()
        rho = 0.0
        for i, lk in enumerate(self.part.links):  # distances are rigid: measure in the drawing
            local = rot(-alpha[i]) @ (c - t[i])
            rho = max(rho, max(loop.farthest_distance(local) for loop in lk.loops))
        return c, rho


def overlap_area(polys: list) -> float:
    """Summed area of the pairwise intersections of ``polys``."""
    total = 0.0
    for i in range(len(polys)):
        for j in range(i + 1, len(polys)):
            if polys[i].intersects(polys[j]):
                total += polys[i].intersection(polys[j]).area
    return total

"""Hinges between links, and the serial chain they must form.

Link 1 is a chain end: the end link with the larger material area; on a tie
(within 1e-9 relative) the end from which the chain's shape reads larger
(areas, outline lengths, centroid-to-hinge distances in turn: the same in a
mirrored drawing); only for a chain that looks the same from both ends the
one whose centroid is further left, then lower. ``base_link`` names it instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..errors import ChainError, DuplicateHinge, HingeError, ImportFailure
from ._loops import cluster_points


@dataclass(frozen=True)
class LinkInfo:
    """What chain building needs to know about a link."""

    name: str
    shell: Polygon  # the outer outline, holes ignored
    area: float  # material area
    centroid: np.ndarray


def _at(p: np.ndarray) -> str:
    return f"({p[0]:.1f}, {p[1]:.1f})"


def _names(links, idx, limit: int = 8) -> str:
    names = [links[i].name for i in idx]
    more = f" and {len(names) - limit} more" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more


def merge_marks(points: np.ndarray, tol: float) -> np.ndarray:
    """Hinge marks within ``tol`` of each other are one hinge (their mean),
    sorted by position so the numbering is deterministic."""
    if len(points) == 0:
        return np.empty((0, 2))
    k, label = cluster_points(points, tol)
    out = np.zeros((k, 2))
    np.add.at(out, label, points)
    out /= np.bincount(label, minlength=k)[:, None]
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def hinges_from_marks(points: np.ndarray, links: list[LinkInfo], source: str,
                      problems: list[str] | None = None
                      ) -> list[tuple[np.ndarray, tuple[int, int]]]:
    """Each hinge joins the two links whose outer outlines contain it. With
    ``problems`` given, a mark that joins no two links is noted there, not raised."""
    shells = np.array([lk.shell for lk in links], dtype=object)
    out = []
    for p in points:
        inside = np.nonzero(shapely.intersects_xy(shells, p[0], p[1]))[0]
        if len(inside) == 2:
            out.append((p, (int(inside[0]), int(inside[1]))))
            continue
        if len(inside) == 0:
            why = "lies in no link"
        elif len(inside) == 1:
            why = f"lies only in link {links[inside[0]].name} (a hinge joins two links)"
        else:
            why = f"lies in {len(inside)} links ({_names(links, inside)}); a hinge joins two"
        if problems is not None:
            problems.append(f"hinge mark at {_at(p)} ignored: it {why}")
            continue
        raise HingeError(f"hinge at {_at(p)} {why}", source=source)
    return out


def hinges_from_holes(holes: list[tuple[int, np.ndarray, float]], links: list[LinkInfo],
                      tol: float, source: str, problems: list[str] | None = None
                      ) -> list[tuple[np.ndarray, tuple[int, int]]]:
    """A hinge wherever round pin holes ``(link, centre, radius)`` of two links
    share a centre and a radius (both within ``tol``), so that one pin fits
    both: concentric holes of other sizes (a washer's bore inside a plate's
    round cut-out) are no hinge. One hole loop shared by two overlapping
    links counts for both."""
    if not holes:
        return []
    owners = np.array([o for o, _, _ in holes])
    centres = np.array([c for _, c, _ in holes])
    radii = np.array([r for _, _, r in holes], float)
    # a cluster is one centre and one radius: (x, y, r) within tol of each other
    k, label = cluster_points(np.column_stack([centres, radii]), tol)
    found = []
    for c in range(k):
        sel = label == c
        who = np.unique(owners[sel])
        if len(who) < 2:
            continue
        p = centres[sel].mean(axis=0)
        if len(who) > 2 and problems is not None:
            problems.append(f"pin hole at {_at(p)} shared by {len(who)} links "
                            f"({_names(links, who)}) ignored: a hinge joins two")
            continue
        if len(who) > 2:
            raise HingeError(f"pin hole at {_at(p)} is shared by {len(who)} links "
                             f"({_names(links, who)}); a hinge joins two", source=source)
        found.append((p, (int(who[0]), int(who[1]))))
    found.sort(key=lambda h: (h[0][0], h[0][1]))
    return found


def chain_order(links: list[LinkInfo], hinges, base: str | None, source: str
                ) -> tuple[list[int], list[int]]:
    """Link indices in chain order, and the hinge index between each
    consecutive pair. Raises unless links and hinges form one path."""
    n = len(links)
    seen: dict[tuple[int, int], int] = {}
    adj: dict[int, list[tuple[int, int]]] = {i: [] for i in range(n)}
    for h, (p, (i, j)) in enumerate(hinges):
        key = (min(i, j), max(i, j))
        if key in seen:
            q = hinges[seen[key]][0]
            raise DuplicateHinge(f"hinges at {_at(q)} and {_at(p)} both join links "
                                 f"{links[i].name} and {links[j].name}", source=source)
        seen[key] = h
        adj[i].append((j, h))
        adj[j].append((i, h))
    for i in range(n):
        if len(adj[i]) > 2:
            raise ChainError(f"not a serial chain (a tree): link {links[i].name} is "
                             f"joined to {len(adj[i])} links "
                             f"({_names(links, [j for j, _ in adj[i]])})", source=source)
    # components by flood fill (degrees are <= 2, so this is cheap)
    comp = -np.ones(n, int)
    for s in range(n):
        if comp[s] >= 0:
            continue
        stack, comp[s] = [s], s
        while stack:
            u = stack.pop()
            for v, _ in adj[u]:
                if comp[v] < 0:
                    comp[v] = s
                    stack.append(v)
    for c in np.unique(comp):
        members = np.nonzero(comp == c)[0]
        edges = sum(len(adj[int(i)]) for i in members) // 2
        if edges >= len(members) and len(members) > 1:
            raise ChainError(f"not a serial chain (a cycle): links "
                             f"{_names(links, members)} form a closed loop", source=source)
    if len(np.unique(comp)) > 1:
        groups = [np.nonzero(comp == c)[0] for c in np.unique(comp)]
        groups.sort(key=len, reverse=True)
        others = [i for g in groups[1:] for i in g]
        raise ChainError(f"not one serial chain (disconnected): {len(groups)} separate "
                         f"groups; links {_names(links, others)} are not joined to "
                         f"{_names(links, groups[0])} (parts: each, or --each, fixtures "
                         f"the {len(groups)} groups one by one)", source=source)
    ends = [i for i in range(n) if len(adj[i]) <= 1]
    if base is not None:
        match = [i for i in range(n) if links[i].name.upper() == base.upper()]
        if not match:
            raise ChainError(f"base link {base!r} not found (links: "
                             f"{_names(links, range(n), 20)})", source=source)
        if match[0] not in ends:
            raise ChainError(f"base link {base!r} is not a chain end (ends: "
                             f"{_names(links, ends)})", source=source)
        first = match[0]
    else:
        top = max(links[i].area for i in ends)
        best = [i for i in ends if links[i].area >= top * (1 - 1e-9)]
        if len(best) > 1:  # equal areas: the chain's shape seen from each end decides
            sig = {i: _signature(links, hinges, _walk(adj, i, n)) for i in best}
            most = max(sig.values())
            best = [i for i in best if sig[i] == most]
        # left, then lower: only when both ends see the same chain (a symmetric
        # drawing, where either end gives the same fixture, mirrored)
        first = min(best, key=lambda i: tuple(np.round(links[i].centroid, 6)))
    return _walk(adj, first, n)


def _walk(adj, first: int, n: int) -> tuple[list[int], list[int]]:
    """Link indices from chain end ``first``, and the hinge after each link."""
    order, via = [first], []
    while len(order) < n:
        nxt = [(v, h) for v, h in adj[order[-1]] if v not in order]
        v, h = nxt[0]
        order.append(v)
        via.append(h)
    return order, via


def _signature(links, hinges, walk) -> tuple[float, ...]:
    """What the chain looks like from one end, in numbers that a rotation,
    a translation or a mirror image leaves alone: per link in turn its area,
    outline length and the distances from its centroid to its hinges, each
    rounded to 7 significant digits of the drawing's scale. So link 1 of a
    mirrored drawing is the mirror image of link 1 of the original."""
    order, via = walk
    size = max(float(np.sqrt(max(lk.area for lk in links))), 1e-300)
    out: list[float] = []
    for k, i in enumerate(order):
        lk = links[i]
        out += [lk.area / size ** 2, lk.shell.length / size]
        for h in via[max(k - 1, 0):k + 1]:
            out.append(float(np.hypot(*(np.asarray(hinges[h][0]) - lk.centroid))) / size)
    return tuple(round(v, 6) for v in out)


def groups_of(n: int, hinges) -> list[list[int]]:
    """Links joined by hinges, one list per group (link indices ascending)."""
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for _, (i, j) in hinges:
        parent[find(i)] = find(j)
    out: dict[int, list[int]] = {}
    for i in range(n):
        out.setdefault(find(i), []).append(i)
    return list(out.values())


def reading_order(boxes: list[tuple[float, float, float, float]]) -> list[int]:
    """Indices of bounding boxes (xmin, ymin, xmax, ymax) in reading order:
    rows from the top, left to right within a row. A row is led by the highest
    box left; a box belongs to it when its vertical middle lies within the
    leader's height."""
    left = sorted(range(len(boxes)), key=lambda i: (-boxes[i][3], boxes[i][0]))
    order: list[int] = []
    while left:
        lead = boxes[left[0]]
        row = [i for i in left if 0.5 * (boxes[i][1] + boxes[i][3]) >= lead[1]]
        row.sort(key=lambda i: (boxes[i][0], -boxes[i][3]))
        order.extend(row)
        taken = set(row)
        left = [i for i in left if i not in taken]
    return order


def hinge_hint(hinges, holes, links: list[LinkInfo], layers: str, source_kind: str,
               tol: float, source: str) -> str:
    """What a chain error should say first when no hinge mark was found: that the
    hinge layers gave none, and whether the pin holes would make the hinges."""
    if hinges or source_kind != "layer" or len(links) < 2:
        return ""
    hint = f"0 hinges on layers {layers!r}"
    try:
        from_holes = hinges_from_holes(holes, links, tol, source, [])
    except ImportFailure:
        from_holes = []
    if from_holes:
        hint += "; the pin holes coincide: try hinge_source: holes"
    return hint

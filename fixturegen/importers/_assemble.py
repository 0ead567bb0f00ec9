"""From a drawing's outlines to parts: the links with material, the hinges
between them and the groups a sheet splits into.

These are the steps of the DXF importer between reading the loops and
ordering each chain; they know outlines and loops, not the DXF file.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from .._text import plural
from ..errors import FixturegenError, ImportFailure, NoLinks, PartTimeout, ZeroArea
from ..model import Link
from ..options import HingeSource
from ._chain import (
    LinkInfo,
    groups_of,
    hinges_from_holes,
    hinges_from_marks,
    merge_marks,
    reading_order,
)
from ._keepouts import attach
from ._nest import Outline, circle_of
from ._notes import _logos

__all__ = ["find_hinges", "group_parts", "link_outlines"]


def link_outlines(loops_of: dict, names: list[str], outs: list[Outline], lenient: bool,
                  name: str, extra: list[str]
                  ) -> tuple[list[Link], list[LinkInfo], list[Outline]]:
    """The links of the outlines that have material, their facts and the
    outlines kept; on a sheet (``lenient``) a bare circle or a flat outline
    is left out with a note in ``extra``, else it fails the drawing."""
    links, infos, kept, flat, discs = [], [], [], [], 0
    for nm, o in zip(names, outs, strict=True):
        loops = loops_of[o.layer]
        if lenient and not o.holes and circle_of(loops[o.outer]) is not None:
            discs += 1  # a bare circle on a sheet: a hole or a mark, never a part
            continue
        try:
            link = Link(nm, loops[o.outer].loop, tuple(loops[h].loop for h in o.holes))
            area, cen = link.area, link.centroid
            why = None
            if area <= 1e-12 * max(loops[o.outer].polygon.area, 1e-300) or not np.isfinite(
                    area):
                why = ZeroArea(f"link {nm} on layer {o.layer} has no material area",
                               source=name)
        except PartTimeout:
            raise
        except FixturegenError as exc:
            why = ZeroArea(f"link {nm} on layer {o.layer}: {exc}", source=name)
        if why is not None:
            if not lenient:
                raise why
            flat.append(nm)
            continue
        links.append(link)
        infos.append(LinkInfo(nm, loops[o.outer].polygon, area, cen))
        kept.append(o)
    if flat:
        extra.append(f"{plural(len(flat), 'outline')} without material area ignored "
                     f"({', '.join(flat[:3])}{' ...' if len(flat) > 3 else ''})")
    if discs:
        extra.append(f"{discs} plain round outline{'s' if discs > 1 else ''} (no holes) "
                     "ignored: a disc turns freely, no locator can hold it")
    if not links and discs:
        raise NoLinks(f"no part: the only outlines are {discs} plain circles (holes "
                      "or marks; a disc turns freely, no locator can hold it)", source=name)
    if not links:
        raise ZeroArea(f"no outline with material area (of {len(outs)})", source=name)
    return links, infos, kept


def find_hinges(loops_of: dict, marks: Any, join_tol: float, outs: list[Outline],
                infos: list[LinkInfo], settings: Any, name: str,
                problems: list[str] | None) -> tuple[list, list]:
    """The hinges (from the pin holes or the hinge marks, by
    ``hinge_source``) and every round hole as (link, centre, radius)."""
    holes = []
    for k, o in enumerate(outs):
        for h in o.holes:
            c = circle_of(loops_of[o.layer][h])
            if c is not None:
                holes.append((k, c[0], c[1]))  # link, centre, radius
    if settings.hinge_source == HingeSource.HOLES:
        hinges = hinges_from_holes(holes, infos, settings.hole_tol, name, problems)
    elif settings.hinge_source == HingeSource.LAYER:
        hinges = hinges_from_marks(merge_marks(marks, join_tol), infos, name,
                                   problems)
    else:
        raise ImportFailure(f"unknown hinge_source {settings.hinge_source!r} "
                            "(layer or holes)", source=name)
    return hinges, holes


def group_parts(each: bool, infos: list[LinkInfo], hinges: list, outs: list[Outline],
                keep_polys: list, extra: list[str]) -> tuple[list[list[int]], list[tuple]]:
    """The groups of links that make parts (one, or each hinge-joined group of
    a sheet in reading order) and the keep-outs of each."""
    if each:
        groups = groups_of(len(infos), hinges)
        boxes = []
        for g in groups:
            b = np.array([infos[i].shell.bounds for i in g])
            boxes.append((b[:, 0].min(), b[:, 1].min(), b[:, 2].max(), b[:, 3].max()))
        groups = [groups[i] for i in reading_order(boxes)]
        extra.extend(_logos(groups, infos, outs))
        group_kos, notes = attach(keep_polys, [shapely.union_all([infos[i].shell for i in g])
                                               for g in groups])
        extra.extend(notes)
    else:
        groups = [list(range(len(infos)))]
        group_kos = [tuple(keep_polys)]
    return groups, group_kos

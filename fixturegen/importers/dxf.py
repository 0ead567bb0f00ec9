"""The DXF importer: a drawing in, a validated serial chain out.

The convention it reads is docs/dxf-convention.md; docs/importer.md describes it as
implemented (link naming, chain order, units, ``hinge_source: holes``, errors).
:func:`read_outlines` stops before any chain validation, for drawings that are
not (yet) prepared as parts; :meth:`DxfImporter.load_with_report` adds what
``fixturegen check`` prints.
"""

from __future__ import annotations

import re
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..errors import (
    FixturegenError,
    ImportFailure,
    NoLinks,
    OpenOutline,
    SelfIntersection,
    ZeroArea,
)
from ..model import Hinge, Link, Part
from . import ImportSettings
from ._chain import LinkInfo, chain_order, hinges_from_holes, hinges_from_marks, merge_marks
from ._entities import Origin, Reader, Roles
from ._loops import Gap, Outline, RawLoop, chain, circle_of, closed_loops, nest
from ._read import drawing_units, open_document, quiet_ezdxf

__all__ = ["DxfImporter", "ImportReport", "Outlines", "read_outlines"]

_POINT = re.compile(r"\[\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)")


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

    @property
    def count(self) -> int:
        """Closed loops on link layers."""
        return sum(len(v) for k, v in self.loops.items() if self.roles.get(k) == "link")

    def of_role(self, role: str) -> list[Outline]:
        return [o for o in self.outlines if self.roles.get(o.layer) == role]


@dataclass(frozen=True)
class ImportReport:
    """What ``fixturegen check`` prints besides the part itself.

    Per-link tuples are in chain order, like ``Part.links``.
    """

    source: str
    dxf_version: str
    units: str
    unit_scale: float
    layers: tuple[str, ...]
    link_layers: tuple[str, ...]
    link_entities: tuple[int, ...]
    link_holes: tuple[int, ...]
    hinge_source: str
    hinge_marks: int
    loops: int
    seconds: float
    warnings: tuple[str, ...]


def _validate(raw: RawLoop, origins) -> tuple[RawLoop | None, Issue | None]:
    """Keep a loop with area that does not cross itself; micro-crossings at
    joints (within the join tolerance) are repaired, not refused."""
    ring = raw.ring
    x, y = ring[:, 0], ring[:, 1]
    signed = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    who = ", ".join(str(origins[o]) for o in sorted(raw.origins)[:3])
    if len(raw.origins) > 3:
        who += f" and {len(raw.origins) - 3} more"
    lo, hi = ring.min(axis=0), ring.max(axis=0)
    poly = Polygon(ring) if len(ring) >= 3 else None
    if poly is not None and poly.is_valid and abs(signed) > 1e-9 * raw.loop.length ** 2:
        return raw, None
    fixed = shapely.make_valid(poly) if poly is not None else None
    if fixed is None or fixed.area <= 1e-9 * max(raw.loop.length, 1e-12) ** 2:
        c = 0.5 * (lo + hi)
        return None, Issue(ZeroArea, f"outline on layer {raw.layer} at "
                           f"({c[0]:.1f}, {c[1]:.1f}) encloses no area ({who})", raw.layer)
    if abs(fixed.area - abs(signed)) <= 1e-6 * abs(signed) and fixed.geom_type == "Polygon":
        return raw, None  # a micro-crossing at a joint, within the join tolerance
    reason = shapely.is_valid_reason(poly)
    m = _POINT.search(reason)
    where = f" at ({float(m[1]):.1f}, {float(m[2]):.1f})" if m else ""
    return None, Issue(SelfIntersection, f"outline on layer {raw.layer} crosses "
                       f"itself{where} ({who})", raw.layer)


def _read(path: Path, settings: ImportSettings) -> Outlines:
    name = path.name
    doc, data, notes = open_document(path)
    units = drawing_units(doc, data, settings.units, name)
    roles = Roles(settings.links, settings.hinges, settings.keepout)
    reader = Reader(roles, units.scale, settings.flatten_rel, min_len=1e-9)
    got = reader.read(doc.modelspace())
    warnings = list(notes)
    if units.warning:
        warnings.append(units.warning)
    loops: dict[str, tuple[RawLoop, ...]] = {}
    outlines: list[Outline] = []
    gaps: list[Gap] = []
    issues: list[Issue] = []
    dups = 0
    layer_roles = {lay: roles.of(lay) for lay in got.layers}
    for layer in sorted(set(got.open_pieces) | set(got.closed)):
        raws = closed_loops(layer, got.closed.get(layer, []))
        found, layer_gaps, dup = chain(layer, got.open_pieces.get(layer, []),
                                       settings.join_tol)
        dups += dup
        gaps.extend(layer_gaps)
        good = []
        for raw in raws + found:
            ok, issue = _validate(raw, got.origins)
            if ok is not None:
                good.append(ok)
            else:
                assert issue is not None  # _validate returns a loop or an issue
                issues.append(issue)
        polys = np.array([r.polygon for r in good], dtype=object)
        nested, dropped = nest(good, polys, settings.join_tol)
        dups += len(dropped)
        keep = [i for i in range(len(good)) if i not in set(dropped)]
        remap = {old: new for new, old in enumerate(keep)}
        loops[layer] = tuple(good[i] for i in keep)
        outlines.extend(Outline(o.layer, remap[o.outer], tuple(remap[h] for h in o.holes))
                        for o in nested)
    if dups:
        warnings.append(f"{dups} duplicate entities or loops ignored")
    for why, count in sorted(got.skipped.items()):
        warnings.append(f"{count} entities ignored: {why}")
    if got.problems:
        more = f" (and {len(got.problems) - 3} more)" if len(got.problems) > 3 else ""
        warnings.append("; ".join(got.problems[:3]) + more)
    marks = np.array([m for m, _ in got.marks]).reshape(-1, 2)
    return Outlines(name, doc.dxfversion, units.name, units.scale,
                    tuple(sorted(got.layers)), loops, tuple(outlines), tuple(gaps),
                    tuple(issues), marks, tuple(got.origins),
                    {k: v for k, v in layer_roles.items() if v}, tuple(warnings))


def read_outlines(path, settings: ImportSettings | None = None) -> Outlines:
    """Closed outlines per layer without chain validation; raises only
    :class:`~fixturegen.errors.ImportFailure` (e.g. for a file that is not a DXF)."""
    path = Path(path)
    return _guard(path, lambda: _read(path, settings or ImportSettings()))


def _guard(path: Path, fn):
    """Let only importer errors out: anything else becomes an ImportFailure
    naming the file, so a batch reports it on one line and goes on."""
    try:
        with quiet_ezdxf():
            return fn()
    except ImportFailure:
        raise
    except FixturegenError as exc:
        raise ImportFailure(str(exc), source=path.name) from exc
    except RecursionError as exc:
        raise ImportFailure("drawing nested too deeply to read", source=path.name) from exc
    except Exception as exc:  # noqa: BLE001 - the contract: nothing else escapes
        raise ImportFailure(f"cannot import ({type(exc).__name__}: {exc})",
                            source=path.name) from exc


def _link_names(outs: list[Outline], loops) -> list[str]:
    """A layer with one outline names its link; several on a layer are
    ``<LAYER>-1``, ``<LAYER>-2`` ... by centroid, left to right then bottom to top."""
    by_layer: dict[str, list[int]] = defaultdict(list)
    for i, o in enumerate(outs):
        by_layer[o.layer].append(i)
    names = [""] * len(outs)
    for layer, idx in by_layer.items():
        if len(idx) == 1:
            names[idx[0]] = layer
            continue
        cents = [np.array(loops[outs[i].layer][outs[i].outer].polygon.centroid.coords[0])
                 for i in idx]
        order = sorted(range(len(idx)), key=lambda k: (round(cents[k][0], 6),
                                                       round(cents[k][1], 6)))
        for rank, k in enumerate(order, start=1):
            names[idx[k]] = f"{layer}-{rank}"
    taken: set[str] = set()
    for i, nm in enumerate(names):  # a generated name may equal another layer's
        base, k = nm, 1
        while nm.upper() in taken:
            k += 1
            nm = f"{base}~{k}"
        taken.add(nm.upper())
        names[i] = nm
    return names


def _build(path: Path, settings: ImportSettings) -> tuple[Part, ImportReport]:
    t0 = time.perf_counter()
    name = path.name
    out = _read(path, settings)
    link_layers = sorted(k for k, v in out.roles.items() if v == "link")
    if not link_layers or not any(out.loops.get(k) for k in link_layers) and not any(
            g.layer in link_layers for g in out.gaps) and not any(
            i.layer in link_layers for i in out.issues):
        seen = ", ".join(out.layers[:12]) or "none"
        raise NoLinks(f"no outline on a layer matching {settings.links!r} "
                      f"(layers: {seen})", source=name)
    for role in ("link", "keepout"):
        gaps = sorted((g for g in out.gaps if out.roles.get(g.layer) == role),
                      key=lambda g: (g.layer, g.at[0], g.at[1]))
        if gaps:
            more = f" (and {len(gaps) - 1} more)" if len(gaps) > 1 else ""
            raise OpenOutline(gaps[0].describe(out.origins) + more, source=name)
    for issue in out.issues:
        raise issue.kind(issue.message, source=name)
    outs = out.of_role("link")
    if not outs:
        raise NoLinks(f"no closed outline on layers {', '.join(link_layers)}", source=name)
    names = _link_names(outs, out.loops)
    links, infos = [], []
    for nm, o in zip(names, outs, strict=True):
        loops = out.loops[o.layer]
        link = Link(nm, loops[o.outer].loop, tuple(loops[h].loop for h in o.holes))
        try:
            area, cen = link.area, link.centroid
        except FixturegenError as exc:
            raise ZeroArea(f"link {nm} on layer {o.layer}: {exc}", source=name) from exc
        if area <= 1e-12 * max(loops[o.outer].polygon.area, 1e-300) or not np.isfinite(area):
            raise ZeroArea(f"link {nm} on layer {o.layer} has no material area", source=name)
        links.append(link)
        infos.append(LinkInfo(nm, loops[o.outer].polygon, area, cen))
    if settings.hinge_source == "holes":
        holes = []
        for k, o in enumerate(outs):
            for h in o.holes:
                c = circle_of(out.loops[o.layer][h])
                if c is not None:
                    holes.append((k, c[0]))
        hinges = hinges_from_holes(holes, infos, settings.hole_tol, name)
    elif settings.hinge_source == "layer":
        hinges = hinges_from_marks(merge_marks(out.marks, settings.join_tol), infos, name)
    else:
        raise ImportFailure(f"unknown hinge_source {settings.hinge_source!r} "
                            "(layer or holes)", source=name)
    order, via = chain_order(infos, hinges, settings.base_link, name)
    keepouts = []
    for o in out.of_role("keepout"):
        loops = out.loops[o.layer]
        keepouts.append(Polygon(loops[o.outer].ring, [loops[h].ring for h in o.holes]))
    part = Part(
        links=tuple(links[i] for i in order),
        hinges=tuple(Hinge(hinges[h][0], (j, j + 1)) for j, h in enumerate(via)),
        keepouts=tuple(keepouts), name=path.stem, source=name,
        source_units=out.units, unit_scale=out.unit_scale, warnings=out.warnings)
    ents = []
    for i in order:
        o = outs[i]
        loops = out.loops[o.layer]
        ents.append(len(set().union(*(loops[k].origins for k in (o.outer, *o.holes)))))
    report = ImportReport(
        source=name, dxf_version=out.dxf_version, units=out.units,
        unit_scale=out.unit_scale, layers=out.layers, link_layers=tuple(link_layers),
        link_entities=tuple(ents), link_holes=tuple(len(outs[i].holes) for i in order),
        hinge_source=settings.hinge_source, hinge_marks=len(out.marks), loops=out.count,
        seconds=time.perf_counter() - t0, warnings=out.warnings)
    return part, report


class DxfImporter:
    """The ``dxf`` importer plugin (entry point ``fixturegen.importers``)."""

    suffixes = (".dxf",)

    def load(self, path, settings: ImportSettings | None = None) -> Part:
        return self.load_with_report(path, settings)[0]

    def load_with_report(self, path, settings: ImportSettings | None = None
                         ) -> tuple[Part, ImportReport]:
        """The part and what ``fixturegen check`` shows about the import."""
        path = Path(path)
        return _guard(path, lambda: _build(path, settings or ImportSettings()))

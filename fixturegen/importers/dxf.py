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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

from .._text import plural
from ..errors import (
    ChainError,
    FixturegenError,
    ImportFailure,
    NoLinks,
    OpenOutline,
    PartTimeout,
    SelfIntersection,
    ZeroArea,
)
from ..model import Arc, Curve, Hinge, Part, Segment, ring_signed_area
from ..options import Parts
from . import Importer, ImportSettings
from ._assemble import find_hinges, group_parts, link_outlines
from ._chain import (
    chain_order,
    hinge_hint,
)
from ._cuts import cut_lines
from ._entities import LayerTable, Reader, Roles
from ._keepouts import keepout_polygons
from ._loops import Gap, RawLoop, chain, closed_loops, piece_ends
from ._nest import Outline, nest
from ._notes import (
    _close_with,
    _drop_non_parts,
    _leftovers,
    _no_links,
    _paper_space,
    _read_notes,
    _skipped,
    source_version,
)
from ._outlines import Issue, Outlines
from ._read import drawing_units, open_document, quiet_ezdxf

__all__ = ["DxfImporter", "ImportReport", "Outlines", "SheetRead", "read_outlines"]

_POINT = re.compile(r"\[\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)")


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
    join_tol: float = 0.01
    ignored: dict[str, int] = field(default_factory=dict)  # reason -> entities
    ignored_items: dict[str, tuple[str, ...]] = field(default_factory=dict)
    part: int | None = None  # k of ``{stem}-{k}`` on a sheet read with parts: each
    parts_skipped: tuple[str, ...] = ()  # groups of the sheet that are not parts
    #: with parts: each, the link outlines that could not be read (an open
    #: outline, a self-crossing loop): each fails alone, the other parts are read
    failures: tuple[ImportFailure, ...] = ()


@dataclass(frozen=True)
class SheetRead:
    """A drawing read with ``parts: each``: the parts that could be read (each
    with its report) and, one error each, the link outlines that could not,
    so a caller can fail those alone and go on with the rest."""

    parts: tuple[tuple[Part, ImportReport], ...]
    failures: tuple[ImportFailure, ...]


def _validate(raw: RawLoop, origins) -> tuple[RawLoop | None, Issue | None]:
    """Keep a loop with area that does not cross itself; micro-crossings at
    joints (within the join tolerance) are repaired, not refused."""
    ring = raw.ring
    signed = ring_signed_area(ring)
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


def auto_join_tol(extent: float) -> float:
    """The default join tolerance: 1e-4 of the drawing's extent, at least 0.01 mm,
    so a large drawing's drafting slop is closed while a small one stays exact."""
    return max(0.01, 1e-4 * extent)


def _extent(got) -> float:
    """Diagonal of the bounding box of every piece read (mm)."""
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    pieces = [p for items in got.open_pieces.values() for p, _ in items]
    pieces += [pc for items in got.closed.values() for lp, _ in items for pc in lp.pieces]
    arcs = [p for p in pieces if isinstance(p, Arc)]
    if arcs:
        c = np.array([p.center for p in arcs], float)
        r = np.array([p.radius for p in arcs], float)[:, None]
        lo, hi = np.minimum(lo, (c - r).min(axis=0)), np.maximum(hi, (c + r).max(axis=0))
    for p in pieces:
        if isinstance(p, Curve):
            lo, hi = np.minimum(lo, p.points.min(axis=0)), np.maximum(hi, p.points.max(axis=0))
    segs = [p for p in pieces if isinstance(p, Segment)]
    if segs:
        pts = piece_ends(segs)
        lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    if not np.isfinite(lo).all():
        return 0.0
    return float(np.hypot(*(hi - lo)))


POOL = ""  # the key of the loops of every link layer, read together (links: "*")


def _nest_layer(layer: str, good: list[RawLoop], join_tol: float, loops, outlines,
                borders, find_borders: str = "auto", sheet: bool = False) -> int:
    """Outer loops and holes of one layer's (or the pool's) loops, recorded in
    ``loops``/``outlines``/``borders`` (the warnings; on a ``sheet`` also the
    rectangles that may be borders); returns the duplicates dropped."""
    polys = np.array([r.polygon for r in good], dtype=object)
    nested, dropped, frames, doubts = nest(good, polys, join_tol, find_borders)
    for f in frames:
        c = good[f.index].polygon.bounds
        borders.append(f"layer {good[f.index].layer}: the rectangle from ({c[0]:.1f}, "
                       f"{c[1]:.1f}) to ({c[2]:.1f}, {c[3]:.1f}) is read as a sheet border, "
                       f"not a part: it encloses {f.encloses} of the {f.others} other "
                       f"outlines and {f.rule}"
                       + (f"; with it go {plural(len(f.furniture), 'outline')} drawn "
                          "against or in it (a title block)" if f.furniture else "")
                       + " (borders: none reads it as a part)")
    for i, n in doubts if sheet else ():
        c = good[i].polygon.bounds
        borders.append(f"layer {good[i].layer}: the outline from ({c[0]:.1f}, {c[1]:.1f}) "
                       f"to ({c[2]:.1f}, {c[3]:.1f}) is a rectangle round every other "
                       f"outline, read as a part with {n} cut-outs; if it is a sheet border "
                       "round holeless parts, borders: outer (or a pattern matching its "
                       "layer) reads them as parts")
    keep = [i for i in range(len(good)) if i not in set(dropped)]
    remap = {old: new for new, old in enumerate(keep)}
    loops[layer] = tuple(good[i] for i in keep)
    outlines.extend(Outline(o.layer if layer != POOL else POOL, remap[o.outer],
                            tuple(remap[h] for h in o.holes)) for o in nested)
    return len(dropped)


def _read(path: Path, settings: ImportSettings) -> Outlines:
    name = path.name
    doc, data, notes = open_document(path)
    units = drawing_units(doc, data, settings.units, name)
    roles = Roles(settings.links, settings.hinges, settings.keepout)
    table = LayerTable(doc, settings.include_hidden)
    reader = Reader(roles, units.scale, settings.flatten_rel, min_len=1e-9, table=table)
    got = reader.read(doc.modelspace())
    notes = list(notes)
    dashed = [w for w in got.ignored if w.startswith("linetype ")]
    if dashed and not got.open_pieces and not got.closed:
        # everything drawn in a dashed linetype (often layer 0's default): the
        # linetype says nothing about construction lines here, so read it all
        table = LayerTable(doc, settings.include_hidden, linetypes=False)
        reader = Reader(roles, units.scale, settings.flatten_rel, min_len=1e-9, table=table)
        got = reader.read(doc.modelspace())
        notes.append(f"every outline entity has a dashed linetype "
                     f"({', '.join(w.split()[1] for w in dashed)}): read all the same")
    n_paper, paper_items = _paper_space(doc)
    if n_paper:
        got.ignored["in paper space (layouts are not read)"] = paper_items + [""] * (
            n_paper - len(paper_items))
    extent = _extent(got)
    join_tol = settings.join_tol if settings.join_tol is not None else auto_join_tol(extent)
    warnings = list(notes)
    if units.warning:
        warnings.append(units.warning)
    warnings.extend(_read_notes(got, reader))
    loops: dict[str, tuple[RawLoop, ...]] = {}
    outlines: list[Outline] = []
    gaps: list[Gap] = []
    issues: list[Issue] = []
    joins: list[str] = []
    borders: list[str] = []
    dups = 0
    layer_roles = {lay: roles.of(lay) for lay in got.layers}
    # links: "*" reads a drawing as drawn: a layer is a pen or a tool, not a
    # part, so link loops of all layers nest together (a hole cut with another
    # tool is still a hole); they are pooled under the layer key POOL
    pool = settings.links.strip() == "*"
    pooled: list[RawLoop] = []
    find_borders = settings.borders
    sheet = pool or settings.parts == Parts.EACH
    for layer in sorted(set(got.open_pieces) | set(got.closed)):
        opened, closed = got.open_pieces.get(layer, []), got.closed.get(layer, [])
        opened, closed = cut_lines(layer, opened, closed, join_tol, joins)
        raws = closed_loops(layer, closed)
        found, layer_gaps, dup, joined = chain(layer, opened, join_tol, joins)
        dups += dup
        gaps.extend(layer_gaps)
        if joined is not None:
            joins.append(joined.describe())
        good = []
        for raw in raws + found:
            ok, issue = _validate(raw, got.origins)
            if ok is not None:
                good.append(ok)
            else:
                assert issue is not None  # _validate returns a loop or an issue
                issues.append(issue)
        if pool and layer_roles.get(layer) == "link":
            pooled.extend(good)
            continue
        dups += _nest_layer(layer, good, join_tol, loops, outlines, borders,
                            find_borders if layer_roles.get(layer) == "link" else "none", sheet)
    if pooled:
        layer_roles[POOL] = "link"
        dups += _nest_layer(POOL, pooled, join_tol, loops, outlines, borders, find_borders,
                            sheet)
    warnings.extend(joins)
    if dups:
        warnings.append(f"{dups} duplicate or overlapping entities or loops merged")
    warnings.extend(borders)
    for why, count in sorted(got.skipped.items()):
        warnings.append(f"{plural(count, 'entity')} ignored: {why}")
    if got.problems:
        more = f" (and {len(got.problems) - 3} more)" if len(got.problems) > 3 else ""
        warnings.append("; ".join(got.problems[:3]) + more)
    marks = np.array([m for m, _ in got.marks]).reshape(-1, 2)
    ignored = {why: len(v) for why, v in sorted(got.ignored.items())}
    items = {why: tuple(x for x in v if x) for why, v in sorted(got.ignored.items())}
    return Outlines(name, source_version(data, doc.dxfversion), units.name, units.scale,
                    tuple(sorted(got.layers)), loops, tuple(outlines), tuple(gaps),
                    tuple(issues), marks, tuple(got.origins),
                    {k: v for k, v in layer_roles.items() if v}, tuple(warnings),
                    join_tol, extent, ignored, items, tuple(got.problems))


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
    except (ImportFailure, PartTimeout):  # a timeout is the part's, not the drawing's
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
        by_layer[loops[o.layer][o.outer].layer].append(i)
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


def _build(path: Path, settings: ImportSettings
           ) -> tuple[list[tuple[Part, ImportReport]], list[str]]:
    """The parts of a drawing (one, or every hinge-joined group with
    ``parts: each``) and, for a sheet, the groups that are not parts."""
    t0 = time.perf_counter()
    out = _read(path, settings)
    try:
        return _parts(out, path, settings, t0)
    except ImportFailure as exc:
        note = _skipped(out)
        if not note or not exc.detail or note in exc.detail:
            raise
        raise type(exc)(exc.detail + note, source=exc.source) from exc


def _bad_outlines(out: Outlines, name: str, lenient: bool, alone: bool, any_links: bool
                  ) -> list[ImportFailure]:
    """Open outlines and bad loops: raised as the drawing's error, except those
    on link layers of a sheet (``alone``: parts: each with links found), which
    are returned to fail alone, and leftovers that ``links: "*"`` forgives."""
    failures: list[ImportFailure] = []
    for role in ("link", "keepout"):
        if role == "link" and lenient and any_links:
            continue
        gaps = sorted((g for g in out.gaps if out.roles.get(g.layer) == role),
                      key=lambda g: (g.layer, g.at[0], g.at[1]))
        if role == "link" and alone:
            failures.extend(OpenOutline(g.describe(out.origins) + _close_with(g.width),
                                        source=name) for g in gaps)
        elif gaps:
            more = f" (and {len(gaps) - 1} more)" if len(gaps) > 1 else ""
            raise OpenOutline(gaps[0].describe(out.origins) + more
                              + _close_with(gaps[0].width), source=name)
    for issue in out.issues:
        if lenient and any_links and out.roles.get(issue.layer) == "link":
            continue
        if alone and out.roles.get(issue.layer) == "link":
            failures.append(issue.kind(issue.message, source=name))
            continue
        raise issue.kind(issue.message, source=name)
    return failures


def _parts(out: Outlines, path: Path, settings: ImportSettings, t0: float
           ) -> tuple[list[tuple[Part, ImportReport]], list[str]]:
    """:func:`_build` after the drawing is read."""
    name = path.name
    each = settings.parts == Parts.EACH
    lenient = settings.links.strip() == "*"
    link_layers = sorted(k for k, v in out.roles.items() if v == "link")
    extra: list[str] = []
    failures: list[ImportFailure] = []
    has_links = any(out.loops.get(k) for k in link_layers)
    if not link_layers or not has_links and not any(
            g.layer in link_layers for g in out.gaps) and not any(
            i.layer in link_layers for i in out.issues):
        raise _no_links(out, settings, link_layers, name)
    outs = out.of_role("link")
    failures.extend(_bad_outlines(out, name, lenient, each and bool(outs), bool(outs)))
    for f in failures:
        extra.append(f"not read: {f.detail}")
    if lenient:
        extra.extend(_leftovers(out, set(link_layers)))
    if not outs:
        raise NoLinks(f"no closed outline on layers {', '.join(link_layers[:12])}",
                      source=name)
    names = _link_names(outs, out.loops)
    if lenient or each:
        outs, names = _drop_non_parts(outs, names, out, settings, extra)
        if not outs:
            raise NoLinks(f"no part: every outline is smaller than min_part_area "
                          f"({settings.min_part_area:g} mm2) or text ({extra[-1]})",
                          source=name)
    links, infos, outs = link_outlines(out.loops, names, outs, lenient, name, extra)
    problems: list[str] | None = [] if each else None
    hinges, holes = find_hinges(out.loops, out.marks, out.join_tol, outs, infos, settings,
                                name, problems)
    keep_polys = keepout_polygons(out)
    groups, group_kos = group_parts(each, infos, hinges, outs, keep_polys, extra)
    warnings = [*out.warnings, *extra]
    sheet: list[str] = list(problems or [])
    built: list[tuple[Part, ImportReport]] = []
    for g, kos in zip(groups, group_kos, strict=True):
        pos = {old: new for new, old in enumerate(g)}
        sub_h = [(p, (pos[i], pos[j])) for p, (i, j) in hinges if i in pos and j in pos]
        sub = [infos[i] for i in g]
        try:
            order_local, via = chain_order(sub, sub_h, settings.base_link if not each
                                           else None, name)
        except ImportFailure as exc:
            if not each:
                hint = hinge_hint(hinges, holes, infos, settings.hinges, settings.hinge_source,
                                   settings.hole_tol, name)
                if hint:
                    raise type(exc)(f"{hint}; {exc.detail}", source=name) from None
                raise
            sheet.append(f"links {', '.join(infos[i].name for i in g[:6])}"
                         f"{' ...' if len(g) > 6 else ''} not fixtured: {exc.detail}")
            continue
        order = [g[i] for i in order_local]
        k = len(built) + 1
        part = Part(
            links=tuple(links[i] for i in order),
            hinges=tuple(Hinge(sub_h[h][0], (j, j + 1)) for j, h in enumerate(via)),
            keepouts=kos, name=f"{path.stem}-{k}" if each else path.stem, source=name,
            source_units=out.units, unit_scale=out.unit_scale,
            warnings=tuple(warnings), index=k if each else None)
        ents = []
        for i in order:
            o = outs[i]
            loops = out.loops[o.layer]
            ents.append(len(set().union(*(loops[q].origins for q in (o.outer, *o.holes)))))
        report = ImportReport(
            source=name, dxf_version=out.dxf_version, units=out.units,
            unit_scale=out.unit_scale, layers=out.layers,
            link_layers=tuple(k for k in link_layers if k != POOL),
            link_entities=tuple(ents), link_holes=tuple(len(outs[i].holes) for i in order),
            hinge_source=settings.hinge_source, hinge_marks=len(out.marks), loops=out.count,
            seconds=time.perf_counter() - t0, warnings=tuple(warnings),
            join_tol=out.join_tol, ignored=out.ignored, ignored_items=out.ignored_items,
            part=k if each else None, parts_skipped=tuple(sheet),
            failures=tuple(failures))
        built.append((part, report))
    if not built and failures:
        raise failures[0]
    if not built:
        raise ChainError(f"no part: {len(groups)} groups of links, none a serial chain "
                         f"({sheet[0] if sheet else 'no links'})", source=name)
    return built, sheet


class DxfImporter(Importer):
    """The ``dxf`` importer plugin (entry point ``fixturegen.importers``)."""

    suffixes = (".dxf",)

    def load(self, path, settings: ImportSettings | None = None) -> Part:
        return self.load_with_report(path, settings)[0]

    def load_with_report(self, path, settings: ImportSettings | None = None
                         ) -> tuple[Part, ImportReport]:
        """The part and what ``fixturegen check`` shows about the import (the
        first part of a sheet read with ``parts: each``)."""
        return self.load_parts_with_report(path, settings)[0]

    def load_parts(self, path, settings: ImportSettings | None = None) -> list[Part]:
        """Every part of the drawing: one, or each group with ``parts: each``."""
        return [p for p, _ in self.load_parts_with_report(path, settings)]

    def load_parts_with_report(self, path, settings: ImportSettings | None = None
                               ) -> list[tuple[Part, ImportReport]]:
        path = Path(path)
        return _guard(path, lambda: _build(path, settings or ImportSettings())[0])

    def load_sheet(self, path, settings: ImportSettings | None = None) -> SheetRead:
        """Every part of a sheet, and the outlines that failed alone (with
        ``parts: each``; otherwise one bad outline fails the drawing)."""
        found = self.load_parts_with_report(path, settings)
        return SheetRead(tuple(found), found[0][1].failures if found else ())

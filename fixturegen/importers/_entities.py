"""DXF entities to exact boundary pieces (in millimetres), block references expanded.

Lines become :class:`Segment`, arcs and polyline bulges :class:`Arc` (exact
centre and radius), ellipses and splines :class:`Curve` sampled from the curve
itself with tangents from its derivative, so contact normals never come from a
flattened polygon. Each piece remembers the entity it came from, for messages.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fnmatch import fnmatchcase

import numpy as np
from ezdxf.math import bulge_center

from .. import limits
from ..errors import LimitExceeded, PartTimeout
from ..model import Arc, Curve, Loop, Segment
from ._blocks import _clipped, block_entities, expand_block
from ._curves import MAX_TURN, _ellipse_pieces, hatch_rings, make_curve, sample_bspline

__all__ = ["MAX_TURN", "Collected", "DrawnPiece", "LayerTable", "Origin", "Reader", "Roles",
           "_ellipse_pieces", "make_curve", "sample_bspline"]

DrawnPiece = Segment | Arc | Curve  # a piece as read from the drawing (model.Piece: any piece)

_MAX_DEPTH = 16  # nested INSERTs deeper than this are a reference cycle
_TAU = 2.0 * math.pi


@dataclass(frozen=True)
class Origin:
    """The entity a piece came from: ``handle`` is a path through INSERTs."""

    kind: str
    handle: str
    layer: str

    def __str__(self) -> str:
        return f"{self.kind} #{self.handle}"


@dataclass(frozen=True)
class Roles:
    """Which layers hold what (fnmatch patterns, case-insensitive).

    Hinge and keep-out layers are never link layers, so ``links="*"`` does not
    turn a hinge mark or a keep-out into a link.
    """

    links: str
    hinges: str
    keepout: str
    _cache: dict[str, str | None] = field(default_factory=dict, compare=False)

    def of(self, layer: str) -> str | None:
        role = self._cache.get(layer, "?")
        if role == "?":
            up = layer.upper()
            if fnmatchcase(up, self.hinges.upper()):
                role = "hinge"
            elif fnmatchcase(up, self.keepout.upper()):
                role = "keepout"
            elif fnmatchcase(up, self.links.upper()):
                role = "link"
            else:
                role = None
            self._cache[layer] = role
        return role


@dataclass
class Collected:
    """Everything read from the modelspace, by layer."""

    open_pieces: dict[str, list[tuple[DrawnPiece, int]]] = field(default_factory=dict)
    closed: dict[str, list[tuple[Loop, int]]] = field(default_factory=dict)
    marks: list[tuple[np.ndarray, int]] = field(default_factory=list)
    origins: list[Origin] = field(default_factory=list)
    layers: set[str] = field(default_factory=set)
    skipped: Counter = field(default_factory=Counter)
    problems: list[str] = field(default_factory=list)
    #: entities left out on purpose, by reason -> "KIND #handle on layer L"
    ignored: dict[str, list[str]] = field(default_factory=dict)


#: Entity kinds that annotate a drawing and never outline a part.
ANNOTATION = frozenset({
    "TEXT", "MTEXT", "DIMENSION", "ARC_DIMENSION", "LARGE_RADIAL_DIMENSION", "LEADER",
    "MLEADER", "MULTILEADER", "TOLERANCE", "ATTRIB", "ATTDEF", "HATCH", "MPOLYGON",
    "SOLID", "TRACE", "WIPEOUT", "IMAGE", "UNDERLAY", "PDFUNDERLAY", "DWFUNDERLAY",
    "DGNUNDERLAY", "VIEWPORT", "XLINE", "RAY", "SHAPE", "OLE2FRAME", "TABLE",
    "ACAD_TABLE", "HELIX", "ACAD_PROXY_ENTITY",
})
#: Layers that CAD programs never plot (dimension definition points).
NEVER_PLOTTED = frozenset({"DEFPOINTS"})
#: Why a keep-out entity is left out: said as a warning, never silently.
HIDDEN_KEEPOUT = "keep-out on a frozen or switched-off layer"
#: ... and why one inside a block reference that is not drawn is left out.
HIDDEN_BLOCK_KEEPOUT = ("keep-out in a block reference on a frozen, switched-off or "
                        "never-plotted layer")
_MAX_ITEMS = 2000  # per reason: what ``check -v`` can list, counts stay exact


class LayerTable:
    """Visibility and linetype of the drawing's layers and linetypes, so that
    construction geometry (centre, hidden, phantom lines) and hidden layers
    never become outlines."""

    def __init__(self, doc, include_hidden: bool = False, linetypes: bool = True) -> None:
        self.include_hidden = include_hidden
        self.linetypes = linetypes
        self._layers: dict[str, tuple[bool, str]] = {}
        self._dashed: dict[str, bool] = {}
        if doc is None:
            return
        for lay in doc.layers:
            try:
                hidden = bool(lay.is_frozen() or lay.is_off())
            except Exception:  # noqa: BLE001 - a damaged flag: treat as visible
                hidden = False
            self._layers[lay.dxf.name.upper()] = (hidden, lay.dxf.get("linetype", "") or "")
        for lt in doc.linetypes:
            try:
                gaps = any(t.code == 49 and float(t.value) < 0 for t in lt.pattern_tags.tags)
            except Exception:  # noqa: BLE001
                gaps = False
            self._dashed[lt.dxf.name.upper()] = gaps

    def hidden(self, layer: str) -> bool:
        if self.include_hidden:
            return False
        return self._layers.get(layer.upper(), (False, ""))[0]

    def layer_linetype(self, layer: str) -> str:
        return self._layers.get(layer.upper(), (False, ""))[1]

    def dashed(self, linetype: str) -> bool:
        """True for a linetype with gaps in its pattern (CENTER, HIDDEN, ...);
        an unknown name is judged by the usual names."""
        up = linetype.upper()
        if not self.linetypes or up in ("", "BYLAYER", "BYBLOCK", "CONTINUOUS"):
            return False
        if up in self._dashed:
            return self._dashed[up]
        return bool(_DASHED_NAME.search(up))


_DASHED_NAME = re.compile(
    r"CENT|HIDDEN|DASH|PHANTOM|DOT|DIVIDE|BORDER|ACAD_ISO0[2-9]|ACAD_ISO1")


def _real(*values) -> None:
    """Refuse an entity whose numbers are not finite, or whose coordinates (mm)
    lie beyond ``limits.MAX_COORDINATE``: NaN compares false with every length
    test and would vanish without a word, and products of huge coordinates
    overflow or lose every digit of the part. Raised as ValueError, so the
    entity is skipped with a warning like any other unreadable one."""
    for v in values:
        a = np.asarray(v, dtype=float)
        if not np.isfinite(a).all():
            raise ValueError("a coordinate is not a finite number")
        big = float(np.abs(a).max(initial=0.0))
        if big > limits.MAX_COORDINATE:
            raise ValueError(f"a coordinate of {big:.3g} mm, beyond "
                             f"{limits.MAX_COORDINATE:.0e} mm (limit MAX_COORDINATE)")


def _xy(v) -> np.ndarray:
    return np.array((v[0], v[1]), dtype=float)


def _flat(extrusion) -> float:
    """+1 or -1 for an entity in a plane parallel to XY, 0 for a tilted one."""
    z = float(extrusion[2]) if extrusion is not None else 1.0
    return math.copysign(1.0, z) if abs(abs(z) - 1.0) < 1e-9 else 0.0


def _bulge_pieces(pts: np.ndarray, bulges: np.ndarray, closed: bool, sign: float,
                  min_len: float) -> list[DrawnPiece]:
    """Polyline vertices (WCS, mm) with bulges as segments and exact arcs."""
    n = len(pts)
    out: list[DrawnPiece] = []
    for i in range(n if closed else n - 1):
        p, q = pts[i], pts[(i + 1) % n]
        if np.hypot(*(q - p)) <= min_len:
            continue
        b = float(bulges[i]) * sign
        if abs(b) < 1e-12:
            out.append(Segment(p, q))
            continue
        c = _xy(bulge_center(p, q, b))
        r = float(np.hypot(*(p - c)))
        _real(c, r)
        out.append(Arc(c, r, math.atan2(p[1] - c[1], p[0] - c[0]), 4.0 * math.atan(b)))
    return out


class Reader:
    """Walks the modelspace, expanding INSERTs, into a :class:`Collected`."""

    def __init__(self, roles: Roles, scale: float, flatten_rel: float,
                 min_len: float, table: LayerTable | None = None) -> None:
        self.roles = roles
        self.table = table or LayerTable(None)
        self.s = scale
        self.rel = flatten_rel
        self.min_len = min_len
        self.out = Collected()
        self.entities = 0  # read so far, blocks expanded (limits.MAX_ENTITIES)
        self.clipped: list[str] = []  # INSERTs with an XCLIP boundary, read whole
        self.hidden_blocks: list[str] = []  # INSERTs not drawn that hold keep-outs
        self.handlers: dict[str, Callable] = {
            "LINE": self._line, "ARC": self._arc, "CIRCLE": self._circle,
            "ELLIPSE": self._ellipse, "SPLINE": self._spline,
            "LWPOLYLINE": self._lwpolyline, "POLYLINE": self._polyline,
            "POINT": self._point, "HATCH": self._hatch,
        }

    # -- bookkeeping -------------------------------------------------------
    def _origin(self, e, layer: str, path: str) -> int:
        own = e.dxf.get("handle") or (e.source_of_copy.dxf.get("handle")
                                      if getattr(e, "source_of_copy", None) else None)
        handle = f"{path}>{own or '?'}" if path else (own or "?")
        self.out.origins.append(Origin(e.dxftype(), handle, layer))
        return len(self.out.origins) - 1

    def _open(self, layer: str, pieces: Iterable[DrawnPiece], oid: int) -> None:
        self.out.open_pieces.setdefault(layer, []).extend((p, oid) for p in pieces)

    def _loop(self, layer: str, pieces: list[DrawnPiece], oid: int) -> None:
        if pieces:
            self.out.closed.setdefault(layer, []).append((Loop(tuple(pieces)), oid))

    def _skip(self, why: str) -> None:
        self.out.skipped[why] += 1

    def ignore(self, why: str, e, layer: str, path: str = "", count: int = 1,
               item: str = "") -> None:
        """Leave an entity out on purpose, remembering why and which one."""
        items = self.out.ignored.setdefault(why, [])
        if not item:
            own = e.dxf.get("handle") if e is not None else None
            handle = f"{path}>{own or '?'}" if path else (own or "?")
            kind = e.dxftype() if e is not None else "?"
            item = f"{kind} #{handle} on layer {layer}"
        for _ in range(count):
            items.append("" if len(items) >= _MAX_ITEMS else item)  # past it: counted only

    def _noise(self, e, kind: str, layer: str, linetype: str,
               role: str | None = None) -> str | None:
        """Why an entity is not part geometry, or None when it may be (a HATCH
        on a keep-out layer is a zone drawn filled: its boundary counts)."""
        if kind in ANNOTATION and not (kind == "HATCH" and role == "keepout"):
            return f"{kind} (annotation)"
        if layer.upper() in NEVER_PLOTTED:
            return f"on layer {layer.upper()} (never plotted)"
        if self.table.hidden(layer):
            if self.roles.of(layer) == "keepout":
                return HIDDEN_KEEPOUT
            return "on a frozen or switched-off layer"
        if self.table.dashed(linetype):
            return f"linetype {linetype.upper()} (construction line, not continuous)"
        return None

    def _keepouts_left_out(self, e, layer: str, path: str, why: str) -> None:
        """A block reference left out unread (hidden or never-plotted layer)
        takes its keep-outs with it: each is recorded, so the drop is said
        (a keep-out is a safety constraint, never dropped silently)."""
        state = "which never plots" if "never" in why else "frozen or switched off"
        where = (f"INSERT #{e.dxf.get('handle') or '?'} of block {e.dxf.get('name', '?')!r} "
                 f"on layer {layer}, {state}")
        found = False
        for ent, lay, handle in block_entities(e, layer, path):
            self._count(1)
            kind = ent.dxftype()
            if self.roles.of(lay) != "keepout" or kind in ANNOTATION and kind != "HATCH":
                continue
            if kind not in self.handlers or kind == "POINT":
                continue
            found = True
            self.ignore(HIDDEN_BLOCK_KEEPOUT, ent, lay, item=f"{kind} #{handle} on layer {lay}")
        if found:
            self.hidden_blocks.append(where)

    def _linetype(self, e, layer: str, parent_ltype: str) -> str:
        """The entity's effective linetype: BYLAYER and BYBLOCK resolved."""
        lt = e.dxf.get("linetype", "BYLAYER") or "BYLAYER"
        if lt.upper() == "BYBLOCK":
            lt = parent_ltype or "BYLAYER"
        if lt.upper() == "BYLAYER":
            lt = self.table.layer_linetype(layer) or "CONTINUOUS"
        return lt

    # -- traversal ---------------------------------------------------------
    def read(self, entities, parent_layer: str | None = None, path: str = "",
             depth: int = 0, parent_ltype: str = "", outer=None) -> Collected:
        """Read ``entities``; INSERTs among them still need ``outer`` applied."""
        for e in entities:
            self._count(1)
            kind = e.dxftype()
            layer = e.dxf.get("layer", "0") or "0"
            if parent_layer is not None and layer == "0":
                layer = parent_layer  # layer 0 inside a block takes the INSERT's layer
            self.out.layers.add(layer)
            try:
                linetype = self._linetype(e, layer, parent_ltype)
                role = self.roles.of(layer)
                # a hinge mark or a keep-out counts whatever its linetype: a
                # keep-out drawn dashed is still a safety constraint; an
                # INSERT's linetype reaches only its BYBLOCK children, so
                # those are judged, not the INSERT
                judged = "" if role in ("hinge", "keepout") or kind == "INSERT" else linetype
                why = self._noise(e, kind, layer, judged, role)
                if why is not None:
                    self.ignore(why, e, layer, path)
                    if kind == "INSERT" and why != HIDDEN_KEEPOUT:
                        self._keepouts_left_out(e, layer, path, why)
                    continue
                if kind == "INSERT":
                    self._insert(e, layer, path, depth, linetype, outer)
                    continue
                handler = self.handlers.get(kind)
                if handler is None:
                    self.ignore(f"{kind} (not 2D outline geometry)", e, layer, path)
                    continue
                if role is None:
                    self.ignore("on a layer that is not a link, hinge or keep-out layer",
                                e, layer, path)
                    continue
                if role == "hinge" and kind not in ("POINT", "CIRCLE"):
                    self.ignore(f"{kind} on a hinge layer (hinges are POINTs, CIRCLEs "
                                "or INSERTs)", e, layer, path)
                    continue
                if role != "hinge" and kind == "POINT":
                    self.ignore("POINT not on a hinge layer", e, layer, path)
                    continue
                handler(e, layer, path, role)
            except LimitExceeded as exc:
                if exc.detail.startswith(("SPLINE", "ELLIPSE")):
                    handle = e.dxf.get("handle") or "?"
                    raise LimitExceeded(f"{exc.detail.split(' ', 1)[0]} #{handle} on layer "
                                        f"{layer} {exc.detail.split(' ', 1)[1]}") from None
                raise
            except PartTimeout:  # the part's time is up, not a bad entity
                raise
            except Exception as exc:  # noqa: BLE001 - one bad entity must not stop the rest
                handle = e.dxf.get("handle") or "?"
                self.out.problems.append(f"{kind} #{handle} on layer {layer} skipped "
                                         f"({type(exc).__name__}: {exc})")
        return self.out

    def _insert(self, e, layer: str, path: str, depth: int, linetype: str = "",
                outer=None) -> None:
        """Expand an INSERT (or MINSERT array). ``outer`` is the transform of
        the block this INSERT sits in, still to be applied: nested INSERTs are
        never transformed as INSERTs (one inside a non-uniformly scaled block
        cannot be represented as an INSERT, and ezdxf approximates it); their
        entities get the exact composite instead (see :func:`expand_block`)."""
        handle = e.dxf.get("handle") or "?"
        attribs = len(getattr(e, "attribs", ()) or ())
        if attribs:
            self.ignore("ATTRIB (annotation)", e, layer, path, attribs)
        if self.roles.of(layer) == "hinge":
            at = e.ocs().to_wcs(e.dxf.insert)
            if outer is not None:
                at = outer.transform(at)
            at = _xy(at) * self.s
            _real(at)
            self.out.marks.append((at, self._origin(e, layer, path)))
        if depth >= _MAX_DEPTH:
            self.out.problems.append(f"INSERT #{handle}: blocks nested deeper than "
                                     f"{_MAX_DEPTH} (a reference cycle?) not expanded")
            return
        here = f"{path}>{handle}" if path else handle
        block = e.dxf.get("name", "?")

        def skipped(ent, why: str) -> None:
            self.out.problems.append(f"{ent.dxftype()} in block {block!r} skipped ({why})")

        copies = max(1, int(e.dxf.get("row_count", 1) or 1)) * max(
            1, int(e.dxf.get("column_count", 1) or 1))
        blk = e.block()
        self._count(copies * (len(blk) if blk is not None else 0), check_only=True,
                    where=f"INSERT #{handle} of block {block!r} ({copies:,} copies)")
        if _clipped(e):
            self.clipped.append(f"INSERT #{here} of block {block!r} on layer {layer}")
        for ref in e.multi_insert():  # MINSERT arrays; a plain INSERT yields itself
            m = ref.matrix44() if outer is None else ref.matrix44() * outer
            children = list(expand_block(ref, m, skipped))
            self.read(children, layer, here, depth + 1, linetype, outer=m)

    def _count(self, n: int, check_only: bool = False, where: str = "") -> None:
        """Refuse a drawing past limits.MAX_ENTITIES, blocks expanded: checked
        before an INSERT or MINSERT is expanded, and per entity read."""
        total = self.entities + n
        if total > limits.MAX_ENTITIES:
            at = f" at {where}" if where else ""
            raise LimitExceeded(f"more than {limits.MAX_ENTITIES:,} entities after "
                                f"expanding blocks{at} (limit MAX_ENTITIES)")
        if not check_only:
            self.entities = total

    # -- entity kinds --------------------------------------------------------
    def _line(self, e, layer, path, role):
        a, b = e.dxf.start, e.dxf.end
        if abs(a[2] - b[2]) > 1e-9 * max(1.0, abs(a[2]), abs(b[2])):
            return self._skip("3D LINE not parallel to XY")
        p, q = _xy(a) * self.s, _xy(b) * self.s
        _real(p, q)
        if np.hypot(*(q - p)) > self.min_len:
            self._open(layer, [Segment(p, q)], self._origin(e, layer, path))

    def _arc(self, e, layer, path, role):
        sign = _flat(e.dxf.extrusion)
        if not sign:
            return self._skip("ARC not parallel to XY")
        c = _xy(e.ocs().to_wcs(e.dxf.center)) * self.s
        r = float(e.dxf.radius) * self.s
        _real(c, r, (e.dxf.start_angle, e.dxf.end_angle))
        a0, a1 = float(e.dxf.start_angle), float(e.dxf.end_angle)
        sweep = math.radians((a1 - a0) % 360.0)
        full = sweep == 0.0 and a0 != a1  # 0 -> 360, 90 -> 450: a whole circle
        if r <= self.min_len or not full and sweep * r <= self.min_len:
            return
        p0 = _xy(e.start_point) * self.s - c
        if full:
            self._loop(layer, [Arc(c, r, math.atan2(p0[1], p0[0]), _TAU * sign)],
                       self._origin(e, layer, path))
            return
        self._open(layer, [Arc(c, r, math.atan2(p0[1], p0[0]), sweep * sign)],
                   self._origin(e, layer, path))

    def _circle(self, e, layer, path, role):
        sign = _flat(e.dxf.extrusion)
        c = _xy(e.ocs().to_wcs(e.dxf.center)) * self.s
        _real(c)
        if role == "hinge":
            self.out.marks.append((c, self._origin(e, layer, path)))
            return
        if not sign:
            return self._skip("CIRCLE not parallel to XY")
        r = float(e.dxf.radius) * self.s
        _real(r)
        if r > self.min_len:
            self._loop(layer, [Arc(c, r, 0.0, _TAU * sign)], self._origin(e, layer, path))

    def _point(self, e, layer, path, role):
        at = _xy(e.dxf.location) * self.s
        _real(at)
        self.out.marks.append((at, self._origin(e, layer, path)))

    def _ellipse(self, e, layer, path, role):
        if not _flat(e.dxf.extrusion):
            return self._skip("ELLIPSE not parallel to XY")
        ce = e.construction_tool()
        ce.transform(_scale_matrix(self.s))
        _real(ce.center, ce.major_axis, (ce.ratio, ce.start_param, ce.end_param))
        sign = _flat(ce.extrusion)
        piece, full = _ellipse_pieces(ce, self.rel, sign)
        if piece is None:
            return
        if full:
            self._loop(layer, [piece], self._origin(e, layer, path))
        else:
            self._open(layer, [piece], self._origin(e, layer, path))

    def _hatch(self, e, layer, path, role):
        """A HATCH on a keep-out layer (annotation elsewhere): each boundary
        path is a loop, flattened (a keep-out is a polygon anyway), so a zone
        drawn only as a fill is not lost; an island path becomes its hole."""
        if not _flat(e.dxf.extrusion):
            return self._skip("HATCH not parallel to XY")
        oid = self._origin(e, layer, path)
        for ring in hatch_rings(e, self.rel):
            pts = ring * self.s
            _real(pts)
            self._loop(layer, _bulge_pieces(pts, np.zeros(len(pts)), True, 1.0,
                                            self.min_len), oid)

    def _spline(self, e, layer, path, role):
        bs = e.construction_tool().transform(_scale_matrix(self.s))
        _real(bs.control_points, bs.knots(), bs.weights())
        curve = make_curve(*sample_bspline(bs, self.rel))
        if curve is not None and curve.length > self.min_len:
            self._open(layer, [curve], self._origin(e, layer, path))

    def _lwpolyline(self, e, layer, path, role):
        sign = _flat(e.dxf.extrusion)
        if not sign:
            return self._skip("LWPOLYLINE not parallel to XY")
        xyb = np.array(e.get_points("xyb"), dtype=float).reshape(-1, 3)
        if len(xyb) < 2:
            return
        elev = float(e.dxf.get("elevation", 0.0) or 0.0)
        ocs = e.ocs()
        pts = np.array([_xy(v) for v in ocs.points_to_wcs(
            [(x, y, elev) for x, y in xyb[:, :2]])]) * self.s
        _real(pts, xyb[:, 2])
        self._poly(layer, path, e, pts, xyb[:, 2], bool(e.closed), sign)

    def _polyline(self, e, layer, path, role):
        if e.is_2d_polyline:
            sign = _flat(e.dxf.extrusion)
            if not sign:
                return self._skip("POLYLINE not parallel to XY")
            # spline-fit polylines mix frame and fit vertices: draw the fit ones
            verts = [v for v in e.vertices if not v.dxf.get("flags", 0) & 16]
            if len(verts) < 2:
                return
            ocs = e.ocs()
            elev = float(e.dxf.elevation[2]) if e.dxf.hasattr("elevation") else 0.0
            pts = np.array([_xy(ocs.to_wcs((v.dxf.location[0], v.dxf.location[1], elev)))
                            for v in verts]) * self.s
            bulges = np.array([float(v.dxf.get("bulge", 0.0) or 0.0) for v in verts])
            _real(pts, bulges)
            self._poly(layer, path, e, pts, bulges, bool(e.is_closed), sign)
        elif e.is_3d_polyline:
            pts = np.array([_xy(v.dxf.location) for v in e.vertices]) * self.s
            _real(pts)
            if len(pts) >= 2:
                self._poly(layer, path, e, pts, np.zeros(len(pts)), bool(e.is_closed), 1.0)
        else:
            self._skip("POLYLINE mesh or polyface")

    def _poly(self, layer, path, e, pts, bulges, closed, sign):
        if closed and len(pts) == 2 and not np.any(bulges):
            # there and back along one line: no area, only one reading (Inkscape
            # flags the straight pieces of an outline closed): an open segment
            closed = False
        if not closed and len(pts) > 2 and np.hypot(*(pts[-1] - pts[0])) <= self.min_len:
            closed = True  # ends on its start: closed in all but the flag
        pieces = _bulge_pieces(pts, bulges, closed, sign, self.min_len)
        oid = self._origin(e, layer, path)
        if closed:
            self._loop(layer, pieces, oid)
        else:
            self._open(layer, pieces, oid)


def _scale_matrix(s: float):
    from ezdxf.math import Matrix44

    return Matrix44.scale(s, s, s)

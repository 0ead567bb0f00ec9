"""Block references expanded with the exact composite transform."""

from __future__ import annotations

from collections.abc import Iterable


def _clipped(insert) -> bool:
    """True for an INSERT with an active XCLIP boundary."""
    try:
        from ezdxf.xclip import XClip

        return bool(XClip(insert).has_clipping_path)
    except Exception:  # noqa: BLE001 - a damaged filter: read as unclipped
        return False


def _similarity(m) -> bool:
    """True when ``m`` maps the XY plane by a similarity (rotation, mirror,
    uniform scale): circles stay circles. ezdxf compares only the lengths of
    the mapped axes, so it takes a shear (a rotated block inside a
    non-uniformly scaled one) for uniform and keeps its circles round."""
    x, y = m.transform_direction((1, 0, 0)), m.transform_direction((0, 1, 0))
    lx, ly = x.magnitude, y.magnitude
    return bool(abs(lx - ly) <= 1e-9 * max(lx, ly)
                and abs(x.dot(y)) <= 1e-9 * max(lx * ly, 1e-300))


def _has_arcs(ent) -> bool:
    try:
        if ent.dxftype() == "LWPOLYLINE":
            return any(abs(b) > 1e-12 for *_, b in ent.get_points("xyb"))
        return any(abs(v.dxf.get("bulge", 0.0) or 0.0) > 1e-12 for v in ent.vertices)
    except Exception:  # noqa: BLE001 - unreadable vertices: let transform decide
        return False


def expand_block(ref, m, skipped) -> Iterable:
    """The entities of the block of INSERT ``ref`` in world coordinates under
    the composite transform ``m`` (the INSERT's own and every enclosing one),
    as ezdxf's ``virtual_entities`` makes them, except that nested INSERTs are
    yielded untransformed (the caller applies ``m`` to them in turn)."""
    from ezdxf.entities import Ellipse
    from ezdxf.entities.copy import CopyNotSupported
    from ezdxf.math import NonUniformScalingError

    similar = _similarity(m)

    def transform(entities):
        for ent in entities:
            kind = ent.dxftype()
            if kind == "INSERT":
                yield ent
                continue
            if not similar and kind in ("ARC", "CIRCLE") and abs(ent.dxf.radius) > 1e-12:
                yield Ellipse.from_arc(ent).transform(m)  # ezdxf keeps a sheared circle
                continue
            if not similar and kind in ("LWPOLYLINE", "POLYLINE") and _has_arcs(ent):
                yield from transform(ent.virtual_entities())
                continue
            try:
                ent.transform(m)
            except NotImplementedError:
                skipped(ent, "non transformable")
            except NonUniformScalingError:
                kind = ent.dxftype()
                if kind in ("ARC", "CIRCLE") and abs(ent.dxf.radius) > 1e-12:
                    yield Ellipse.from_arc(ent).transform(m)
                elif kind in ("LWPOLYLINE", "POLYLINE"):  # has arcs
                    yield from transform(ent.virtual_entities())
                else:
                    skipped(ent, "unsupported non-uniform scaling")
            else:
                yield ent

    block = ref.block()
    if block is None:
        raise ValueError(f"block {ref.dxf.get('name', '?')!r} is not defined")
    copies = []
    for ent in block:
        if ent.dxftype() == "ATTDEF":
            continue
        try:
            copies.append(ent.copy())
        except CopyNotSupported:
            if hasattr(ent, "virtual_entities"):
                copies.extend(ent.virtual_entities())
            else:
                skipped(ent, "non copyable")
    return transform(copies)



def block_entities(insert, layer: str, path: str, depth: int = 0, limit: int = 16):
    """``(entity, effective layer, handle path)`` for every entity in the block
    of ``insert`` and the blocks nested in it, untransformed: what a block
    reference that is not drawn would have held (an entity on layer 0 takes
    the layer of the reference holding it)."""
    try:
        block = insert.block()
    except Exception:  # noqa: BLE001 - a damaged reference holds nothing readable
        block = None
    if block is None or depth >= limit:
        return
    here = f"{path}>{insert.dxf.get('handle') or '?'}" if path else (
        insert.dxf.get("handle") or "?")
    for ent in block:
        lay = ent.dxf.get("layer", "0") or "0"
        if lay == "0":
            lay = layer
        if ent.dxftype() == "INSERT":
            yield from block_entities(ent, lay, here, depth + 1, limit)
        else:
            yield ent, lay, f"{here}>{ent.dxf.get('handle') or '?'}"

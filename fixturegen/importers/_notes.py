"""What the DXF importer says besides the part: warnings about what it left
out, hints in its errors, and the version the file itself names."""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import numpy as np

from ..errors import NoLinks
from . import ImportSettings
from ._entities import HIDDEN_BLOCK_KEEPOUT, HIDDEN_KEEPOUT, Reader
from ._nest import Outline, circle_of
from ._text import left_out

if TYPE_CHECKING:
    from ._outlines import Outlines


def _paper_space(doc) -> tuple[int, list[str]]:
    """Entities on paper-space layouts (title blocks, viewports): never read."""
    items = []
    try:
        for layout in doc.layouts:
            if layout.is_modelspace:
                continue
            for e in layout:
                items.append(f"{e.dxftype()} #{e.dxf.get('handle') or '?'} on layout "
                             f"{layout.name}")
    except Exception:  # noqa: BLE001 - a damaged layout: nothing to report
        pass
    return len(items), items[:2000]


_ACADVER = re.compile(rb"\$ACADVER\s*\r?\n\s*1\s*\r?\n\s*(AC\d{4})")


def source_version(data: bytes, loaded: str) -> str:
    """The DXF version the file says it is ($ACADVER): ezdxf loads R13/R14
    (AC1012, AC1014) as AC1015, which is not what the writer wrote."""
    m = _ACADVER.search(data[:65536])
    return m[1].decode("ascii") if m else loaded


def _read_notes(got, reader: Reader) -> list[str]:
    """Warnings for what the reader left out that could change the fixture:
    keep-outs on hidden layers or in block references that are not drawn (a
    safety constraint is never dropped silently) and XCLIP'd blocks, which
    are read whole."""
    out = []
    hidden = [x for x in got.ignored.get(HIDDEN_KEEPOUT, ()) if x]
    if hidden:
        n = len(got.ignored[HIDDEN_KEEPOUT])
        layers = sorted({x.rsplit(" on layer ", 1)[-1] for x in hidden})
        out.append(f"{n} keep-out entit{'y' if n == 1 else 'ies'} left out: layer"
                   f"{'s' if len(layers) > 1 else ''} {', '.join(layers[:6])} "
                   f"{'are' if len(layers) > 1 else 'is'} frozen or switched off "
                   f"(first: {hidden[0].split(' on layer ')[0]}; layers: {{include_hidden: "
                   "true} reads them, or thaw the layer)")
    inside = [x for x in got.ignored.get(HIDDEN_BLOCK_KEEPOUT, ()) if x]
    if inside:
        n = len(got.ignored[HIDDEN_BLOCK_KEEPOUT])
        first = reader.hidden_blocks[0]
        fix = ("move the block reference to a plotted layer" if "never plots" in first
               else "layers: {include_hidden: true} reads it, or thaw the layer")
        more = (f" and {len(reader.hidden_blocks) - 1} more"
                if len(reader.hidden_blocks) > 1 else "")
        out.append(f"{n} keep-out entit{'y' if n == 1 else 'ies'} left out with the block "
                   f"reference that holds {'it' if n == 1 else 'them'}: {first}{more} "
                   f"(first: {inside[0].split(' on layer ')[0]}; {fix})")
    if reader.clipped:
        n = len(reader.clipped)
        out.append(f"{n} block reference{'s' if n > 1 else ''} with an XCLIP boundary "
                   f"read whole, the clip is not applied (first: {reader.clipped[0]}): "
                   "outlines outside the clip count; remove the clip or explode the block")
    return out


def _close_with(width: float) -> str:
    """A join_tol (two significant digits, rounded up) that closes a gap."""
    if not np.isfinite(width) or width <= 0:
        return ""
    e = math.floor(math.log10(width)) - 1
    v = math.ceil(width * 1.05 / 10 ** e) * 10 ** e
    return f"; join_tol: {v:.{max(0, -e)}f} would close it"


def _no_links(out: Outlines, settings: ImportSettings, link_layers, name: str) -> NoLinks:
    if not link_layers:
        seen = ", ".join(out.layers[:12]) or "none"
        hint = ("; a drawing without LINK layers: layers: {links: \"*\"} reads every "
                "layer (or fixturegen init --template sheet for a sheet of parts)"
                if settings.links.strip() != "*" else "")
        return NoLinks(f"no outline on a layer matching {settings.links!r} "
                       f"(layers: {seen}){hint}", source=name)
    ign = sum(out.ignored.values())
    top = max(out.ignored.items(), key=lambda kv: kv[1])[0] if ign else ""
    many = ", most" if len(out.ignored) > 1 else ""
    why = (f"; {ign} entit{'y' if ign == 1 else 'ies'} ignored{many}: {top} "
           "(see fixturegen check)" if ign else "")
    shown = ", ".join(link_layers[:12]) + (" ..." if len(link_layers) > 12 else "")
    return NoLinks(f"no closed outline on layers {shown}{why}", source=name)


def _skipped(out: Outlines) -> str:
    """The entities that could not be read, for an error that may be their
    consequence (a check that fails prints no warnings)."""
    n = len(out.skipped)
    if not n:
        return ""
    return (f"; {n} entit{'y' if n == 1 else 'ies'} could not be read, first: "
            f"{out.skipped[0]}")


def _leftovers(out: Outlines, link_layers: set[str]) -> list[str]:
    """What a drawing read with ``links: "*"`` leaves over, as warnings."""
    w = []
    gaps = sorted((g for g in out.gaps if g.layer in link_layers),
                  key=lambda g: (g.layer, g.at[0], g.at[1]))
    if gaps:
        layers = sorted({g.layer for g in gaps})
        w.append(f"{len(gaps)} open ends of linework ignored (not closed outlines) on "
                 f"layer{'s' if len(layers) > 1 else ''} {', '.join(layers[:6])}"
                 f"{' ...' if len(layers) > 6 else ''}; first: "
                 f"{gaps[0].describe(out.origins)}")
    issues = [i for i in out.issues if i.layer in link_layers]
    if issues:
        more = f" (and {len(issues) - 1} more)" if len(issues) > 1 else ""
        w.append(f"{len(issues)} closed loops ignored: {issues[0].message}{more}")
    return w


#: A round hole of at least this diameter (mm; an M1.6 tap drill) ...
DRILL_MIN = 1.25
#: ... and at most this share of its outline's narrower side is a drilled hole:
#: a bolt or pin hole, which no glyph has (a glyph's round counter, as in an o,
#: fills most of the glyph).
DRILL_SHARE = 0.5


def _drilled(hole, shell) -> bool:
    """Whether ``hole`` (a RawLoop) is a drilled hole of the outline ``shell``."""
    c = circle_of(hole)
    if c is None:
        return False
    x0, y0, x1, y1 = shell.bounds
    return DRILL_MIN <= 2 * c[1] <= DRILL_SHARE * min(x1 - x0, y1 - y0)


def _drop_non_parts(outs: list[Outline], names: list[str], out: Outlines,
                    settings: ImportSettings, notes: list[str]
                    ) -> tuple[list[Outline], list[str]]:
    """A sheet's outlines less specks and text glyphs (:mod:`._text`), the
    reasons appended to ``notes``. An outline with a drilled hole is never a
    glyph: a row of small plates with bolt holes is parts."""
    shells, areas, drilled = [], [], set()
    for k, o in enumerate(outs):
        loops = out.loops[o.layer]
        shell = loops[o.outer].polygon
        shells.append(shell)
        areas.append(shell.area - sum(loops[h].polygon.area for h in o.holes))
        if any(_drilled(loops[h], shell) for h in o.holes):
            drilled.add(k)
    gone = left_out(shells, np.array(areas, float), settings.min_part_area,
                    settings.text_rule, keep=drilled)
    notes.extend(gone.notes)
    drop = set(gone.small) | set(gone.text)
    return ([o for i, o in enumerate(outs) if i not in drop],
            [nm for i, nm in enumerate(names) if i not in drop])



#: On a sheet, a part of one link without holes and under this share of the
#: largest link's material area may be a logo: listed, still fixtured (only a
#: warning, so the share is generous; a star logo beside small brackets is 15 %).
LOGO_SHARE = 0.2


def _logos(groups: list[list[int]], infos, outs: list[Outline]) -> list[str]:
    """A warning listing the sheet's parts that may be logos: one link, no
    holes, far smaller than the largest link. A logo's outline is a closed
    shape like any part, so only its size and bareness tell; the user decides."""
    if len(infos) < 2:
        return []
    big = max(lk.area for lk in infos)
    found = [g[0] for g in groups if len(g) == 1 and not outs[g[0]].holes
             and infos[g[0]].area < LOGO_SHARE * big]
    if not found:
        return []
    top = max(infos[i].area for i in found)
    x, y = infos[found[0]].centroid
    return [f"{len(found)} part{'s' if len(found) > 1 else ''} may be a logo, not a part "
            f"(one link, no holes, under {LOGO_SHARE:.0%} of the largest link's area), "
            f"fixtured all the same; first: {infos[found[0]].name} at ({x:.1f}, {y:.1f}); "
            f"min_part_area above {top:.0f} mm2 leaves {'them' if len(found) > 1 else 'it'} "
            "out (and any part as small)"]

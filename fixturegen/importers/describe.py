"""What ``fixturegen check PART.dxf`` prints: the part as imported."""

from __future__ import annotations

from .._text import plural
from ..model import Part


def describe(part: Part, report=None) -> str:
    """A readable summary of a part: links (area, holes, entities), hinges,
    chain order, units and warnings. ``report`` is the
    :class:`~fixturegen.importers.dxf.ImportReport` of the import, if any."""
    lines = [f"{part.source or part.name}: {part.n} link{'s' if part.n != 1 else ''}, "
             f"{len(part.hinges)} hinge{'s' if len(part.hinges) != 1 else ''}"]
    units = f"units: {part.source_units} ({part.unit_scale:g} mm per drawing unit)"
    if report is not None:
        units += f"; DXF {report.dxf_version}; hinges from {report.hinge_source}"
    lines.append(units)
    lines.append("links (chain order):")
    for i, link in enumerate(part.links):
        ents = f", {plural(report.link_entities[i], 'entity')}" if report is not None else ""
        cx, cy = link.centroid
        lines.append(f"  {i + 1}. {link.name}: area {link.area:.2f} mm2, "
                     f"{len(link.holes)} hole{'s' if len(link.holes) != 1 else ''}{ents}, "
                     f"centroid ({cx:.2f}, {cy:.2f})")
    if part.hinges:
        lines.append("hinges:")
        for j, h in enumerate(part.hinges):
            a, b = (part.links[k].name for k in h.links)
            lines.append(f"  {j + 1}. ({h.point[0]:.2f}, {h.point[1]:.2f}) joins {a} - {b}")
    lines.append("chain: " + " - ".join(lk.name for lk in part.links))
    if part.keepouts:
        lines.append(f"keep-outs: {len(part.keepouts)} "
                     f"({sum(k.area for k in part.keepouts):.2f} mm2)")
    if report is not None:
        lines.append(f"layers: {', '.join(report.layers) or 'none'}")
    for w in part.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)


def _ignored(report, verbose: bool) -> list[str]:
    """Entities left out on purpose: a count per reason, each one with ``-v``."""
    ignored = getattr(report, "ignored", None) or {}
    if not ignored:
        return []
    lines = [f"ignored: {plural(sum(ignored.values()), 'entity')}"]
    for why, count in sorted(ignored.items(), key=lambda kv: (-kv[1], kv[0])):
        lines.append(f"  {count:6d}  {why}")
        if verbose:
            items = report.ignored_items.get(why, ())
            lines.extend(f"            {it}" for it in items)
            if len(items) < count:
                lines.append(f"            ... and {count - len(items)} more")
    return lines


def describe_all(found, verbose: bool = False) -> str:
    """``check`` output for every part found: one part as :func:`describe`; a
    sheet (``parts: each``) part by part, then what was not a part, and, once,
    what was ignored and the warnings of the drawing."""
    if not found:
        return ""
    first_part, first = found[0]
    if len(found) == 1 and (first is None or first.part is None):
        text = [describe(first_part, first)]
        text.extend(_ignored(first, verbose))
        return "\n".join(text)
    src = first_part.source or first_part.name
    lines = [f"{src}: {len(found)} part{'s' if len(found) != 1 else ''} (parts: each)"]
    for part, report in found:
        body = describe(part, report).splitlines()
        # warnings are the drawing's, listed once below
        body = [ln for ln in body if not ln.startswith("warning: ")]
        lines.append(f"part {part.index}: {part.name} — " + body[0].split(": ", 1)[1])
        lines.extend("  " + ln for ln in body[1:]
                     if not ln.startswith(("units:", "layers:")))
    if first is not None:
        lines.append(f"units: {first.units} ({first.unit_scale:g} mm per drawing unit); "
                     f"DXF {first.dxf_version}; hinges from {first.hinge_source}; "
                     f"join_tol {first.join_tol:.3g} mm")
        for skipped in first.parts_skipped:
            lines.append(f"not a part: {skipped}")
        lines.extend(_ignored(first, verbose))
    for w in first_part.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)

"""What ``fixturegen check PART.dxf`` prints: the part as imported."""

from __future__ import annotations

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
        ents = f", {report.link_entities[i]} entities" if report is not None else ""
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

"""The report page on buildability: the verdict, the price in Q1 of each hole
zone (a table and a bar chart), and the ranked alternative designs."""

from __future__ import annotations

from xml.sax.saxutils import escape

from ..result import Result

MM = 72.0 / 25.4


def buildable_page(result: Result, width: float) -> list:
    """Flowables of the page (empty when the result has no buildability check)."""
    from reportlab.platypus import Paragraph, Spacer

    from .pdf import _styles, _table

    if result.buildable is None:
        return []
    st = _styles()
    doc = result.to_json()
    b = doc["buildable"]
    plate = doc.get("plate") or {}
    req = plate.get("position_zone_required")
    verdict = ("Buildable: every hole keeps the required position zone "
               f"\u00d8{req:g} mm, every pin clears the links it does not touch by the "
               "profile tolerance, every web meets the minimum." if b["ok"] else
               "NOT buildable to the process. The grasp below is the closest found:")
    story: list = [Paragraph("Buildable to tolerance", st["h"]),
                   Paragraph(escape(verdict), st["small"])]
    story += [Paragraph(escape(f"- {r}"), st["small"]) for r in b["reasons"]]
    story.append(Spacer(1, 3 * MM))
    rows = doc.get("tradeoff", [])
    if rows:
        best = max((r["q1"] for r in rows if r["q1"]), default=None) or 1.0
        table = [["position zone \u00d8 (mm)", "best Q1 found", "share of zone 0"]]
        for r in rows:
            mark = "  (required)" if req is not None and abs(r["zone"] - req) < 1e-9 else ""
            table.append([f"{r['zone']:.3f}{mark}",
                          f"{r['q1']:.4g}" if r["q1"] else "none found",
                          f"{r['q1'] / best:.3f}" if r["q1"] else ""])
        story += [Paragraph("The price in Q1 of the hole zone", st["h"]),
                  _table(table, [m * MM for m in (48, 30, 30)], (0,)),
                  Paragraph(escape(
                      "Each row is the best certified design found on the way whose "
                      "smallest hole zone is at least the row's; a finer machine (a smaller "
                      "zone) buys the Q1 of the rows above the required one. 'none found': "
                      "no design met on the way leaves that zone (the search looks no "
                      "further than the required zone)."), st["small"]),
                  Spacer(1, 3 * MM)]
    alts = doc.get("alternatives", [])
    if alts:
        table = [["design", "Q1", "smallest zone \u00d8", "clamp", "preload (N/N)",
                  "buildable", "contacts (link: x, y)"]]
        for k, a in enumerate(alts, start=1):
            where = "; ".join(f"{lc['link']}: {lc['point'][0]:.3f}, {lc['point'][1]:.3f}"
                              for lc in a["locators"])
            table.append([f"#{k + 1}", f"{a['q1']:.4g}",
                          "" if a["min_zone"] is None else f"{a['min_zone']:.3f}",
                          a["clamp"] or "none",
                          "" if a["preload"] is None else f"{a['preload']:.3f}",
                          "yes" if a["buildable"] else "no",
                          Paragraph(escape(where), st["small"])])
        asked = result.options.alternatives
        fewer = (f" {len(alts)} of the {asked} asked: the search's other optima share all but "
                 "one contact with these." if len(alts) < asked else "")
        story += [Paragraph("Ranked alternatives (the chosen design is #1)", st["h"]),
                  _table(table, [m * MM for m in (14, 18, 28, 14, 24, 18, width / MM - 125)],
                         (0, 3, 5, 6)),
                  Paragraph(escape(
                      "Each alternative differs from the chosen design and from the others in "
                      "at least two contacts; all are certified like the chosen one "
                      f"(result.json alternatives).{fewer}"), st["small"])]
    return story

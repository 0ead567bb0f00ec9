"""The solver benchmark set: parts that look like real work.

The sample drawings (n = 1..5: concave outlines, holes, a slot, keep-outs, a
part drawn in inches and one in cm) plus code-built parts: random star-shaped
chains with arc edges (n = 3, 4, 6, 8), bar chains (n = 4, 8) and a 4-link
bar chain scaled to inches and back (the same part in other units). All with
6 mm pins.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from pathlib import Path

import numpy as np

from fixturegen.importers import ImportSettings, load_part
from fixturegen.model import Part
from fixturegen.testing import bar_chain, random_chain

SAMPLES = Path(__file__).resolve().parent.parent / "samples"
FILES = ["bracket", "scissors", "pliers", "stapler", "laptop", "truck", "caliper_holes",
         "chain3", "chain5"]


def _sample(name: str) -> Part:
    settings = ImportSettings(hinge_source="holes") if name == "caliper_holes" else None
    return load_part(SAMPLES / f"{name}.dxf", settings)


def benchmark_parts() -> list[Part]:
    """The parts, in table order (name, n from the part)."""
    out = [_sample(f) for f in FILES]
    for n, seed in ((3, 13), (4, 14), (6, 16), (8, 18)):
        p = random_chain(n, np.random.default_rng(seed), scale=40.0 * (n + 1))
        out.append(p)
    out.append(bar_chain(4))
    out.append(bar_chain(8, length=45.0, width=14.0))
    return out


#: (links, random_chain seed, size in mm) of the parts the solver was never tuned on
UNSEEN = [(1, 3, 80.0), (2, 13, 30.0), (3, 21, 120.0), (4, 7, 60.0), (5, 12, 160.0),
          (6, 5, 160.0), (7, 9, 200.0), (8, 11, 200.0)]
#: random chains drawn to a DXF file and read back by the importer, never tuned
#: on: (links, seed, size in mm, units, keep-out). Each seed is the first from
#: 31 whose drawing the importer accepts (random_chain puts a hinge inside only
#: one of its links on most seeds, which a drawing may not: a hinge joins the
#: two links whose outlines hold it); for 8 links the next after 332, whose
#: first seven links are the 7-link part's.
UNSEEN_DRAWN = [(1, 31, 80.0, "mm", False), (2, 31, 30.0, "mm", False),
                (3, 37, 90.0, "in", False), (4, 39, 140.0, "mm", True),
                (5, 91, 160.0, "mm", False), (6, 96, 160.0, "in", False),
                (7, 332, 200.0, "mm", True), (8, 1858, 200.0, "mm", False)]


def unseen_parts() -> list[Part]:
    """Random chains never tuned on (n = 1..8, 30 to 200 mm across, arc edges),
    each named by how it is made: first built in code, then the drawings of
    :data:`UNSEEN_DRAWN` read by the importer (two in inches, two with a
    keep-out over a stretch of an outline)."""
    out = [dataclasses.replace(random_chain(n, np.random.default_rng(seed), scale=size),
                               name=f"random_chain({n}, {seed}, {size:g} mm)")
           for n, seed, size in UNSEEN]
    for n, seed, size, units, keepout in UNSEEN_DRAWN:
        name = f"drawn random_chain({n}, {seed}, {size:g} mm)" + (
            " in inches" if units == "in" else "") + (" with a keep-out" if keepout else "")
        part = random_chain(n, np.random.default_rng(seed), scale=size)
        with tempfile.TemporaryDirectory() as tmp:
            file = Path(tmp) / "part.dxf"
            _draw(part, file, units, keepout)
            out.append(dataclasses.replace(load_part(file), name=name))
    return out


def _draw(part: Part, file: Path, units: str, keepout: bool) -> None:
    """``part`` as a drawing of the input convention: LINEs and ARCs on a
    layer per link, POINTs on HINGE; in inches ($INSUNITS 1) or mm (4); with
    ``keepout``, a circle on KEEPOUT over a vertex of the second link (a
    fifth of a link across), so the contacts must keep off that stretch."""
    import ezdxf

    f = 1.0 / 25.4 if units == "in" else 1.0
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 1 if units == "in" else 4
    msp = doc.modelspace()
    for link in part.links:
        for loop in link.loops:
            for piece in loop.pieces:
                attrs = {"layer": link.name}
                if hasattr(piece, "radius"):
                    a0, a1 = piece.start_angle, piece.start_angle + piece.sweep
                    if piece.sweep < 0:
                        a0, a1 = a1, a0
                    msp.add_arc(tuple(piece.center * f), piece.radius * f, math.degrees(a0),
                                math.degrees(a1), dxfattribs=attrs)
                else:
                    msp.add_line(tuple(piece.start * f), tuple(piece.end * f), dxfattribs=attrs)
    for hinge in part.hinges:
        msp.add_point(tuple(hinge.point * f), dxfattribs={"layer": "HINGE"})
    if keepout:
        link = part.links[1] if len(part.links) > 1 else part.links[0]
        corner = link.loops[0].pieces[2].start
        size = float(np.ptp(np.array([p.start for p in link.loops[0].pieces if
                                      hasattr(p, "start")]), axis=0).max())
        msp.add_circle(tuple(corner * f), 0.1 * size * f, dxfattribs={"layer": "KEEPOUT"})
    doc.saveas(file)

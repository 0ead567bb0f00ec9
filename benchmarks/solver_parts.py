"""The solver benchmark set: parts that look like real work.

The sample drawings (n = 1..5: concave outlines, holes, a slot, keep-outs, a
part drawn in inches and one in cm) plus code-built parts: random star-shaped
chains with arc edges (n = 3, 4, 6, 8), bar chains (n = 4, 8) and a 4-link
bar chain scaled to inches and back (the same part in other units). All with
6 mm pins.
"""

from __future__ import annotations

import dataclasses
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


def unseen_parts() -> list[Part]:
    """Random chains never tuned on (n = 1..8, 30 to 200 mm across, arc edges),
    each named by how it is made."""
    return [dataclasses.replace(random_chain(n, np.random.default_rng(seed), scale=size),
                                name=f"random_chain({n}, {seed}, {size:g} mm)")
            for n, seed, size in UNSEEN]


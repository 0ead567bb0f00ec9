"""Import time of a generated 10,000-entity drawing (target <= 2 s) and of
each sample; prints a table.

    python benchmarks/bench_import.py
"""

from __future__ import annotations

import math
import random
import tempfile
import time
from pathlib import Path

import ezdxf

from fixturegen.importers import ImportSettings
from fixturegen.importers.dxf import DxfImporter

SAMPLES = Path(__file__).resolve().parents[1] / "samples"


def big_drawing(path: Path, entities: int = 10_000, links: int = 5) -> int:
    """A chain of ``links`` gear-like links, each outline of LINE and ARC
    pieces shuffled and half reversed, plus pin holes and hinge points."""
    rng = random.Random(0)
    doc = ezdxf.new("R2018")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    per = (entities - 3 * links) // links
    count = 0
    for k in range(links):
        cx, layer = 150.0 * k, f"LINK-{k + 1}"
        pieces = []
        for i in range(per):
            a0, a1 = 2 * math.pi * i / per, 2 * math.pi * (i + 1) / per
            r0 = 100.0 + (3.0 if i % 2 else 0.0)
            if i % 2:
                pieces.append(("arc", (cx, 0.0), r0, math.degrees(a0), math.degrees(a1)))
            else:
                p = (cx + 103.0 * math.cos(a0), 103.0 * math.sin(a0))
                q = (cx + 103.0 * math.cos(a1), 103.0 * math.sin(a1))
                pieces.append(("line", p, q))
        # the arcs sit on r = 103 too, so pieces join end to end
        rng.shuffle(pieces)
        for kind, *args in pieces:
            if kind == "arc":
                c, _, a, b = args
                msp.add_arc(c, 103.0, a, b, dxfattribs={"layer": layer})
            else:
                p, q = args if rng.random() < 0.5 else args[::-1]
                msp.add_line(p, q, dxfattribs={"layer": layer})
            count += 1
        for h in (cx - 75.0, cx + 75.0):
            msp.add_circle((h, 0.0), 4.0, dxfattribs={"layer": layer})
            count += 1
    for k in range(links - 1):
        msp.add_point((150.0 * k + 75.0, 0.0), dxfattribs={"layer": "HINGE"})
        count += 1
    doc.saveas(path)
    return count


def timed(path: Path, settings: ImportSettings | None = None, repeat: int = 3):
    best, part = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        part = DxfImporter().load(path, settings)
        best = min(best, time.perf_counter() - t0)
    return best, part


def main() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        big = Path(tmp) / "big.dxf"
        n = big_drawing(big)
        t, part = timed(big)
        rows.append((f"generated ({n} entities)", part.n, len(part.hinges), t))
    for f in sorted(SAMPLES.glob("*.dxf")):
        st = ImportSettings(hinge_source="holes") if "holes" in f.stem else None
        t, part = timed(f, st)
        rows.append((f.name, part.n, len(part.hinges), t))
    print(f"{'drawing':32s} {'links':>5s} {'hinges':>6s} {'seconds':>8s}")
    for name, links, hinges, t in rows:
        print(f"{name:32s} {links:5d} {hinges:6d} {t:8.3f}")


if __name__ == "__main__":
    main()

"""Grid fixtures on the sample drawings and the parts built in code.

Per part: links, the free-pin Q1, the grid design's Q1 and their ratio, the
seconds of the grid search, and the reason when there is no design. Each
design is checked independently (tests/test_05_grid.py's checks) before it
counts. The table of docs/grid.md comes from this script.

Run: ``nice python benchmarks/bench_grid.py [--markdown]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from fixturegen.grid import design_grid  # noqa: E402
from fixturegen.importers import ImportSettings, load_part  # noqa: E402
from fixturegen.options import GridOptions, SolveOptions  # noqa: E402
from fixturegen.solver import solve  # noqa: E402
from fixturegen.testing import bar_chain, plate_with_hole, random_chain  # noqa: E402

OPTIONS = SolveOptions(restarts=8, kicks=8, tolerances=False)


def parts():
    for path in sorted((ROOT / "samples").glob("*.dxf")):
        src = "holes" if path.stem == "caliper_holes" else "layer"
        yield path.name, load_part(path, ImportSettings(hinge_source=src))
    yield "testing.plate_with_hole", plate_with_hole()
    yield "testing.bar_chain(4)", bar_chain(4)
    yield "testing.bar_chain(8)", bar_chain(8)
    yield "testing.random_chain(6, scale=400)", random_chain(6, np.random.default_rng(6), 400.0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    from test_05_grid import verify  # the independent checks

    ratios = []
    rows = []
    for name, part in parts():
        result = solve(part, OPTIONS)
        t = time.perf_counter()
        design = design_grid(result, GridOptions())
        dt = time.perf_counter() - t
        if design.best is not None:
            verify(part, design)
            ratio = design.best.q1 / result.quality_final
            ratios.append(ratio)
            rows.append((name, part.n, result.quality_final, design.best.q1, ratio, dt, ""))
        else:
            rows.append((name, part.n, result.quality_final, None, None, dt, design.reason))
    if args.markdown:
        print("| part | links | free-pin Q1 | grid Q1 | grid / free | search s | note |")
        print("|---|---|---|---|---|---|---|")
    for name, n, qf, qg, ratio, dt, why in rows:
        if args.markdown:
            g = "none" if qg is None else f"{qg:.4f}"
            r = "" if ratio is None else f"{ratio:.2f}"
            print(f"| {name} | {n} | {qf:.4f} | {g} | {r} | {dt:.1f} | {why or ''} |")
        else:
            print(name, n, f"{qf:.4f}", qg, ratio, f"{dt:.1f}s", why or "")
    found = len(ratios)
    med = statistics.median(ratios) if ratios else float("nan")
    print(f"\n{found} of {len(rows)} parts have a verified grid fixture; "
          f"median grid Q1 / free-pin Q1 = {med:.2f}")


if __name__ == "__main__":
    main()

"""Tolerance computation time per part and the median interval width (mm).

Columns: the original grid walk with facet normals (``orig``), the certified
walk with facet normals (``facets``) and the widened vectors (``widened``, the
default). Run: ``python benchmarks/bench_tolerance.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from fixturegen import SolveOptions, solve
from fixturegen.fixture import tolerance_intervals
from fixturegen.importers import ImportSettings, load_part
from fixturegen.problem import Problem
from fixturegen.testing import bar_chain, plate_with_hole, random_chain

ROOT = Path(__file__).resolve().parents[1]


def parts():
    """Every sample that imports, then a few parts built in code."""
    for path in sorted((ROOT / "samples").glob("*.dxf")):
        settings = ImportSettings(hinge_source="holes") if "holes" in path.stem \
            else ImportSettings()
        try:
            yield path.stem, load_part(path, settings)
        except Exception as exc:  # report and go on
            print(f"# {path.name}: does not import ({exc})", file=sys.stderr)
    yield "bar_chain3", bar_chain(3)
    yield "plate", plate_with_hole()
    yield "random4", random_chain(4, np.random.default_rng(1))
    yield "random6", random_chain(6, np.random.default_rng(2))


def timed(fn, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"# {os.cpu_count()} cores, python {sys.version.split()[0]}; best of {args.repeat}")
    head = ("| part | n | k | Q1 | t facets s | t widened s | median facets |"
            " median widened | min widened |")
    print(head)
    print("|---" * 9 + "|")
    times = []
    for name, part in parts():
        res = solve(part, SolveOptions(tolerances=False))
        problem = Problem.of(part, res.options)  # the problem the result was solved from

        alpha = res.options.tolerance_alpha
        tf, facets = timed(lambda res=res, problem=problem, alpha=alpha: tolerance_intervals(
            res, problem, alpha=alpha, method="facets"), args.repeat)
        tw, wide = timed(lambda res=res, problem=problem, alpha=alpha: tolerance_intervals(
            res, problem, alpha=alpha), args.repeat)
        times.append(tw)
        med = [float(np.median([a + b for a, b in tols])) for tols in (facets, wide)]
        mn = min(min(t) for t in wide)
        print(f"| {name} | {part.n} | {len(res.locators)} | {res.quality_final:.4f} | {tf:.3f} |"
              f" {tw:.3f} | {med[0]:.2f} | {med[1]:.2f} | {mn:.3f} |")
    print(f"# widened: median {np.median(times):.3f} s, max {np.max(times):.3f} s per part")


if __name__ == "__main__":
    main()

"""Every drawing of a folder of real DXF files read as a sheet of parts
(``links: "*"``, ``hinge_source: holes``, ``parts: each``) and solved: parts
found, parts fixtured with force closure verified independently (the grasp
matrix has full rank and the origin is strictly inside the convex hull of its
primitive wrenches, checked by an LP), and the refusals, one line each.

    python benchmarks/bench_corpus_sheets.py [FOLDER] [--max-parts N]

``--max-parts`` solves at most N parts per drawing (a 556-part sheet would
otherwise dominate the run); the count of parts found is always complete.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from fixturegen.errors import FixturegenError, ImportFailure
from fixturegen.importers import ImportSettings
from fixturegen.importers.dxf import DxfImporter
from fixturegen.options import SolveOptions
from fixturegen.solver import solve

SHEET = ImportSettings(links="*", hinge_source="holes", parts="each")
FAST = SolveOptions(restarts=2, starts=8, kicks=0, candidates=120, tolerances=False)


def force_closure_lp(w: np.ndarray) -> bool:
    """Independent check: wrenches ``w`` (k, m) positively span R^m, i.e. full
    rank and sum(l_i w_i) = 0 with all l_i >= 1 feasible (origin strictly inside)."""
    k, m = w.shape
    if np.linalg.matrix_rank(w) < m:
        return False
    res = linprog(np.zeros(k), A_eq=w.T, b_eq=np.zeros(m), bounds=[(1.0, None)] * k,
                  method="highs")
    return bool(res.status == 0)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", type=Path,
                    default=Path(__file__).resolve().parents[2] / "shared" / "dxf-corpus")
    ap.add_argument("--max-parts", type=int, default=40)
    args = ap.parse_args()
    files = sorted(args.folder.glob("*.dxf")) + sorted(args.folder.glob("*.DXF"))
    print(f"{'drawing':40s} {'parts':>5s} {'solved':>6s} {'FC ok':>5s} {'seconds':>8s}")
    tot_parts = tot_fc = yielding = 0
    refusals = []
    t_all = time.perf_counter()
    for f in files:
        t0 = time.perf_counter()
        try:
            parts = DxfImporter().load_parts(f, SHEET)
        except ImportFailure as exc:
            refusals.append(str(exc))
            print(f"{f.name[:40]:40s} {0:5d} {0:6d} {0:5d} {time.perf_counter() - t0:8.2f}")
            continue
        yielding += 1
        fc = solved = 0
        for part in parts[:args.max_parts]:
            try:
                r = solve(part, FAST)
            except FixturegenError as exc:
                refusals.append(f"{f.name} part {part.index}: {exc}".splitlines()[0])
                continue
            solved += 1
            if r.force_closure and force_closure_lp(r.wrenches()):
                fc += 1
        tot_parts += len(parts)
        tot_fc += fc
        print(f"{f.name[:40]:40s} {len(parts):5d} {solved:6d} {fc:5d} "
              f"{time.perf_counter() - t0:8.2f}")
    print(f"\n{len(files)} drawings, {yielding} yield parts; {tot_parts} parts found; "
          f"{tot_fc} fixtured with force closure verified by LP "
          f"(at most {args.max_parts} solved per drawing); "
          f"{time.perf_counter() - t_all:.1f} s")
    for line in refusals:
        print("refused:", line)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Default search against the best known Q1 per benchmark part, and the
effort knob ``budget_s``.

Best known = the larger of the cached heavy reference
(``benchmarks/reference.py``) and anything measured here. Prints two
markdown tables: (1) part, n, candidates, default Q1, reference Q1, ratio to
the best known, seconds (whole solve without tolerances), paper ratio
(default / the paper's Algorithm 1, same seed); (2) the ratio at budgets of
0.25, 1 and 5 s. Figures are for seed 0; seconds are medians of ``--repeat``.

Run: ``nice python benchmarks/bench_quality.py [--repeat 3] [--no-budget]``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference import load  # noqa: E402
from solver_parts import benchmark_parts  # noqa: E402

from fixturegen import SolveOptions, solve  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-budget", action="store_true")
    args = ap.parse_args()
    ref = load()
    print(f"machine: {platform.machine()}, python {platform.python_version()}; seconds are "
          f"medians of {args.repeat}")
    print()
    print("| part | n | candidates | default Q1 | reference Q1 | ratio | seconds | paper ratio |")
    print("|---|---|---|---|---|---|---|---|")
    base = SolveOptions(tolerances=False)
    ratios, secs, rows = [], [], []
    for part in benchmark_parts():
        times, r = [], None
        for _ in range(args.repeat):
            t = time.perf_counter()
            r = solve(part, base)
            times.append(time.perf_counter() - t)
        assert r is not None
        paper = solve(part, base.with_changes(strategy="paper"))
        rq = ref.get(part.name, {}).get("q1", 0.0)
        best = max(rq, r.quality_final)
        ratio = r.quality_final / best
        ratios.append(ratio)
        secs.append(statistics.median(times))
        rows.append((part, best))
        print(f"| {part.name} | {part.n} | {r.candidates} | {r.quality_final:.5g} | {rq:.5g} | "
              f"{ratio:.3f} | {statistics.median(times):.2f} | "
              f"{r.quality_final / max(paper.quality_final, 1e-300):.2f} |", flush=True)
    print()
    print(f"median ratio {statistics.median(ratios):.3f}, worst {min(ratios):.3f}; "
          f"median seconds {statistics.median(secs):.2f}, worst {max(secs):.2f}")
    print()
    if args.no_budget:
        return
    budgets = (0.25, 1.0, 5.0)
    print("| part | " + " | ".join(f"budget {b:g} s (ratio, s)" for b in budgets) + " |")
    print("|---|" + "---|" * len(budgets))
    per = {b: [] for b in budgets}
    for part, best in rows:
        cells = []
        for b in budgets:
            t = time.perf_counter()
            r = solve(part, base.with_changes(budget_s=b))
            dt = time.perf_counter() - t
            per[b].append(r.quality_final / best)
            cells.append(f"{r.quality_final / best:.3f}, {dt:.2f}")
        print(f"| {part.name} | " + " | ".join(cells) + " |", flush=True)
    print("| **median** | " + " | ".join(f"{statistics.median(per[b]):.3f}" for b in budgets)
          + " |")
    print("| **worst** | " + " | ".join(f"{min(per[b]):.3f}" for b in budgets) + " |")


if __name__ == "__main__":
    main()

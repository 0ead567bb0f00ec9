"""Default search against the best known Q1 per benchmark part, and the
effort knob ``budget_s``.

Best known = the largest of the cached heavy reference
(``benchmarks/reference.py``) and anything measured here (every seed). Prints two
markdown tables: (1) part, n, candidates, default Q1, best known Q1, ratio to
the best known, seconds (whole solve without tolerances), paper ratio
(default / the paper's Algorithm 1, same seed); (2) the ratio at budgets of
0.25, 1 and 5 s. Figures are for seed 0; seconds are medians of ``--repeat``.

A third table shows how much the default depends on its seed: the worst,
median and best ratio over seeds 0..N-1 (``--seeds``, default 5).

Run: ``nice python benchmarks/bench_quality.py [--repeat 3] [--no-budget] [--seeds 5]``.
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
    ap.add_argument("--seeds", type=int, default=5,
                    help="seeds 0..N-1 for the table of how the default varies by seed (0: none)")
    args = ap.parse_args()
    ref = load()
    print(f"machine: {platform.machine()}, python {platform.python_version()}; seconds are "
          f"medians of {args.repeat}")
    print()
    print("| part | n | candidates | default Q1 | best known Q1 | ratio | seconds | paper ratio |")
    print("|---|---|---|---|---|---|---|---|")
    base = SolveOptions(tolerances=False)
    parts = benchmark_parts()
    # the other seeds first, so that every table uses the same best known
    by_seed = {p.name: [solve(p, base.with_changes(seed=s)).quality_final
                        for s in range(1, args.seeds)] for p in parts}
    ratios, secs, rows = [], [], []
    for part in parts:
        times, r = [], None
        for _ in range(args.repeat):
            t = time.perf_counter()
            r = solve(part, base)
            times.append(time.perf_counter() - t)
        assert r is not None
        paper = solve(part, base.with_changes(strategy="paper"))
        rq = ref.get(part.name, {}).get("q1", 0.0)
        best = max(rq, r.quality_final, *by_seed[part.name])
        ratio = r.quality_final / best
        ratios.append(ratio)
        secs.append(statistics.median(times))
        rows.append((part, best))
        print(f"| {part.name} | {part.n} | {r.candidates} | {r.quality_final:.5g} | {best:.5g} | "
              f"{ratio:.3f} | {statistics.median(times):.2f} | "
              f"{r.quality_final / max(paper.quality_final, 1e-300):.2f} |", flush=True)
    print()
    print(f"median ratio {statistics.median(ratios):.3f}, worst {min(ratios):.3f}; "
          f"median seconds {statistics.median(secs):.2f}, worst {max(secs):.2f}")
    print()
    if args.seeds > 1:
        print(f"| part | n | ratio over seeds 0..{args.seeds - 1}: worst | median | best |")
        print("|---|---|---|---|---|")
        worst_all, med_all = [], []
        for (part, best), r0 in zip(rows, ratios, strict=True):
            rs = [r0] + [q / best for q in by_seed[part.name]]
            worst_all.append(min(rs))
            med_all.append(statistics.median(rs))
            print(f"| {part.name} | {part.n} | {min(rs):.3f} | {statistics.median(rs):.3f} | "
                  f"{max(rs):.3f} |", flush=True)
        print(f"| **all parts** | | {min(worst_all):.3f} | {statistics.median(med_all):.3f} | |")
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

"""Solver benchmark: the paper's Algorithm 1 against the default strategy.

Prints three tables (markdown):
1. per part: paper (median of 5 seeds) vs default: initial Q1, final Q1, ratio
   to the paper, iterations, seconds, and the gap to the default strategy with
   20x its restarts and starts;
2. time vs candidate count (500 -> 20,000) with the cost per iteration;
3. time vs number of links (1 -> 8).

Run: ``python benchmarks/bench_solver.py [--quick]``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np

from fixturegen import SolveOptions, solve
from fixturegen.testing import bar_chain, plate_with_hole, random_chain


def parts():
    out = [plate_with_hole()]
    for n in range(1, 7):
        out.append(random_chain(n, np.random.default_rng(100 + n)))
    out += [bar_chain(2), bar_chain(3), bar_chain(5)]
    return out


def timed(part, opts):
    t = time.perf_counter()
    r = solve(part, opts)
    return r, time.perf_counter() - t


def table_strategies(seeds: int, big: int) -> None:
    base = SolveOptions(tolerances=False)
    print("| part | n | cand. | paper Q1 init | paper Q1 final (median) | paper s | default Q1 "
          "(seeds >= paper's, same seed) | default s | iters | ratio | 20x restarts Q1 | gap |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    ratios, gaps, times = [], [], []
    for part in parts():
        paper = [timed(part, base.with_changes(strategy="paper", seed=s)) for s in range(seeds)]
        pq = statistics.median(r.quality_final for r, _ in paper)
        ps = statistics.median(t for _, t in paper)
        d, ds = timed(part, base)
        ref, _ = timed(part, base.with_changes(restarts=base.restarts * big,
                                               starts=base.starts * big))
        ratio = d.quality_final / pq
        gap = 1 - d.quality_final / max(ref.quality_final, d.quality_final)
        ratios.append(ratio)
        gaps.append(gap)
        if part.n <= 5:
            times.append(ds)
        # per seed: the default against the paper from the same seed
        same = [solve(part, base.with_changes(seed=s)).quality_final
                >= paper[s][0].quality_final * (1 - 1e-9) for s in range(seeds)]
        worse = f" ({sum(same)}/{seeds})"
        print(f"| {part.name} | {part.n} | {d.candidates} | {d.quality_initial:.4f} | {pq:.4f} | "
              f"{ps:.2f} | {d.quality_final:.4f}{worse} | {ds:.2f} | {d.iterations} | "
              f"{ratio:.2f} | {ref.quality_final:.4f} | {100 * gap:.1f} % |")
    print()
    print(f"median ratio to paper: {statistics.median(ratios):.2f}; median gap to {big}x "
          f"restarts: {100 * statistics.median(gaps):.1f} %; worst gap {100 * max(gaps):.1f} %; "
          f"median default time (n <= 5): {statistics.median(times):.2f} s")
    print()


def table_candidates(counts) -> None:
    """Whole solves, and the cost of one search step, against the candidate count."""
    from fixturegen.candidates import sample_candidates
    from fixturegen.search import Pool, _batched_ascent, _random_grasp, swap_qualities

    part = bar_chain(4)
    print("| candidates | solve s | iterations | Q1 | one batched step (32 grasps) ms "
          "| one full swap scan ms | scan ns per candidate |")
    print("|---|---|---|---|---|---|---|")
    for count in counts:
        opts = SolveOptions(candidates=count, tolerances=False)
        r, t = timed(part, opts)
        cand, _ = sample_candidates(part, opts)
        from fixturegen.mechanics import wrenches

        W = wrenches(cand.points, cand.normals, cand.link, part.hinge_points,
                     part.reference_point, part.torque_scale())
        pool = Pool(np.column_stack([W, np.ones(len(W))]), cand.pin_centers(6.0), 6.0)
        k = part.dof + 1
        starts = np.array([_random_grasp(pool, k, np.random.default_rng([0, i]))
                           for i in range(32)])
        t0 = time.perf_counter()
        for _ in range(5):
            _batched_ascent(pool, starts, 1, 64)
        step = (time.perf_counter() - t0) / 5
        B = next(np.linalg.inv(pool.aug[s].T) for s in starts
                 if abs(np.linalg.det(pool.aug[s].T)) > 1e-12)
        t0 = time.perf_counter()
        for _ in range(5):
            swap_qualities(B, pool.aug)
        scan = (time.perf_counter() - t0) / 5
        print(f"| {len(cand)} | {t:.2f} | {r.iterations} | {r.quality_final:.4f} | "
              f"{1000 * step:.2f} | {1000 * scan:.2f} | {1e9 * scan / len(cand):.0f} |")
    print()


def table_links(max_n: int) -> None:
    print("| links | candidates | seconds | iterations | Q1 |")
    print("|---|---|---|---|---|")
    for n in range(1, max_n + 1):
        part = bar_chain(n, length=45.0, width=14.0)
        r, t = timed(part, SolveOptions(tolerances=False))
        print(f"| {n} | {r.candidates} | {t:.2f} | {r.iterations} | {r.quality_final:.4f} |")
    print()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer seeds and sizes")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}, "
          f"python {platform.python_version()}")
    print()
    table_strategies(seeds=2 if args.quick else 5, big=20)
    table_candidates([500, 2000, 5000] if args.quick else [500, 1000, 2000, 5000, 10000, 20000])
    table_links(4 if args.quick else 8)


if __name__ == "__main__":
    main()

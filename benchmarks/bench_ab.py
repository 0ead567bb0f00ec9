"""Interleaved before/after timing of the default solve on the benchmark parts.

Two source trees (say an exported older commit and the working tree) are
timed in alternation, one sweep over all parts per tree and repeat, each in
a fresh subprocess after an untimed warm-up solve, so that both see the same
load on a shared machine. Prints, per part, Q1 over the best known
(the cached reference, ``benchmarks/reference.py``), the median wall
seconds and the median CPU seconds of the process (less sensitive to other
load) of each tree, then the medians over the parts.

Run: ``nice python benchmarks/bench_ab.py BEFORE_TREE AFTER_TREE [--repeat 3]``
(``git archive COMMIT | tar -x -C DIR`` gives a tree of an older commit).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reference import load  # noqa: E402

_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1] + "/benchmarks")
import fixturegen
assert fixturegen.__file__.startswith(sys.argv[1]), fixturegen.__file__
from solver_parts import benchmark_parts
from fixturegen import SolveOptions, solve
parts = benchmark_parts()[:int(sys.argv[2])]
solve(parts[0], SolveOptions(tolerances=False))  # warm-up: lazy imports
for part in parts:
    t, c = time.perf_counter(), time.process_time()
    r = solve(part, SolveOptions(tolerances=False))
    print(json.dumps({"part": part.name, "q": r.quality_final, "s": time.perf_counter() - t,
                      "cpu": time.process_time() - c}))
"""


def _sweep(tree: str, n: int) -> list[dict]:
    env = dict(os.environ, PYTHONPATH=tree)
    out = subprocess.run([sys.executable, "-c", _CHILD, tree, str(n)], env=env, check=True,
                         capture_output=True, text=True, cwd=tree)
    return [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--parts", type=int, default=15, help="how many of the parts, in order")
    args = ap.parse_args()
    trees = [str(Path(args.before).resolve()), str(Path(args.after).resolve())]
    ref = load()
    print("| part | ratio before | ratio after | s before | s after | speed-up | "
          "CPU s before | CPU s after | CPU speed-up |")
    print("|---|---|---|---|---|---|---|---|---|")
    rat: list[list[float]] = [[], []]
    sec: list[list[float]] = [[], []]
    cpu: list[list[float]] = [[], []]
    sweeps: list[list[list[dict]]] = [[], []]
    for _ in range(args.repeat):
        for j, tree in enumerate(trees):
            sweeps[j].append(_sweep(tree, args.parts))
    for i in range(len(sweeps[0][0])):
        runs = [[sw[i] for sw in sweeps[j]] for j in (0, 1)]
        name = runs[0][0]["part"]
        q = [runs[j][0]["q"] for j in (0, 1)]
        best = max([ref.get(name, {}).get("q1", 0.0), *q])
        s = [statistics.median(r["s"] for r in runs[j]) for j in (0, 1)]
        c = [statistics.median(r["cpu"] for r in runs[j]) for j in (0, 1)]
        for j in (0, 1):
            rat[j].append(q[j] / best)
            sec[j].append(s[j])
            cpu[j].append(c[j])
        print(f"| {name} | {q[0] / best:.4f} | {q[1] / best:.4f} | {s[0]:.2f} | {s[1]:.2f} | "
              f"{s[0] / s[1]:.2f} | {c[0]:.2f} | {c[1]:.2f} | {c[0] / c[1]:.2f} |", flush=True)
    print(f"| **median** | {statistics.median(rat[0]):.4f} | {statistics.median(rat[1]):.4f} | "
          f"{statistics.median(sec[0]):.2f} | {statistics.median(sec[1]):.2f} | "
          f"{statistics.median(sec[0]) / statistics.median(sec[1]):.2f} | "
          f"{statistics.median(cpu[0]):.2f} | {statistics.median(cpu[1]):.2f} | "
          f"{statistics.median(cpu[0]) / statistics.median(cpu[1]):.2f} |")
    print(f"| **worst** | {min(rat[0]):.4f} | {min(rat[1]):.4f} | {max(sec[0]):.2f} | "
          f"{max(sec[1]):.2f} | | {max(cpu[0]):.2f} | {max(cpu[1]):.2f} | |")


if __name__ == "__main__":
    main()

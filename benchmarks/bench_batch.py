"""Parts per second of a production run, serial vs process, reports included.

    python benchmarks/bench_batch.py                  # 200 parts, default and fast settings
    python benchmarks/bench_batch.py --parts 50 --settings fast

The parts are copies of the good samples (``samples/*.dxf``) under distinct
names in a temporary folder. Each run is end to end, as ``fixturegen run``
does it: import, solve, the five per-part reports, summary.json/.csv/.pdf.
A per-stage breakdown (import / solve / each reporter, one process) shows
what dominates.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import yaml

from fixturegen.batch import run_batch
from fixturegen.config import parse_config
from fixturegen.run_templates import template

SAMPLES = Path(__file__).resolve().parents[1] / "samples"
#: default: every option at its default; fast: the solver section of the
#: fast template (templates/fast.yaml), as `fixturegen init --template fast` writes it.
SETTINGS = {
    "default": "",
    "fast": "solver: " + json.dumps(yaml.safe_load(template("fast").text)["solver"]) + "\n",
}


def make_parts(folder: Path, n: int) -> None:
    good = sorted(SAMPLES.glob("*.dxf"))
    for i in range(n):
        src = good[i % len(good)]
        shutil.copyfile(src, folder / f"{src.stem}_{i:04d}.dxf")


def run(folder: Path, executor: str, workers: int, settings: str) -> tuple[float, int]:
    out = folder / f"out-{executor}"
    shutil.rmtree(out, ignore_errors=True)
    text = (f'inputs: ["{folder.as_posix()}/*.dxf"]\noutput: "{out.as_posix()}"\n'
            f"executor: {{kind: {executor}, workers: {workers}}}\n"
            "overrides:\n  - {match: 'caliper_holes_*', hinge_source: holes}\n" + settings)
    cfg = parse_config(text, base_dir=folder)
    t0 = time.perf_counter()
    report = run_batch(cfg, quiet=True)
    return time.perf_counter() - t0, len(report.failed)


def breakdown(settings: str, repeat: int = 2) -> dict[str, float]:
    """Mean seconds per part of each stage, in this process (after a warm-up)."""
    from fixturegen.importers import load_part
    from fixturegen.plugins import reporters
    from fixturegen.reporters import ReportContext
    from fixturegen.solver import solve

    cfg = parse_config(f'inputs: ["{SAMPLES.as_posix()}/*.dxf"]\n'
                       "overrides:\n  - {match: 'caliper_holes*', hinge_source: holes}\n"
                       + settings, base_dir=SAMPLES)
    from fixturegen.plate import with_plate

    reps = reporters(["json", "dxf", "pdf", "plate", "template"])
    totals: dict[str, float] = {}
    n = 0
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeat + 1):
            for path in cfg.inputs:
                s = cfg.settings_for(path)
                t = time.perf_counter()
                part = load_part(path, s.import_settings)
                stages = {"import": time.perf_counter() - t}
                t = time.perf_counter()
                result = solve(part, s.solve_options)
                stages["solve"] = time.perf_counter() - t
                t = time.perf_counter()
                result = with_plate(result, s.plate)
                stages["plate"] = time.perf_counter() - t
                for rep in reps:
                    t = time.perf_counter()
                    rep.write(result, Path(tmp) / f"x{rep.suffix}", ReportContext(path))
                    stages[f"report {rep.name}"] = time.perf_counter() - t
                if k:  # the first round warms caches and imports
                    n += 1
                    for key, v in stages.items():
                        totals[key] = totals.get(key, 0.0) + v
    return {k: v / n for k, v in totals.items()}


def _burn(n: int) -> float:
    t = time.perf_counter()
    s = 0
    for i in range(n):
        s += i * i
    return time.perf_counter() - t


def available_parallelism(workers: int) -> float:
    """How many cores this run really gets: ``workers`` CPU-bound processes
    against one (a shared or throttled machine gives less than ``workers``)."""
    from multiprocessing import get_context

    n = 3_000_000
    one = min(_burn(n) for _ in range(2))
    with get_context("forkserver").Pool(workers) as pool:
        many = max(pool.map(_burn, [n] * workers))
    return workers * one / many


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=int, default=200)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--settings", choices=[*SETTINGS, "both"], default="both")
    args = ap.parse_args()
    names = list(SETTINGS) if args.settings == "both" else [args.settings]
    print(f"{args.parts} parts (copies of {len(list(SAMPLES.glob('*.dxf')))} samples), "
          f"{os.cpu_count()} CPUs, process workers: {args.workers}\n")
    par = available_parallelism(args.workers)
    print(f"available parallelism: {par:.2f} of {args.workers} (CPU-bound processes, "
          "pure Python); the speed-up cannot exceed it\n")
    print(f"{'settings':<9} {'executor':<9} {'seconds':>8} {'parts/s':>8} {'speed-up':>8} "
          f"{'failed':>6}")
    for name in names:
        with tempfile.TemporaryDirectory(prefix="fixturegen-bench-") as tmp:
            folder = Path(tmp)
            make_parts(folder, args.parts)
            t_serial, f1 = run(folder, "serial", 1, SETTINGS[name])
            t_proc, f2 = run(folder, "process", args.workers, SETTINGS[name])
        for ex, t, f in (("serial", t_serial, f1), ("process", t_proc, f2)):
            print(f"{name:<9} {ex:<9} {t:8.1f} {args.parts / t:8.2f} "
                  f"{t_serial / t:8.2f} {f:>6}", flush=True)
    print("\nper-part stage times, one process (mean over the samples):")
    for name in names:
        stages = breakdown(SETTINGS[name])
        total = sum(stages.values())
        cells = ", ".join(f"{k} {v * 1000:.0f} ms ({100 * v / total:.0f} %)"
                          for k, v in stages.items())
        print(f"  {name}: {total * 1000:.0f} ms = {cells}")


if __name__ == "__main__":
    main()

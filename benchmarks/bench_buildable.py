"""Buildable to tolerance: what the process rules and the required hole zone cost.

For every part of the solver benchmark set, the default solve (process
defaults: profile tolerance 0.1 mm, zone 0.05 mm, web 2 mm) and a table of

- Q1 of the zone-0 row (the rules alone, no zone required),
- Q1 at the required zone (``quality.final``) and its ratio to the zone-0 row,
- both as a share of the best known Q1 without any process rule
  (benchmarks/reference_q1.json, the same 6 mm pins, no clearance or web),
- the smallest certified hole zone, whether the part is buildable, how many
  searches it took, the whole solve's seconds and the first search's alone.

    python benchmarks/bench_buildable.py [--seed N] [--unseen]

``--unseen``: instead, random chains the solver was never tuned on (n = 1..8,
30 to 200 mm across, arc edges), built in code and drawn to DXF files read by
the importer (in inches, with keep-outs), a summary for each; their best
known Q1 without rules comes from ``reference.py --unseen``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

from solver_parts import benchmark_parts, unseen_parts

from fixturegen import SolveOptions, solve

HERE = Path(__file__).resolve().parent


def search_seconds(part, options: SolveOptions) -> float:
    """Seconds of the first search alone (frame, candidates, certificate, the
    discrete search and its refinement), as solve() runs it first."""
    from fixturegen.buildable import Process
    from fixturegen.problem import Problem
    from fixturegen.solver import certify, search

    t = time.perf_counter()
    problem = Problem.of(part, Process.of(None).rules(options))
    search(problem, certify(problem), t)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--unseen", action="store_true", help="random chains never tuned on")
    args = ap.parse_args()
    if args.unseen:
        unseen(args.seed)
        return
    ref = json.loads((HERE / "reference_q1.json").read_text())
    print(f"{'part':14s} {'n':>2s} {'Q1 zone 0':>10s} {'Q1 req':>10s} {'req/z0':>7s} "
          f"{'z0/best':>8s} {'req/best':>8s} {'min zone':>8s} {'ok':>3s} {'s':>6s} "
          f"{'search':>6s}")
    ratios, best_ratios, secs, oks, searches = [], [], [], 0, []
    for part in benchmark_parts():
        t = time.perf_counter()
        r = solve(part, SolveOptions(seed=args.seed))
        dt = time.perf_counter() - t
        searches.append(search_seconds(part, SolveOptions(seed=args.seed)))
        z0 = dict(r.tradeoff).get(0.0, float("nan"))
        best = ref.get(part.name, {}).get("q1")
        zone = r.plate.min_zone if r.plate is not None else None
        ok = bool(r.buildable and r.buildable.ok)
        oks += ok
        ratios.append(r.quality_final / z0)
        secs.append(dt)
        if best:
            best_ratios.append(r.quality_final / best)
        print(f"{part.name:14s} {part.n:2d} {z0:10.5f} {r.quality_final:10.5f} "
              f"{r.quality_final / z0:7.3f} "
              f"{(z0 / best if best else float('nan')):8.3f} "
              f"{(r.quality_final / best if best else float('nan')):8.3f} "
              f"{zone if zone is not None else float('nan'):8.3f} {'yes' if ok else 'no':>3s} "
              f"{dt:6.2f} {searches[-1]:6.2f}")
    print(f"\nbuildable {oks}/{len(secs)}; Q1 at the requirement / zone-0 row: median "
          f"{statistics.median(ratios):.3f}, worst {min(ratios):.3f}; / best known without "
          f"rules: median {statistics.median(best_ratios):.3f}, worst {min(best_ratios):.3f}; "
          f"solve seconds: median {statistics.median(secs):.2f}, slowest {max(secs):.2f}; "
          f"first search: median {statistics.median(searches):.2f}")


def measured_rules(part, result, zone: float) -> tuple[float, float]:
    """The smallest gap (mm) from a pin to a link it does not touch, and the
    smallest web between two pin holes drilled ``zone`` apart off their
    places, measured here from the part's own outlines (shapely), not by the
    solver's check."""
    from shapely import Point

    gaps, webs = [math.inf], [math.inf]
    for a, lc in enumerate(result.locators):
        pin = Point(lc.pin_center)
        gaps += [link.polygon.distance(pin) - 0.5 * lc.pin_diameter
                 for i, link in enumerate(part.links) if i != lc.link - 1]
        webs += [math.dist(lc.pin_center, other.pin_center)
                 - 0.5 * (lc.pin_diameter + other.pin_diameter) - zone
                 for other in result.locators[a + 1:]]
    return min(gaps), min(webs)


def unseen(seed: int) -> None:
    ref = json.loads((HERE / "reference_q1.json").read_text())
    print(f"{'part':52s} {'n':>2s} {'Q1 zone 0':>10s} {'Q1 req':>10s} {'req/z0':>7s} "
          f"{'z0/best':>8s} {'req/best':>8s} {'min zone':>8s} {'gap':>6s} {'web':>6s} "
          f"{'ok':>3s} {'s':>6s} {'search':>6s}")
    rows: dict[str, list[tuple[float, ...]]] = {"built in code": [], "drawings": []}
    for part in unseen_parts():
        t = time.perf_counter()
        r = solve(part, SolveOptions(seed=seed))
        dt = time.perf_counter() - t
        search = search_seconds(part, SolveOptions(seed=seed))
        z0 = dict(r.tradeoff).get(0.0, float("nan"))
        best = ref.get(part.name, {}).get("q1", float("nan"))
        zone = r.plate.min_zone if r.plate is not None else None
        ok = bool(r.buildable and r.buildable.ok)
        group = "drawings" if part.name.startswith("drawn") else "built in code"
        gap, web = measured_rules(part, r, 0.05)
        rows[group].append((r.quality_final / z0, r.quality_final / best, z0 / best, dt, search,
                            float(ok), zone if zone is not None else 0.0, gap, web))
        print(f"{part.name:52s} {part.n:2d} {z0:10.5f} {r.quality_final:10.5f} "
              f"{r.quality_final / z0:7.3f} {z0 / best:8.3f} {r.quality_final / best:8.3f} "
              f"{zone if zone is not None else float('nan'):8.3f} {gap:6.2f} {web:6.2f} "
              f"{'yes' if ok else 'no':>3s} {dt:6.2f} {search:6.2f}")
    for group, got in rows.items():
        if not got:
            continue
        cols = [list(c) for c in zip(*got, strict=True)]
        req_z0, req_best, z0_best, secs, searches, oks, zones, gaps, webs = cols
        print(f"\n{group}: buildable {int(sum(oks))}/{len(got)}, smallest zone "
              f"{min(zones):.3f}, pin gap {min(gaps):.2f} mm, web {min(webs):.2f} mm; Q1 at "
              f"the requirement / zone-0 row: median "
              f"{statistics.median(req_z0):.3f}, worst {min(req_z0):.3f}; / best known without "
              f"rules: median {statistics.median(req_best):.3f}, worst {min(req_best):.3f}; "
              f"zone-0 row / best known: median {statistics.median(z0_best):.3f}; solve "
              f"seconds: median {statistics.median(secs):.2f}; first search: median "
              f"{statistics.median(searches):.2f}")


if __name__ == "__main__":
    main()

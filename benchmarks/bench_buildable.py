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


def measure(part, seed: int, ref: dict) -> dict:
    """One part's default solve: Q1 of the zone-0 row and at the requirement,
    the best known without rules (nan when none), the smallest zone, whether
    it is buildable, the solve's and the first search's seconds."""
    t = time.perf_counter()
    r = solve(part, SolveOptions(seed=seed))
    dt = time.perf_counter() - t
    return {"result": r, "z0": dict(r.tradeoff).get(0.0, float("nan")), "q": r.quality_final,
            "best": ref.get(part.name, {}).get("q1") or float("nan"),
            "zone": r.plate.min_zone if r.plate is not None else None,
            "ok": bool(r.buildable and r.buildable.ok), "s": dt,
            "search": search_seconds(part, SolveOptions(seed=seed))}


def _columns(m: dict) -> str:
    """The table's columns after the part's name and n."""
    zone = m["zone"] if m["zone"] is not None else float("nan")
    return (f"{m['z0']:10.5f} {m['q']:10.5f} {m['q'] / m['z0']:7.3f} "
            f"{m['z0'] / m['best']:8.3f} {m['q'] / m['best']:8.3f} {zone:8.3f}")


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
    got = []
    for part in benchmark_parts():
        m = measure(part, args.seed, ref)
        got.append(m)
        print(f"{part.name:14s} {part.n:2d} {_columns(m)} {'yes' if m['ok'] else 'no':>3s} "
              f"{m['s']:6.2f} {m['search']:6.2f}")
    ratios = [m["q"] / m["z0"] for m in got]
    best_ratios = [m["q"] / m["best"] for m in got if not math.isnan(m["best"])]
    secs = [m["s"] for m in got]
    print(f"\nbuildable {sum(m['ok'] for m in got)}/{len(got)}; Q1 at the requirement / "
          f"zone-0 row: median {statistics.median(ratios):.3f}, worst {min(ratios):.3f}; / best "
          f"known without rules: median {statistics.median(best_ratios):.3f}, worst "
          f"{min(best_ratios):.3f}; solve seconds: median {statistics.median(secs):.2f}, "
          f"slowest {max(secs):.2f}; first search: median "
          f"{statistics.median(m['search'] for m in got):.2f}")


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
        m = measure(part, seed, ref)
        group = "drawings" if part.name.startswith("drawn") else "built in code"
        gap, web = measured_rules(part, m["result"], 0.05)
        rows[group].append((m["q"] / m["z0"], m["q"] / m["best"], m["z0"] / m["best"], m["s"],
                            m["search"], float(m["ok"]),
                            m["zone"] if m["zone"] is not None else 0.0, gap, web))
        print(f"{part.name:52s} {part.n:2d} {_columns(m)} {gap:6.2f} {web:6.2f} "
              f"{'yes' if m['ok'] else 'no':>3s} {m['s']:6.2f} {m['search']:6.2f}")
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

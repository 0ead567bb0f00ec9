"""A heavy reference search: the best Q1 we can find per benchmark part.

Per part and per seed: candidates every 1 mm along every outline
(or twice the default density, whichever is denser), 8x the
default starts, restarts and kicks (2,048 random force-closure-seeking starts,
256 climbers, exact best-improvement polish over the whole single-swap
neighbourhood by rank-one updates, iterated local search), then the solver's
continuous refinement (coordinate pattern search along each outline and the
joint SLSQP on the epigraph). The best over the seeds and over a second pass
at the default candidate density is kept. Same pin diameter (6 mm) and the
same candidate rules as the default solve, so the ratio default / reference
is a fair gap.

Results are cached in ``benchmarks/reference_q1.json`` (part name -> Q1,
locator points, seeds, seconds); ``--force`` recomputes.

Run: ``nice python benchmarks/reference.py [--seeds 3] [--force]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from solver_parts import benchmark_parts  # noqa: E402

from fixturegen import SolveOptions, solve  # noqa: E402

CACHE = Path(__file__).resolve().parent / "reference_q1.json"


def reference(part, seeds: int) -> dict:
    t0 = time.perf_counter()
    total = sum(loop.length for lk in part.links for loop in lk.loops)
    best = None
    runs = []
    for dense in (True, False):
        for seed in range(seeds):
            opts = SolveOptions(seed=1000 + seed, tolerances=False, starts=2048, restarts=256,
                                kicks=256,
                                candidates=max(4000, int(total)) if dense else 2000)
            r = solve(part, opts)
            runs.append(r.quality_final)
            if best is None or r.quality_final > best.quality_final:
                best = r
    assert best is not None
    return {"n": part.n, "q1": best.quality_final, "candidates": best.candidates,
            "runs": runs, "seconds": time.perf_counter() - t0,
            "locators": [list(lc.point) for lc in best.locators]}


def load() -> dict:
    return json.loads(CACHE.read_text()) if CACHE.exists() else {}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--force", action="store_true")
    args = ap.parse_args()
    cache = {} if args.force else load()
    for part in benchmark_parts():
        if part.name in cache:
            continue
        cache[part.name] = reference(part, args.seeds)
        print(f"{part.name}: Q1 {cache[part.name]['q1']:.6g} "
              f"({cache[part.name]['seconds']:.0f} s)", flush=True)
        tmp = CACHE.with_suffix(".tmp")
        tmp.write_text(json.dumps(cache, indent=1, sort_keys=True))
        tmp.replace(CACHE)


if __name__ == "__main__":
    main()

"""A heavy reference search: the best Q1 we can find per benchmark part.

Per part and per seed: candidates every 1 mm along every outline
(or twice the default density, whichever is denser), 8x the
default starts, restarts and kicks (2,048 random force-closure-seeking starts,
256 climbers, exact best-improvement polish over the whole single-swap
neighbourhood by rank-one updates), 8 rounds of iterated local search
instead of 2 to 4, then the continuous refinement of the 12 best distinct
optima (pattern search along each outline, then the joint LP refinement on
the epigraph, each optimum climbed to its end) instead of 8 screened and 2
finished. The best over the seeds and over a second pass at the default
candidate density is kept. Same pin diameter (6 mm) and the same candidate
rules as the default solve, so the ratio default / reference is a fair gap.

Best known never falls: an entry cached by an older method (``METHOD``) is
searched again and replaced only where the new search beats it, and
``bench_quality.py`` takes the larger of this and anything it measures.

Results are cached in ``benchmarks/reference_q1.json`` (part name -> Q1,
locator points, the Q1 of every run, seconds, method); ``--force`` starts
from nothing.

Run: ``nice python benchmarks/reference.py [--seeds 3] [--force] [--unseen]``
(``--unseen``: the random chains of ``solver_parts.unseen_parts`` instead, never
tuned on, for ``bench_buildable.py --unseen``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from solver_parts import benchmark_parts, unseen_parts  # noqa: E402

from fixturegen import SolveOptions  # noqa: E402
from fixturegen.climb import Effort, default_search  # noqa: E402
from fixturegen.mechanics import simplex_quality  # noqa: E402
from fixturegen.problem import Problem  # noqa: E402
from fixturegen.refine import refine  # noqa: E402
from fixturegen.solver import certify  # noqa: E402

CACHE = Path(__file__).resolve().parent / "reference_q1.json"
#: version of the reference method; a cached entry of an older one is searched
#: again and kept only where the new search beats it (best known never falls).
#: 3: the default search's starts touch every link and its best ends climb on
#: with a wider screen, so the heavy search has both too
METHOD = 3


def _heavy(part, opts: SolveOptions, rounds: int) -> tuple[float, list]:
    """One heavy search: the default pipeline with ``rounds`` rounds of
    iterated local search and 12 optima refined (every one finished)."""
    problem = Problem.of(part, opts)
    pool = certify(problem)
    found = default_search(pool, problem.k, Effort(opts.seed, opts.restarts, opts.max_iterations,
                                                   opts.kicks, opts.starts, polish=12,
                                                   rounds=rounds))
    chosen, found = refine(problem, found, top=12, finish=12)
    q = simplex_quality(problem.wrench_of(chosen))
    return q, chosen.points.tolist()


def reference(part, seeds: int, old: dict | None) -> dict:
    t0 = time.perf_counter()
    total = sum(loop.length for lk in part.links for loop in lk.loops)
    best_q, best_pts = (old["q1"], old["locators"]) if old else (-1.0, [])
    runs = list(old["runs"]) if old else []
    for dense in (True, False):
        for seed in range(seeds):
            opts = SolveOptions(seed=1000 + seed, tolerances=False, starts=2048, restarts=256,
                                kicks=256,
                                candidates=max(4000, int(total)) if dense else 2000)
            q, pts = _heavy(part, opts, rounds=8)
            runs.append(q)
            if q > best_q:
                best_q, best_pts = q, pts
    return {"n": part.n, "q1": best_q, "runs": runs,
            "seconds": time.perf_counter() - t0 + (old["seconds"] if old else 0.0),
            "locators": best_pts}


def shape_of(part) -> str:
    """A fingerprint of the part's geometry (links, outline length, area,
    hinges), so a cached best of a part that has since changed is not kept."""
    length = sum(loop.length for lk in part.links for loop in lk.loops)
    area = sum(lk.polygon.area for lk in part.links)
    hinges = ";".join(f"{h.point[0]:.6f},{h.point[1]:.6f}" for h in part.hinges)
    return f"{part.n}:{length:.6f}:{area:.6f}:{hinges}"


def load() -> dict:
    return json.loads(CACHE.read_text()) if CACHE.exists() else {}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--force", action="store_true")
    ap.add_argument("--unseen", action="store_true", help="the random chains never tuned on")
    args = ap.parse_args()
    cache = {} if args.force else load()
    for part in unseen_parts() if args.unseen else benchmark_parts():
        old = cache.get(part.name)
        if old is not None and old.get("shape") != shape_of(part):
            old = None  # the part itself changed: its old best says nothing of it
        if old is not None and old.get("method", 1) >= METHOD:
            continue
        cache[part.name] = {**reference(part, args.seeds, old), "method": METHOD,
                            "shape": shape_of(part)}
        print(f"{part.name}: Q1 {cache[part.name]['q1']:.6g} "
              f"({cache[part.name]['seconds']:.0f} s)", flush=True)
        tmp = CACHE.with_suffix(".tmp")
        tmp.write_text(json.dumps(cache, indent=1, sort_keys=True))
        tmp.replace(CACHE)


if __name__ == "__main__":
    main()

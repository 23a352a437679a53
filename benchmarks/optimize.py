"""Evaluations per second of ``shapemotion optimize`` on 1 and 2 workers.

Run: python benchmarks/optimize.py [--budget N] [--repeats N]

Runs :func:`shapemotion.optimize.optimize` on ``scenarios/two-posts.toml``
(5 variables, swept-area objective, clearance margin 0.05) with ``workers=1``
(in this process) and ``workers=2`` (a process pool, its start-up included),
interleaved, and prints the median evaluations per second of each and their
ratio, for

- the whole run (what a user waits for: pool start-up, the serial baseline and
  Nelder–Mead polish, and the final reruns and figure, which do not parallelise),
- the differential-evolution generations alone (the part that runs on the workers).

It also checks that both worker counts give the same history, and prints the
load average: other processes on the two cores slow the 2-worker runs most.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "two-posts.toml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=60, help="evaluations per run (default 60)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per worker count (>= 1)")
    args = ap.parse_args(argv)

    from shapemotion import optimize as opt
    from shapemotion.optimize import search
    from shapemotion.scenario import load_scenario

    sc = load_scenario(SCENARIO)
    problem = opt.problem_from(sc, budget=args.budget)

    # Time the DE generations: the recorder's map calls (several candidates each).
    de = {"t": 0.0, "n": 0}
    real_de_map = search.Recorder.de_map

    def timed_de_map(self, func, iterable):
        before = len(self.history)
        t0 = time.perf_counter()
        try:
            return real_de_map(self, func, iterable)
        finally:
            de["t"] += time.perf_counter() - t0
            de["n"] += len(self.history) - before

    search.Recorder.de_map = timed_de_map

    total = {1: [], 2: []}
    gens = {1: [], 2: []}
    histories = {}
    with tempfile.TemporaryDirectory() as tmp:
        opt.optimize(
            sc,
            out=Path(tmp) / "warm",
            problem=problem.__class__(**{**problem.__dict__, "budget": 2}),
            progress=False,
        )  # imports, caches
        for r in range(max(1, args.repeats)):
            for workers in (1, 2):
                de.update(t=0.0, n=0)
                t0 = time.perf_counter()
                res = opt.optimize(
                    sc,
                    out=Path(tmp) / f"w{workers}-{r}",
                    problem=problem,
                    workers=workers,
                    progress=False,
                )
                dt = time.perf_counter() - t0
                total[workers].append(res.evaluations / dt)
                gens[workers].append(de["n"] / de["t"] if de["t"] else float("nan"))
                histories.setdefault(workers, res.history)
                print(
                    f"  run {r + 1}, {workers} worker(s): {res.evaluations} evaluations in "
                    f"{dt:.2f} s ({de['n']} in DE generations, {de['t']:.2f} s); best "
                    f"{res.best.objective if res.best else None}",
                    file=sys.stderr,
                )

    search.Recorder.de_map = real_de_map
    m1, m2 = statistics.median(total[1]), statistics.median(total[2])
    g1, g2 = statistics.median(gens[1]), statistics.median(gens[2])
    print(
        f"scenario {SCENARIO.name}, budget {args.budget}, {len(problem.variables)} variables, "
        f"{max(1, args.repeats)} run(s) per worker count (medians)"
    )
    print(
        f"whole run:       1 worker {m1:6.2f} eval/s, 2 workers {m2:6.2f} eval/s, "
        f"ratio {m2 / m1:.2f}"
    )
    print(
        f"DE generations:  1 worker {g1:6.2f} eval/s, 2 workers {g2:6.2f} eval/s, "
        f"ratio {g2 / g1:.2f}"
    )
    same = histories[1] == histories[2]
    print(f"same history with 1 and 2 workers: {'yes' if same else 'NO'}")
    print(f"load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} CPUs)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

"""Throughput of comparison studies on 1 and 2 workers (issue: compare).

Run: python benchmarks/study.py [--repeats N]

Times ``study.run_study`` on the 5 e x 3 weight-set grid of
``scenarios/narrow-gap.toml`` with ``workers=1`` (in this process) and
``workers=2`` (a process pool, its start-up included), interleaved, and
prints the median rows/s of each and their ratio (target: 2 workers >= 1.7x).

To explain a ratio below target it also prints what bounds it: the pool
start-up alone, the spread of the per-row times (15 rows on 2 workers cannot
split evenly; the bound is the makespan of handing rows out in grid order,
which is what the pool does), the CPU time per row with 1 and 2 workers
(equal when the pool adds no work: no re-imports, no pickling cost) and the
load average (other processes on the two cores take time from the workers
but hardly from the 1-worker run).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "narrow-gap.toml"
E = (0.1, 0.3, 0.5, 0.8, 1.0)
WEIGHTS = ((1.0, 1.0, 1.0), (1.0, 0.25, 1.0), (1.0, 5.0, 1.0))


def _noop(x):
    return x


def _cpu() -> float:
    """CPU seconds of this process and of its finished (joined) children."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def greedy_makespan(durations, workers: int) -> float:
    """Finish time of handing tasks out in order to the first free worker."""
    free = [0.0] * workers
    for d in durations:
        k = free.index(min(free))
        free[k] += d
    return max(free)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="runs per worker count (>= 3)")
    args = ap.parse_args(argv)
    repeats = max(3, args.repeats)

    from shapemotion import study
    from shapemotion.scenario import load_scenario

    sc = load_scenario(SCENARIO)
    points = study.grid_points(sc, e=E, weights=WEIGHTS)
    rows = sum(len(study.point_movers(sc, p)) for p in points)

    # Per-row times, serially, after one warm-up row.
    study.run_point(sc, points[0])
    per_row = []
    for p in points:
        t0 = time.perf_counter()
        study.run_point(sc, p)
        per_row.append(time.perf_counter() - t0)

    times: dict[int, list[float]] = {1: [], 2: []}
    cpu: dict[int, list[float]] = {1: [], 2: []}
    reference = None
    for _ in range(repeats):
        for workers in (1, 2):
            c0 = _cpu()
            t0 = time.perf_counter()
            res = study.run_study(sc, points, workers=workers, progress=False)
            times[workers].append(time.perf_counter() - t0)
            cpu[workers].append(_cpu() - c0)
            if reference is None:
                reference = res.rows
            elif res.rows != reference:
                print("error: rows differ between runs", file=sys.stderr)
                return 1

    startup = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        with study.executor_map(workers=2) as pmap:
            pmap(_noop, [0, 1])
        startup.append(time.perf_counter() - t0)

    rate = {w: rows / statistics.median(t) for w, t in times.items()}
    ratio = rate[2] / rate[1]
    serial = sum(per_row)
    bound = serial / greedy_makespan(per_row, 2)
    print(
        f"study throughput, {SCENARIO.name}, {len(E)} e x {len(WEIGHTS)} weight sets = "
        f"{rows} rows, medians of {repeats} runs"
    )
    print(
        f"  1 worker : {rate[1]:7.2f} rows/s  ({statistics.median(times[1]):.3f} s; "
        f"runs {', '.join(f'{t:.2f}' for t in times[1])})"
    )
    print(
        f"  2 workers: {rate[2]:7.2f} rows/s  ({statistics.median(times[2]):.3f} s; "
        f"runs {', '.join(f'{t:.2f}' for t in times[2])})"
    )
    print(f"  ratio    : {ratio:.2f}x  (target >= 1.7x)")
    print(
        f"  bounds   : pool start-up + shutdown {statistics.median(startup) * 1e3:.0f} ms; "
        f"rows {min(per_row) * 1e3:.0f}-{max(per_row) * 1e3:.0f} ms "
        f"(sum {serial:.2f} s), best ratio for grid-order scheduling {bound:.2f}x; "
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    c1, c2 = (statistics.median(cpu[w]) / rows * 1e3 for w in (1, 2))
    print(
        f"  CPU/row  : 1 worker {c1:.0f} ms, 2 workers {c2:.0f} ms (parent + workers); "
        f"equal CPU but a low ratio means the cores were busy with other work"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

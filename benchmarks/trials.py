"""Trials: runs/s on 1 and 2 workers, per-run overhead, and peak memory against rows.

Run: python benchmarks/trials.py [--scenes N] [--repeats R]

1. Throughput: ``trials.run_trials`` on the first N scenes (default 64, two settings) of
   ``tests/trials/small-family.toml`` with 1 worker (this process) and 2 workers (one
   process pool for the run, its start-up included), interleaved; the median runs/s of each
   and their ratio (target: 2 workers >= 1.8x).
2. Overhead: in this process, ``trials.evaluate_scene`` (drawing the scene, the
   preflight, the run, the row) against ``pipeline.run_scenario`` alone on the same
   scenes and settings, interleaved; the median of the relative difference (target
   <= 10 %).
3. Memory: the peak resident memory of this process (``ru_maxrss`` of a fresh child
   process) for 1,000 and 10,000 rows streamed to Parquet and summarised. The rows
   come from a stand-in for ``evaluate_scene`` that returns rows of the real schema at
   once, so what is measured is what grows with the number of rows (batches, the
   writer, the resume mask and the summary), not the pipeline, whose memory is per run
   (target: the same within 50 MB).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FAMILY = ROOT / "tests" / "trials" / "small-family.toml"
RTOL = 0.1


def _plan(scenes: int):
    from shapemotion import trials

    base, fam = trials.load_family(FAMILY)
    return trials.TrialPlan(base, replace(fam, scenes=scenes), swept_rtol=RTOL)


def throughput(scenes: int, repeats: int) -> dict:
    from shapemotion import trials

    plan = _plan(scenes)
    rates: dict[int, list[float]] = {1: [], 2: []}
    cpu: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(repeats):
        for workers in (1, 2):
            with tempfile.TemporaryDirectory() as d:
                t, c = time.perf_counter(), _cpu()
                trials.run_trials(plan, Path(d), workers=workers)
                rates[workers].append(plan.family.rows / (time.perf_counter() - t))
                cpu[workers].append((_cpu() - c) / plan.family.rows)
    one, two = statistics.median(rates[1]), statistics.median(rates[2])
    return {
        "runs_per_s_1": one,
        "runs_per_s_2": two,
        "ratio": two / one,
        # equal when the pool adds no work: a low ratio is then the other load on the cores
        "cpu_s_per_run_1": statistics.median(cpu[1]),
        "cpu_s_per_run_2": statistics.median(cpu[2]),
    }


def _cpu() -> float:
    """CPU seconds of this process and of its finished (joined) children."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def overhead(scenes: int, repeats: int) -> dict:
    from shapemotion import trials
    from shapemotion.pipeline import run_scenario

    plan = _plan(scenes)
    fam = plan.family
    ratios = []
    for _ in range(repeats):
        for k in range(scenes):
            t = time.process_time()
            trials.evaluate_scene(plan, k)
            with_rows = time.process_time() - t
            sc = trials.scene(plan.base, fam, k)
            runs = [trials.setting_scenario(sc, fam, s) for s in fam.settings]
            t = time.process_time()
            for r in runs:
                run_scenario(r, swept_rtol=RTOL)
            plain = time.process_time() - t
            ratios.append(with_rows / plain - 1)
    return {"overhead_median": statistics.median(ratios)}


def _fake_rows(plan, k):
    """Rows of the real schema without a run (for the memory measurement only)."""
    return [
        {
            "scene": k,
            "setting": j,
            "e": 0.1 if j == 0 else 1.0,
            "collided": bool((k + j) % 3 == 0),
            "first_contact_s": 0.5,
            "clearance": 0.01 * (k % 50) - 0.2,
            "swept_area": 10.0 + 0.001 * k + j,
            "swept_area_lower": 9.9,
            "swept_area_upper": 10.1,
            "path_length": 8.0,
            "object_norm_length": 8.1,
            "peak_speed": 3.0,
            "status": "ok",
        }
        for j in range(len(plan.family.settings))
    ]


def _memory_child(rows: int) -> None:
    from shapemotion import trials
    from shapemotion.trials import run as run_module

    plan = _plan(rows // 2)
    run_module.evaluate_scene = _fake_rows
    with tempfile.TemporaryDirectory() as d:
        trials.trials(plan, Path(d), workers=1, batch=64)
    print(json.dumps({"maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def memory() -> dict:
    out = {}
    for rows in (1_000, 10_000):
        res = subprocess.run(
            [sys.executable, __file__, "--memory-child", str(rows)],
            capture_output=True,
            text=True,
            check=True,
        )
        out[f"peak_mb_{rows}"] = json.loads(res.stdout.strip().splitlines()[-1])["maxrss_mb"]
    out["peak_difference_mb"] = out["peak_mb_10000"] - out["peak_mb_1000"]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--memory-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_child:
        _memory_child(args.memory_child)
        return 0
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    t = time.perf_counter()
    result = {**memory(), **overhead(4, args.repeats), **throughput(args.scenes, args.repeats)}
    print(f"load average {os.getloadavg()[0]:.1f} after {time.perf_counter() - t:.0f} s")
    for k, v in result.items():
        print(f"{k}: {v:.4g}")
    ok = result["ratio"] >= 1.8 and result["overhead_median"] <= 0.10
    ok = ok and abs(result["peak_difference_mb"]) <= 50
    print("targets met" if ok else "a target missed (see above; the machine may be loaded)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

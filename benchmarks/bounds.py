"""Tightness and cost of the proven motion bound on the shipped scenarios (issue 16).

Run: python benchmarks/bounds.py

For every mover of every scenarios/*.toml (principal control poses, e, weights,
frame and samples from ``pipeline.prepare_mover``), over each default step (the
uniform samples): the proven travel bound ``Σ (piece width)·(sup |d'| +
r_max·|θ'|)`` from ``motion.enclosure``, with each step cut into ``k`` equal
pieces (k = 1, 2, 4), and the bound detection itself uses
(``sim.bound.TravelBound`` on the default grid, from the pipeline's
``Track.speed_bound``), against the true travel ``∫ |d'| + r_max·|θ'| ds``
measured as a chord sum on 4,096 sub-steps per step (a lower bound that has
converged to ~1e-7). Prints the distribution of proven / true (median, p90,
max; target max <= 1.5) and the median time per step of the bound (one core).
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

import numpy as np

from shapemotion import sim
from shapemotion.motion.enclosure import CasteljauEnclosure, step_travel
from shapemotion.motion.kind_enclosure import speed_bound
from shapemotion.pipeline import prepare_mover
from shapemotion.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
DENSE = 4096
PIECES = (1, 2, 4)
REPEATS = 5


def true_travel(enc: CasteljauEnclosure, s: np.ndarray, r_max: float) -> np.ndarray:
    """Chord sums on DENSE sub-steps per step: converged lower bounds on the travel."""
    out = np.empty(len(s) - 1)
    f = np.linspace(0.0, 1.0, DENSE + 1)
    for k in range(len(s) - 1):
        p = enc.poses_at(s[k] + (s[k + 1] - s[k]) * f)
        d = np.diff(p, axis=0)
        out[k] = np.sum(np.hypot(d[:, 0], d[:, 1]) + r_max * np.abs(d[:, 2]))
    return out


def main():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    ratios = {k: [] for k in (*PIECES, "sim")}
    per_step = {k: [] for k in (*PIECES, "sim")}
    print(
        f"{'scenario/mover':<34} {'steps':>5} "
        + " ".join(f"{'max k=' + str(k):>9}" for k in PIECES)
        + "   max sim"
    )
    for path in sorted(SCENARIOS.glob("*.toml")):
        sc = load_scenario(path)
        for mover in sc.movers:
            p = prepare_mover(mover)
            m = p.motion
            enc = m.enclosure  # the proven enclosure of the mover's kind and frame
            s = np.linspace(0.0, 1.0, m.samples)
            true = true_travel(enc, s, p.body.r_max)
            row = []
            for k in PIECES:
                proven = step_travel(enc, s, p.body.r_max, pieces=k)
                moving = true > 1e-12
                r = proven[moving] / true[moving]
                assert np.all(r >= 1.0 - 1e-7), (path.name, mover.name, r.min())
                ratios[k].extend(r.tolist())
                times = []
                for _ in range(REPEATS):
                    t0 = time.perf_counter()
                    step_travel(enc, s, p.body.r_max, pieces=k)
                    times.append(time.perf_counter() - t0)
                per_step[k].append(statistics.median(times) / (len(s) - 1))
                row.append(float(r.max()))
            # what detection uses: the pipeline's speed bound on the first grid
            senc = m.enclosure
            track = sim.Track(
                p.name,
                p.body.pieces,
                p.body.r_max,
                m.poses_at,
                m.samples,
                1.0,
                speed_bound=lambda a, b, r, enc=senc: speed_bound(enc, a, b, r),
            )
            proven = sim.bound.TravelBound(track, s, p.body.r_max).steps
            r = proven[moving] / true[moving]
            assert np.all(r >= 1.0 - 1e-7), (path.name, mover.name, r.min())
            ratios["sim"].extend(r.tolist())
            times = []
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                sim.bound.TravelBound(track, s, p.body.r_max)
                times.append(time.perf_counter() - t0)
            per_step["sim"].append(statistics.median(times) / (len(s) - 1))
            row.append(float(r.max()))
            name = f"{path.stem}/{mover.name}"
            print(f"{name:<34} {len(s) - 1:>5} " + " ".join(f"{x:9.4f}" for x in row))
    print()
    for k in (*PIECES, "sim"):
        r = np.asarray(ratios[k])
        us = 1e6 * statistics.median(per_step[k])
        print(
            f"k = {k}: proven/true over {len(r)} steps: median {np.median(r):.4f}, "
            f"p90 {np.percentile(r, 90):.4f}, max {r.max():.4f}; "
            f"{us:.1f} µs per step (median over movers)"
        )
    print("target: max <= 1.5 (the sim row is what detection and clearance use)")


if __name__ == "__main__":
    main()

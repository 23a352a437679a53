"""Tightness and cost of the proven motion bound on the shipped scenarios (issue 16).

Run: python benchmarks/bounds.py [--random-only]

Also (``random_motions``): 60 seeded random motions with few samples (3–5 samples,
Bézier of degree 2–6, B-spline of degree 5, e in [0.02, 0.1], frames start/world/pair,
weights within ×25): the proven speed of each first-grid step (``speed_bound``, tight
pieces) against its true supremum, sampled on 4,000 points of the step's exact
derivative; prints median, p90 and max of proven / true.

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


def _random_motion(rng, k: int):
    kind = ("bezier", "bspline")[k % 2]
    n = int(rng.integers(3, 8)) if kind == "bezier" else int(rng.integers(6, 9))
    ctrl = np.column_stack(
        [np.cumsum(rng.normal(0, 3, (n, 2)), axis=0), np.cumsum(rng.uniform(-2.2, 2.2, n))]
    )
    w = np.exp(rng.uniform(0.0, np.log(25.0), n))
    kw = {"e": float(rng.uniform(0.02, 0.1)), "weights": w / w.min()}
    kw["frame"] = str(rng.choice(["start", "world", "pair"]))
    if kind == "bspline":
        kw["degree"] = 5
    return kind, ctrl, kw, int(rng.integers(3, 6))


def random_motions(count: int = 60, r_max: float = 1.0) -> None:
    from shapemotion.errors import InputError
    from shapemotion.motion.dispatch import motion_poses
    from shapemotion.motion.kind_enclosure import motion_enclosure

    rng = np.random.default_rng(2026)
    ratios, times, refused = [], [], 0
    for k in range(count):
        kind, ctrl, kw, samples = _random_motion(rng, k)
        try:
            motion_poses(kind, ctrl, np.linspace(0, 1, 2001), **kw)
            enc = motion_enclosure(kind, ctrl, **kw)
            s = np.linspace(0.0, 1.0, samples)
            t0 = time.perf_counter()
            proven = speed_bound(enc, s[:-1], s[1:], r_max)
            times.append(time.perf_counter() - t0)
        except InputError:  # a vanishing denominator: no motion to bound
            refused += 1
            continue
        for a, b, p in zip(s[:-1], s[1:], proven, strict=True):
            q = np.linspace(a, b, 4000)
            d = motion_poses(kind, ctrl, q, order=1, **kw)[1]
            true = float(np.max(np.hypot(d[:, 0], d[:, 1]) + r_max * np.abs(d[:, 2])))
            assert p >= true * (1 - 1e-9), (k, p, true)
            ratios.append(p / true)
    r = np.asarray(ratios)
    print(
        f"random motions: {count - refused} motions ({refused} refused), {len(r)} first-grid "
        f"steps: proven/true median {np.median(r):.3f}, p90 {np.percentile(r, 90):.3f}, "
        f"max {r.max():.3f}; speed_bound per motion median {statistics.median(times):.2f} s"
    )


if __name__ == "__main__":
    import sys

    if "--random-only" not in sys.argv:
        main()
    random_motions()

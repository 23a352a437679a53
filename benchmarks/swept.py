"""Swept area of a 1,000-sample motion (issue: swept area, target <= 20 ms).

Run: python benchmarks/swept.py

A 4 × 0.4 plank (4 vertices) on two 1,000-sample motions that translate and
turn: (a) straight, x 0 -> 20, y 0 -> 6, theta 0 -> -60°; (b) the paper's
two-pose shape-dependent motion P0 = (2, 4, 0°) -> P1 = (20, 10, -60°) with
e = 0.1 (the plank's own b/a) and weights (1, 0.25). For each, in the same run:
``swept_region(plank, poses)`` with default settings (the 1,000 poses as given;
this includes the half-grid comparison behind ``error_bound``) against the
naive ``shapely.union_all`` of the 1,000 sampled polygons, and the relative
error of both against a reference: ``swept_region`` on 32,001 samples of the
same motion. Also the adaptive path (``poses_at`` as a callable, defaults), and
the proven bracket ``area_bounds`` (``bracket=CasteljauEnclosure(...)``, default
``bracket_rtol = 1e-3``; target <= 20 ms) on the same 1,000 uniform samples,
against the same call without it; both motions are de Casteljau motions (the
straight one is e = 1 between its end poses), and the reference must lie inside.
Pinned to one core; medians of repeated runs, the machine is noisy.
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np
import shapely

from shapemotion import casteljau, vertices_at
from shapemotion.measure import swept_region
from shapemotion.motion.enclosure import CasteljauEnclosure

PLANK = np.array([[-2.0, -0.2], [2.0, -0.2], [2.0, 0.2], [-2.0, 0.2]])
N = 1_000
REFERENCE_SAMPLES = 32_001
REPEATS = 21
DEG = np.pi / 180


STRAIGHT = CasteljauEnclosure([[0.0, 0.0, 0.0], [20.0, 6.0, -60 * DEG]], e=1.0)
PAPER = CasteljauEnclosure([[2.0, 4.0, 0.0], [20.0, 10.0, -60 * DEG]], e=0.1, weights=[1.0, 0.25])


def straight(s):
    s = np.asarray(s, dtype=float)
    return np.column_stack([20 * s, 6 * s, -60 * DEG * s])


def paper(s):
    control = np.array([[2.0, 4.0, 0.0], [20.0, 10.0, -60 * DEG]])
    return casteljau(control, np.asarray(s, dtype=float), e=0.1, weights=[1.0, 0.25])


def median_ms(fn, repeats=REPEATS):
    fn()  # warm up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def naive(poses):
    return shapely.union_all(shapely.polygons(vertices_at(poses, PLANK))).area


def main():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    print(f"{N} samples, 4-vertex plank 4 x 0.4; medians of {REPEATS} runs on one core\n")
    print(f"{'motion':<10} {'method':<28} {'time':>9} {'rel. error':>11} {'error_bound':>12}")
    for name, motion, enc in (("straight", straight, STRAIGHT), ("paper", paper, PAPER)):
        poses = motion(np.linspace(0.0, 1.0, N))
        ref = swept_region(PLANK, motion, samples=REFERENCE_SAMPLES)

        ours = swept_region(PLANK, poses)
        t_ours = median_ms(lambda p=poses: swept_region(PLANK, p))
        t_naive = median_ms(lambda p=poses: naive(p))
        a_naive = naive(poses)
        adaptive = swept_region(PLANK, motion)
        t_adaptive = median_ms(lambda m=motion: swept_region(PLANK, m))

        rows = [
            ("swept_region(poses)", t_ours, ours.area, ours.error_bound),
            ("naive union_all of samples", t_naive, a_naive, None),
            (
                f"swept_region(callable) n={adaptive.samples}",
                t_adaptive,
                adaptive.area,
                adaptive.error_bound,
            ),
        ]
        plain = median_ms(lambda m=motion: swept_region(PLANK, m, samples=N))
        br = swept_region(PLANK, enc.poses_at, samples=N, bracket=enc)
        t_br = median_ms(lambda e=enc: swept_region(PLANK, e.poses_at, samples=N, bracket=e))
        lower, upper = br.area_bounds
        for label, t, area, bound in rows:
            err = abs(area - ref.area) / ref.area
            b = f"{bound / area:12.1e}" if bound is not None else f"{'-':>12}"
            print(f"{name:<10} {label:<28} {t:7.2f}ms {err:11.1e} {b}")
        inside = lower <= ref.area <= upper
        print(
            f"{name:<10} {'bracket, callable n=' + str(N):<28} {t_br:7.2f}ms "
            f"(without: {plain:.2f}ms) width {(upper - lower) / br.area:.1e} rel., "
            f"reference inside: {inside}"
        )
        ratio = t_naive / t_ours
        better = abs(a_naive - ref.area) / max(abs(ours.area - ref.area), 1e-300)
        print(
            f"{name:<10} speed-up {ratio:.1f}x over naive; error {better:.0f}x smaller; "
            f"reference {ref.area:.10g} (error_bound {ref.error_bound / ref.area:.0e} rel.)\n"
        )
    print("target: swept_region on 1,000 samples <= 20 ms, and more accurate than naive;")
    print("        the proven bracket at 1e-3 on the 1,000-sample plank <= 20 ms")


if __name__ == "__main__":
    main()

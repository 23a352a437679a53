"""Throughput of the shape-dependent de Casteljau algorithm (issue: motion core).

Run: python benchmarks/core.py

Pins itself to one core, then times 10^6 samples at degrees 2, 3 and 5, beside
(a) the classical rational Bézier in Bernstein form (numpy, the e = 1 reference)
and (b) a plain per-sample Python loop of Eqs. (25), (27)-(30), timed on fewer
samples. Then a cubic shape-dependent B-spline with 50 control poses at 10^6
samples, plain and with exact first derivatives (order=1), beside scipy's BSpline
evaluating the classical rational B-spline on homogeneous coordinates (the e = 1
reference, compiled code). Last, ``Motion.poses`` beside the function it wraps (the value
validates once, then evaluates through the same code). Medians of 7 runs; the machine is
noisy.
"""

from __future__ import annotations

import itertools
import math
import os
import statistics
import time

import numpy as np
from scipy.interpolate import BSpline

from shapemotion import Motion, casteljau, rational_bezier
from shapemotion.motion import bspline, clamped_uniform_knots

N = 1_000_000
REPEATS = 7


def loop_casteljau(ctrl, s, e, w):
    """Textbook scalar recursion, one s at a time: the competitor."""
    out = []
    e2 = e * e
    for si in s:
        pts = [(p[0], p[1], p[2], wi, wi, wi) for p, wi in zip(ctrl, w, strict=True)]
        while len(pts) > 1:
            nxt = []
            for p0, p1 in itertools.pairwise(pts):
                (x0, y0, t0, wx0, wy0, wt0), (x1, y1, t1, wx1, wy1, wt1) = p0, p1
                c = (1 - e2) * math.sin((t1 - t0) / 2) ** 2
                fx = si * math.sqrt((e2 + si * si * c) / (e2 + c))
                fy = si * math.sqrt((1 - si * si * c) / (1 - c))
                wx = wx0 * (1 - fx) + wx1 * fx
                wy = wy0 * (1 - fy) + wy1 * fy
                wt = wt0 * (1 - si) + wt1 * si
                nxt.append(
                    (
                        (wx0 * x0 * (1 - fx) + wx1 * x1 * fx) / wx,
                        (wy0 * y0 * (1 - fy) + wy1 * y1 * fy) / wy,
                        (wt0 * t0 * (1 - si) + wt1 * t1 * si) / wt,
                        wx,
                        wy,
                        wt,
                    )
                )
            pts = nxt
        out.append(pts[0][:3])
    return out


def median_rate(fn, count):
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return count / statistics.median(times)


def main():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    rng = np.random.default_rng(1)
    s = np.linspace(0.0, 1.0, N)
    s_small = s[:: N // 2000]
    print(
        f"{'degree':>6} {'shapemotion':>14} {'Bernstein e=1':>14} {'python loop':>12} "
        f"{'vs Bernstein':>13} {'vs loop':>8}"
    )
    for degree in (2, 3, 5):
        ctrl = np.column_stack(
            [
                np.linspace(0, 20, degree + 1) + rng.normal(0, 2, degree + 1),
                rng.uniform(0, 15, degree + 1),
                np.linspace(0, -np.pi / 3, degree + 1),
            ]
        )
        w = rng.uniform(0.5, 2.0, degree + 1)
        ours = median_rate(lambda c=ctrl, w=w: casteljau(c, s, e=0.1, weights=w), N)
        bern = median_rate(lambda c=ctrl, w=w: rational_bezier(c, s, w), N)
        loop = median_rate(lambda c=ctrl, w=w: loop_casteljau(c, s_small, 0.1, w), len(s_small))
        print(
            f"{degree:>6} {ours:>12.3g}/s {bern:>12.3g}/s {loop:>10.3g}/s "
            f"{ours / bern:>12.2f}x {ours / loop:>7.0f}x"
        )
    print("target: >= 2.9e6 poses/s at degree 3 on one core")
    bench_bspline(rng, s)
    bench_motion_value(rng, s)


def bench_bspline(rng, s, count=50):
    ctrl = np.column_stack(
        [
            np.cumsum(rng.uniform(0.5, 2.0, count)),
            rng.uniform(-5, 5, count),
            np.cumsum(rng.uniform(-0.5, 0.5, count)),
        ]
    )
    w = rng.uniform(0.5, 2.0, count)
    knots = clamped_uniform_knots(count, 3)
    homog = BSpline(knots, np.column_stack([ctrl * w[:, None], w]), 3)

    def scipy_rational():
        h = homog(s)
        return h[:, :3] / h[:, 3:]

    ours = median_rate(lambda: bspline(ctrl, s, e=0.1, weights=w), N)
    ours_d = median_rate(lambda: bspline(ctrl, s, e=0.1, weights=w, order=1), N)
    ref = median_rate(scipy_rational, N)
    print(f"\ncubic B-spline, {count} control poses, {N:.0e} samples")
    print(f"{'shapemotion':>14} {'with d/ds':>14} {'scipy e=1':>14} {'vs scipy':>9}")
    print(f"{ours:>12.3g}/s {ours_d:>12.3g}/s {ref:>12.3g}/s {ours / ref:>8.2f}x")
    print("target: >= 2e6 poses/s plain, >= 1e6 poses/s with first derivatives")
    few = ctrl[:8]
    ours_few = median_rate(lambda: bspline(few, s, e=0.1, weights=w[:8]), N)
    print(
        f"same with 8 control poses: {ours_few:.3g}/s (cost per sample does not grow "
        f"with the number of poses: {ours / ours_few:.2f}x)"
    )


def bench_motion_value(rng, s, count=50):
    ctrl = np.column_stack(
        [np.cumsum(rng.uniform(0.5, 2.0, count)), rng.uniform(-5, 5, count), np.zeros(count)]
    )
    w = rng.uniform(0.5, 2.0, count)
    motion = Motion("bspline", ctrl, e=0.1, weights=w)
    value = median_rate(lambda: motion.poses(s), N)
    function = median_rate(lambda: bspline(ctrl, s, e=0.1, weights=w), N)
    print(
        f"\nMotion('bspline', 50 poses).poses: {value:.3g}/s, bspline(...): {function:.3g}/s "
        f"({value / function:.2f}x)"
    )


if __name__ == "__main__":
    main()

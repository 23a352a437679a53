"""Measure the velocity jump of shape-dependent cubic B-spline motions at their knots.

Run: python benchmarks/knot_jump.py

The construction of docs/math.md ("B-spline motions") is continuous at every knot but,
for e < 1, not C1. For 200 random cubic motions (8 control poses, x increasing by 0.5-3
per pose, y in [-3, 3], the angle turning by up to ±1 rad per pose, clamped uniform
knots, unit weights) this prints, per e, the relative jump of the centroid velocity
|v+ − v−| / |v+| at the interior knots, from the exact one-sided derivatives.
"""

from __future__ import annotations

import numpy as np

from shapemotion.motion import bspline, clamped_uniform_knots

CASES = 200


def main():
    rng = np.random.default_rng(2026)
    knots = clamped_uniform_knots(8, 3)
    inner = knots[4:-4]
    es = (0.1, 0.3, 0.5, 0.8, 1.0)
    jumps = {e: [] for e in es}
    for _ in range(CASES):
        ctrl = np.column_stack(
            [
                np.cumsum(rng.uniform(0.5, 3.0, 8)),
                rng.uniform(-3.0, 3.0, 8),
                np.cumsum(rng.uniform(-1.0, 1.0, 8)),
            ]
        )
        for e in es:
            for frame in ("start", "pair"):
                left = bspline(ctrl, np.nextafter(inner, 0), e=e, order=1, frame=frame)[1]
                right = bspline(ctrl, inner, e=e, order=1, frame=frame)[1]
                rel = np.linalg.norm(right[:, :2] - left[:, :2], axis=1) / np.linalg.norm(
                    right[:, :2], axis=1
                )
                jumps[e].extend(rel)
    print(f"{'e':>4} {'median':>9} {'p95':>9} {'max':>9}   (relative velocity jump at knots)")
    for e in es:
        j = np.array(jumps[e])
        print(f"{e:>4} {np.median(j):>9.3%} {np.percentile(j, 95):>9.3%} {j.max():>9.3%}")


if __name__ == "__main__":
    main()

"""Time of fit_motion: 200 given poses, 12 control poses, cubic B-spline (issue 15).

Run: python benchmarks/fit.py [--repeats N]

Pins itself to one core and one BLAS thread, then times the whole fit (object-norm
parametrisation, control fit, foot-point refinement) with the exact Jacobian (forward
mode through the recursion, plus the motion's s-derivatives for the foot points) and
with scipy's '2-point' finite differences in the same solver. Reports medians of
wall-clock and CPU time: the machine is shared, so CPU time is the figure that says
what one core needs. The given poses: a random shape-dependent B-spline at e = 0.1
(a 4 x 0.4 plank), sampled at 200 parameters, with 0.01 noise on every coordinate.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads: one core
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # after the thread settings (E402 is not selected)
import statistics
import time

import numpy as np

from shapemotion.fit import fit_motion
from shapemotion.motion import bspline

A = 4 / np.sqrt(3)  # the 4 x 0.4 plank: mean u² = a²/4 = 4²/12
B = A / 10


def poses(seed: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = 12
    ctrl = np.column_stack(
        [
            np.cumsum(rng.uniform(0.5, 2.0, n)),
            rng.uniform(-2, 2, n),
            np.cumsum(rng.uniform(-0.8, 0.8, n)),
        ]
    )
    s = np.linspace(0, 1, 200)
    return bspline(ctrl, s, e=0.1, degree=3) + 0.01 * rng.standard_normal((200, 3))


def timed(given, jacobian, repeats):
    wall, cpu, res = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        res = fit_motion(given, a=A, b=B, controls=12, degree=3, compare=False, jacobian=jacobian)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    given = poses()
    fit_motion(given[:20], a=A, b=B, controls=5, compare=False)  # warm-up (imports)
    rows = {}
    for jac, reps in (("exact", args.repeats), ("2-point", max(1, args.repeats // 2))):
        rows[jac] = timed(given, jac, reps)
        wall, cpu, res = rows[jac]
        print(
            f"{jac:8s} wall {wall:7.3f} s  cpu {cpu:7.3f} s  (median of {reps})  "
            f"object-norm RMS {res.rms_norm:.6g}  evaluations {res.evaluations}"
        )
    ratio_wall = rows["2-point"][0] / rows["exact"][0]
    ratio_cpu = rows["2-point"][1] / rows["exact"][1]
    print(
        f"2-point / exact: wall {ratio_wall:.1f}x, cpu {ratio_cpu:.1f}x; target: exact "
        f"under 1 s of one core ({'met' if rows['exact'][1] < 1.0 else 'NOT met'} in CPU "
        f"time)"
    )


if __name__ == "__main__":
    main()

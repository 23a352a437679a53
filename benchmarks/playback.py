"""Playback benchmarks: detection throughput, and time against the obstacle count.

Run with ``python benchmarks/playback.py``. Two noisy cores: every figure is the
median of several repeats.

(1) Poses per second of :func:`shapemotion.sim.play` (detection; no props)
    against a plain loop of ``Space.shape_query`` over the same poses, in the
    same space, when nothing is near the path. Target: ratio >= 0.7.
(2) Time of ``play`` with 10, 100, 1,000 and 10,000 obstacles scattered away
    from the path plus a few near it. Target: 10,000 / 10 <= 3.
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np
import pymunk

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.geometry import box_vertices
from shapemotion.motion.kind_enclosure import motion_enclosure, speed_bound

SQUARE = box_vertices(0.5, 0.5)
R_MAX = float(np.hypot(0.25, 0.25))


def straight(p0, p1):
    p0 = np.asarray(p0, dtype=np.float64)
    p1 = np.asarray(p1, dtype=np.float64)
    return lambda s: p0 + np.asarray(s, dtype=np.float64)[:, None] * (p1 - p0)


def track(samples: int, proven: bool = True) -> pb.Track:
    # 20 units along x while turning one full turn: the path is y = 0. With
    # ``proven`` it is the casteljau motion of the two end poses at e = 1 (the same
    # straight, steady motion) with the proven speed bound the pipeline passes;
    # otherwise a bare poses_at, bounded by the chord estimate.
    ends = [(-10.0, 0.0, 0.0), (10.0, 0.0, 2 * np.pi)]
    if not proven:
        return pb.Track("box", (SQUARE,), R_MAX, straight(*ends), samples, 1e-3 * 2 * R_MAX)
    enc = motion_enclosure("bezier", ends, e=1.0)
    return pb.Track(
        "box",
        (SQUARE,),
        R_MAX,
        enc.poses_at,
        samples,
        1e-3 * 2 * R_MAX,
        speed_bound=lambda a, b, r: speed_bound(enc, a, b, r),
    )


def scattered(n: int, seed: int = 0, near: int = 3) -> list[model.Obstacle]:
    """n obstacles: ``near`` of them 1 unit off the path, the rest at |y| >= 3."""
    rng = np.random.default_rng(seed)
    obs = [
        model.Obstacle(f"near{k}", model.Circle((-6.0 + 6.0 * k, 1.2), 0.2))
        for k in range(min(near, n))
    ]
    side = int(np.ceil(np.sqrt(n)))
    while len(obs) < n:
        x = rng.uniform(-12.0, 12.0)
        y = rng.uniform(3.0, 3.0 + 0.5 * side) * rng.choice([-1.0, 1.0])
        shape = (
            model.Circle((x, y), 0.15)
            if len(obs) % 2
            else model.Box((0.3, 0.2), center=(x, y), angle=float(rng.uniform(0, np.pi)))
        )
        obs.append(model.Obstacle(f"o{len(obs)}", shape))
    return obs


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def plain_loop(t: pb.Track, obstacles) -> float:
    """Seconds of a bare ``shape_query`` loop over the same poses in the same space."""
    scene = pb.build_space([t], obstacles)
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    shapes = [pymunk.Poly(body, [tuple(q) for q in p.tolist()]) for p in t.pieces]
    poses = t.poses_at(np.linspace(0.0, 1.0, t.samples)).tolist()
    space = scene.space
    t0 = time.perf_counter()
    for x, y, th in poses:
        body.position = (x, y)
        body.angle = th
        for sh in shapes:
            space.shape_query(sh)
    return time.perf_counter() - t0


def throughput(samples: int = 50_000, repeats: int = 9) -> None:
    t, est = track(samples), track(samples, proven=False)
    obstacles = scattered(200, near=0)  # nothing within 2.5 units of the path
    m = pb.play([t], obstacles).movers[0]
    base, ours, estimated = [], [], []
    for _ in range(repeats):  # interleaved, so that all see the same noise
        base.append(plain_loop(t, obstacles))
        ours.append(timed(lambda: pb.play([t], obstacles)))
        estimated.append(timed(lambda: pb.play([est], obstacles)))
    b, o, e = (statistics.median(x) for x in (base, ours, estimated))
    print(
        f"(1) {samples} poses, 200 obstacles, none near: queries {m.queries}, "
        f"clearance {m.clearance.min:.4f}; medians of {repeats}; load {os.getloadavg()[0]:.2f}"
    )
    print(f"    plain shape_query loop:  {samples / b:,.0f} poses/s ({b * 1e3:.1f} ms)")
    print(f"    play(), proven bound:    {samples / o:,.0f} poses/s ({o * 1e3:.1f} ms)")
    print(f"    play(), chord estimate:  {samples / e:,.0f} poses/s ({e * 1e3:.1f} ms)")
    print(f"    ratio {b / o:.2f} proven, {b / e:.2f} estimate (target >= 0.7)")


def scaling(samples: int = 5_000, repeats: int = 5) -> None:
    t = track(samples)
    rows = []
    for n in (10, 100, 1_000, 10_000):
        obstacles = scattered(n)
        m = pb.play([t], obstacles).movers[0]
        build, detect, total = [], [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            scene = pb.build_space([t], obstacles)
            t1 = time.perf_counter()
            pb.detect_contacts([t], obstacles, scene=scene)
            t2 = time.perf_counter()
            build.append(t1 - t0)
            detect.append(t2 - t1)
            total.append(timed(lambda obstacles=obstacles: pb.play([t], obstacles)))
        rows.append(
            (n, *(statistics.median(x) for x in (build, detect, total)), m.queries, m.clearance.min)
        )
    print(
        f"(2) {samples} samples, obstacles scattered away from the path plus 3 near it; "
        f"medians of {repeats}"
    )
    print("    obstacles   build ms  detect ms   play() ms  queries  clearance")
    for n, b, d, tot, q, c in rows:
        print(f"    {n:>9} {b * 1e3:10.1f} {d * 1e3:10.1f} {tot * 1e3:11.1f} {q:8d}  {c:.4f}")
    print(
        f"    ratio 10,000 / 10: detection {rows[-1][2] / rows[0][2]:.2f} (target <= 3), "
        f"play() with building the space {rows[-1][3] / rows[0][3]:.2f}"
    )


if __name__ == "__main__":
    throughput()
    scaling()

"""Rendering speed: render_gif against plain matplotlib animation, and render_png
against render_gif on a scene with 20,000 obstacles.

Run: python benchmarks/render.py [--frames 120] [--size 600] [--repeats 5]
     [--obstacles 20000] [--many-repeats 3]

Both render the same 120 frames at 600×600 of one run: a 4 × 0.4 plank on the
paper's three-pose motion (Eq. 34, e = 0.1) past two circular posts, one of
which it hits. The baseline is what the issue measured: a matplotlib
``FuncAnimation`` saved with ``PillowWriter``, with the obstacles, the faint
control outlines, the moving body, its principal axes and a caption as patches
and lines updated every frame (it draws no trail, so it does less work than
render_gif). Timed with ``time.perf_counter``; medians, since the machine is
noisy. Imports are warmed up before timing.

The second case is the issue's: 20,000 circles of radius 0.05 in a 200 × 100
field below a plank's straight motion; render_png (900×700) against
render_gif (the same 120 frames at 600×600) of the same run. The target is the
PNG within 2× the GIF's time.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import tempfile
import time

import numpy as np

from shapemotion.model import Box, Circle, Mover, Obstacle, Playback, Scenario
from shapemotion.motion.poses import vertices_at
from shapemotion.pipeline import run_scenario
from shapemotion.render import render_gif, render_png

DEG = math.pi / 180.0


def scenario() -> Scenario:
    plank = Mover(
        name="plank",
        body=Box((4.0, 0.4)),
        poses=((2.0, 4.0, 0.0), (8.0, 15.0, -30 * DEG), (20.0, 10.0, -60 * DEG)),
        weights=(1.0, 1.0, 1.0),
        e=0.1,
    )
    posts = (
        Obstacle("post-clear", Circle((6.75, 8.3), 0.3)),
        Obstacle("post-hit", Circle((14.0, 11.2), 0.4)),
    )
    return Scenario(
        name="bench-three-pose-posts",
        movers=(plank,),
        obstacles=posts,
        playback=Playback(duration=4.0),
    )


def baseline_gif(result, frames: int, size: int, path: str) -> None:
    """The FuncAnimation + PillowWriter way, with no display (Agg canvas)."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon

    from shapemotion import geometry

    m = result.movers[0]
    s = np.linspace(0.0, 1.0, frames)
    poses = m.motion.poses_at(s)
    verts = vertices_at(poses, m.body.outline)
    dpi = 100
    fig = Figure(figsize=(size / dpi, size / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    obstacles = []
    for o in result.scenario.obstacles:
        patch = Polygon(
            geometry.outline(o.shape), closed=True, facecolor="#999999", edgecolor="#4D4D4D"
        )
        ax.add_patch(patch)
        obstacles.append((o.name, patch))
    for v in vertices_at(m.motion.control, m.body.outline):
        ax.add_patch(Polygon(v, closed=True, fill=False, edgecolor="#BBBBBB"))
    body = Polygon(verts[0], closed=True, facecolor="#0072B2", edgecolor="black")
    ax.add_patch(body)
    (u_line,) = ax.plot([], [], color="white", lw=2)
    (v_line,) = ax.plot([], [], color="white", lw=2)
    caption = ax.set_title("")
    ax.set_xlim(-1, 22)
    ax.set_ylim(-1, 17)
    ax.set_aspect("equal")
    contacts = list(m.collision.contacts)
    a, b = m.body.a, m.body.b

    def update(k):
        body.set_xy(verts[k])
        x, y, th = poses[k]
        c, sn = math.cos(th), math.sin(th)
        u_line.set_data([x - c * a / 2, x + c * a / 2], [y - sn * a / 2, y + sn * a / 2])
        v_line.set_data([x + sn * b / 2, x - sn * b / 2], [y - c * b / 2, y + c * b / 2])
        for name, patch in obstacles:
            hit = any(ct.with_ == name and ct.s_start <= s[k] <= ct.s_end for ct in contacts)
            patch.set_facecolor("#D55E00" if hit else "#999999")
        caption.set_text(f"s = {s[k]:.3f}  t = {s[k] * 4:.2f} s  e = {m.motion.e:g}")
        return body, u_line, v_line

    anim = FuncAnimation(fig, update, frames=frames, blit=False)
    anim.save(path, writer=PillowWriter(fps=30))


def many_obstacles(n: int) -> Scenario:
    """n small circles in rows of 200 under a plank moving straight along y = 2."""
    posts = tuple(
        Obstacle(f"p{i}", Circle((0.2 * (i % 200), -2.0 - 0.2 * (i // 200)), 0.05))
        for i in range(n)
    )
    plank = Mover("plank", Box((4.0, 0.4)), ((0.0, 2.0, 0.0), (40.0, 2.0, 0.0)), (1.0, 1.0))
    return Scenario(name=f"bench-{n}-posts", movers=(plank,), obstacles=posts)


def bench_many(n: int, frames: int, repeats: int) -> None:
    result = run_scenario(many_obstacles(n), measures=False)
    render_png(result, size=(300, 200))  # warm-up
    png = timed(lambda: render_png(result), repeats)
    gif = timed(lambda: render_gif(result, frames=frames, progress=False), repeats)
    mp, mg = statistics.median(png), statistics.median(gif)
    print(
        f"{n} circle obstacles: render_png 900x700 median {mp:.3f} s "
        f"({', '.join(f'{t:.3f}' for t in png)}); render_gif {frames} frames 600x600 "
        f"median {mg:.3f} s ({', '.join(f'{t:.3f}' for t in gif)}); "
        f"PNG/GIF {mp / mg:.2f} (target <= 2)"
    )


def timed(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--size", type=int, default=600)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline-repeats", type=int, default=2)
    ap.add_argument("--obstacles", type=int, default=20_000)
    ap.add_argument("--many-repeats", type=int, default=3)
    args = ap.parse_args()

    result = run_scenario(scenario())
    n, px = args.frames, args.size
    # Warm-up: imports, font caches.
    render_gif(result, frames=4, size=(px, px), progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "baseline.gif")
        baseline_gif(result, 4, px, path)
        ours = timed(
            lambda: render_gif(result, frames=n, size=(px, px), progress=False), args.repeats
        )
        base = timed(lambda: baseline_gif(result, n, px, path), args.baseline_repeats)
        base_bytes = os.path.getsize(path)
    gif = render_gif(result, frames=n, size=(px, px), progress=False)
    mo, mb = statistics.median(ours), statistics.median(base)
    print(f"{n} frames at {px}x{px}, cpu count {os.cpu_count()}")
    print(
        f"shapemotion render_gif:        median {mo:.3f} s over {len(ours)} runs "
        f"({', '.join(f'{t:.3f}' for t in ours)}), {len(gif) / 1e3:.0f} kB"
    )
    print(
        f"FuncAnimation + PillowWriter:  median {mb:.3f} s over {len(base)} runs "
        f"({', '.join(f'{t:.3f}' for t in base)}), {base_bytes / 1e3:.0f} kB"
    )
    print(f"speed-up: {mb / mo:.1f}x")
    if args.obstacles:
        bench_many(args.obstacles, n, args.many_repeats)


if __name__ == "__main__":
    main()

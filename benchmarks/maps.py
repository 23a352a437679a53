"""Load and run times of ROS occupancy maps of 256², 1,024² and 2,048² cells.

Run: python benchmarks/maps.py

Each map (0.05 a cell) is a grid of rooms 6.4 wide with walls three cells thick, a door
2 wide in every wall, and 16 boxes of clutter per room, written as map_server writes
maps (a PGM and a YAML). One mover passes from the first room through a door to the
next. For every size the script times loading the scenario (YAML, image, cell blocks,
the shapes' validation and convex pieces), a run through the whole map, and the same
run among only the obstacles near the path (within 3 of the path's box): their ratio
shows whether the broadphase and culling keep far obstacles from costing. Medians of
3; the machine may be noisy.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import shapemotion as sm
from shapemotion.geometry import piece_count, shape_bounds
from shapemotion.model import LIMITS

SIZES = (256, 1024, 2048)
REPEATS = 3
ROOM = 128  # cells between walls
DOOR = 40  # cells
CLUTTER = 16  # boxes per room
RES = 0.05


def room_map(n: int, seed: int = 0) -> np.ndarray:
    """Occupancy (True: occupied) of an n × n map, row 0 at the bottom."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((n, n), dtype=bool)
    for k in range(0, n + 1, ROOM):
        lo, hi = max(0, k - 1), min(n, k + 2)
        occ[lo:hi, :] = True
        occ[:, lo:hi] = True
    # a door in every wall segment, in its middle
    mid = ROOM // 2
    for k in range(ROOM, n, ROOM):
        for c in range(0, n, ROOM):
            occ[k - 1 : k + 2, c + mid - DOOR // 2 : c + mid + DOOR // 2] = False
            occ[c + mid - DOOR // 2 : c + mid + DOOR // 2, k - 1 : k + 2] = False
    # clutter: boxes in every room, kept off the room's middle band (where the path is)
    for r0 in range(0, n, ROOM):
        for c0 in range(0, n, ROOM):
            for _ in range(CLUTTER):
                w, h = rng.integers(4, 20, size=2)
                x = c0 + rng.integers(4, ROOM - 24)
                y = r0 + rng.choice([rng.integers(4, mid - 34), rng.integers(mid + 14, ROOM - 24)])
                occ[y : y + h, x : x + w] = True
    return occ


def write_map(folder: Path, n: int) -> Path:
    occ = room_map(n)
    img = np.where(occ, 0, 254).astype(np.uint8)[::-1]  # image row 0 is the top
    Image.fromarray(img).save(folder / f"m{n}.pgm")
    yaml = folder / f"m{n}.yaml"
    yaml.write_text(
        f"image: m{n}.pgm\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
        encoding="utf-8",
    )
    scen = folder / f"m{n}.toml"
    c = ROOM * RES / 2  # the first room's middle
    scen.write_text(
        f"""name = "m{n}"
description = "A box through a door of an {n} × {n} map."
[[movers]]
name = "box"
body = {{ type = "box", size = [0.6, 0.4] }}
poses = [[{c}, {c}, 0], [{2 * c}, {c + 0.1}, 20], [{3 * c}, {c}, 0]]
samples = 201
[[obstacles]]
name = "map"
type = "map"
file = "m{n}.yaml"
""",
        encoding="utf-8",
    )
    return scen


def near_path(sc, margin: float = 3.0):
    """The obstacles whose box is within ``margin`` of the mover's path box."""
    p = np.asarray([m[:2] for m in sc.movers[0].poses])
    lo, hi = p.min(axis=0) - margin, p.max(axis=0) + margin
    keep = []
    for o in sc.obstacles:
        x0, y0, x1, y1 = shape_bounds(o.shape)[:4]
        if x0 <= hi[0] and x1 >= lo[0] and y0 <= hi[1] and y1 >= lo[1]:
            keep.append(o)
    return sc.replace(obstacles=tuple(keep))


def timed(fn, repeats: int = REPEATS):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> int:
    print("| map | obstacles | pieces | load s | run s | run near path s | ratio |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for n in SIZES:
            scen = write_map(Path(tmp), n)

            def load(scen=scen):
                sm.geometry.shapes.convex_parts.cache_clear()  # a cold load each time
                sm.geometry.shapes.outline.cache_clear()
                return sm.load_scenario(scen)

            t_load, sc = timed(load)
            pieces = sum(piece_count(o.shape) for o in sc.obstacles)
            assert pieces <= LIMITS["convex_pieces"] and len(sc.obstacles) <= LIMITS["obstacles"]

            def run(sc=sc):
                sm.geometry.shapes.shape_bounds.cache_clear()  # as a first run after a load
                return sm.run_scenario(sc)

            t_run, full = timed(run)
            near = near_path(sc)
            t_near, part = timed(lambda near=near: sm.run_scenario(near))
            assert full.collided == part.collided
            print(
                f"| {n}² | {len(sc.obstacles)} | {pieces} | {t_load:.2f} | {t_run:.3f} | "
                f"{t_near:.3f} ({len(near.obstacles)} obstacles) | {t_run / t_near:.2f} |"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

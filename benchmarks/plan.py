"""shapemotion plan beside OMPL's own pipeline, on the same problems and seeds (issue 22).

Run: python benchmarks/plan.py [--seeds 3] [--time 60]

Problems: random circle fields (tests/plan_cases.py), a room whose walls are boxes with
door gaps (map obstacles are not built yet, so the "map with doors" is made of boxes),
and the shipped slot (scenarios/slot-plank.toml). For each problem × seed, in one run:

- **OMPL**: RRTConnect with shapemotion's state validity checker (distance ≥ C) and
  OMPL's own discrete motion validator at its default resolution, then
  ``simplifyMax`` and ``smoothBSpline``: the pipeline users run. Its final path is
  checked densely (2,000 poses per unit of object-norm length along OMPL's SE(2)
  interpolation, shapely distances as in tests/plan_cases.py).
- **plan**: ``plan_motion`` with the body's e, and again with ``e = 1``; its motion is
  checked densely the same way (20,001 poses).

Prints per method: rate with a path, rate certified (plan only), rate clear under the
dense check (no contact) and rate keeping C, median time (OMPL: search + simplify +
smooth; plan: until certified, and with the report run that measures the swept area;
wall-clock and CPU seconds, since the CPU time is what a loaded machine still measures),
medians of path length, object-norm length, swept area, min clearance, and repairs.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely
from shapely import affinity

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from plan_cases import body_polygon, circle_field, dense_clearance, obstacle_parts  # noqa: E402
from shapemotion.model import Box, Mover, Obstacle, Plan, Scenario  # noqa: E402
from shapemotion.motion.distance import object_norm_length, path_length  # noqa: E402
from shapemotion.motion.poses import compose  # noqa: E402
from shapemotion.pipeline import body_info  # noqa: E402
from shapemotion.plan import plan_motion  # noqa: E402
from shapemotion.plan.search import search  # noqa: E402
from shapemotion.plan.world import World, segment_poses  # noqa: E402
from shapemotion.scenario import load_scenario  # noqa: E402

C = 0.05


def doors(seed: int = 0) -> Scenario:
    """A 20 × 10 room with two inner walls, each with a 1.2-wide door; a 1.6 plank."""
    walls = [
        Obstacle("outer-s", Box((20.6, 0.3), center=(10, -0.15))),
        Obstacle("outer-n", Box((20.6, 0.3), center=(10, 10.15))),
        Obstacle("outer-w", Box((0.3, 10.6), center=(-0.15, 5))),
        Obstacle("outer-e", Box((0.3, 10.6), center=(20.15, 5))),
    ]
    for name, x, door in (("a", 7.0, 7.5), ("b", 13.0, 2.5)):
        lo, hi = door - 0.6, door + 0.6
        walls.append(Obstacle(f"wall-{name}-low", Box((0.3, lo), center=(x, lo / 2))))
        walls.append(Obstacle(f"wall-{name}-high", Box((0.3, 10 - hi), center=(x, (10 + hi) / 2))))
    mover = Mover(
        "plank",
        Box((1.6, 0.3)),
        ((2.0, 2.0, np.pi / 2), (18.0, 8.0, np.pi / 2)),
        (1.0, 1.0),
        motion="through",
    )
    return Scenario(
        "doors",
        (mover,),
        tuple(walls),
        plan=Plan(bounds=(0, 0, 20, 10), seed=seed, clearance=C, time=60.0),
    )


def slot(seed: int = 0) -> Scenario:
    sc = load_scenario(ROOT / "scenarios" / "slot-plank.toml")
    return sc.replace(plan=Plan(bounds=sc.plan.bounds, seed=seed, clearance=C, time=60.0))


def field(k: int):
    def make(seed: int = 0) -> Scenario:
        sc = circle_field(k, n=10, clearance=C)
        return sc.replace(plan=Plan(bounds=sc.plan.bounds, seed=seed, clearance=C, time=60.0))

    make.__name__ = f"field{k}"
    return make


PROBLEMS = (field(10), field(11), field(12), doors, slot)


def dense_path(scenario: Scenario, way: np.ndarray, per_unit: float = 2000.0):
    """Dense poses along OMPL's SE(2) interpolation of ``way`` and their min distance."""
    m = scenario.movers[0]
    body = body_info(m.body)
    off = np.asarray(body.offset)
    pieces = []
    for a, b in itertools.pairwise(way):
        seg = object_norm_length(compose(np.stack([a, b]), off), body.a, body.b)
        n = max(2, int(seg * per_unit))
        pieces.append(segment_poses(a, b, np.linspace(0, 1, n)))
    poses = np.concatenate(pieces)
    poly = body_polygon(m.body)
    placed = np.array(
        [
            affinity.affine_transform(poly, [np.cos(t), -np.sin(t), np.sin(t), np.cos(t), x, y])
            for x, y, t in poses
        ]
    )
    d = np.full(len(poses), np.inf)
    for g, r in obstacle_parts(scenario):
        d = np.minimum(d, shapely.distance(placed, g) - r)
    swept = shapely.union_all(placed[:: max(1, len(placed) // 2000)]).area
    princ = compose(poses, off)
    return (
        float(d.min()),
        path_length(princ),
        object_norm_length(princ, body.a, body.b),
        float(swept),
    )


def ompl_pipeline(sc: Scenario, seed: int, limit: float) -> dict:
    m = sc.movers[0]
    body = body_info(m.body)
    world = World.from_scenario(m, sc.obstacles, C + body.size)
    t0, c0 = time.perf_counter(), time.process_time()
    sr = search(
        world,
        start=np.array(m.poses[0]),
        goal=np.array(m.poses[-1]),
        bounds=sc.plan.bounds,
        planner="rrtconnect",
        seed=seed,
        margin=C,
        resolution=1e-3 * body.size,
        deadline=time.monotonic() + limit,
        offset=body.offset,
        a=body.a,
        b=body.b,
        checks_budget=0,
        ompl_motion_validator=True,
    )
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    if not sr.found:
        return {"found": False, "time": elapsed, "cpu": cpu}
    clr, plen, olen, swept = dense_path(sc, sr.ompl_smoothed)
    return {
        "found": True,
        "time": elapsed,
        "cpu": cpu,
        "clear": clr > 0,
        "keeps_c": clr >= C,
        "clearance": clr,
        "path_length": plen,
        "object_norm_length": olen,
        "swept_area": swept,
    }


def plan_once(sc: Scenario, seed: int, e=None) -> dict:
    t0, c0 = time.perf_counter(), time.process_time()
    r = plan_motion(sc, seed=seed, e=e)
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    if r.scenario is None:
        return {"found": False, "time": elapsed, "cpu": cpu, "certified": False}
    clr, _ = dense_clearance(r.scenario)
    m = r.run.movers[0]
    return {
        "found": True,
        "certified": r.certified,
        # the report run (swept area, lengths) comes after certification: timed apart
        "time": elapsed - r.times["report_run"],
        "cpu": cpu - r.times["report_run_cpu"],
        "cpu_with_report": cpu,
        "clear": clr > 0,
        "keeps_c": clr >= C - 1e-9,
        "clearance": m.collision.clearance.min,
        "path_length": m.path_length,
        "object_norm_length": m.object_norm_length,
        "swept_area": m.swept.area,
        "repairs": len(r.repairs),
    }


def _median(rows, key):
    vals = [r[key] for r in rows if r.get("found") and r.get(key) is not None]
    return statistics.median(vals) if vals else float("nan")


def _rate(rows, key):
    return f"{sum(bool(r.get(key)) for r in rows)}/{len(rows)}"


def summary(name: str, rows: list) -> str:
    t = _median(rows, "time")
    cells = [
        name,
        _rate(rows, "found"),
        _rate(rows, "certified") if "certified" in rows[0] else "—",
        _rate(rows, "clear"),
        _rate(rows, "keeps_c"),
        f"{t:.2f}",
        f"{_median(rows, 'cpu'):.2f}",
    ]
    cells.append(f"{_median(rows, 'cpu_with_report'):.2f}" if "certified" in rows[0] else "—")
    for key in ("path_length", "object_norm_length", "swept_area", "clearance"):
        cells.append(f"{_median(rows, key):.3f}")
    cells.append(f"{_median(rows, 'repairs'):.0f}" if "certified" in rows[0] else "—")
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=60.0, help="OMPL's time limit per search")
    args = ap.parse_args()
    rows = {"OMPL": [], "plan": [], "plan e=1": []}
    for make in PROBLEMS:
        for seed in range(args.seeds):
            sc = make(seed)
            o = ompl_pipeline(sc, seed, args.time)
            p = plan_once(sc, seed)
            p1 = plan_once(sc, seed, e=1.0)
            for k, r in (("OMPL", o), ("plan", p), ("plan e=1", p1)):
                rows[k].append(r)
            print(f"{make.__name__} seed {seed}: OMPL {o}\n  plan {p}\n  e=1 {p1}", flush=True)
    print()
    print(
        "| method | path found | certified | clear (dense) | keeps C (dense) | median wall s "
        "| median CPU s | CPU with report run s | path length | object-norm length | "
        "swept area | min clearance | repairs |"
    )
    print("|---" * 13 + "|")
    for k, r in rows.items():
        print(summary(k, r))
    for key in ("time", "cpu"):
        ratio = _median(rows["plan"], key) / _median(rows["OMPL"], key)
        print(f"median {key} plan / OMPL pipeline: {ratio:.2f}")


if __name__ == "__main__":
    main()

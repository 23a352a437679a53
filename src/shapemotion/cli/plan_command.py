"""``shapemotion plan``: from a start and a goal to a proven collision-free motion, on OMPL."""

from __future__ import annotations

import math
import sys

from shapemotion.cli.common import EXIT_COLLISION, EXIT_OK, floats
from shapemotion.errors import UsageError
from shapemotion.model import DEFAULTS, FRAMES, LIMITS, PLAN_KINDS, PLANNERS

__all__ = ["add_plan_parser", "cmd_plan"]


def add_plan_parser(sub) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a proven collision-free motion from a start to a goal (OMPL)",
        description=cmd_plan.__doc__,
    )
    p.add_argument("scenario", metavar="SCENARIO", help="scenario file (its [plan] table too)")
    p.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="directory for plan.toml, report.json, report.md, plan.json, plan.png",
    )
    p.add_argument("--mover", metavar="NAME", help="the mover to plan (default the only one)")
    p.add_argument(
        "--start", metavar="X,Y,THETA", help="start pose, degrees (default the mover's first)"
    )
    p.add_argument(
        "--goal", metavar="X,Y,THETA", help="goal pose, degrees (default the mover's last)"
    )
    p.add_argument(
        "--bounds",
        metavar="X0,Y0,X1,Y1",
        help="where the body's own origin may go (default the obstacles' and poses' box "
        "grown by the body's size)",
    )
    p.add_argument(
        "--planner",
        choices=PLANNERS,
        help=f"OMPL geometric planner (default {DEFAULTS['plan_planner']})",
    )
    p.add_argument(
        "--time",
        type=float,
        metavar="SECONDS",
        help=f"time for the whole plan (default {DEFAULTS['plan_time']:g}, at most "
        f"{LIMITS['plan_time']:g})",
    )
    p.add_argument("--seed", type=int, metavar="S", help="seed of OMPL's RNG (default 0)")
    p.add_argument("--clearance", type=float, metavar="C", help="clearance to certify (default 0)")
    p.add_argument(
        "--kind",
        choices=PLAN_KINDS,
        help=f"motion fitted to the waypoints (default {DEFAULTS['plan_kind']})",
    )
    p.add_argument("--e", type=float, metavar="E", help="shape ratio (default the body's b/a)")
    p.add_argument("--frame", choices=FRAMES, help="frame of Eq. (25) (default the mover's)")
    p.add_argument("--gif", action="store_true", help="also write animation.gif")
    p.add_argument("--png", action="store_true", help="also write figure.png (as run --png)")
    p.set_defaults(func=cmd_plan)


def _pose(text: str | None, what: str):
    if text is None:
        return None
    v = floats(text, what)
    if len(v) != 3:
        raise UsageError(f"{what}: expected X,Y,THETA (3 numbers, degrees), got {text!r}")
    if abs(v[2]) > LIMITS["abs_angle_deg"]:
        raise UsageError(f"{what}: the angle must be at most {LIMITS['abs_angle_deg']:g} deg")
    return (v[0], v[1], math.radians(v[2]))


def cmd_plan(args) -> int:
    """Plan a motion from a start to a goal with an OMPL planner, smooth it as a
    shape-dependent motion, certify it by playback (clearance >= C) and repair it;
    write plan.toml (runnable), report.json/.md (its run), plan.json and plan.png.
    Exit 0 certified, 1 not certified in the time (the best attempt is written)."""
    from shapemotion._io import check_out_dir, write_outputs
    from shapemotion.plan import plan_motion
    from shapemotion.plan.outputs import plan_outputs
    from shapemotion.scenario import load_scenario

    out = check_out_dir(args.out, "--out")
    sc = load_scenario(args.scenario)
    bounds = None
    if args.bounds is not None:
        bounds = floats(args.bounds, "--bounds")
        if len(bounds) != 4:
            raise UsageError(f"--bounds: expected X0,Y0,X1,Y1 (4 numbers), got {args.bounds!r}")
    for name in ("time", "clearance", "e"):
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            raise UsageError(f"--{name}: must be finite, got {v}")
    result = plan_motion(
        sc,
        source=str(out / "plan.toml"),
        mover=args.mover,
        start=_pose(args.start, "--start"),
        goal=_pose(args.goal, "--goal"),
        bounds=bounds,
        planner=args.planner,
        time=args.time,
        seed=args.seed,
        clearance=args.clearance,
        kind=args.kind,
        e=args.e,
        frame=args.frame,
    )
    files = plan_outputs(result, out, gif=args.gif)
    if args.png and result.run is not None:
        from shapemotion import render

        files[out / "figure.png"] = render.render_png(result.run)
    write_outputs(files)
    state = "certified" if result.certified else f"NOT certified: {result.why}"
    clr = "n/a" if result.clearance is None else f"{result.clearance:.6g}"
    print(
        f"plan: {state}; clearance {clr}, {len(result.keyframes)} keyframes, "
        f"{len(result.repairs)} repairs, {result.times.get('total', 0.0):.2f} s; wrote "
        f"{', '.join(str(f) for f in files)}",
        file=sys.stderr,
    )
    return EXIT_OK if result.certified else EXIT_COLLISION

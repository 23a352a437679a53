"""The subcommands: each takes the parsed arguments and returns an exit code."""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from shapemotion._digits import known
from shapemotion.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_COLLISION,
    EXIT_INTERRUPTED,
    EXIT_OK,
    floats,
    gif_bytes,
    one_line,
    overrides_from,
    parse_poses,
    parse_weight_sets,
    png_bytes,
    refuse_unused_render_options,
    render_options,
)
from shapemotion.errors import UsageError
from shapemotion.model import DEFAULTS, LIMITS
from shapemotion.report import fmt_number


def cmd_motion(args) -> int:
    """Print sampled poses of a shape-dependent motion (no body, no scene)."""
    from shapemotion.motion.dispatch import motion_poses
    from shapemotion.scenario.preflight import motion_problem, motion_settings

    ctrl = parse_poses(args.poses)
    weights = floats(args.weights, "--weights") if args.weights is not None else None
    settings = _motion_kind(args, ctrl, weights)
    limit = LIMITS["samples"]
    if not 2 <= args.samples <= limit:
        raise UsageError(f"--samples: must be in [2, {limit}], got {args.samples}")
    # i / (n - 1) is exact where linspace's i * step is not (0.30000000000000004)
    s = np.arange(args.samples) / (args.samples - 1)
    # a library InputError reaches main, which shows it under the option names
    poses = motion_poses(
        args.kind, ctrl, s, e=args.e, frame=args.frame, **motion_settings(args.kind, *settings)
    )
    # a denominator that vanishes between the printed samples is still a pole: the
    # scenario preflight's check, on max(samples, denominator_samples) values of s
    problem = motion_problem(
        ctrl,
        e=args.e,
        frame=args.frame,
        samples=args.samples,
        kind=args.kind,
        weights=settings[0],
        degree=settings[1],
        knots=settings[2],
    )
    if problem:
        raise UsageError(f"--weights: {problem}")
    if not np.all(np.isfinite(poses)):  # the library refuses such input; never print it
        raise UsageError("--poses: the motion is not finite for these poses")
    deg = np.rad2deg(poses[:, 2])
    if args.format == "json":
        rows = [
            {"s": known(si), "x": known(p[0]), "y": known(p[1]), "theta_deg": known(d)}
            for si, p, d in zip(s, poses, deg, strict=True)
        ]
        head = {
            "kind": args.kind,
            "e": args.e,
            "frame": args.frame,
            "weights": list(weights) if weights else [1.0] * len(ctrl),
        }
        if args.kind == "bspline":
            head.update(
                degree=settings[1], knots=None if settings[2] is None else list(settings[2])
            )
        print(json.dumps(head | {"poses": rows}, indent=2, allow_nan=False))
    else:
        print("s,x,y,theta_deg")
        for si, p, d in zip(s, poses, deg, strict=True):
            print(f"{si:.10g},{p[0]:.10g},{p[1]:.10g},{d:.10g}")
    return EXIT_OK


def _motion_kind(args, ctrl, weights):
    """``(weights, degree, knots)`` of ``motion --kind``, refusing what a kind has not."""
    if weights is not None and len(weights) != len(ctrl):
        raise UsageError(
            f"--weights: expected {len(ctrl)} weights (one per pose), got {len(weights)}"
        )
    if args.kind == "through" and weights is not None:
        raise UsageError(
            "--weights: --kind through has no weights (the poses are keyframes "
            "the body passes through)"
        )
    if args.kind != "bspline":
        for option, value in (("--degree", args.degree), ("--knots", args.knots)):
            if value is not None:
                raise UsageError(f"{option}: only used with --kind bspline, got --kind {args.kind}")
        return weights, None, None
    degree = 3 if args.degree is None else args.degree
    knots = floats(args.knots, "--knots") if args.knots is not None else None
    return weights, degree, knots


def cmd_check(args) -> int:
    """Validate scenario files and summarise their bodies, poses and obstacles."""
    from shapemotion import geometry
    from shapemotion.pipeline import prepare_mover
    from shapemotion.scenario import ScenarioError, load_scenario

    failed = 0
    for path in args.files:
        try:
            sc = load_scenario(path)
        except ScenarioError as exc:
            print(f"error: {one_line(exc)}", file=sys.stderr)
            failed += 1
            continue
        print(f"{path}: ok — {sc.name}")
        if sc.description:
            print(f"  {sc.description}")
        for m in sc.movers:
            p = prepare_mover(m)
            b = p.body
            e = f"{p.motion.e:.6g} ({p.motion.e_source})"
            print(
                f"  mover {m.name}: area {b.area:.6g}, a {b.a:.6g}, b {b.b:.6g}, "
                f"body e {b.e:.6g}, {b.convex_pieces} convex piece(s); motion "
                f"{_kind_text(m)}, e {e}, frame {m.frame}, {m.samples} samples"
            )
            ox, oy, oa = b.offset
            print(
                f"    principal frame in the body frame: centroid "
                f"({fmt_number(ox, scale=b.size)}, {fmt_number(oy, scale=b.size)}), "
                f"major axis at {fmt_number(np.rad2deg(oa), scale=360)}°"
            )
            print(f"    {_poses_text(m)}")
        for o in sc.obstacles:
            print(f"  obstacle {o.name}: {geometry.type_name(o.shape)}")
        for p in sc.props:
            print(f"  prop {p.name}: {geometry.type_name(p.shape)}, mass {p.mass:g}")
    return EXIT_BAD_INPUT if failed else EXIT_OK


def _poses_text(m) -> str:
    """``poses (…); weights …``, or ``keyframes (…)`` for a through motion, which has no
    weights and whose poses the body passes through (they are no control polygon)."""
    poses = "; ".join(f"({x:g}, {y:g}, {np.rad2deg(t):g}°)" for x, y, t in m.poses)
    if m.motion == "through":
        return f"keyframes {poses}"
    return f"poses {poses}; weights {', '.join(f'{w:g}' for w in m.weights)}"


def _kind_text(m) -> str:
    """The motion kind as ``check`` prints it: ``bezier degree 2``,
    ``bspline degree 3, knots clamped uniform``, ``through 5 keyframes``."""
    if m.motion == "through":
        return f"through {len(m.poses)} keyframes"
    if m.motion == "bspline":
        knots = (
            "clamped uniform"
            if m.knots is None
            else "[" + ", ".join(f"{k:g}" for k in m.knots) + "]"
        )
        return f"bspline degree {m.motion_degree}, knots {knots}"
    return f"bezier degree {m.motion_degree}"


def cmd_run(args) -> int:
    """Play a scenario back: collisions, swept area, clearance; reports to --out."""
    from shapemotion import report
    from shapemotion._io import check_out_dir, write_outputs
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out, "--out") if args.out else None
    if (args.gif or args.png) and out is None:
        raise UsageError("--gif/--png: need --out DIR to write into")
    refuse_unused_render_options(args)
    render_options(args)
    if not (math.isfinite(args.swept_rtol) and args.swept_rtol > 0):
        raise UsageError(f"--swept-rtol: must be a positive number, got {args.swept_rtol:g}")
    result = run_scenario(sc, overrides_from(args, sc), swept_rtol=args.swept_rtol)
    rep = report.run_to_dict(result)
    files = {}
    if out is not None:
        files = {
            out / "report.json": report.to_json(rep),
            out / "report.md": report.to_markdown(rep),
        }
    if out is not None and (args.gif or args.png):
        opts = render_options(args)
        if args.gif:
            files[out / "animation.gif"] = gif_bytes(result, opts)
        if args.png:
            files[out / "figure.png"] = png_bytes(result, opts)
    if out is not None:
        write_outputs(files)
    fmt = args.format or ("none" if out is not None else "text")
    if fmt == "json":
        sys.stdout.write(report.to_json(rep))
    elif fmt == "text":
        sys.stdout.write(report.to_text(rep))
    if files:
        print(f"wrote {', '.join(str(f) for f in files)}", file=sys.stderr)
    if args.fail_on_collision and result.collided:
        return EXIT_COLLISION
    return EXIT_OK


def cmd_render(args) -> int:
    """Render a scenario's motion off-screen to a GIF animation or a PNG figure."""
    from shapemotion._io import atomic_write, check_out_file
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    suffix = args.output.lower().rsplit(".", 1)[-1] if "." in args.output else ""
    if suffix not in ("gif", "png"):
        raise UsageError(f"-o: the file must end in .gif or .png, got {args.output!r}")
    if suffix == "png" and (args.frames is not None or args.fps != DEFAULTS["gif_fps"]):
        raise UsageError("--frames/--fps: only used for a GIF; -o names a PNG")
    opts = render_options(args)
    check_out_file(args.output, "-o")
    sc = load_scenario(args.scenario)
    result = run_scenario(sc, overrides_from(args, sc))
    data = gif_bytes(result, opts) if suffix == "gif" else png_bytes(result, opts)
    atomic_write(args.output, data)
    print(f"wrote {args.output}", file=sys.stderr)
    return EXIT_OK


def cmd_figures(args) -> int:
    """Regenerate the paper's Figures 4-7 from the shipped paper scenarios."""
    from pathlib import Path

    from shapemotion import render
    from shapemotion._io import check_out_dir, write_outputs

    out = check_out_dir(args.out, "--out")
    if args.scenarios is None:
        from importlib.resources import files

        scen = Path(str(files("shapemotion") / "paper"))
    else:
        scen = Path(args.scenarios)
        if not scen.is_dir():
            raise UsageError(f"--scenarios: {scen} is not a directory")
    figs = render.paper_figures(scen)
    write_outputs({out / name: data for name, data in figs.items()})
    print(f"wrote {len(figs)} figures to {out}: {', '.join(sorted(figs))}", file=sys.stderr)
    return EXIT_OK


def cmd_compare(args) -> int:
    """Run every combination of e, weights and frames (each from the options, else the
    [study] table); rank them in collision-avoidance terms."""
    from shapemotion import study
    from shapemotion._io import check_out_dir
    from shapemotion.scenario import load_scenario

    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out, "--out")
    # an empty value is refused, not taken as "not given"
    e = floats(args.e, "--e") if args.e is not None else None
    weights = parse_weight_sets(args.weights) if args.weights is not None else None
    if weights == ():
        raise UsageError(
            f"--weights: expected weight sets like '1,1,1;1,0.25,1', got {args.weights!r}"
        )
    frames = None
    if args.frame is not None:
        frames = tuple(f.strip() for f in args.frame.split(","))
        if "" in frames:
            raise UsageError(
                f"--frame: expected start, world or both as start,world, got {args.frame!r}"
            )
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be >= 1, got {args.workers}")
    res = study.compare(
        sc,
        out=out,
        e=e,
        weights=weights,
        frames=frames,
        mover=args.mover,
        workers=args.workers,
        dask=args.dask,
        resume=args.resume,
    )
    failed = sum(1 for r in res.rows if r.get("error"))
    note = " (stopped: finished rows kept)" if res.interrupted else ""
    print(
        f"wrote {out}/compare.csv, .json, .md, .png: {len(res.rows)} rows, {failed} failed{note}",
        file=sys.stderr,
    )
    return _stopped_exit(res) if res.interrupted else EXIT_OK


def _stopped_exit(res) -> int:
    """128 + the signal that stopped the work (130 for Ctrl-C, 143 for SIGTERM)."""
    return 128 + res.signal if res.signal is not None else EXIT_INTERRUPTED


def cmd_optimize(args) -> int:
    """Search weights, e and free control poses for the least objective that clears all."""
    from shapemotion import optimize
    from shapemotion._io import check_out_dir
    from shapemotion.scenario import load_scenario

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be >= 1, got {args.workers}")
    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out, "--out")
    problem = optimize.problem_from(
        sc,
        vary=args.vary,
        objective=args.objective,
        clearance=args.clearance,
        budget=args.budget,
        seed=args.seed,
        mover=args.mover,
    )
    res = optimize.optimize(
        sc, out=out, problem=problem, workers=args.workers or 1, dask=args.dask, gif=args.gif
    )
    print(optimize.summary_line(res), file=sys.stderr)
    if res.interrupted:
        return _stopped_exit(res)
    # Nothing feasible: every candidate collided or broke the margin.
    return EXIT_COLLISION if res.best is None else EXIT_OK


def cmd_schema(args) -> int:
    """Print the JSON Schema of scenario files (the one in docs/scenario.schema.json)."""
    from shapemotion._io import atomic_write, check_out_file
    from shapemotion.scenario import schema_json

    text = schema_json()
    if args.output is None:
        sys.stdout.write(text)
        return EXIT_OK
    check_out_file(args.output, "-o")
    atomic_write(args.output, text)
    print(f"wrote {args.output}", file=sys.stderr)
    return EXIT_OK

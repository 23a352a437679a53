"""The ``shapemotion`` command line.

Exit codes: 0 done; 1 something collided and ``--fail-on-collision`` was given;
2 bad input (one ``error:`` line on stderr, nothing written). ``--debug`` shows
the traceback of any error.
"""

from __future__ import annotations

import argparse
import json
import sys
import traceback

import numpy as np

from shapemotion._version import __version__
from shapemotion.model import LIMITS

EXIT_OK, EXIT_COLLISION, EXIT_BAD_INPUT = 0, 1, 2


class UsageError(Exception):
    """A bad command-line value: reported as one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, not argparse's usage block
        raise UsageError(f"{self.prog}: {message}")


# -- argument parsing helpers -------------------------------------------------------------


def _floats(text: str, what: str) -> tuple[float, ...]:
    fields = text.replace(" ", "").split(",")
    if not text.strip() or "" in fields:
        raise UsageError(f"{what}: expected comma-separated numbers with none empty, "
                         f"got {text!r}")
    try:
        vals = tuple(float(v) for v in fields)
    except ValueError:
        raise UsageError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    for v in vals:
        if not np.isfinite(v):
            raise UsageError(f"{what}: must be finite, got {text!r}")
    return vals


def parse_poses(text: str, what: str = "--poses") -> np.ndarray:
    """``"x,y,deg;x,y,deg;..."`` -> (N, 3) array with theta in radians."""
    rows = [r for r in text.split(";") if r.strip()]
    poses = []
    for i, row in enumerate(rows):
        vals = _floats(row, f"{what}[{i}]")
        if len(vals) != 3:
            raise UsageError(f"{what}[{i}]: expected x,y,theta_deg, got {row.strip()!r}")
        poses.append((vals[0], vals[1], np.deg2rad(vals[2])))
    if len(poses) < 2:
        raise UsageError(f"{what}: need at least 2 poses separated by ';', got {text!r}")
    return np.array(poses)


def parse_weight_sets(text: str, what: str = "--weights") -> tuple[tuple[float, ...], ...]:
    return tuple(_floats(part, f"{what}[{i}]")
                 for i, part in enumerate(p for p in text.split(";") if p.strip()))


# -- subcommands ----------------------------------------------------------------------------


def cmd_motion(args) -> int:
    """Print sampled poses of a shape-dependent motion (no body, no scene)."""
    from shapemotion.motion.casteljau import casteljau

    ctrl = parse_poses(args.poses)
    weights = _floats(args.weights, "--weights") if args.weights is not None else None
    if weights is not None and len(weights) != len(ctrl):
        raise UsageError(f"--weights: expected {len(ctrl)} weights (one per pose), "
                         f"got {len(weights)}")
    limit = LIMITS["samples"]
    if not 2 <= args.samples <= limit:
        raise UsageError(f"--samples: must be in [2, {limit}], got {args.samples}")
    s = np.linspace(0.0, 1.0, args.samples)
    try:
        # a denominator that vanishes between the printed samples is still a pole
        casteljau(ctrl, np.linspace(0.0, 1.0, 4097), e=args.e, weights=weights,
                  frame=args.frame)
        poses = casteljau(ctrl, s, e=args.e, weights=weights, frame=args.frame)
    except ValueError as exc:
        raise UsageError(_cli_names(str(exc))) from None
    deg = np.rad2deg(poses[:, 2])
    if args.format == "json":
        rows = [{"s": float(si), "x": float(p[0]), "y": float(p[1]), "theta_deg": float(d)}
                for si, p, d in zip(s, poses, deg, strict=True)]
        print(json.dumps({"e": args.e, "frame": args.frame,
                          "weights": list(weights) if weights else [1.0] * len(ctrl),
                          "poses": rows}, indent=2))
    else:
        print("s,x,y,theta_deg")
        for si, p, d in zip(s, poses, deg, strict=True):
            print(f"{si:.10g},{p[0]:.10g},{p[1]:.10g},{d:.10g}")
    return EXIT_OK


def _cli_names(message: str) -> str:
    """Map library argument names onto the options that carry them."""
    for lib, opt in (("control", "--poses"), ("weights", "--weights"), ("e:", "--e:"),
                     ("frame:", "--frame:")):
        if message.startswith(lib):
            return opt + message[len(lib):]
    return message


def _overrides(args):
    from shapemotion.model import Overrides

    weights = None
    if getattr(args, "weights", None) is not None:
        weights = _floats(args.weights, "--weights")
    return Overrides(e=args.e, weights=weights, frame=args.frame, mover=args.mover,
                     samples=args.samples, tolerance=args.tolerance)


def cmd_check(args) -> int:
    """Validate scenario files and summarise their bodies, poses and obstacles."""
    from shapemotion.pipeline import prepare_mover
    from shapemotion.scenario import ScenarioError, load_scenario

    failed = 0
    for path in args.files:
        try:
            sc = load_scenario(path)
        except ScenarioError as exc:
            print(f"error: {_one_line(exc)}", file=sys.stderr)
            failed += 1
            continue
        print(f"{path}: ok — {sc.name}")
        if sc.description:
            print(f"  {sc.description}")
        for m in sc.movers:
            p = prepare_mover(m)
            b = p.body
            e = f"{p.motion.e:.6g} ({p.motion.e_source})"
            print(f"  mover {m.name}: area {b.area:.6g}, a {b.a:.6g}, b {b.b:.6g}, "
                  f"body e {b.e:.6g}, {b.convex_pieces} convex piece(s); motion e {e}, "
                  f"degree {m.degree}, frame {m.frame}, {m.samples} samples")
            ox, oy, oa = b.offset
            print(f"    principal frame in the body frame: centroid ({ox:.6g}, {oy:.6g}), "
                  f"major axis at {np.rad2deg(oa):.6g}°")
            poses = "; ".join(f"({x:g}, {y:g}, {np.rad2deg(t):g}°)" for x, y, t in m.poses)
            print(f"    poses {poses}; weights {', '.join(f'{w:g}' for w in m.weights)}")
        for o in sc.obstacles:
            print(f"  obstacle {o.name}: {type(o.shape).__name__.lower()}")
        for p in sc.props:
            print(f"  prop {p.name}: {type(p.shape).__name__.lower()}, mass {p.mass:g}")
    return EXIT_BAD_INPUT if failed else EXIT_OK


def cmd_run(args) -> int:
    """Play a scenario back: collisions, swept area, clearance; reports to --out."""
    from shapemotion import report
    from shapemotion._io import check_out_dir, write_outputs
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out) if args.out else None
    if (args.gif or args.png) and out is None:
        raise UsageError("--gif/--png: need --out DIR to write into")
    _render_options(args)
    result = run_scenario(sc, _overrides(args))
    rep = report.run_to_dict(result)
    files = {}
    if out is not None:
        files = {out / "report.json": report.to_json(rep),
                 out / "report.md": report.to_markdown(rep)}
    if out is not None and (args.gif or args.png):
        opts = _render_options(args)
        if args.gif:
            files[out / "animation.gif"] = _gif_bytes(result, opts)
        if args.png:
            files[out / "figure.png"] = _png_bytes(result, opts)
    if out is not None:
        write_outputs(files)
    if args.format == "json":
        sys.stdout.write(report.to_json(rep))
    elif args.format == "text" or out is None:  # without --out, the summary is the output
        sys.stdout.write(report.to_text(rep))
    if files:
        print(f"wrote {', '.join(str(f) for f in files)}", file=sys.stderr)
    if args.fail_on_collision and result.collided:
        return EXIT_COLLISION
    return EXIT_OK


def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size: expected WIDTHxHEIGHT in pixels, got {text!r}") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise UsageError(f"--size: each side must be in [16, 4096] pixels, got {text!r}")
    return w, h


def _render_options(args) -> dict:
    if args.frames is not None and not 2 <= args.frames <= 5000:
        raise UsageError(f"--frames: must be in [2, 5000], got {args.frames}")
    if not 1 <= args.fps <= 100:
        raise UsageError(f"--fps: must be in [1, 100], got {args.fps}")
    if not 10 <= args.dpi <= 1200:
        raise UsageError(f"--dpi: must be in [10, 1200], got {args.dpi}")
    return {"size": _parse_size(args.size) if args.size else None, "dpi": args.dpi,
            "fps": args.fps, "frames": args.frames}


def _gif_bytes(result, opts) -> bytes:
    from shapemotion import render

    kw = {"fps": opts["fps"], "dpi": opts["dpi"]}
    if opts["frames"]:
        kw["frames"] = opts["frames"]
    if opts["size"]:
        kw["size"] = opts["size"]
    return render.render_gif(result, **kw)


def _png_bytes(result, opts) -> bytes:
    from shapemotion import render

    kw = {"dpi": opts["dpi"]}
    if opts["size"]:
        kw["size"] = opts["size"]
    return render.render_png(result, **kw)


def cmd_render(args) -> int:
    """Render a scenario's motion off-screen to a GIF animation or a PNG figure."""
    from shapemotion._io import atomic_write, check_out_file
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    suffix = args.output.lower().rsplit(".", 1)[-1] if "." in args.output else ""
    if suffix not in ("gif", "png"):
        raise UsageError(f"-o: the file must end in .gif or .png, got {args.output!r}")
    opts = _render_options(args)
    check_out_file(args.output, "-o")
    sc = load_scenario(args.scenario)
    result = run_scenario(sc, _overrides(args))
    data = _gif_bytes(result, opts) if suffix == "gif" else _png_bytes(result, opts)
    atomic_write(args.output, data)
    print(f"wrote {args.output}", file=sys.stderr)
    return EXIT_OK


def cmd_figures(args) -> int:
    """Regenerate the paper's Figures 4-7 from the shipped paper scenarios."""
    from pathlib import Path

    from shapemotion import render
    from shapemotion._io import check_out_dir, write_outputs

    out = check_out_dir(args.out)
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
    """Run every combination of e and weights; rank them in collision-avoidance terms."""
    from shapemotion import study
    from shapemotion._io import check_out_dir
    from shapemotion.scenario import load_scenario

    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out)
    e = _floats(args.e, "--e") if args.e else None
    weights = parse_weight_sets(args.weights) if args.weights else None
    frames = tuple(f.strip() for f in args.frame.split(",")) if args.frame else None
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be >= 1, got {args.workers}")
    res = study.compare(sc, out=out, e=e, weights=weights, frames=frames, mover=args.mover,
                        workers=args.workers, dask=args.dask, resume=args.resume)
    failed = sum(1 for r in res.rows if r.get("error"))
    note = " (interrupted: finished rows kept)" if res.interrupted else ""
    print(f"wrote {out}/compare.csv, .json, .md, .png: {len(res.rows)} rows, {failed} failed"
          f"{note}", file=sys.stderr)
    return 130 if res.interrupted else EXIT_OK


def cmd_optimize(args) -> int:
    """Search weights, e and free control poses for the least objective that clears all."""
    from shapemotion import optimize
    from shapemotion._io import check_out_dir
    from shapemotion.scenario import load_scenario

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be >= 1, got {args.workers}")
    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out)
    problem = optimize.problem_from(sc, vary=args.vary, objective=args.objective,
                                    clearance=args.clearance, budget=args.budget,
                                    seed=args.seed, mover=args.mover)
    res = optimize.optimize(sc, out=out, problem=problem, workers=args.workers or 1,
                            dask=args.dask, gif=args.gif)
    print(optimize.summary_line(res), file=sys.stderr)
    if res.interrupted:
        return 130
    # Nothing feasible: every candidate collided or broke the margin.
    return EXIT_COLLISION if res.best is None else EXIT_OK


def _add_render_options(p, default_frames=None):
    p.add_argument("--frames", type=int, default=default_frames,
                   help="GIF frames (default 120)")
    p.add_argument("--fps", type=int, default=30, help="GIF frames per second (default 30)")
    p.add_argument("--size", help="WIDTHxHEIGHT in pixels (default 600x600 GIF, 900x700 PNG)")
    p.add_argument("--dpi", type=int, default=100, help="dots per inch (default 100)")


def _add_motion_overrides(p):
    p.add_argument("--e", type=float, help="override e = b/a in (0, 1] for every mover "
                   "(or for --mover)")
    p.add_argument("--weights", help="override the weights, comma-separated, one per pose")
    p.add_argument("--frame", choices=("start", "world"), help="override the frame")
    p.add_argument("--mover", help="apply --e/--weights/--frame to this mover only")
    p.add_argument("--samples", type=int, help="evenly spaced samples per mover")
    p.add_argument("--tolerance", type=float,
                   help="collision tolerance relative to the mover's size (default 1e-3)")


# -- parser ---------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="shapemotion",
        description="Shape-dependent planar motions, played back in pymunk: collisions, "
        "swept area, clearance and headless animations.",
    )
    parser.add_argument("--version", action="version", version=f"shapemotion {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    common = _Parser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    _add = sub.add_parser

    def add_parser(name, **kw):
        return _add(name, parents=[common], **kw)

    sub.add_parser = add_parser

    p = sub.add_parser("motion", help="print the sampled poses of a motion",
                       description=cmd_motion.__doc__)
    p.add_argument("--poses", required=True,
                   help='control poses "x,y,theta_deg;x,y,theta_deg;..." (at least two)')
    p.add_argument("--e", type=float, required=True, help="shape ratio b/a in (0, 1]")
    p.add_argument("--weights", help='comma-separated weights, one per pose (default all 1)')
    p.add_argument("--samples", type=int, default=11, help="evenly spaced s values (default 11)")
    p.add_argument("--frame", choices=("start", "world"), default="start",
                   help="frame of Eq. (25): start (default, invariant) or world (literal)")
    p.add_argument("--format", choices=("csv", "json"), default="csv",
                   help="csv (default) or json")
    p.set_defaults(func=cmd_motion)

    p = sub.add_parser("check", help="validate scenario files", description=cmd_check.__doc__)
    p.add_argument("files", nargs="+", metavar="FILE")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("run", help="play a scenario back and report",
                       description=cmd_run.__doc__)
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--out", help="directory for report.json and report.md")
    _add_motion_overrides(p)
    p.add_argument("--fail-on-collision", action="store_true",
                   help="exit with code 1 when anything collides")
    p.add_argument("--format", choices=("text", "json", "none"), default="none",
                   help="also print the report to stdout (text is the default without --out)")
    p.add_argument("--gif", action="store_true", help="also write DIR/animation.gif")
    p.add_argument("--png", action="store_true", help="also write DIR/figure.png")
    _add_render_options(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("render", help="render a scenario to a GIF or PNG",
                       description=cmd_render.__doc__)
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="FILE.gif (animation) or FILE.png (figure)")
    _add_render_options(p)
    _add_motion_overrides(p)
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("figures", help="regenerate the paper's figures 4-7",
                       description=cmd_figures.__doc__)
    p.add_argument("--out", required=True, help="directory for the PNG files")
    p.add_argument("--scenarios",
                   help="folder holding paper-two-poses.toml and paper-three-poses.toml "
                        "(default: the copies installed with shapemotion)")
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("compare", help="compare a grid of e and weights",
                       description=cmd_compare.__doc__)
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--e", help="comma-separated e values (default: the [study] table)")
    p.add_argument("--weights", help='weight sets "1,1,1;1,0.25,1;..." (default: [study])')
    p.add_argument("--frame", help="start, world, or both as start,world")
    p.add_argument("--mover", help="vary this mover only (default: every mover)")
    p.add_argument("--out", required=True, help="directory for compare.csv/.json/.md/.png")
    p.add_argument("--workers", type=int, help="local processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="run on an existing Dask cluster (needs shapemotion[dask])")
    p.add_argument("--resume", action="store_true", help="skip rows already in compare.csv")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("optimize", help="optimise weights, e and free poses",
                       description=cmd_optimize.__doc__)
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--out", required=True, help="directory for best.toml and optimize.*")
    p.add_argument("--vary", action="append",
                   help='what may change: weights[=LO:HI], e=LO:HI, "poses[1].y=LO:HI" '
                        "(repeatable; default: the [optimize] table)")
    p.add_argument("--objective", choices=("swept_area", "object_norm_length", "path_length",
                                           "swept_overlap_area"))
    p.add_argument("--clearance", type=float, help="margin every obstacle must keep")
    p.add_argument("--budget", type=int, help="number of evaluations")
    p.add_argument("--seed", type=int, help="random seed (same seed, same result)")
    p.add_argument("--mover", help="the mover to optimise (default: the only one)")
    p.add_argument("--workers", type=int, help="local processes (default 1)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on an existing Dask cluster")
    p.add_argument("--gif", action="store_true", help="also write the best motion's animation")
    p.set_defaults(func=cmd_optimize)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    try:
        args = build_parser().parse_args(argv)
        if not getattr(args, "func", None):
            build_parser().print_help()
            return EXIT_OK
        return args.func(args)
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except BrokenPipeError:  # e.g. `shapemotion check ... | head`: not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if debug:
            traceback.print_exc()
        if _is_input_error(exc):
            print(f"error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        print(f"error: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(please report it; --debug shows the traceback)", file=sys.stderr)
        return 3


def _is_input_error(exc: BaseException) -> bool:
    try:
        from shapemotion.scenario import ScenarioError
    except ImportError:  # pragma: no cover - only while scenario.py is absent
        ScenarioError = UsageError
    return isinstance(exc, UsageError | ScenarioError | ValueError | OSError)


def _one_line(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())

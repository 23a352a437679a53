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

EXIT_OK, EXIT_COLLISION, EXIT_BAD_INPUT = 0, 1, 2


class UsageError(Exception):
    """A bad command-line value: reported as one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, not argparse's usage block
        raise UsageError(f"{self.prog}: {message}")


# -- argument parsing helpers -------------------------------------------------------------


def _floats(text: str, what: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in text.replace(" ", "").split(",") if v != "")
    except ValueError:
        raise UsageError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if not vals:
        raise UsageError(f"{what}: expected comma-separated numbers, got {text!r}")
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
    from shapemotion.casteljau import casteljau

    ctrl = parse_poses(args.poses)
    weights = _floats(args.weights, "--weights") if args.weights else None
    if args.samples < 2:
        raise UsageError(f"--samples: must be >= 2, got {args.samples}")
    s = np.linspace(0.0, 1.0, args.samples)
    try:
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
    if getattr(args, "weights", None):
        weights = _floats(args.weights, "--weights")
    return Overrides(e=args.e, weights=weights, frame=args.frame, mover=args.mover,
                     samples=args.samples, tolerance=args.tolerance)


def cmd_check(args) -> int:
    """Validate scenario files and summarise their bodies, poses and obstacles."""
    from shapemotion.pipeline import prepare_mover
    from shapemotion.scenario import load_scenario

    for path in args.files:
        sc = load_scenario(path)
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
            poses = "; ".join(f"({x:g}, {y:g}, {np.rad2deg(t):g}°)" for x, y, t in m.poses)
            print(f"    poses {poses}; weights {', '.join(f'{w:g}' for w in m.weights)}")
        for o in sc.obstacles:
            print(f"  obstacle {o.name}: {type(o.shape).__name__.lower()}")
        for p in sc.props:
            print(f"  prop {p.name}: {type(p.shape).__name__.lower()}, mass {p.mass:g}")
    return EXIT_OK


def cmd_run(args) -> int:
    """Play a scenario back: collisions, swept area, clearance; reports to --out."""
    from shapemotion import report
    from shapemotion._io import check_out_dir, write_outputs
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    sc = load_scenario(args.scenario)
    out = check_out_dir(args.out) if args.out else None
    result = run_scenario(sc, _overrides(args))
    rep = report.run_to_dict(result)
    if out is not None:
        write_outputs({out / "report.json": report.to_json(rep),
                       out / "report.md": report.to_markdown(rep)})
    if args.format == "text" or out is None:
        sys.stdout.write(report.to_text(rep))
    elif args.format == "json":
        sys.stdout.write(report.to_json(rep))
    if out is not None:
        print(f"wrote {out / 'report.json'} and {out / 'report.md'}", file=sys.stderr)
    if args.fail_on_collision and result.collided:
        return EXIT_COLLISION
    return EXIT_OK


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
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("motion", help="print the sampled poses of a motion",
                       description=cmd_motion.__doc__)
    p.add_argument("--poses", required=True,
                   help='control poses "x,y,theta_deg;x,y,theta_deg;..." (at least two)')
    p.add_argument("--e", type=float, required=True, help="shape ratio b/a in (0, 1]")
    p.add_argument("--weights", help='comma-separated weights, one per pose (default all 1)')
    p.add_argument("--samples", type=int, default=11, help="evenly spaced s values (default 11)")
    p.add_argument("--frame", choices=("start", "world"), default="start",
                   help="frame of Eq. (25): start (default, invariant) or world (literal)")
    p.add_argument("--format", choices=("csv", "json"), default="csv")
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
    p.set_defaults(func=cmd_run)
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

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

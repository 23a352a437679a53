"""The argument parser: every command, option, default and help text.

Defaults shown in ``--help`` are read from :data:`shapemotion.model.DEFAULTS` and the
limits from :data:`shapemotion.model.LIMITS`, so the help cannot drift from the library.
"""

from __future__ import annotations

import argparse

from shapemotion._version import __version__
from shapemotion.cli.commands import (
    cmd_check,
    cmd_compare,
    cmd_figures,
    cmd_motion,
    cmd_optimize,
    cmd_render,
    cmd_run,
    cmd_schema,
)
from shapemotion.cli.common import Parser
from shapemotion.cli.fit_command import add_fit_parser
from shapemotion.cli.plan_command import add_plan_parser
from shapemotion.cli.trials_command import add_trials_parser
from shapemotion.model import DEFAULTS, FRAMES, LIMITS, MOTIONS, OBJECTIVES

_FRAME_HELP = (
    "frame of Eq. (25): start (the first control pose's, invariant under rigid "
    "changes of the world frame), world (world axes, the paper read literally), "
    "pair (each blend in its own first pose's frame, invariant)"
)


def _size(wh) -> str:
    return f"{wh[0]}x{wh[1]}"


def _add_render_options(p) -> None:
    p.add_argument(
        "--frames",
        type=int,
        metavar="N",
        help=f"GIF frames, 2 to {LIMITS['frames']} (default {DEFAULTS['gif_frames']})",
    )
    p.add_argument(
        "--fps",
        type=int,
        default=DEFAULTS["gif_fps"],
        metavar="F",
        help=f"GIF frames per second, 1 to {LIMITS['fps']} (default "
        f"{DEFAULTS['gif_fps']}): a GIF stores each delay in whole "
        "hundredths of a second, and browsers slow delays under 20 ms down "
        "to 100 ms",
    )
    p.add_argument(
        "--size",
        metavar="WxH",
        help=f"image size in pixels, each side 16 to {LIMITS['pixels']} (default "
        f"{_size(DEFAULTS['gif_size'])} for a GIF, "
        f"{_size(DEFAULTS['png_size'])} for a PNG)",
    )
    lo, hi = LIMITS["dpi"]
    p.add_argument(
        "--dpi",
        type=int,
        default=DEFAULTS["dpi"],
        metavar="D",
        help=f"dots per inch of text and lines, {lo} to {hi} (default {DEFAULTS['dpi']})",
    )


def _add_motion_overrides(p) -> None:
    p.add_argument(
        "--e",
        type=float,
        metavar="E",
        help="override e = b/a in (0, 1] for every mover (or for --mover)",
    )
    p.add_argument(
        "--weights",
        metavar="W,W,...",
        help="override the weights, comma-separated, one per control pose",
    )
    p.add_argument("--frame", choices=FRAMES, help=f"override the {_FRAME_HELP}")
    p.add_argument("--mover", metavar="NAME", help="apply --e/--weights/--frame to this mover only")
    p.add_argument(
        "--samples",
        type=int,
        metavar="N",
        help=f"evenly spaced samples per mover, 2 to {LIMITS['samples']} (default: the scenario's)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        metavar="T",
        help="collision tolerance relative to the mover's size "
        f"(default {DEFAULTS['tolerance']:g})",
    )


def _add_executors(p, *, default: str) -> None:
    p.add_argument("--workers", type=int, metavar="N", help=f"local processes ({default})")
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786 (needs "
        "pip install 'shapemotion[dask]'; not with --workers)",
    )


def _motion(sub) -> None:
    p = sub.add_parser(
        "motion", help="print the sampled poses of a motion", description=cmd_motion.__doc__
    )
    p.add_argument(
        "--poses",
        required=True,
        metavar="X,Y,DEG;...",
        help='control poses "x,y,theta_deg;x,y,theta_deg;..." (at least two)',
    )
    p.add_argument("--e", type=float, required=True, metavar="E", help="shape ratio b/a in (0, 1]")
    p.add_argument(
        "--weights", metavar="W,W,...", help="comma-separated weights, one per pose (default all 1)"
    )
    p.add_argument(
        "--samples", type=int, default=11, metavar="N", help="evenly spaced s values (default 11)"
    )
    p.add_argument(
        "--frame",
        choices=FRAMES,
        default=DEFAULTS["frame"],
        help=f"the {_FRAME_HELP} (default {DEFAULTS['frame']})",
    )
    p.add_argument(
        "--kind",
        choices=MOTIONS,
        default="bezier",
        help="bezier (one motion of degree = poses - 1, the default), bspline "
        "(the poses are B-spline control poses) or through (the poses are "
        "keyframes the body passes through; no --weights)",
    )
    p.add_argument(
        "--degree", type=int, metavar="P", help="--kind bspline: the spline degree (default 3)"
    )
    p.add_argument(
        "--knots",
        metavar="K,K,...",
        help="--kind bspline: poses + degree + 1 clamped knots, e.g. "
        "0,0,0,0,0.5,1,1,1,1 (default clamped uniform)",
    )
    p.add_argument("--format", choices=("csv", "json"), default="csv", help="csv (default) or json")
    p.set_defaults(func=cmd_motion)


def _check(sub) -> None:
    p = sub.add_parser("check", help="validate scenario files", description=cmd_check.__doc__)
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario files (TOML)")
    p.set_defaults(func=cmd_check)


def _run(sub) -> None:
    p = sub.add_parser("run", help="play a scenario back and report", description=cmd_run.__doc__)
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (TOML)")
    p.add_argument("--out", metavar="DIR", help="directory for report.json and report.md")
    _add_motion_overrides(p)
    p.add_argument(
        "--fail-on-collision", action="store_true", help="exit with code 1 when anything collides"
    )
    p.add_argument(
        "--format",
        choices=("text", "json", "none"),
        help="print the report to stdout as text or json, or nothing (default: "
        "text without --out, nothing with it)",
    )
    p.add_argument("--gif", action="store_true", help="also write DIR/animation.gif")
    p.add_argument("--png", action="store_true", help="also write DIR/figure.png")
    p.add_argument(
        "--swept-rtol",
        type=float,
        default=1e-3,
        metavar="R",
        help="relative width (upper - lower)/lower of the proven bracket on each "
        "swept area, 1e-6 to 1 (default 1e-3; the swept-area estimate is refined to a "
        "tenth of it)",
    )
    _add_render_options(p)
    p.set_defaults(func=cmd_run)


def _render(sub) -> None:
    p = sub.add_parser(
        "render", help="render a scenario to a GIF or PNG", description=cmd_render.__doc__
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (TOML)")
    p.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FILE",
        help="FILE.gif (animation) or FILE.png (figure)",
    )
    _add_render_options(p)
    _add_motion_overrides(p)
    p.set_defaults(func=cmd_render)


def _figures(sub) -> None:
    p = sub.add_parser(
        "figures", help="regenerate the paper's figures 4-7", description=cmd_figures.__doc__
    )
    p.add_argument("--out", required=True, metavar="DIR", help="directory for the PNG files")
    p.add_argument(
        "--scenarios",
        metavar="DIR",
        help="folder holding paper-two-poses.toml and paper-three-poses.toml "
        "(default: the copies installed with shapemotion)",
    )
    p.set_defaults(func=cmd_figures)


def _compare(sub) -> None:
    p = sub.add_parser(
        "compare",
        help="compare a grid of e, weights and frames",
        description=cmd_compare.__doc__.strip()
        + f" A study runs at most {LIMITS['study_points']} combinations (grid points).",
        epilog="Rows are ranked: collision-free by swept area, then colliding "
        "by max depth, then failed; values within the tolerance (lengths "
        "within the collision tolerance, others within 1e-9 relative) rank "
        "as equal and the next key decides (clearance, path length; contact "
        "fraction, swept area).",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (TOML)")
    p.add_argument(
        "--e", metavar="E,E,...", help="comma-separated e values (default: the [study] table)"
    )
    p.add_argument(
        "--weights",
        metavar="W,W;W,W",
        help='weight sets "1,1,1;1,0.25,1;..." (default: the [study] table)',
    )
    p.add_argument(
        "--frame",
        metavar="F[,F]",
        help="frames to compare, comma-separated: start, world, pair (default: [study])",
    )
    p.add_argument(
        "--mover",
        metavar="NAME",
        help="the mover to vary (required when the scenario has several; "
        "default: [study].mover or the only mover)",
    )
    p.add_argument(
        "--out", required=True, metavar="DIR", help="directory for compare.csv, .json, .md and .png"
    )
    _add_executors(p, default="default: all cores, since the grid's runs are independent")
    p.add_argument("--resume", action="store_true", help="skip rows already in compare.csv")
    p.set_defaults(func=cmd_compare)


def _optimize(sub) -> None:
    p = sub.add_parser(
        "optimize", help="optimise weights, e and free poses", description=cmd_optimize.__doc__
    )
    p.add_argument(
        "scenario",
        metavar="SCENARIO",
        help="a scenario file (TOML), with an [optimize] table or --vary",
    )
    p.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="directory for best.toml, optimize.json, .md and .png",
    )
    p.add_argument(
        "--vary",
        action="append",
        metavar="SPEC",
        help='what may change: weights[=LO:HI], e=LO:HI, "poses[1].y=LO:HI" '
        "(repeatable; default: the [optimize] table). A bare weights holds the first "
        "weight at 1 (only ratios matter) and varies each other weight in "
        f"{DEFAULTS['weight_range'][0]:g} to {DEFAULTS['weight_range'][1]:g}, searched "
        "in log space; e stays inside (0, 1]; poses[i].x and .y are in scene units and "
        "poses[i].theta in degrees",
    )
    p.add_argument(
        "--objective",
        choices=OBJECTIVES,
        help="the measure to minimise over collision-free motions (default: the "
        f"[optimize] table's, else {DEFAULTS['objective']})",
    )
    p.add_argument(
        "--clearance",
        type=float,
        metavar="C",
        help="margin every obstacle must keep (default: the [optimize] table's, "
        f"else {DEFAULTS['clearance']:g})",
    )
    p.add_argument(
        "--budget",
        type=int,
        metavar="N",
        help=f"number of evaluations (default: the [optimize] table's, else {DEFAULTS['budget']})",
    )
    p.add_argument(
        "--seed",
        type=int,
        metavar="S",
        help="random seed; the same seed gives the same result (default: the "
        f"[optimize] table's, else {DEFAULTS['seed']})",
    )
    p.add_argument("--mover", metavar="NAME", help="the mover to optimise (default: the only one)")
    _add_executors(
        p,
        default="default 1: the search is mostly serial, and 2 workers speed "
        "up only its generations",
    )
    p.add_argument(
        "--gif", action="store_true", help="also write DIR/best.gif, the best motion's animation"
    )
    p.set_defaults(func=cmd_optimize)


def _schema(sub) -> None:
    p = sub.add_parser(
        "schema", help="print the JSON Schema of scenario files", description=cmd_schema.__doc__
    )
    p.add_argument("-o", "--output", metavar="FILE", help="write it to FILE instead")
    p.set_defaults(func=cmd_schema)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="shapemotion",
        description="Shape-dependent planar motions, played back in pymunk: collisions, "
        "swept area, clearance and headless animations.",
        epilog="exit codes: 0 done, 1 collided with --fail-on-collision (or nothing "
        "feasible), 2 bad input, 3 internal error, 130 interrupted, 143 terminated",
    )
    parser.add_argument("--version", action="version", version=f"shapemotion {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    common = Parser(add_help=False)
    common.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    _add = sub.add_parser

    def add_parser(name, **kw):
        return _add(name, parents=[common], **kw)

    sub.add_parser = add_parser
    for add in (
        _motion,
        _check,
        _run,
        _render,
        _figures,
        _compare,
        _optimize,
        add_fit_parser,
        add_trials_parser,
        add_plan_parser,
        _schema,
    ):
        add(sub)
    return parser

"""The argument parser: every command, option, default and help text."""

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
)
from shapemotion.cli.common import Parser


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


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="shapemotion",
        description="Shape-dependent planar motions, played back in pymunk: collisions, "
        "swept area, clearance and headless animations.",
    )
    parser.add_argument("--version", action="version", version=f"shapemotion {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    common = Parser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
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



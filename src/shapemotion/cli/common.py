"""What every command shares: exit codes, option names, argument parsing."""

from __future__ import annotations

import argparse
import re

import numpy as np

from shapemotion.errors import UsageError
from shapemotion.model import DEFAULTS, LIMITS

EXIT_OK, EXIT_COLLISION, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143

#: Library argument names whose messages the CLI shows under its option names.
#: ``overrides.NAME`` (from :class:`~shapemotion.model.Overrides`) maps the same way.
OPTIONS = {
    **{
        name: f"--{name}"
        for name in (
            "e",
            "weights",
            "frame",
            "mover",
            "samples",
            "tolerance",
            "workers",
            "dask",
            "vary",
            "objective",
            "clearance",
            "budget",
            "seed",
            "resume",
            "frames",
            "fps",
            "size",
            "dpi",
            "kind",
            "degree",
            "knots",
        )
    },
    # after the plain names, so that these win (study's "frames" is compare's --frame)
    "control": "--poses",
    "keyframes": "--poses",
    "output": "-o",
    "out": "--out",
    "frames": "--frame",
    "swept_rtol": "--swept-rtol",
}


def option_names(message: str) -> str:
    """Show a library message under the option that carries its argument.

    ``"overrides.e: must be ..."`` and ``"e: must be ..."`` become ``"--e: must be ..."``;
    a message that starts with anything else (a file name) is left as it is.
    """
    head = message.removeprefix("overrides.")
    for sep in (":", "["):
        name, found, rest = head.partition(sep)
        if found and name in OPTIONS:
            return f"{OPTIONS[name]}{sep}{rest}"
    return message


class Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kw):
        kw.setdefault("allow_abbrev", False)  # `--sample 3` must not mean --samples
        super().__init__(*args, **kw)
        # An argument that starts with '-' and a digit is a value, not an option (no option
        # is spelt so): `--size -5x500` and `--weights -1,2` then reach their own checks,
        # which name the rule, instead of argparse's "expected one argument".
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):  # one line, not argparse's usage block
        raise UsageError(f"{self.prog}: {message}")


def floats(text: str, what: str) -> tuple[float, ...]:
    fields = text.replace(" ", "").split(",")
    if not text.strip() or "" in fields:
        raise UsageError(f"{what}: expected comma-separated numbers with none empty, got {text!r}")
    try:
        vals = tuple(float(v) for v in fields)
    except ValueError:
        raise UsageError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    limit = LIMITS["abs_value"]
    for v in vals:
        if not np.isfinite(v) or abs(v) > limit:
            raise UsageError(
                f"{what}: each number must be finite and at most {limit:g} in "
                f"magnitude, got {text!r}"
            )
    return vals


def parse_poses(text: str, what: str = "--poses") -> np.ndarray:
    """``"x,y,deg;x,y,deg;..."`` -> (N, 3) array with theta in radians."""
    rows = [r for r in text.split(";") if r.strip()]
    poses = []
    for i, row in enumerate(rows):
        vals = floats(row, f"{what}[{i}]")
        if len(vals) != 3:
            raise UsageError(f"{what}[{i}]: expected x,y,theta_deg, got {row.strip()!r}")
        if abs(vals[2]) > LIMITS["abs_angle_deg"]:
            raise UsageError(
                f"{what}[{i}]: theta must be at most {LIMITS['abs_angle_deg']:g} "
                f"degrees in magnitude, got {vals[2]:g}"
            )
        poses.append((vals[0], vals[1], np.deg2rad(vals[2])))
    if len(poses) < 2:
        raise UsageError(f"{what}: need at least 2 poses separated by ';', got {text!r}")
    return np.array(poses)


def parse_weight_sets(text: str, what: str = "--weights") -> tuple[tuple[float, ...], ...]:
    return tuple(
        floats(part, f"{what}[{i}]")
        for i, part in enumerate(p for p in text.split(";") if p.strip())
    )


# -- subcommands ----------------------------------------------------------------------------


def overrides_from(args, scenario=None):
    """The run-time overrides the options give; with ``scenario``, ``--weights`` that does
    not suit one of several movers is refused with a pointer to ``--mover``."""
    from shapemotion.model import Overrides

    weights = None
    if getattr(args, "weights", None) is not None:
        weights = floats(args.weights, "--weights")
        if scenario is not None and args.mover is None:
            _refuse_weights_for_all(scenario, weights)
    if args.mover is not None and args.e is None and weights is None and args.frame is None:
        raise UsageError(
            "--mover: selects the mover that --e, --weights or --frame change, "
            "and none of them was given"
        )
    return Overrides(
        e=args.e,
        weights=weights,
        frame=args.frame,
        mover=args.mover,
        samples=args.samples,
        tolerance=args.tolerance,
    )


def _refuse_weights_for_all(scenario, weights) -> None:
    """``--weights`` without ``--mover`` applies to every mover; say so when one does not fit."""
    if len(scenario.movers) < 2:
        return  # the pipeline's own message names the one mover
    names = ", ".join(m.name for m in scenario.movers)
    for m in scenario.movers:
        if m.motion == "through":
            why = f'mover {m.name!r} has motion "through", which has no weights'
        elif len(m.poses) != len(weights):
            why = f"mover {m.name!r} has {len(m.poses)} control poses, got {len(weights)} weights"
        else:
            continue
        raise UsageError(
            f"--weights: {why}; without --mover the weights apply to every mover: "
            f"give --mover NAME (movers: {names})"
        )


def refuse_unused_render_options(args) -> None:
    """``run --frames 60`` without ``--gif`` would be silently ignored: say so instead."""
    given = [
        opt
        for opt, value, default in (
            ("--frames", args.frames, None),
            ("--fps", args.fps, DEFAULTS["gif_fps"]),
            ("--size", args.size, None),
            ("--dpi", args.dpi, DEFAULTS["dpi"]),
        )
        if value != default
    ]
    if given and not (args.gif or args.png):
        raise UsageError(f"{given[0]}: only used with --gif or --png, and neither was given")
    gif_only = [opt for opt in given if opt in ("--frames", "--fps")]
    if gif_only and not args.gif:
        raise UsageError(f"{gif_only[0]}: only used with --gif (a PNG has no frames)")


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size: expected WIDTHxHEIGHT in pixels, got {text!r}") from None
    hi = LIMITS["pixels"]
    if not (16 <= w <= hi and 16 <= h <= hi):
        raise UsageError(f"--size: each side must be in [16, {hi}] pixels, got {text!r}")
    return w, h


def _in_range(value: int, lo: int, hi: int, option: str, why: str = "") -> None:
    if not lo <= value <= hi:
        raise UsageError(f"{option}: must be in [{lo}, {hi}]{why}, got {value}")


def render_options(args) -> dict:
    """The render options, checked against the library's limits."""
    if args.frames is not None:
        _in_range(args.frames, 2, LIMITS["frames"], "--frames")
    _in_range(
        args.fps,
        1,
        LIMITS["fps"],
        "--fps",
        " (a GIF stores delays in whole hundredths of a second; faster plays slower)",
    )
    _in_range(args.dpi, *LIMITS["dpi"], "--dpi")
    return {
        "size": parse_size(args.size) if args.size else None,
        "dpi": args.dpi,
        "fps": args.fps,
        "frames": args.frames,
    }


def gif_bytes(result, opts) -> bytes:
    from shapemotion import render

    kw = {"fps": opts["fps"], "dpi": opts["dpi"]}
    if opts["frames"]:
        kw["frames"] = opts["frames"]
    if opts["size"]:
        kw["size"] = opts["size"]
    return render.render_gif(result, **kw)


def png_bytes(result, opts) -> bytes:
    from shapemotion import render

    kw = {"dpi": opts["dpi"]}
    if opts["size"]:
        kw["size"] = opts["size"]
    return render.render_png(result, **kw)


def one_line(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())

"""``shapemotion fit``: fit a shape-dependent motion to given poses in the object norm."""

from __future__ import annotations

import csv
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shapemotion.errors import InputError, LimitError, ScenarioError, UsageError
from shapemotion.model import LIMITS

__all__ = ["add_fit_parser", "cmd_fit"]

_FRAMES = ("start", "world", "pair")
_COLUMNS = ("x", "y", "theta_deg")
_OPTIONAL = ("s", "weight")


@dataclass
class _Given:
    """Poses to fit, in the body's own frame (radians), and where they came from."""

    file: str
    poses: np.ndarray
    rows: list[int]  # file row (line) of each pose
    s: np.ndarray | None = None
    weight: np.ndarray | None = None
    scenario: object | None = None  # the input Scenario, if the poses came from one
    mover: object | None = None
    delimiter: str | None = None  # a CSV's delimiter; None for a scenario file


def add_fit_parser(sub) -> None:
    p = sub.add_parser(
        "fit", help="fit a motion to given poses in the object norm", description=cmd_fit.__doc__
    )
    p.add_argument(
        "poses",
        metavar="POSES",
        help="a CSV with a header and x,y,theta_deg columns (optional s, weight), "
        "poses of the body's own frame; or a scenario file (FILE or "
        "FILE:NAME) whose mover's poses are fitted",
    )
    p.add_argument(
        "--body",
        metavar="BODY",
        help="box:WxH, ellipse:WxH, or a scenario file (FILE or FILE:NAME) whose "
        "mover's body is used (default: the POSES scenario's mover)",
    )
    p.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="directory for fit.toml, fit.json, fit.md and fit.png",
    )
    p.add_argument(
        "--kind",
        choices=("bezier", "bspline"),
        default="bspline",
        help="motion kind (default bspline)",
    )
    p.add_argument(
        "--degree",
        type=int,
        default=None,
        metavar="P",
        help="B-spline degree (default 3, or poses-1 for fewer than 4 poses); a Bezier "
        "motion has degree controls-1",
    )
    p.add_argument(
        "--controls",
        type=int,
        metavar="N",
        help="number of control poses (default: one per given pose for a B-spline, "
        "which interpolates; degree+1 for a Bezier motion)",
    )
    p.add_argument(
        "--e", type=float, metavar="E", help="shape ratio in (0, 1] (default the body's b/a)"
    )
    p.add_argument(
        "--frame",
        choices=_FRAMES,
        default="start",
        help="frame of Eq. (25): start, world or pair (default start)",
    )
    p.add_argument("--fit-weights", action="store_true", help="also fit the motion weights")
    p.add_argument(
        "--parametrize",
        choices=("objectnorm", "chord", "uniform", "given"),
        help="the starting s of each given pose: objectnorm spaces consecutive poses by "
        "their object-norm distance (Eq. 5, the RMS displacement of the body's points; the "
        "default), chord by sqrt(dx² + dy² + dθ²), uniform evenly, given reads the CSV's s "
        "column (the default when it has one; kept as given, not refined)",
    )
    p.add_argument(
        "--free-ends",
        action="store_true",
        help="fit the end poses too instead of matching them exactly",
    )
    p.set_defaults(func=cmd_fit)


def cmd_fit(args) -> int:
    """Fit a shape-dependent motion through or near given poses, minimising the sum of
    squared object-norm distances (Eq. 5); write fit.toml, fit.json, fit.md and fit.png."""
    from shapemotion._io import check_out_dir, write_outputs
    from shapemotion.fit import fit_motion

    out = check_out_dir(args.out, "--out")
    given = _read_poses(args.poses)
    shape, body = _body(args.body, given)
    parametrize = args.parametrize or ("given" if given.s is not None else "objectnorm")
    if given.s is not None and parametrize != "given":
        raise UsageError(
            f"--parametrize {parametrize}: {given.file} has an s column; use "
            "--parametrize given or remove the column"
        )
    if parametrize == "given" and given.s is None:
        raise UsageError(f"--parametrize given: {given.file} has no s column")
    degree = _check_counts(args, given)
    from shapemotion.motion.poses import compose

    principal = compose(given.poses, np.asarray(body.offset))
    try:
        res = fit_motion(
            principal,
            a=body.a,
            b=body.b,
            kind=args.kind,
            degree=degree,
            controls=args.controls,
            e=args.e,
            frame=args.frame,
            fit_weights=args.fit_weights,
            parametrize=parametrize,
            params=given.s,
            pose_weights=given.weight,
            free_ends=args.free_ends,
        )
    except (UsageError, ScenarioError):
        raise
    except InputError as exc:  # a library message: show it under the file's rows
        raise UsageError(_cli_message(str(exc), given)) from None
    files, d = _outputs(out, res, given, shape, body, principal, args, parametrize)
    write_outputs(files)
    for warning in d["warnings"]:
        print(f"fit: warning: {warning}", file=sys.stderr)
    for note in res.notes:
        print(f"fit: note: {note}", file=sys.stderr)
    # the minimised (weighted) objective first: unweighted RMS values can rank the fits the
    # other way when the CSV has a weight column
    w = d["weighted_objective"]
    print(
        f"fit: minimised objective sum w D^2 {w['this_fit']:.4g} (unit-weight x, y, theta "
        f"fit: {w['xytheta_fit']:.4g}); object-norm RMS {res.rms_norm:.4g} (max "
        f"{res.max_norm:.4g}), x, y, theta fit RMS {res.baseline.rms_norm:.4g}"
        f"{' (unweighted)' if given.weight is not None else ''}; wrote "
        f"{', '.join(str(f) for f in files)}",
        file=sys.stderr,
    )
    return 0


def _check_counts(args, given: _Given) -> int:
    n = given.poses.shape[0]
    if (
        args.kind == "bezier"
        and args.degree is not None
        and args.controls is not None
        and args.degree != args.controls - 1
    ):
        raise UsageError(
            f"--degree: a Bezier motion with {args.controls} control poses has "
            f"degree {args.controls - 1}, got --degree {args.degree}"
        )
    if args.kind == "bezier" and args.controls is not None and args.controls < 2:
        raise UsageError(
            f"--controls: a Bezier motion needs at least 2 control poses, got {args.controls}"
        )
    degree = _default_degree(args, n)
    if degree < 1:
        raise UsageError(f"--degree: must be >= 1, got {degree}")
    if n < degree + 1:
        raise UsageError(
            f"{given.file}: {n} poses, but degree {degree} needs at least {degree + 1}"
        )
    if args.controls is not None:
        if args.controls > n:
            raise UsageError(
                f"--controls: {args.controls} control poses need at least as "
                f"many given poses, and {given.file} has {n}"
            )
        if args.controls < degree + 1:
            raise UsageError(
                f"--controls: degree {degree} needs at least {degree + 1} "
                f"control poses, got {args.controls}"
            )
    count = args.controls or (n if args.kind == "bspline" else degree + 1)
    if count > LIMITS["control_poses"]:
        raise LimitError(
            f"--controls: at most {LIMITS['control_poses']} control poses, got "
            f"{count}"
            + ("" if args.controls else f" (one per pose of {given.file}): give --controls")
        )
    return degree


def _default_degree(args, n: int) -> int:
    """The degree the options give; unset, 3, or as many as the poses allow (a cubic needs
    4 control poses, and 3 poses fit exactly with a quadratic)."""
    if args.kind == "bezier" and args.controls is not None:
        return args.controls - 1
    if args.degree is not None:
        return args.degree
    return min(3, n - 1) if n >= 2 else 3


def _cli_message(message: str, given: _Given) -> str:
    """A library message under the CLI's names: ``poses[4]`` becomes the file's row."""

    def row(match):
        i = int(match.group(1))
        return f"row {given.rows[i]}" if 0 <= i < len(given.rows) else match.group(0)

    for name, column in (("params", "s"), ("pose_weights", "weight")):
        m = re.match(rf"{name}\[(\d+)\]: (.*)", message)
        if m:
            return f"{given.file}: {row(m)}, {column}: {m.group(2)}"
    if message.startswith("poses["):
        return f"{given.file}: " + re.sub(r"poses\[(\d+)\]", row, message)
    for name in ("controls", "degree", "e", "frame", "weights"):
        if message.startswith(f"{name}:"):
            return f"--{name.replace('_', '-')}{message[len(name) :]}"
    return f"{given.file}: {message}"


# -- inputs --------------------------------------------------------------------------------


def _split_name(spec: str) -> tuple[str, str | None]:
    """``FILE`` or ``FILE:NAME`` (a path that exists as given is never split)."""
    if Path(spec).exists() or ":" not in spec:
        return spec, None
    file, _, name = spec.rpartition(":")
    return file, name


def _scenario_mover(spec: str, what: str):
    from shapemotion.scenario import load_scenario

    file, name = _split_name(spec)
    sc = load_scenario(file)
    if name is None:
        return sc, sc.movers[0]
    try:
        return sc, sc.mover(name)
    except KeyError as exc:
        raise UsageError(f"{what}: {file}: {exc.args[0]}") from None


def _read_poses(spec: str) -> _Given:
    file, _ = _split_name(spec)
    if file.lower().endswith(".toml"):
        sc, mover = _scenario_mover(spec, "POSES")
        poses = mover.poses_array
        return _Given(spec, poses, [i + 1 for i in range(poses.shape[0])], scenario=sc, mover=mover)
    return _read_csv(spec)


#: Delimiters a CSV may use throughout, in the order tried; spreadsheets in locales with a
#: decimal comma save ';'-separated files (docs/fit.md, "The poses file").
_DELIMITERS = {",": "commas", ";": "semicolons", "\t": "tabs"}


def _csv_text(file: str) -> str:
    """The file's text: UTF-8, with a leading byte-order mark dropped as the TOML loader does."""
    path = Path(file)
    if path.is_dir():
        raise UsageError(f"{file}: is a directory, not a CSV file")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise UsageError(f"{file}: cannot read the poses: {exc.strerror or exc}") from None
    raw = raw.removeprefix(b"\xef\xbb\xbf")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = raw.rfind(b"\n", 0, exc.start) + 1
        row = raw.count(b"\n", 0, exc.start) + 1
        where = f"row {row}"
        header = raw.split(b"\n", 1)[0].decode("utf-8", errors="replace")
        delim = _delimiter(header, file)
        names = [h.strip() for h in header.split(delim)]
        col = raw[line_start : exc.start].decode("utf-8", errors="replace").count(delim)
        if row > 1 and col < len(names):
            where += f", {names[col]}"
        raise UsageError(
            f"{file}: {where}: not UTF-8 (byte 0x{raw[exc.start]:02x}); save the file as UTF-8 CSV"
        ) from None


def _delimiter(header: str, file: str) -> str:
    """The one delimiter the header uses; a header mixing two is refused."""
    used = [d for d in _DELIMITERS if d in header]
    if len(used) > 1:
        raise UsageError(
            f"{file}: row 1: the header mixes {' and '.join(_DELIMITERS[d] for d in used)}; "
            f"the file must be comma-separated (or semicolon- or tab-separated throughout), "
            f"got {header.strip()!r}"
        )
    return used[0] if used else ","


def _read_csv(file: str) -> _Given:
    text = _csv_text(file)
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines()) if ln.strip()]
    if not lines:
        raise UsageError(f"{file}: empty; expected a header row with x,y,theta_deg")
    delim = _delimiter(lines[0][1], file)
    header = [h.strip() for h in next(csv.reader([lines[0][1]], delimiter=delim))]
    for col in _COLUMNS:
        if col not in header:
            raise UsageError(
                f"{file}: row {lines[0][0]}: missing column {col!r} (the header "
                f"must name x,y,theta_deg; optional s, weight; comma-separated, or "
                f"semicolon- or tab-separated throughout), got {delim.join(header)!r}"
            )
    for col in header:
        if col not in _COLUMNS + _OPTIONAL or header.count(col) > 1:
            raise UsageError(
                f"{file}: row {lines[0][0]}, {col}: unknown or repeated column "
                f"(allowed: {', '.join(_COLUMNS + _OPTIONAL)})"
            )
    if len(lines) - 1 > LIMITS["samples"]:
        raise LimitError(f"{file}: at most {LIMITS['samples']} poses, got {len(lines) - 1}")
    values = {col: [] for col in header}
    for row, ln in lines[1:]:
        cells = [c.strip() for c in next(csv.reader([ln], delimiter=delim))]
        if len(cells) != len(header):
            raise UsageError(
                f"{file}: row {row}: expected {len(header)} values "
                f"({delim.join(header)}), got {len(cells)}"
            )
        for col, cell in zip(header, cells, strict=True):
            values[col].append(_number(cell, file, row, col))
    poses = (
        np.column_stack([values["x"], values["y"], np.deg2rad(values["theta_deg"])])
        if len(lines) > 1
        else np.zeros((0, 3))
    )
    rows = [r for r, _ in lines[1:]]
    s = np.array(values["s"]) if "s" in values else None
    weight = np.array(values["weight"]) if "weight" in values else None
    return _Given(file, poses, rows, s=s, weight=weight, delimiter=delim)


def _number(cell: str, file: str, row: int, col: str) -> float:
    try:
        v = float(cell)
    except ValueError:
        hint = " (write decimals with a point)" if "," in cell else ""
        raise UsageError(f"{file}: row {row}, {col}: not a number, got {cell!r}{hint}") from None
    limit = LIMITS["abs_angle_deg"] if col == "theta_deg" else LIMITS["abs_value"]
    if not np.isfinite(v) or abs(v) > limit:
        raise UsageError(
            f"{file}: row {row}, {col}: must be finite and at most {limit:g} in "
            f"magnitude, got {cell!r}"
        )
    if col == "weight" and not v > 0:
        raise UsageError(f"{file}: row {row}, weight: must be > 0, got {cell!r}")
    return v


_SHORTHAND = re.compile(r"(box|ellipse):([^x]+)x(.+)", re.IGNORECASE)


def _body(spec: str | None, given: _Given):
    """The body's shape and its BodyInfo (a, b, offset, outline)."""
    from shapemotion.model import Box, Ellipse
    from shapemotion.pipeline import body_info

    if spec is None:
        if given.mover is None:
            raise UsageError(
                "--body: required when POSES is a CSV file (box:WxH, "
                "ellipse:WxH or a scenario file)"
            )
        shape = given.mover.body
    else:
        m = _SHORTHAND.fullmatch(spec.strip())
        if m:
            try:
                w, h = float(m.group(2)), float(m.group(3))
            except ValueError:
                raise UsageError(
                    f"--body: expected {m.group(1)}:WxH with two numbers, got {spec!r}"
                ) from None
            if not (np.isfinite(w) and np.isfinite(h) and w > 0 and h > 0):
                raise UsageError(f"--body: width and height must be finite and > 0, got {spec!r}")
            shape = Box((w, h)) if m.group(1).lower() == "box" else Ellipse(w / 2, h / 2)
        elif spec.lower().startswith(("box:", "ellipse:")) or not _split_name(spec)[
            0
        ].lower().endswith(".toml"):
            raise UsageError(
                f"--body: expected box:WxH, ellipse:WxH or a scenario file "
                f"(FILE.toml or FILE.toml:NAME), got {spec!r}"
            )
        else:
            shape = _scenario_mover(spec, "--body")[1].body
    try:
        return shape, body_info(shape)
    except ValueError as exc:
        raise UsageError(f"--body: {spec!r}: {exc}") from None


# -- outputs -------------------------------------------------------------------------------


def _outputs(out: Path, res, given: _Given, shape, body, principal, args, parametrize):
    from shapemotion.fit import report
    from shapemotion.fit.plot import fit_png
    from shapemotion.model import Mover, Scenario
    from shapemotion.motion.poses import compose, inverse
    from shapemotion.scenario import scenario_to_toml

    control = compose(res.control, inverse(np.asarray(body.offset)))
    name = given.mover.name if given.mover is not None else "fitted"
    mover = Mover(
        name=name,
        body=shape,
        poses=tuple(tuple(map(float, p)) for p in control),
        weights=tuple(float(w) for w in res.weights),
        e=None if args.e is None else float(args.e),
        frame=args.frame,
        motion=res.kind,
        degree=res.degree if res.kind == "bspline" else None,
        knots=tuple(map(float, res.knots)) if res.kind == "bspline" else None,
    )
    stem = Path(_split_name(given.file)[0]).stem
    sc = Scenario(
        name=f"{stem}-fitted",
        movers=(mover,),
        description=f"A {res.kind} motion fitted by shapemotion fit to the poses "
        f"of {given.file} in the object norm (Eq. 5).",
    )
    if given.scenario is not None:
        sc = sc.replace(obstacles=given.scenario.obstacles, playback=given.scenario.playback)
    settings = {
        "kind": args.kind,
        "degree": res.degree,
        "controls": res.control.shape[0],
        "e": args.e,  # as given; the e used is fit.json's "e"
        "frame": args.frame,
        "fit_weights": bool(args.fit_weights),
        "parametrize": parametrize,
        "free_ends": bool(args.free_ends),
        "delimiter": given.delimiter,
        "body": args.body or f"{given.file} (its mover's body)",
    }
    d = report.fit_to_dict(
        res,
        offset=body.offset,
        source=given.file,
        rows=given.rows,
        settings=settings,
        poses=principal,
        pose_weights=given.weight,
    )
    png = fit_png(res, principal, body.outline, title=f"{stem}: {res.kind} fit", rows=given.rows)
    files = {
        out / "fit.toml": scenario_to_toml(sc),
        out / "fit.json": report.to_json(d),
        out / "fit.md": report.to_markdown(d),
        out / "fit.png": png,
    }
    return files, d

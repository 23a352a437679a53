"""``shapemotion trials``: a family of random scenes under paired settings, to Parquet."""

from __future__ import annotations

import math
import sys

from shapemotion.errors import UsageError

__all__ = ["add_trials_parser", "cmd_trials"]


def add_trials_parser(sub) -> None:
    p = sub.add_parser(
        "trials",
        help="run random scenes of a [family] under paired settings",
        description=cmd_trials.__doc__,
        epilog="Rows stream to DIR/trials.parquet as batches of scenes finish; when every "
        "scene is done, DIR/summary.json, .md and .png give rates with Wilson intervals, "
        "exact McNemar tests and bootstrap intervals (docs/trials.md).",
    )
    p.add_argument("family", metavar="FAMILY", help="a scenario file with a [family] table")
    p.add_argument(
        "--out", metavar="DIR", help="directory for trials.parquet and summary.json, .md, .png"
    )
    p.add_argument(
        "--scene",
        type=int,
        metavar="K",
        help="write scene K as a plain scenario file (-o FILE) instead of running",
    )
    p.add_argument(
        "--setting",
        type=int,
        metavar="J",
        help="with --scene: write setting J (0-based, as in the rows) into the mover",
    )
    p.add_argument("-o", "--output", metavar="FILE", help="with --scene: the scenario file")
    p.add_argument("--workers", type=int, metavar="N", help="local processes (default: all cores)")
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786 (not with --workers)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the rows in DIR/trials.parquet (same family only) and run the rest",
    )
    p.add_argument(
        "--batch",
        type=int,
        metavar="N",
        help="scenes unfinished at once, and per row group (default 16 per worker)",
    )
    p.add_argument(
        "--swept-rtol",
        type=float,
        default=1e-3,
        metavar="R",
        help="relative width of the proven swept-area bracket, as for run (default 1e-3)",
    )
    p.set_defaults(func=cmd_trials)


def _write_scene(args, plan) -> int:
    from shapemotion._io import atomic_write, check_out_file
    from shapemotion.trials import scene_file

    if args.output is None:
        raise UsageError("--scene: needs -o FILE to write the scene to")
    for option in ("out", "workers", "dask", "batch"):
        if getattr(args, option) is not None:
            raise UsageError(f"--{option}: not used with --scene")
    if args.resume:
        raise UsageError("--resume: not used with --scene")
    check_out_file(args.output, "-o")
    text = scene_file(plan, args.scene, args.setting)
    atomic_write(args.output, text)
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


def _check_run_options(args) -> None:
    if args.out is None:
        raise UsageError("--out: required (or --scene K -o FILE)")
    for option, value in (("--setting", args.setting), ("-o", args.output)):
        if value is not None:
            raise UsageError(f"{option}: only used with --scene")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be >= 1, got {args.workers}")
    if args.batch is not None and args.batch < 1:
        raise UsageError(f"--batch: must be >= 1, got {args.batch}")


def cmd_trials(args) -> int:
    """Run every random scene of a family under every setting; rows to Parquet, a summary."""
    from shapemotion import trials
    from shapemotion._io import check_out_dir
    from shapemotion.trials.store import done_scenes

    if not (math.isfinite(args.swept_rtol) and 1e-6 <= args.swept_rtol < 1):
        raise UsageError(f"--swept-rtol: must be in [1e-6, 1), got {args.swept_rtol:g}")
    base, family = trials.load_family(args.family)
    plan = trials.TrialPlan(base, family, swept_rtol=args.swept_rtol)
    if args.scene is not None:
        return _write_scene(args, plan)
    _check_run_options(args)
    out = check_out_dir(args.out, "--out")
    if args.resume and (out / "trials.parquet").exists():
        done_scenes(out / "trials.parquet", plan)  # refuse a changed family before any work
    res = trials.trials(
        plan, out, workers=args.workers, dask=args.dask, resume=args.resume, batch=args.batch
    )
    run = res.run
    if run.interrupted:
        print(
            f"stopped: {run.scenes_done} of {family.scenes} scenes in {run.path} "
            f"({run.rows} rows); run again with --resume to finish",
            file=sys.stderr,
        )
        return 128 + run.signal
    print(f"wrote {run.path} ({run.rows} rows) and {out}/summary.json, .md, .png", file=sys.stderr)
    return 0

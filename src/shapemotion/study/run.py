"""Running a study: each grid point through the one pipeline, on any executor.

A row's numbers are read from the pipeline's :class:`~shapemotion.pipeline.MoverResult`
record with the same conversion as ``report.json`` (:func:`shapemotion.report.json_float`:
a float, or None where not finite), so they equal ``shapemotion run``'s with the
same overrides to the last digit, and no report key is ever read back.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from shapemotion import executors
from shapemotion._digits import known
from shapemotion.errors import InputError
from shapemotion.model import Scenario
from shapemotion.report import json_float
from shapemotion.study.formats import NUMBERS
from shapemotion.study.grid import GridPoint, Lazy, base_e, point_keys, point_movers, row_key

__all__ = ["PointResult", "StudyResult", "evaluate_point", "run_point", "run_study"]


@dataclass(frozen=True, eq=False)
class PointResult:
    """Rows of one grid point and, for each row that ran, its centroid path."""

    rows: list[dict]
    paths: list[dict]


@dataclass(eq=False)
class StudyResult:
    """Rows in grid order, the centroid paths of the rows that ran, and whether a
    stop signal ended the study early (then only the finished rows are here).

    ``signal`` is the number of that signal (``signal.SIGINT`` for Ctrl-C,
    ``signal.SIGTERM``), None when the study ran to the end; a command exits
    ``128 + signal``.
    """

    rows: list[dict]
    paths: list[dict] = field(default_factory=list)
    interrupted: bool = False
    signal: int | None = None


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _failed_row(key: tuple, message: str) -> dict:
    name, e, w, f = key
    row = {"mover": name, "e": e, "weights": w, "frame": f, "collided": None}
    row.update(dict.fromkeys(NUMBERS))
    row["error"] = _one_line(message) or "failed"
    return row


def row_from_result(mr) -> dict:
    """The row of one mover's :class:`~shapemotion.pipeline.MoverResult`.

    The row's identity, e and the weights, is kept to 15 significant digits
    (:func:`shapemotion._digits.known`, as :func:`~shapemotion.study.grid.point_keys` keys
    it): a body's e of 0.4 / 2 is 0.2, not 0.20000000000000004. The measures are those of
    ``report.json`` to the last digit.
    """
    coll, motion = mr.collision, mr.motion
    return {
        "mover": mr.name,
        "e": known(motion.e),
        "weights": tuple(known(w) for w in motion.weights),
        "frame": motion.frame,
        "collided": bool(coll.collided),
        "first_contact_s": json_float(coll.first_contact_s),
        "contact_fraction": json_float(coll.contact_fraction),
        "max_depth": json_float(coll.max_depth),
        "min_clearance": json_float(coll.clearance.min),
        "swept_area": json_float(mr.swept.area) if mr.swept is not None else None,
        "swept_overlap_area": json_float(mr.swept_overlap_area),
        "path_length": json_float(mr.path_length),
        "object_norm_length": json_float(mr.object_norm_length),
        "error": "",
    }


def _path(row: dict, xy) -> dict:
    return {
        "mover": row["mover"],
        "e": row["e"],
        "weights": row["weights"],
        "frame": row["frame"],
        "collided": row["collided"],
        "xy": np.asarray(xy, dtype=np.float64),
    }


def evaluate_point(scenario: Scenario, point: GridPoint) -> PointResult:
    """Rows and centroid paths of one grid point; never raises for a bad combination.

    A ``ValueError`` (:class:`~shapemotion.errors.DenominatorError` among
    them) gives a row per mover of the point with the message in ``error``
    and empty numbers, and no path. Other exceptions propagate.
    """
    from shapemotion.pipeline import run_scenario

    try:
        result = run_scenario(scenario, point.overrides())
    except ValueError as exc:
        keys = point_keys(scenario, point, Lazy(lambda: base_e(scenario)))
        return PointResult([_failed_row(k, str(exc)) for k in keys], [])
    wanted = set(point_movers(scenario, point))
    rows, paths = [], []
    for mr in result.movers:
        if mr.name not in wanted:
            continue
        row = row_from_result(mr)
        rows.append(row)
        paths.append(_path(row, mr.motion.poses_at(mr.s)[:, :2]))
    return PointResult(rows, paths)


def run_point(scenario: Scenario, point: GridPoint) -> list[dict]:
    """The rows (one per mover of ``point``) of one grid point; see :func:`evaluate_point`."""
    return evaluate_point(scenario, point).rows


def motion_paths(scenario: Scenario, point: GridPoint, rows: list[dict]) -> list[dict]:
    """Centroid paths of rows read back from a file: the motion only, no playback."""
    from shapemotion.pipeline import apply_overrides, prepare_mover

    ok = [r for r in rows if not r["error"]]
    if not ok:
        return []
    sc = apply_overrides(scenario, point.overrides())
    out = []
    for row in ok:
        motion = prepare_mover(sc.mover(row["mover"])).motion
        s = np.linspace(0.0, 1.0, motion.samples)
        out.append(_path(row, motion.poses_at(s)[:, :2]))
    return out


def progress_bar(total: int, enabled):
    """The bar of ``compare`` (a name tests can replace)."""
    return executors.progress_bar(total, enabled, desc="compare", unit="run")


def _gather(scenario, points, todo, results, workers, dask, progress) -> None:
    """Run ``points[i]`` for i in ``todo`` into ``results`` as they finish."""
    jobs = executors.run_unordered(
        evaluate_point, [points[i] for i in todo], shared=scenario, workers=workers, dask=dask
    )
    bar = None
    try:
        with contextlib.closing(jobs):
            for k, res in jobs:
                results[todo[k]] = res
                # Made after the first result, so a fork pool forks before tqdm's thread.
                if bar is None:
                    bar = progress_bar(len(todo), progress)
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()


def run_study(
    scenario: Scenario,
    points: Iterable[GridPoint],
    *,
    workers: int | None = None,
    dask=None,
    progress: bool | None = None,
    skip: Iterable[dict] = (),
) -> StudyResult:
    """Run grid points and gather their rows in grid order.

    Parameters
    ----------
    scenario : Scenario
    points : iterable of GridPoint
        From :func:`~shapemotion.study.grid_points`.
    workers : int, optional
        Local processes (default ``os.cpu_count()``); 1 runs in this process.
    dask : str or distributed.Client, optional
        Run on an existing Dask cluster instead (``shapemotion[dask]`` extra);
        the workers need shapemotion installed.
    progress : bool, optional
        A tqdm bar on stderr; None: only when stderr is a terminal.
    skip : iterable of dict
        Rows already done (``--resume``): a point whose rows are all here is
        not run again, and these rows are returned in its place.

    Returns
    -------
    StudyResult
        ``interrupted`` is True after Ctrl-C (or, inside
        :func:`shapemotion.executors.stop_signals`, SIGTERM): the pending work
        was cancelled, the workers stopped, and ``rows`` holds the finished ones
        (still in grid order).
    """
    points = list(points)
    if dask is not None and workers is not None:
        raise InputError("workers: not used with --dask (the cluster has its own workers)")
    n = 1 if dask is not None else executors.check_workers(workers)
    e_of = Lazy(lambda: base_e(scenario))
    done = {row_key(r): r for r in skip}
    keys = [point_keys(scenario, p, e_of) if done else None for p in points]
    todo = [i for i, k in enumerate(keys) if not (k and all(x in done for x in k))]

    results: dict[int, PointResult] = {}
    stopped = None
    if todo:
        try:
            _gather(scenario, points, todo, results, n, dask, progress)
        except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM as executors.Terminated
            stopped = executors.signal_of(exc)

    rows, paths = [], []
    for i, point in enumerate(points):
        if i in results:
            rows += results[i].rows
            paths += results[i].paths
        elif keys[i] is not None and all(k in done for k in keys[i]):
            old = [done[k] for k in keys[i]]
            rows += old
            paths += motion_paths(scenario, point, old)
    return StudyResult(rows=rows, paths=paths, interrupted=stopped is not None, signal=stopped)

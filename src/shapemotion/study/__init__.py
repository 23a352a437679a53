"""Comparison studies: a grid of e, weights and frames, run and ranked.

``shapemotion compare`` calls :func:`compare`, which builds the grid
(:func:`grid_points`), runs every point through the one pipeline
(:func:`run_point` → :func:`shapemotion.pipeline.run_scenario` →
:func:`shapemotion.report.run_to_dict`) on local processes or a Dask cluster
(:func:`run_study`), and writes ``compare.csv``, ``compare.json``,
``compare.md`` and ``compare.png`` atomically.

A row's numbers are read from the report dict of ``shapemotion run`` with the
same overrides, so they are equal to the last digit; the CSV writes floats with
``repr`` so they survive a round trip (:func:`rows_to_csv`,
:func:`rows_from_csv`). Results do not depend on the executor or the number of
workers, and rows always come in grid order.

A combination whose motion cannot be evaluated (a vanishing rational
denominator, or any other ``ValueError``) becomes a row with its error message
and empty numbers; the other rows complete. Ctrl-C cancels the pending work and
keeps the finished rows (``StudyResult.interrupted``).

:func:`executor_map` gives the same executors as a ``map``-like callable, for
example for ``scipy.optimize.differential_evolution(workers=...)``.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import itertools
import json
import math
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shapemotion._version import __version__
from shapemotion.model import FRAMES, Overrides, Scenario
from shapemotion.motion.casteljau import check_weights
from shapemotion.motion.interpolants import check_e

__all__ = [
    "COLUMNS",
    "MAX_GRID",
    "GridPoint",
    "MissingExtraError",
    "PointResult",
    "StudyResult",
    "compare",
    "compare_outputs",
    "evaluate_point",
    "executor_map",
    "grid_points",
    "rank_rows",
    "rows_from_csv",
    "rows_to_csv",
    "rows_to_markdown",
    "run_point",
    "run_study",
]

#: The columns of a row and of ``compare.csv``, in order.
COLUMNS = (
    "mover", "e", "weights", "frame", "collided", "first_contact_s", "contact_fraction",
    "max_depth", "min_clearance", "swept_area", "swept_overlap_area", "path_length",
    "object_norm_length", "error",
)
#: The measured columns: None in a failed row.
NUMBERS = COLUMNS[5:-1]
#: Most grid points one study may have (len e × weight sets × frames).
MAX_GRID = 10_000

CSV_NAME, JSON_NAME, MD_NAME, PNG_NAME = "compare.csv", "compare.json", "compare.md", "compare.png"


class MissingExtraError(ImportError, ValueError):
    """An optional dependency is missing (a ValueError too: the CLI reports it in one line)."""


@dataclass(frozen=True)
class GridPoint:
    """One combination of a study: the overrides of one run.

    ``mover`` None applies ``e``, ``weights`` and ``frame`` to every mover and
    gives a row per mover; a name gives that mover's row only. ``e``,
    ``weights`` or ``frame`` None keeps the mover's own value.
    """

    mover: str | None
    e: float | None
    weights: tuple[float, ...] | None
    frame: str | None

    def overrides(self) -> Overrides:
        return Overrides(e=self.e, weights=self.weights, frame=self.frame, mover=self.mover)


@dataclass(frozen=True, eq=False)
class PointResult:
    """Rows of one grid point and, for each row that ran, its centroid path."""

    rows: list[dict]
    paths: list[dict]


@dataclass(eq=False)
class StudyResult:
    """Rows in grid order, the centroid paths of the rows that ran, and whether
    Ctrl-C stopped the study early (then only the finished rows are here)."""

    rows: list[dict]
    paths: list[dict] = field(default_factory=list)
    interrupted: bool = False


# ----------------------------------------------------------------------------------- grid


def _as_tuple(value):
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, str | float | int):
        return (value,)
    out = tuple(value)
    return out or None


def _no_duplicates(values, what: str) -> None:
    seen = []
    for v in values:
        if v in seen:
            raise ValueError(f"{what}: lists {list(v) if isinstance(v, tuple) else v!r} twice")
        seen.append(v)


def grid_points(scenario: Scenario, *, e=None, weights=None, frames=None,
                mover: str | None = None) -> list[GridPoint]:
    """The cartesian product of the study's e values, weight sets and frames.

    Each argument left as None (or empty) comes from the scenario's ``[study]``
    table; given values win. An axis given nowhere keeps each mover's own value.
    Order: e outermost, then weights, then frames, as listed.

    Parameters
    ----------
    scenario : Scenario
    e : sequence of float, optional
        Shape ratios in (0, 1].
    weights : sequence of sequences of float, optional
        Weight sets, one weight per control pose of each mover varied.
    frames : sequence of str, optional
        ``"start"`` and/or ``"world"`` (a single string is one frame).
    mover : str, optional
        Vary this mover only; None: ``[study] mover``, else every mover.

    Raises
    ------
    ValueError
        Naming the option (``--e``, ``--weights``, ``--frame``, ``--mover``,
        or ``study.*`` for values from the file): no grid at all, an unknown
        mover, a value out of range, a value listed twice, a weight set whose
        length differs from a mover's number of control poses, too many points.
    """
    st = scenario.study
    es, e_src = _as_tuple(e), "--e"
    ws, w_src = _as_tuple(weights), "--weights"
    fs, f_src = _as_tuple(frames), "--frame"
    mv, m_src = mover, "--mover"
    if ws is not None and ws and not isinstance(ws[0], Sequence):
        ws = (ws,)  # one weight set given flat
    if st is not None:
        if es is None and st.e:
            es, e_src = tuple(st.e), "study.e"
        if ws is None and st.weights:
            ws, w_src = tuple(st.weights), "study.weights"
        if fs is None and st.frames:
            fs, f_src = tuple(st.frames), "study.frames"
        if mv is None and st.mover is not None:
            mv, m_src = st.mover, "study.mover"
    if es is None and ws is None and fs is None:
        raise ValueError(
            "--e/--weights/--frame: nothing to compare: give --e, --weights or --frame, or a "
            f"[study] table in the scenario ({scenario.source or scenario.name})"
        )

    names = [m.name for m in scenario.movers]
    if mv is not None and mv not in names:
        raise ValueError(f"{m_src}: no mover named {mv!r} (movers: {', '.join(names)})")
    varied = [m for m in scenario.movers if mv in (None, m.name)]

    if es is not None:
        es = tuple(check_e(v, f"{e_src}[{k}]") for k, v in enumerate(es))
        _no_duplicates(es, e_src)
    if ws is not None:
        rows = []
        for j, w in enumerate(ws):
            path = f"{w_src}[{j}]"
            if isinstance(w, str | bytes) or not isinstance(w, Sequence):
                raise ValueError(f"{path}: must be a list of weights, got {w!r}")
            for m in varied:
                if len(w) != len(m.poses):
                    hint = "" if mv is not None or len(varied) == 1 else "; give --mover"
                    raise ValueError(f"{path}: mover {m.name!r} has {len(m.poses)} control "
                                     f"poses, got {len(w)} weights{hint}")
            rows.append(tuple(float(x) for x in check_weights(w, len(w), path)))
        ws = tuple(rows)
        _no_duplicates(ws, w_src)
    if fs is not None:
        for k, f in enumerate(fs):
            if f not in FRAMES:
                raise ValueError(f"{f_src}[{k}]: must be one of {', '.join(FRAMES)}, got {f!r}")
        _no_duplicates(fs, f_src)

    count = len(es or (None,)) * len(ws or (None,)) * len(fs or (None,))
    if count > MAX_GRID:
        raise ValueError(f"{e_src}/{w_src}: the grid has {count} points, more than the limit "
                         f"of {MAX_GRID}")
    return [GridPoint(mover=mv, e=ev, weights=wv, frame=fv)
            for ev, wv, fv in itertools.product(es or (None,), ws or (None,), fs or (None,))]


def point_movers(scenario: Scenario, point: GridPoint) -> list[str]:
    """Names of the movers that get a row for ``point``, in scenario order."""
    return [m.name for m in scenario.movers if point.mover in (None, m.name)]


def _base_e(scenario: Scenario) -> dict[str, float]:
    """Each mover's e without overrides (its own, else its body's)."""
    from shapemotion.pipeline import prepare_mover

    return {m.name: float(prepare_mover(m).motion.e) if m.e is None else float(m.e)
            for m in scenario.movers}


def _point_keys(scenario: Scenario, point: GridPoint, base_e) -> list[tuple]:
    """The (mover, e, weights, frame) identities of the rows of ``point``."""
    keys = []
    for m in scenario.movers:
        if point.mover not in (None, m.name):
            continue
        e = point.e if point.e is not None else base_e()[m.name]
        w = point.weights if point.weights is not None else m.weights
        f = point.frame if point.frame is not None else m.frame
        keys.append((m.name, float(e), tuple(float(x) for x in w), f))
    return keys


def row_key(row: dict) -> tuple:
    """A row's identity in its study: (mover, e, weights, frame)."""
    return (row["mover"], float(row["e"]), tuple(float(x) for x in row["weights"]),
            row["frame"])


# ---------------------------------------------------------------------------- one point


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _failed_row(key: tuple, message: str) -> dict:
    name, e, w, f = key
    row = {"mover": name, "e": e, "weights": w, "frame": f, "collided": None}
    row.update(dict.fromkeys(NUMBERS))
    row["error"] = _one_line(message) or "failed"
    return row


def _row_from_report(md: dict) -> dict:
    c = md["collision"]
    return {
        "mover": md["name"],
        "e": md["motion"]["e"],
        "weights": tuple(md["motion"]["weights"]),
        "frame": md["motion"]["frame"],
        "collided": c["collided"],
        "first_contact_s": c["first_contact_s"],
        "contact_fraction": c["contact_fraction"],
        "max_depth": c["max_depth"],
        "min_clearance": md["clearance"]["min"],
        "swept_area": md["swept_area"],
        "swept_overlap_area": md["swept_overlap_area"],
        "path_length": md["path_length"],
        "object_norm_length": md["object_norm_length"],
        "error": "",
    }


def _path(row: dict, xy) -> dict:
    return {"mover": row["mover"], "e": row["e"], "weights": row["weights"],
            "collided": row["collided"], "xy": np.asarray(xy, dtype=np.float64)}


def evaluate_point(scenario: Scenario, point: GridPoint) -> PointResult:
    """Rows and centroid paths of one grid point; never raises for a bad combination.

    A ``ValueError`` (:class:`~shapemotion.motion.casteljau.DenominatorError` among
    them) gives a row per mover of the point with the message in ``error``
    and empty numbers, and no path. Other exceptions propagate.
    """
    from shapemotion import report
    from shapemotion.pipeline import run_scenario

    try:
        result = run_scenario(scenario, point.overrides())
        rep = report.run_to_dict(result)
    except ValueError as exc:
        keys = _point_keys(scenario, point, _lazy(lambda: _base_e(scenario)))
        return PointResult([_failed_row(k, str(exc)) for k in keys], [])
    wanted = set(point_movers(scenario, point))
    rows, paths = [], []
    for md, mr in zip(rep["movers"], result.movers, strict=True):
        if md["name"] not in wanted:
            continue
        row = _row_from_report(md)
        rows.append(row)
        paths.append(_path(row, mr.motion.poses_at(mr.s)[:, :2]))
    return PointResult(rows, paths)


def run_point(scenario: Scenario, point: GridPoint) -> list[dict]:
    """The rows (one per mover of ``point``) of one grid point; see :func:`evaluate_point`."""
    return evaluate_point(scenario, point).rows


def _motion_paths(scenario: Scenario, point: GridPoint, rows: list[dict]) -> list[dict]:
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


class _lazy:
    """A value computed on first call."""

    def __init__(self, fn):
        self._fn, self._done, self._value = fn, False, None

    def __call__(self):
        if not self._done:
            self._value, self._done = self._fn(), True
        return self._value


# ------------------------------------------------------------------------------ executors


def _check_workers(workers) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers: must be an integer >= 1, got {workers!r}")
    return workers


def _preload() -> None:
    """Import everything a run needs, so forked workers inherit it loaded."""
    import pymunk  # noqa: F401
    import shapely  # noqa: F401

    from shapemotion import measure, report, sim  # noqa: F401
    from shapemotion.pipeline import run_scenario  # noqa: F401


_PRELOAD = ("pymunk", "shapely", "shapemotion.pipeline", "shapemotion.sim",
            "shapemotion.measure", "shapemotion.report", "shapemotion.study")


def _mp_context():
    """fork when it is safe (one thread), else forkserver, else spawn.

    fork starts a worker in milliseconds with the parent's imports; it is not
    safe in a process that runs other threads (a Dask client, a progress bar),
    so those get the forkserver, which imports the modules once.
    """
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and sys.platform != "darwin" and threading.active_count() == 1:
        with contextlib.suppress(ImportError):
            _preload()
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(list(_PRELOAD))
        return ctx
    return multiprocessing.get_context("spawn")


_WORKER_SCENARIO: Scenario | None = None


def _init_worker(scenario: Scenario | None) -> None:
    """Pool initializer: leave Ctrl-C to the parent, load the modules, keep the scenario."""
    global _WORKER_SCENARIO
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(ImportError):
        _preload()
    _WORKER_SCENARIO = scenario


def _worker_point(point: GridPoint) -> PointResult:
    return evaluate_point(_WORKER_SCENARIO, point)


def _pool(workers: int, scenario: Scenario | None = None):
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=workers, mp_context=_mp_context(),
                               initializer=_init_worker, initargs=(scenario,))


def _abandon(executor) -> None:
    """Cancel what has not started and stop the workers at once."""
    if hasattr(executor, "terminate_workers"):  # Python >= 3.14
        executor.terminate_workers()
        return
    # Before 3.14 there is no public way; shutdown() forgets the processes, so take
    # them first.
    procs = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)


def _dask_client(dask):
    """(client, owned): a Client for an address string, or the Client given."""
    try:
        import distributed
    except ImportError as exc:
        raise MissingExtraError(
            "--dask: needs the 'distributed' package: pip install 'shapemotion[dask]'"
        ) from exc
    if isinstance(dask, distributed.Client):
        return dask, False
    if isinstance(dask, str):
        try:
            return distributed.Client(dask, set_as_default=False, timeout="10s"), True
        except (OSError, TimeoutError, ValueError) as exc:
            raise ValueError(f"--dask: cannot connect to {dask!r}: {_one_line(exc)}") from exc
    raise TypeError(f"dask: expected an address string or a distributed.Client, got {dask!r}")


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _progress_bar(total: int, enabled: bool):
    # tqdm(disable=True) still starts tqdm's monitor thread and never stops it, and
    # a thread in this process rules out fork for the next pool: no tqdm at all then.
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, file=sys.stderr, unit="run", desc="compare", dynamic_ncols=True)


def _run_serial(scenario, todo, points, results, make_bar):
    bar = make_bar()
    for i in todo:
        results[i] = evaluate_point(scenario, points[i])
        bar.update(1)


def _run_pool(scenario, todo, points, results, make_bar, workers):
    from concurrent.futures import FIRST_COMPLETED, wait

    # The pool forks before the progress bar starts its monitor thread.
    with _pool(min(workers, len(todo)), scenario) as ex:
        futures = {ex.submit(_worker_point, points[i]): i for i in todo}
        pending = set(futures)
        try:
            bar = make_bar()
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=futures.__getitem__):
                    results[futures[fut]] = fut.result()
                    bar.update(1)
        except BaseException:
            _abandon(ex)
            raise


def _run_dask(scenario, todo, points, results, make_bar, dask):
    client, owned = _dask_client(dask)
    try:
        import distributed

        bar = make_bar()
        sc = client.scatter(scenario, broadcast=True, hash=False)
        futures = [client.submit(evaluate_point, sc, points[i], pure=False) for i in todo]
        index = {f.key: i for f, i in zip(futures, todo, strict=True)}
        try:
            for fut in distributed.as_completed(futures):
                results[index[fut.key]] = fut.result()
                bar.update(1)
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        if owned:
            client.close()


def run_study(scenario: Scenario, points: Iterable[GridPoint], *, workers: int | None = None,
              dask=None, progress: bool | None = None, skip: Iterable[dict] = ()) -> StudyResult:
    """Run grid points and gather their rows in grid order.

    Parameters
    ----------
    scenario : Scenario
    points : iterable of GridPoint
        From :func:`grid_points`.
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
        ``interrupted`` is True after Ctrl-C: the pending work was cancelled
        and ``rows`` holds the finished ones (still in grid order).
    """
    points = list(points)
    if dask is not None and workers is not None:
        raise ValueError("--workers: not used with --dask (the cluster has its own workers)")
    n = 1 if dask is not None else _check_workers(workers)
    base = _lazy(lambda: _base_e(scenario))
    done = {row_key(r): r for r in skip}
    keys = [_point_keys(scenario, p, base) if done else None for p in points]
    todo = [i for i, k in enumerate(keys) if not (k and all(x in done for x in k))]
    if progress is None:
        progress = bool(getattr(sys.stderr, "isatty", lambda: False)())

    results: dict[int, PointResult] = {}
    interrupted = False
    bars = []

    def make_bar():
        bars.append(_progress_bar(len(todo), progress))
        return bars[-1]

    if todo:
        try:
            if dask is not None:
                _run_dask(scenario, todo, points, results, make_bar, dask)
            elif n == 1 or len(todo) == 1:
                _run_serial(scenario, todo, points, results, make_bar)
            else:
                _run_pool(scenario, todo, points, results, make_bar, n)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            for bar in bars:
                bar.close()

    rows, paths = [], []
    for i, point in enumerate(points):
        if i in results:
            rows += results[i].rows
            paths += results[i].paths
        elif keys[i] is not None and all(k in done for k in keys[i]):
            old = [done[k] for k in keys[i]]
            rows += old
            paths += _motion_paths(scenario, point, old)
    return StudyResult(rows=rows, paths=paths, interrupted=interrupted)


@contextlib.contextmanager
def executor_map(workers: int | None = None, dask=None) -> Iterator[Callable]:
    """A ``map``-like callable ``f(func, iterable) -> list`` on local processes or Dask.

    Results come in input order whatever the executor. The processes (or the
    Dask connection) live as long as the ``with`` block, so repeated calls (the
    generations of ``scipy.optimize.differential_evolution(workers=f)``) pay
    the start-up once. ``func`` and the items must be picklable (module-level
    functions) unless ``workers=1``.
    """
    if dask is not None:
        if workers is not None:
            raise ValueError("--workers: not used with --dask (the cluster has its own workers)")
        client, owned = _dask_client(dask)
        try:
            def dask_map(func, iterable):
                futures = client.map(func, list(iterable), pure=False)
                try:
                    return client.gather(futures)
                except BaseException:
                    client.cancel(futures)
                    raise

            yield dask_map
        finally:
            if owned:
                client.close()
        return
    n = _check_workers(workers)
    if n == 1:
        yield lambda func, iterable: list(map(func, iterable))
        return
    with _pool(n) as ex:
        def pool_map(func, iterable):
            items = list(iterable)
            chunk = max(1, math.ceil(len(items) / (4 * n)))
            return list(ex.map(func, items, chunksize=chunk))

        try:
            yield pool_map
        except BaseException:
            _abandon(ex)
            raise


# --------------------------------------------------------------------------------- formats


def _csv_float(x) -> str:
    return "" if x is None else repr(float(x))


def rows_to_csv(rows: Iterable[dict]) -> str:
    """CSV with the :data:`COLUMNS` header; floats as ``repr`` (exact round trip).

    Weights are one field ``"1.0,0.25,1.0"``; ``collided`` is ``true``/``false``;
    a missing number is an empty field.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        collided = r["collided"]
        w.writerow([
            r["mover"], _csv_float(r["e"]), ",".join(_csv_float(x) for x in r["weights"]),
            r["frame"], "" if collided is None else ("true" if collided else "false"),
            *(_csv_float(r[c]) for c in NUMBERS), r["error"] or "",
        ])
    return buf.getvalue()


def rows_from_csv(text: str) -> list[dict]:
    """Rows back from :func:`rows_to_csv` text, equal to the rows written.

    Raises
    ------
    ValueError
        For another header or a field that does not parse (with its line).
    """
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None or tuple(header) != COLUMNS:
        raise ValueError(f"expected the header {','.join(COLUMNS)}, got "
                         f"{','.join(header) if header else 'nothing'}")
    rows = []
    for line, rec in enumerate(reader, start=2):
        if not rec:
            continue
        if len(rec) != len(COLUMNS):
            raise ValueError(f"line {line}: expected {len(COLUMNS)} fields, got {len(rec)}")
        d = dict(zip(COLUMNS, rec, strict=True))
        try:
            row = {"mover": d["mover"], "e": float(d["e"]),
                   "weights": tuple(float(x) for x in d["weights"].split(",")),
                   "frame": d["frame"]}
            if d["collided"] not in ("true", "false", ""):
                raise ValueError(f"collided: expected true, false or nothing, got "
                                 f"{d['collided']!r}")
            row["collided"] = None if d["collided"] == "" else d["collided"] == "true"
            for c in NUMBERS:
                row[c] = None if d[c] == "" else float(d[c])
        except ValueError as exc:
            raise ValueError(f"line {line}: {exc}") from None
        row["error"] = d["error"]
        rows.append(row)
    return rows


def _failed(row: dict) -> bool:
    return bool(row["error"]) or row["collided"] is None


def _or_inf(x) -> float:
    return math.inf if x is None else float(x)


def rank_rows(rows: Iterable[dict]) -> list[dict]:
    """Collision-free rows by swept area (ascending), then colliding rows by max
    depth (ascending), then failed rows; ties keep their grid order."""
    def key(r):
        if _failed(r):
            return (2, 0.0)
        if not r["collided"]:
            return (0, _or_inf(r["swept_area"]))
        return (1, _or_inf(r["max_depth"]))

    return sorted(rows, key=key)


def _md(x, digits: int = 6) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x.replace("|", "\\|")
    return f"{float(x):.{digits}g}"


def rows_to_markdown(rows: Iterable[dict]) -> str:
    """A ranked Markdown table (see :func:`rank_rows`), then the failed rows' errors."""
    ranked = rank_rows(rows)
    lines = [
        "| rank | mover | e | weights | frame | collided | swept area | max depth | "
        "min clearance | first contact s | path length | object-norm length |",
        "|---:|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    errors = []
    for k, r in enumerate(ranked, start=1):
        weights = ", ".join(_md(w, 4) for w in r["weights"])
        if _failed(r):
            errors.append((k, r))
            collided = "failed"
        else:
            collided = _md(r["collided"])
        lines.append(
            f"| {k} | {_md(r['mover'])} | {_md(r['e'], 4)} | {weights} | {_md(r['frame'])} | "
            f"{collided} | {_md(r['swept_area'])} | {_md(r['max_depth'])} | "
            f"{_md(r['min_clearance'])} | {_md(r['first_contact_s'])} | "
            f"{_md(r['path_length'])} | {_md(r['object_norm_length'])} |"
        )
    if errors:
        lines += ["", "Failed rows:", ""]
        lines += [f"- rank {k}: {_md(r['error'] or 'failed')}" for k, r in errors]
    return "\n".join(lines) + "\n"


def fingerprint(scenario: Scenario) -> str:
    """Identifies the scenario's content and the shapemotion version (for ``--resume``)."""
    text = f"{__version__}\n{scenario.replace(source=None)!r}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _weights_label(weights) -> str:
    return ",".join(f"{float(w):g}" for w in weights)


def _json_row(r: dict) -> dict:
    return {**r, "weights": list(r["weights"])}


def _axes(points: Sequence[GridPoint]) -> dict:
    def uniq(values):
        out = []
        for v in values:
            if v is not None and v not in out:
                out.append(v)
        return out

    return {"mover": points[0].mover if points else None,
            "e": uniq(p.e for p in points),
            "weights": [list(w) for w in uniq(p.weights for p in points)],
            "frames": uniq(p.frame for p in points)}


def compare_outputs(scenario: Scenario, result: StudyResult, *, out,
                    points: Sequence[GridPoint] | None = None,
                    png: bool = True) -> dict[Path, str | bytes]:
    """``{path: data}`` for compare.csv, compare.json, compare.md and compare.png in ``out``.

    ``png=False`` leaves the plot out (it needs :mod:`shapemotion.render`).
    """
    out = Path(out)
    rows = list(result.rows)
    ranked = rank_rows(rows)
    ids = {id(r): i for i, r in enumerate(rows)}
    order = [ids[id(r)] for r in ranked]
    ok = [r for r in rows if not _failed(r)]
    clear = sum(1 for r in ok if not r["collided"])
    failed = len(rows) - len(ok)
    expected = None
    if points is not None:
        expected = sum(len(point_movers(scenario, p)) for p in points)
    report = {
        "scenario": scenario.name,
        "source": scenario.source,
        "version": __version__,
        "fingerprint": fingerprint(scenario),
        "interrupted": bool(result.interrupted),
        "grid": _axes(points) if points is not None else None,
        "expected_rows": expected,
        "columns": list(COLUMNS),
        "rows": [_json_row(r) for r in rows],
        "ranking": order,
    }
    text = json.dumps(report, indent=2, ensure_ascii=False, allow_nan=False) + "\n"

    head = [f"# Comparison: {scenario.name}", ""]
    if scenario.description:
        head += [scenario.description, ""]
    summary = (f"{len(rows)} rows: {clear} collision-free, {len(ok) - clear} colliding, "
               f"{failed} failed. shapemotion {__version__}, source `{scenario.source}`.")
    head += [summary, ""]
    if result.interrupted:
        missing = f" ({expected - len(rows)} of {expected} rows missing)" if expected else ""
        head += [f"**Interrupted**: only the finished rows are listed{missing}; "
                 "run again with `--resume` to complete them.", ""]
    head += ["Ranked: collision-free rows by swept area, then colliding rows by max depth, "
             "then failed rows.", ""]
    outputs: dict[Path, str | bytes] = {
        out / CSV_NAME: rows_to_csv(rows),
        out / JSON_NAME: text,
        out / MD_NAME: "\n".join(head) + "\n" + rows_to_markdown(rows),
    }
    if png:
        from shapemotion import render

        outputs[out / PNG_NAME] = render.compare_png(
            [render.StudyPoint(r["mover"], float(r["e"]), _weights_label(r["weights"]),
                               str(r["frame"]), r["collided"], r["min_clearance"],
                               r["swept_area"]) for r in rows],
            [render.MotionTrace(p["mover"], float(p["e"]), _weights_label(p["weights"]),
                                bool(p["collided"]), p["xy"]) for p in result.paths],
            scenario)
    return outputs


def _resume_rows(scenario: Scenario, out: Path, mover: str | None) -> list[dict]:
    """Rows of an earlier compare in ``out`` that this one may reuse.

    Refused when compare.json says they were made for other scenario content
    (or shapemotion version), or, with several movers, with another ``--mover``
    (varying one mover or all of them gives different runs for equal rows).
    """
    csv_path, json_path = out / CSV_NAME, out / JSON_NAME
    if not csv_path.exists():
        return []
    if json_path.exists():
        try:
            old = json.loads(json_path.read_text(encoding="utf-8"))
            old_print = old.get("fingerprint")
            old_mover = (old.get("grid") or {}).get("mover")
        except (OSError, ValueError, AttributeError):
            old_print = old_mover = None
        if old_print is not None and old_print != fingerprint(scenario):
            raise ValueError(
                f"--resume: {csv_path} was written for another version of this scenario "
                "(or of shapemotion); remove it or leave out --resume"
            )
        if len(scenario.movers) > 1 and old_print is not None and old_mover != mover:
            def said(m):
                return "every mover" if m is None else f"--mover {m}"

            raise ValueError(
                f"--resume: {csv_path} was written varying {said(old_mover)}, this study "
                f"varies {said(mover)}; give the same --mover, or leave out --resume"
            )
    try:
        return rows_from_csv(csv_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"--resume: cannot read {csv_path}: {exc}") from exc
    except ValueError as exc:
        raise ValueError(f"--resume: {csv_path}: {exc}") from exc


def compare(scenario: Scenario, *, out, e=None, weights=None, frames=None,
            mover: str | None = None, workers: int | None = None, dask=None,
            resume: bool = False, progress: bool | None = None,
            png: bool = True) -> StudyResult:
    """Build the grid, run it (resuming from ``out/compare.csv`` if asked) and write
    compare.csv, .json, .md and .png to ``out`` atomically.

    The files are written after a Ctrl-C too, with the finished rows; a later
    ``resume=True`` run computes only the missing ones. Arguments as in
    :func:`grid_points` and :func:`run_study`.
    """
    from shapemotion._io import check_out_dir, write_outputs

    out = check_out_dir(out)
    points = grid_points(scenario, e=e, weights=weights, frames=frames, mover=mover)
    if dask is None:
        _check_workers(workers)
    varied = points[0].mover if points else mover
    done = _resume_rows(scenario, out, varied) if resume else []
    result = run_study(scenario, points, workers=workers, dask=dask, progress=progress,
                       skip=done)
    write_outputs(compare_outputs(scenario, result, out=out, points=points, png=png))
    return result

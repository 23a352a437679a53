"""Running a family: scenes in bounded batches on any executor, rows streamed to Parquet.

Scenes go to :func:`shapemotion.executors.run_unordered` on one pool (or cluster) for
the whole run, at most ``batch`` of them unfinished at once (never all: by default 16
per worker), and their rows are released in scene order and written as one row group
per ``batch`` scenes, sorted by scene and setting, so an uninterrupted run writes the
rows in that order. Ctrl-C or SIGTERM (inside
:func:`shapemotion.executors.stop_signals`) cancels what is running, writes the rows of
every scene that had finished and closes the file; ``--resume`` then runs only the
scenes that are missing. Rows do not depend on the executor: scene k is drawn from
``(seed, k)`` alone.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shapemotion import executors
from shapemotion._version import __version__
from shapemotion.errors import InputError
from shapemotion.trials.rows import TrialPlan, evaluate_scene
from shapemotion.trials.store import RowWriter, arrow_schema, done_scenes

__all__ = ["TrialsRun", "run_trials"]

#: Scenes unfinished at once (and per row group), per worker, when ``batch`` is not
#: given: enough to keep every worker busy, few enough that little runs past a stop.
SCENES_PER_WORKER = 16


@dataclass(frozen=True)
class TrialsRun:
    """What a run did: rows in the file, scenes done, and the stop signal (None: none)."""

    path: Path
    rows: int
    scenes_done: int
    signal: int | None = None

    @property
    def interrupted(self) -> bool:
        return self.signal is not None


def progress_bar(total: int, enabled):
    """The bar of ``trials`` (a name tests can replace)."""
    return executors.progress_bar(total, enabled, desc="trials", unit="scene")


class _Runner:
    """One run: executor arguments, the writer, the bar and the rows not yet written."""

    def __init__(self, plan, writer, workers, client, progress, total):
        self.plan, self.writer = plan, writer
        self.workers, self.client = workers, client
        self.progress, self.total = progress, total
        self.bar = None
        self.done = 0

    def run(self, todo: np.ndarray, size: int, guard) -> None:
        """Run every scene of ``todo`` on one pool (or cluster), at most ``size`` at once.

        Rows are released in the order of ``todo`` and written a row group of ``size``
        scenes at a time, so an uninterrupted run writes them in scene order whatever
        the workers' timing; a stop writes every finished row, in order or not.
        """
        finished: dict[int, list] = {}  # position in todo -> rows, not yet released
        group: list[dict] = []
        released = in_group = 0
        jobs = executors.run_unordered(
            evaluate_scene,
            (int(k) for k in todo),
            shared=self.plan,
            workers=self.workers,
            dask=self.client,
            window=size,
        )
        try:
            with contextlib.closing(jobs):
                for pos, rows in jobs:
                    finished[pos] = rows
                    self.done += 1
                    # made after the first result: a fork pool forks before tqdm's thread
                    if self.bar is None:
                        self.bar = progress_bar(self.total, self.progress)
                    self.bar.update(1)
                    while released in finished:
                        group += finished.pop(released)
                        released, in_group = released + 1, in_group + 1
                        if in_group == size:
                            with guard.deferred():
                                self.writer.write(group)
                            group, in_group = [], 0
                    if guard.signum is not None:  # a signal swallowed as "unraisable"
                        raise executors.Terminated(guard.signum)
        finally:  # also on Ctrl-C or SIGTERM: keep every finished row
            rest = group + [row for pos in sorted(finished) for row in finished[pos]]
            with guard.deferred():
                self.writer.write(rest)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


@contextlib.contextmanager
def _quiet_unraisable() -> Iterator[None]:
    """Drop a stop signal that Python can only report as "Exception ignored".

    A pool forks its workers, and a SIGTERM that lands in a fork hook (logging's
    lock release) is raised where Python swallows exceptions and prints a traceback.
    The guard has recorded it; the run loop raises it again at the next result.
    """
    default = sys.unraisablehook

    def hook(unraisable):
        if not isinstance(unraisable.exc_value, executors.Terminated):
            default(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        sys.unraisablehook = default


def _check_options(workers, dask, batch) -> int:
    if dask is not None and workers is not None:
        raise InputError("workers: not used with --dask (the cluster has its own workers)")
    n = 1 if dask is not None else executors.check_workers(workers)
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
        raise InputError(f"batch: must be an integer >= 1, got {batch!r}")
    return n


def _cluster_size(client) -> int:
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # the size only sets the batch length; any answer will do
        return 1


def run_trials(
    plan: TrialPlan,
    out: Path,
    *,
    workers: int | None = None,
    dask=None,
    resume: bool = False,
    progress: bool | None = None,
    batch: int | None = None,
) -> TrialsRun:
    """Run every scene of ``plan``'s family (all its settings) into ``out/trials.parquet``.

    Parameters
    ----------
    plan : TrialPlan
    out : Path
        The directory (made if missing, after the Dask cluster answered).
    workers : int, optional
        Local processes (default ``os.cpu_count()``); 1 runs in this process.
    dask : str or distributed.Client, optional
        Run on a Dask cluster instead (not with ``workers``).
    resume : bool
        Keep the rows of ``out/trials.parquet`` (which must come from the same family)
        and run only the scenes it lacks.
    progress : bool, optional
        A tqdm bar on stderr; None: only when stderr is a terminal.
    batch : int, optional
        Scenes unfinished at once, and per row group (default 16 per worker).

    Returns
    -------
    TrialsRun
        ``signal`` is set when Ctrl-C or (inside
        :func:`~shapemotion.executors.stop_signals`) SIGTERM stopped the run; the rows
        that had finished are in the file.
    """
    n = _check_options(workers, dask, batch)
    path = Path(out) / "trials.parquet"
    fam = plan.family
    old = path if resume and path.exists() else None
    done = done_scenes(path, plan) if old is not None else np.zeros(fam.scenes, dtype=bool)
    todo = np.flatnonzero(~done)
    with contextlib.ExitStack() as stack:
        client = None
        if dask is not None and len(todo):
            client = stack.enter_context(executors.dask_client(dask))
            n = _cluster_size(client)
        size = batch or SCENES_PER_WORKER * n
        guard = stack.enter_context(executors.stop_signals())
        stack.enter_context(_quiet_unraisable())
        with guard.deferred():
            path.parent.mkdir(parents=True, exist_ok=True)
            writer = RowWriter(path, arrow_schema(plan, __version__), keep_from=old)
        runner = _Runner(plan, writer, 1 if client else n, client, progress, len(todo))
        stopped = None
        try:
            if len(todo):
                runner.run(todo, size, guard)
            if guard.signum is not None:  # arrived while a row group was written
                raise executors.Terminated(guard.signum)
        except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM as executors.Terminated
            stopped = executors.signal_of(exc)
        finally:
            runner.close()
            with guard.deferred():
                writer.close()
    return TrialsRun(path, writer.rows, int(done.sum()) + runner.done, stopped)

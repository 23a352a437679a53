"""Comparison studies: a grid of e, weights and frames, run and ranked.

``shapemotion compare`` calls :func:`compare`, which builds the grid
(:func:`grid_points`, module :mod:`~shapemotion.study.grid`), runs every point
through the one pipeline (:func:`run_point` → :func:`shapemotion.pipeline.run_scenario`)
on local processes or a Dask cluster (:func:`run_study`, module
:mod:`~shapemotion.study.run`, executors from :mod:`shapemotion.executors`), and
writes ``compare.csv``, ``compare.json``, ``compare.md`` and ``compare.png`` as one
set (:mod:`~shapemotion.study.outputs`; formats and ranking in
:mod:`~shapemotion.study.formats`).

A study varies **one** mover: with several movers it must be named (``mover=``,
``--mover`` or ``[study].mover``), as ``[study]`` and ``optimize`` require; the
other movers keep their motions. A grid has at most ``model.LIMITS["study_points"]``
points, from a file or the command line alike.

A row's numbers come from the pipeline's result records, converted as
``report.json`` converts them, so they equal ``shapemotion run``'s with the same
overrides to the last digit; the CSV writes floats with ``repr`` so they survive a
round trip (:func:`rows_to_csv`, :func:`rows_from_csv`). Results do not depend on
the executor or the number of workers, and rows always come in grid order.

A combination whose motion cannot be evaluated (a vanishing rational
denominator, or any other ``ValueError``) becomes a row with its error message
and empty numbers; the other rows complete. Ctrl-C or SIGTERM cancels the
pending work and keeps the finished rows (``StudyResult.interrupted``,
``StudyResult.signal``).

Ranking (:func:`rank_rows`): collision-free rows by swept area, then colliding
rows by max depth, then failed rows; values within the tolerance (lengths within
the collision tolerance, other values within a relative 1e-9) rank as equal and
the next key decides (min clearance, path length; contact fraction, swept area);
full ties keep their grid order.

Examples
--------
>>> from shapemotion import load_scenario, study  # doctest: +SKIP
>>> sc = load_scenario("scenarios/three-pose-post.toml")  # doctest: +SKIP
>>> res = study.compare(sc, out="o", e=(0.1, 0.5, 1.0), workers=2)  # doctest: +SKIP
"""

from __future__ import annotations

from shapemotion.executors import MissingExtraError, executor_map
from shapemotion.study.formats import (
    COLUMNS,
    NUMBERS,
    RANKING,
    rank_rows,
    rows_from_csv,
    rows_to_csv,
    rows_to_markdown,
)
from shapemotion.study.grid import GridPoint, grid_points, point_movers, row_key
from shapemotion.study.outputs import compare, compare_outputs, fingerprint
from shapemotion.study.run import PointResult, StudyResult, evaluate_point, run_point, run_study

__all__ = [
    "COLUMNS",
    "NUMBERS",
    "RANKING",
    "GridPoint",
    "MissingExtraError",
    "PointResult",
    "StudyResult",
    "compare",
    "compare_outputs",
    "evaluate_point",
    "executor_map",
    "fingerprint",
    "grid_points",
    "point_movers",
    "rank_rows",
    "row_key",
    "rows_from_csv",
    "rows_to_csv",
    "rows_to_markdown",
    "run_point",
    "run_study",
]

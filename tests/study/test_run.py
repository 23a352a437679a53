"""study.run: rows equal to `run`, from the result records; failures; executors; Ctrl-C."""

from __future__ import annotations

import multiprocessing
import signal

import numpy as np
import pytest

from shapemotion import pipeline, report, study
from shapemotion.model import Overrides
from shapemotion.study import run as study_run
from study_cases import GRID, TINY, TWO


def test_rows_equal_run_to_the_last_digit(baseline):
    points = study.grid_points(TINY, **GRID)
    assert [r["e"] for r in baseline.rows] == [p.e for p in points]
    assert any(r["collided"] for r in baseline.rows)
    assert any(not r["collided"] for r in baseline.rows)
    for point, row in zip(points, baseline.rows, strict=True):
        assert list(row) == list(study.COLUMNS)
        # The second method: the report of `shapemotion run` with the same overrides.
        o = Overrides(e=point.e, weights=point.weights, frame=point.frame, mover=point.mover)
        m = report.run_to_dict(pipeline.run_scenario(TINY, o))["movers"][0]
        c = m["collision"]
        want = {
            "mover": m["name"],
            "e": m["motion"]["e"],
            "weights": tuple(m["motion"]["weights"]),
            "frame": m["motion"]["frame"],
            "collided": c["collided"],
            "first_contact_s": c["first_contact_s"],
            "contact_fraction": c["contact_fraction"],
            "max_depth": c["max_depth"],
            "min_clearance": m["clearance"]["min"],
            "swept_area": m["swept_area"],
            "swept_overlap_area": m["swept_overlap_area"],
            "path_length": m["path_length"],
            "object_norm_length": m["object_norm_length"],
            "error": "",
        }
        assert row == want  # exact, not approx
    # ...and they survive the CSV exactly.
    assert study.rows_from_csv(study.rows_to_csv(baseline.rows)) == baseline.rows


def test_rows_do_not_read_the_report(monkeypatch, baseline):
    """A study reads the result records: with report's dict builders gone (a renamed
    key, a new layout), the rows are the same."""

    def gone(*_a, **_k):
        raise AssertionError("a study must not read report dicts")

    monkeypatch.setattr(report, "run_to_dict", gone)
    monkeypatch.setattr(report, "mover_to_dict", gone)
    point = study.grid_points(TINY, **GRID)[2]
    assert study.run_point(TINY, point) == [baseline.rows[2]]


def test_paths_are_the_centroid_paths(baseline):
    assert len(baseline.paths) == len(baseline.rows)
    point = study.grid_points(TINY, **GRID)[1]
    res = pipeline.run_scenario(TINY, point.overrides())
    m = res.movers[0]
    path = baseline.paths[1]
    assert (path["mover"], path["e"], path["weights"]) == ("bar", point.e, point.weights)
    assert path["collided"] == baseline.rows[1]["collided"]
    np.testing.assert_array_equal(path["xy"], m.motion.poses_at(m.s)[:, :2])


def test_a_failing_row_is_recorded_and_the_others_complete():
    points = study.grid_points(TWO, e=(0.1,), weights=((1, 1), (1, 0.25)))
    res = study.run_study(TWO, points, workers=1, progress=False)
    ok, bad = res.rows
    assert ok["error"] == "" and ok["collided"] is False and ok["swept_area"] > 0
    assert "denominator" in bad["error"]
    assert (bad["mover"], bad["e"], bad["weights"], bad["frame"]) == (
        "bar",
        0.1,
        (1.0, 0.25),
        "start",
    )
    assert bad["collided"] is None and all(bad[c] is None for c in study.NUMBERS)
    assert "\n" not in bad["error"]
    assert [p["weights"] for p in res.paths] == [(1.0, 1.0)]  # no path for the failure
    assert study.rows_from_csv(study.rows_to_csv(res.rows)) == res.rows
    assert study.rank_rows(res.rows)[-1] is bad
    md = study.rows_to_markdown(res.rows)
    assert "| failed |" in md and "denominator" in md


class _InterruptingBar:
    """Ctrl-C arriving in the parent after the second finished point."""

    def __init__(self, total, enabled):
        self.n = 0

    def update(self, n=1):
        self.n += n
        if self.n == 2:
            raise KeyboardInterrupt

    def close(self):
        pass


def test_interrupt_with_a_pool_cancels_and_stops_the_workers(monkeypatch, baseline):
    monkeypatch.setattr(study_run, "progress_bar", _InterruptingBar)
    points = study.grid_points(TINY, **GRID)
    res = study.run_study(TINY, points, workers=2, progress=False)
    assert res.interrupted and res.signal == signal.SIGINT
    assert len(res.rows) == 2
    assert all(r in baseline.rows for r in res.rows)
    order = [baseline.rows.index(r) for r in res.rows]
    assert order == sorted(order)  # still in grid order
    assert multiprocessing.active_children() == []


def test_one_and_two_workers_agree(baseline):
    two = study.run_study(TINY, study.grid_points(TINY, **GRID), workers=2, progress=False)
    assert two.rows == baseline.rows and not two.interrupted and two.signal is None
    for a, b in zip(two.paths, baseline.paths, strict=True):
        np.testing.assert_array_equal(a["xy"], b["xy"])
    assert multiprocessing.active_children() == []


def test_dask_in_process_cluster_agrees(baseline):
    distributed = pytest.importorskip("distributed")
    points = study.grid_points(TINY, **GRID)
    with (
        distributed.LocalCluster(
            processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster, set_as_default=False) as client,
    ):
        res = study.run_study(TINY, points, dask=client, progress=False)
        # No default client anywhere: the address path makes and uses its own.
        by_address = study.run_study(
            TINY, points[:1], dask=cluster.scheduler_address, progress=False
        )
    assert res.rows == baseline.rows and not res.interrupted
    for a, b in zip(res.paths, baseline.paths, strict=True):
        np.testing.assert_array_equal(a["xy"], b["xy"])
    assert by_address.rows == baseline.rows[:1]


def test_bad_executor_arguments():
    points = study.grid_points(TINY, e=(1.0,))
    with pytest.raises(ValueError, match="workers: must be an integer >= 1, got 0"):
        study.run_study(TINY, points, workers=0)
    with pytest.raises(ValueError, match="workers: not used with --dask"):
        study.run_study(TINY, points, workers=2, dask="tcp://127.0.0.1:1")

"""Comparison studies: grid, rows equal to ``run``, ranking, failures, resume, executors."""

from __future__ import annotations

import json
import math
import multiprocessing

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion import pipeline, report, study
from shapemotion.model import Box, Circle, Mover, Obstacle, Overrides, Scenario, Study

DEG = np.pi / 180.0


def _has_render() -> bool:
    try:
        from shapemotion import render
    except ImportError:
        return False
    return hasattr(render, "compare_png")


HAVE_RENDER = _has_render()
NO_RENDER = "shapemotion.render.compare_png is not there yet: compare.png left out"


def _bar(name="bar", poses=((0.0, 0.0, 0.0), (4.0, 2.0, -30 * DEG), (8.0, 0.0, -60 * DEG)),
         samples=11):
    return Mover(name=name, body=Box(size=(2.0, 0.2)), poses=poses,
                 weights=(1.0,) * len(poses), samples=samples)


#: A 2 x 0.2 bar on the paper's kind of three-pose motion, a post on its way:
#: some combinations hit it, some do not. 11 samples: ~0.1 s a run.
TINY = Scenario(name="tiny", movers=(_bar(),),
                obstacles=(Obstacle(name="post", shape=Circle(center=(4.0, 0.3), radius=0.3)),))
GRID = {"e": (0.1, 1.0), "weights": ((1, 1, 1), (1, 0.25, 1), (1, 5, 1))}

#: Two poses 150° apart: with e = 0.1, weights (1, 0.25) make the y denominator vanish.
TWO = Scenario(name="two", movers=(_bar(poses=((0.0, 0.0, 0.0), (10.0, 10.0, 150 * DEG))),))


@pytest.fixture(scope="module")
def baseline():
    """The TINY grid run in this process: the reference for the other executors."""
    return study.run_study(TINY, study.grid_points(TINY, **GRID), workers=1, progress=False)


def _stub_run(calls: list | None = None):
    """A stand-in for run_scenario that only counts (for grid-shape tests)."""
    real = pipeline.run_scenario

    def run(scenario, overrides=None, **kw):
        if calls is not None:
            calls.append(overrides)
        return real(scenario, overrides, **kw)

    return run


# ------------------------------------------------------------------------------------ grid


def test_grid_is_the_full_product_in_order():
    sc = TINY.replace(movers=(_bar("a"), _bar("b")))
    e = (0.1, 0.3, 0.5, 0.8, 1.0)
    w = ((1, 1, 1), (1, 0.25, 1), (1, 5, 1))
    points = study.grid_points(sc, e=e, weights=w)
    assert len(points) == 15
    assert [(p.e, p.weights) for p in points] == [
        (ev, tuple(float(x) for x in wv)) for ev in e for wv in w]
    assert all(p.mover is None and p.frame is None for p in points)
    # A study of every mover gives a row per mover: 15 rows per mover.
    assert sum(len(study.point_movers(sc, p)) for p in points) == 30
    one = study.grid_points(sc, e=e, weights=w, mover="b")
    assert {p.mover for p in one} == {"b"}
    assert sum(len(study.point_movers(sc, p)) for p in one) == 15
    both = study.grid_points(sc, e=(0.5,), frames=("start", "world"))
    assert [(p.e, p.weights, p.frame) for p in both] == [(0.5, None, "start"),
                                                         (0.5, None, "world")]


def test_grid_rows_per_mover(monkeypatch):
    """Running a point that varies every mover gives one row per mover, in mover order."""
    sc = TINY.replace(movers=(_bar("a"), _bar("b", poses=(
        (0.0, 5.0, 0.0), (4.0, 7.0, 0.0), (8.0, 5.0, 0.0)))), obstacles=())
    points = study.grid_points(sc, e=(0.5,), weights=((1, 2, 1),))
    rows = study.run_point(sc, points[0])
    assert [r["mover"] for r in rows] == ["a", "b"]
    assert all(r["e"] == 0.5 and r["weights"] == (1.0, 2.0, 1.0) for r in rows)
    rows = study.run_point(sc, study.grid_points(sc, e=(0.5,), mover="b")[0])
    assert [r["mover"] for r in rows] == ["b"]


def test_grid_from_the_study_table_and_command_line_wins():
    sc = TINY.replace(study=Study(e=(0.1, 0.5), weights=((1, 1, 1), (1, 2, 1)),
                                  frames=("world",)))
    points = study.grid_points(sc)
    assert [(p.e, p.weights, p.frame) for p in points] == [
        (0.1, (1, 1, 1), "world"), (0.1, (1, 2, 1), "world"),
        (0.5, (1, 1, 1), "world"), (0.5, (1, 2, 1), "world")]
    points = study.grid_points(sc, e=(1.0,), frames=("start",))
    assert [(p.e, p.weights, p.frame) for p in points] == [
        (1.0, (1, 1, 1), "start"), (1.0, (1, 2, 1), "start")]


@pytest.mark.parametrize("kwargs, fragment", [
    ({}, "nothing to compare"),
    ({"e": (0.1,), "weights": ((1, 1),)}, "--weights[0]: mover 'bar' has 3 control poses, "
                                          "got 2 weights"),
    ({"e": (0.1, 1.5)}, "--e[1]: must be in (0, 1]"),
    ({"e": (0.1, 0.1)}, "--e: lists 0.1 twice"),
    ({"weights": ((1, 1, 1), (1, 0, 1))}, "--weights[1][1]: must be > 0"),
    ({"weights": ((1, 1, 1), (1, 1, 1))}, "--weights: lists [1.0, 1.0, 1.0] twice"),
    ({"e": (0.5,), "frames": ("start", "sideways")}, "--frame[1]: must be one of start, world"),
    ({"e": (0.5,), "mover": "nobody"}, "--mover: no mover named 'nobody' (movers: bar)"),
])
def test_grid_errors_name_the_option(kwargs, fragment):
    with pytest.raises(ValueError) as info:
        study.grid_points(TINY, **kwargs)
    assert fragment in str(info.value)


def test_grid_error_names_the_study_table():
    sc = TINY.replace(movers=(*TINY.movers, _bar("pair", poses=((0, 0, 0), (1, 1, 0)))),
                      study=Study(weights=((1, 1, 1),), mover=None))
    with pytest.raises(ValueError, match=r"study.weights\[0\]: mover 'pair' has 2 control "
                                         r"poses, got 3 weights; give --mover"):
        study.grid_points(sc)
    assert len(study.grid_points(sc, mover="bar")) == 1


# ------------------------------------------------------------------------------------ rows


def test_rows_equal_run_to_the_last_digit(baseline):
    points = study.grid_points(TINY, **GRID)
    assert [r["e"] for r in baseline.rows] == [p.e for p in points]
    assert any(r["collided"] for r in baseline.rows)
    assert any(not r["collided"] for r in baseline.rows)
    for point, row in zip(points, baseline.rows, strict=True):
        assert list(row) == list(study.COLUMNS)
        o = Overrides(e=point.e, weights=point.weights, frame=point.frame, mover=point.mover)
        m = report.run_to_dict(pipeline.run_scenario(TINY, o))["movers"][0]
        c = m["collision"]
        want = {
            "mover": m["name"], "e": m["motion"]["e"], "weights": tuple(m["motion"]["weights"]),
            "frame": m["motion"]["frame"], "collided": c["collided"],
            "first_contact_s": c["first_contact_s"], "contact_fraction": c["contact_fraction"],
            "max_depth": c["max_depth"], "min_clearance": m["clearance"]["min"],
            "swept_area": m["swept_area"], "swept_overlap_area": m["swept_overlap_area"],
            "path_length": m["path_length"], "object_norm_length": m["object_norm_length"],
            "error": "",
        }
        assert row == want  # exact, not approx
    # ...and they survive the CSV exactly.
    assert study.rows_from_csv(study.rows_to_csv(baseline.rows)) == baseline.rows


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
        "bar", 0.1, (1.0, 0.25), "start")
    assert bad["collided"] is None and all(bad[c] is None for c in study.NUMBERS)
    assert "\n" not in bad["error"]
    assert [p["weights"] for p in res.paths] == [(1.0, 1.0)]  # no path for the failure
    assert study.rows_from_csv(study.rows_to_csv(res.rows)) == res.rows
    assert study.rank_rows(res.rows)[-1] is bad
    md = study.rows_to_markdown(res.rows)
    assert "| failed |" in md and "denominator" in md


# --------------------------------------------------------------------------------- ranking


def _row(name, collided, swept=None, depth=None, error=""):
    r = {c: None for c in study.COLUMNS}
    r.update(mover=name, e=0.5, weights=(1.0, 1.0), frame="start", collided=collided,
             swept_area=swept, max_depth=depth, error=error)
    if error:
        r["collided"] = None
    return r


def test_ranking_order():
    rows = [
        _row("fail-a", None, error="weights: the rational denominator vanishes"),
        _row("hit-deep", True, swept=1.0, depth=0.5),
        _row("clear-big", False, swept=30.0, depth=0.0),
        _row("hit-shallow", True, swept=50.0, depth=0.01),
        _row("clear-small", False, swept=10.0, depth=0.0),
        _row("fail-b", None, error="boom"),
        _row("clear-tie", False, swept=10.0, depth=0.0),
    ]
    got = [r["mover"] for r in study.rank_rows(rows)]
    assert got == ["clear-small", "clear-tie", "clear-big", "hit-shallow", "hit-deep",
                   "fail-a", "fail-b"]
    md = study.rows_to_markdown(rows)
    body = [ln for ln in md.splitlines() if ln.startswith("| ") and "rank" not in ln]
    assert [ln.split("|")[2].strip() for ln in body] == got
    assert "- rank 6: weights: the rational denominator vanishes" in md


# ------------------------------------------------------------------------------------ CSV

_num = st.one_of(st.none(), st.floats(allow_nan=False, allow_infinity=False))


@given(e=st.floats(min_value=1e-9, max_value=1.0),
       weights=st.lists(st.floats(min_value=1e-6, max_value=1e6), min_size=2, max_size=5),
       collided=st.one_of(st.none(), st.booleans()), numbers=st.lists(_num, min_size=8,
                                                                       max_size=8),
       name=st.text(min_size=1, max_size=12).filter(lambda s: s.strip() == s and "\r" not in s),
       error=st.text(max_size=30).filter(lambda s: "\r" not in s and "\n" not in s))
def test_csv_round_trips_exactly(e, weights, collided, numbers, name, error):
    row = {"mover": name, "e": e, "weights": tuple(weights), "frame": "world",
           "collided": collided, **dict(zip(study.NUMBERS, numbers, strict=True)),
           "error": error}
    assert study.rows_from_csv(study.rows_to_csv([row, row])) == [row, row]


def test_csv_refuses_other_files():
    with pytest.raises(ValueError, match="expected the header"):
        study.rows_from_csv("a,b\n1,2\n")
    good = study.rows_to_csv([_row("x", False, swept=1.0, depth=0.0)])
    with pytest.raises(ValueError, match="line 2: "):
        study.rows_from_csv(good.replace(",0.5,", ",zz,", 1))


# ------------------------------------------------------------------------- compare, resume


def test_compare_writes_four_files(tmp_path, baseline):
    res = study.compare(TINY, out=tmp_path, workers=1, progress=False, png=HAVE_RENDER, **GRID)
    assert res.rows == baseline.rows and not res.interrupted
    assert study.rows_from_csv((tmp_path / "compare.csv").read_text()) == res.rows
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data["columns"] == list(study.COLUMNS) and data["expected_rows"] == 6
    assert [r["e"] for r in data["rows"]] == [r["e"] for r in res.rows]
    ranked = study.rank_rows(res.rows)
    assert [res.rows[i] for i in data["ranking"]] == ranked
    assert data["grid"]["e"] == [0.1, 1.0] and len(data["grid"]["weights"]) == 3
    md = (tmp_path / "compare.md").read_text()
    assert md.startswith("# Comparison: tiny") and "| rank | mover |" in md
    if not HAVE_RENDER:
        pytest.skip(NO_RENDER)
    assert (tmp_path / "compare.png").read_bytes().startswith(b"\x89PNG")


def test_resume_skips_done_rows_and_equals_a_fresh_run(tmp_path, monkeypatch):
    grid = {"e": (0.1, 1.0), "weights": ((1, 1, 1), (1, 5, 1))}
    fresh = tmp_path / "fresh"
    study.compare(TINY, out=fresh, workers=1, progress=False, png=False, **grid)

    out = tmp_path / "resumed"
    calls: list = []
    monkeypatch.setattr(pipeline, "run_scenario", _stub_run(calls))
    part = study.compare(TINY, out=out, workers=1, progress=False, png=False,
                         e=(1.0,), weights=grid["weights"])
    assert len(part.rows) == 2 and len(calls) == 2
    calls.clear()
    full = study.compare(TINY, out=out, workers=1, progress=False, png=False,
                         resume=True, **grid)
    assert [c.e for c in calls] == [0.1, 0.1]  # only the missing rows ran
    assert len(full.rows) == 4 and len(full.paths) == 4
    assert (out / "compare.csv").read_text() == (fresh / "compare.csv").read_text()
    assert (out / "compare.md").read_text() == (fresh / "compare.md").read_text()
    # The paths of rows read back are the paths the run would give.
    ref = study.run_study(TINY, study.grid_points(TINY, **grid), workers=1, progress=False)
    for a, b in zip(full.paths, ref.paths, strict=True):
        np.testing.assert_array_equal(a["xy"], b["xy"])
    calls.clear()
    again = study.compare(TINY, out=out, workers=1, progress=False, png=False,
                          resume=True, **grid)
    assert calls == [] and again.rows == full.rows


def test_resume_refuses_results_of_another_scenario(tmp_path):
    grid = {"e": (1.0,), "weights": ((1, 1, 1),)}
    study.compare(TINY, out=tmp_path, workers=1, progress=False, png=False, **grid)
    moved = TINY.replace(obstacles=(Obstacle("post", Circle(center=(4.0, 5.0), radius=0.3)),))
    with pytest.raises(ValueError, match=r"--resume: .*compare.csv was written for another"):
        study.compare(moved, out=tmp_path, workers=1, progress=False, png=False, resume=True,
                      **grid)


def test_resume_refuses_rows_made_varying_another_mover(tmp_path):
    sc = TINY.replace(movers=(_bar("a"), _bar("b", poses=(
        (0.0, 5.0, 0.0), (4.0, 7.0, 0.0), (8.0, 5.0, 0.0)))), obstacles=())
    study.compare(sc, out=tmp_path, workers=1, progress=False, png=False, e=(1.0,), mover="a")
    with pytest.raises(ValueError, match="written varying --mover a, this study varies every"):
        study.compare(sc, out=tmp_path, workers=1, progress=False, png=False, e=(1.0,),
                      resume=True)
    again = study.compare(sc, out=tmp_path, workers=1, progress=False, png=False, e=(1.0,),
                          mover="a", resume=True)
    assert [r["mover"] for r in again.rows] == ["a"]


def test_interrupt_in_process_keeps_finished_rows_and_resume_completes(tmp_path, monkeypatch,
                                                                       baseline):
    real = pipeline.run_scenario
    calls = []
    ctrl_c_at = [3]  # Ctrl-C during the third run, once

    def run(scenario, overrides=None, **kw):
        calls.append(overrides)
        if len(calls) == ctrl_c_at[0]:
            ctrl_c_at[0] = None
            raise KeyboardInterrupt
        return real(scenario, overrides, **kw)

    monkeypatch.setattr(pipeline, "run_scenario", run)
    res = study.compare(TINY, out=tmp_path, workers=1, progress=False, png=False, **GRID)
    assert res.interrupted and res.rows == baseline.rows[:2]
    assert study.rows_from_csv((tmp_path / "compare.csv").read_text()) == baseline.rows[:2]
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data["interrupted"] is True and data["expected_rows"] == 6
    assert "**Interrupted**" in (tmp_path / "compare.md").read_text()
    calls.clear()
    done = study.compare(TINY, out=tmp_path, workers=1, progress=False, png=False,
                         resume=True, **GRID)
    assert len(calls) == 4 and not done.interrupted and done.rows == baseline.rows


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
    monkeypatch.setattr(study, "_progress_bar", _InterruptingBar)
    points = study.grid_points(TINY, **GRID)
    res = study.run_study(TINY, points, workers=2, progress=False)
    assert res.interrupted
    assert len(res.rows) == 2
    assert all(r in baseline.rows for r in res.rows)
    order = [baseline.rows.index(r) for r in res.rows]
    assert order == sorted(order)  # still in grid order
    assert multiprocessing.active_children() == []


# ---------------------------------------------------------------------------- executors


def test_one_and_two_workers_agree(baseline):
    two = study.run_study(TINY, study.grid_points(TINY, **GRID), workers=2, progress=False)
    assert two.rows == baseline.rows and not two.interrupted
    for a, b in zip(two.paths, baseline.paths, strict=True):
        np.testing.assert_array_equal(a["xy"], b["xy"])
    assert multiprocessing.active_children() == []


def test_dask_local_cluster_agrees(baseline):
    distributed = pytest.importorskip("distributed")
    points = study.grid_points(TINY, **GRID)
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = study.run_study(TINY, points, dask=client, progress=False)
        with study.executor_map(dask=client) as dmap:
            squares = dmap(math.sqrt, [16.0, 1.0, 9.0])
        by_address = study.run_study(TINY, points[:1], dask=cluster.scheduler_address,
                                     progress=False)
    assert res.rows == baseline.rows and not res.interrupted
    for a, b in zip(res.paths, baseline.paths, strict=True):
        np.testing.assert_array_equal(a["xy"], b["xy"])
    assert squares == [4.0, 1.0, 3.0]
    assert by_address.rows == baseline.rows[:1]


def test_executor_map_keeps_order():
    items = list(range(40))
    with study.executor_map(workers=2) as pmap:
        assert pmap(math.factorial, items) == [math.factorial(i) for i in items]
        assert pmap(math.sqrt, []) == []
    with study.executor_map(workers=1) as smap:
        assert smap(abs, [-1, 2, -3]) == [1, 2, 3]
    assert multiprocessing.active_children() == []


def test_bad_executor_arguments(monkeypatch):
    points = study.grid_points(TINY, e=(1.0,))
    with pytest.raises(ValueError, match="--workers: must be an integer >= 1, got 0"):
        study.run_study(TINY, points, workers=0)
    with pytest.raises(ValueError, match="--workers: not used with --dask"):
        study.run_study(TINY, points, workers=2, dask="tcp://127.0.0.1:1")
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)
    with pytest.raises(study.MissingExtraError, match=r"shapemotion\[dask\]") as info:
        study.run_study(TINY, points, dask="tcp://127.0.0.1:1")
    assert isinstance(info.value, ValueError)  # the CLI reports it in one line, exit 2
    with pytest.raises(ValueError, match=r"shapemotion\[dask\]"), \
            study.executor_map(dask="tcp://127.0.0.1:1"):
        pass


def test_cli_compare_end_to_end(tmp_path, capsys):
    if not HAVE_RENDER:
        pytest.skip(NO_RENDER)
    from shapemotion.cli import main
    from shapemotion.scenario import load_scenario, scenario_to_toml

    path = tmp_path / "tiny.toml"
    path.write_text(scenario_to_toml(TINY), encoding="utf-8")
    sc = load_scenario(path)
    out = tmp_path / "out"
    assert main(["compare", str(path), "--e", "0.1,1", "--weights", "1,1,1;1,5,1",
                 "--out", str(out), "--workers", "1"]) == 0
    assert "4 rows, 0 failed" in capsys.readouterr().err
    rows = study.rows_from_csv((out / "compare.csv").read_text())
    want = study.run_study(sc, study.grid_points(sc, e=(0.1, 1.0),
                                                 weights=((1, 1, 1), (1, 5, 1))),
                           workers=1, progress=False)
    assert rows == want.rows
    assert (out / "compare.png").read_bytes().startswith(b"\x89PNG")

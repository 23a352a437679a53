"""optimize.outputs: best.toml, optimize.json/.md, the GIF, bound notes, the summary."""

from __future__ import annotations

import json
import math

import pytest

from optimize_cases import GAP, run, scenario
from shapemotion import optimize as opt
from shapemotion.scenario import load_scenario


def test_best_toml_keeps_the_problem_and_round_trips(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)],
        obstacles=GAP,
        vary={"weights": True, "e": [0.05, 1], "poses[1]": {"y": [0, 6], "theta": [-20, 20]}},
        budget=12,
    )
    res = run(sc, tmp_path)
    back = load_scenario(tmp_path / "out" / "best.toml")
    assert back.optimize == sc.optimize
    assert back.movers == res.best_scenario.movers
    w1, w2, e, y, th = res.best.x
    m = back.movers[0]
    assert m.weights == (1.0, w1, w2) and m.e == e
    assert m.poses[1][1] == y and math.isclose(m.poses[1][2], th, rel_tol=1e-15)
    md = (tmp_path / "out" / "optimize.md").read_text()
    assert "| baseline | best |" in md and "poses[1].theta (°)" in md


def test_gif_of_the_best_motion(tmp_path):
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=2)
    res = run(sc, tmp_path, gif=True)
    gif = tmp_path / "out" / "best.gif"
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert gif in res.outputs and "best.gif" in res.report["outputs"]


def test_best_on_a_bound_is_reported(tmp_path):
    """Issue 13 item 8: the swept area of the bent plank falls as the middle pose comes
    down to y = 0 (9.6 there, growing with |y|), so with y limited to [1, 3] the best is
    y = 1, the lower bound: optimize.md, optimize.json and the summary say so."""
    sc = scenario(
        [(0, 0, 0), (10, 2, 0), (20, 0, 0)], vary={"poses[1]": {"y": [1, 3]}}, budget=30, seed=1
    )
    res = run(sc, tmp_path)
    assert res.best.x == (1.0,)
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["best_on_bounds"] == [{"name": "poses[1].y", "bound": "lo", "value": 1.0}]
    md = (tmp_path / "out" / "optimize.md").read_text()
    assert "**On a bound**: the best poses[1].y = 1 sits on the lower bound" in md
    assert "on a bound (it may limit the result): poses[1].y = 1 (lower)" in opt.summary_line(res)
    # Inside the range: no note.
    free = scenario(
        [(0, 0, 0), (10, 2, 0), (20, 0, 0)], vary={"poses[1]": {"y": [-3, 3]}}, budget=30, seed=1
    )
    res = run(free, tmp_path, "free")
    assert res.report["best_on_bounds"] == [] and "on a bound" not in opt.summary_line(res)


def test_on_bounds_measures_weights_in_log_space():
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": [0.1, 10]})
    p = opt.problem_from(sc)
    ev = opt.Evaluation(
        index=1,
        x=(10.0, 0.1 * (1 + 1e-12)),
        objective=1.0,
        feasible=True,
        clearance=1.0,
        collided=False,
        error=None,
        penalised=1.0,
    )
    assert opt.on_bounds(p, ev) == [
        {"name": "weights[1]", "bound": "hi", "value": 10.0},
        {"name": "weights[2]", "bound": "lo", "value": pytest.approx(0.1)},
    ]
    mid = opt.Evaluation(
        index=1,
        x=(1.0, 0.1 * 1.001),
        objective=1.0,
        feasible=True,
        clearance=1.0,
        collided=False,
        error=None,
        penalised=1.0,
    )
    assert opt.on_bounds(p, mid) == []


def test_metrics_come_from_the_records_not_the_report(tmp_path, monkeypatch):
    from shapemotion import report

    def gone(*_a, **_k):
        raise AssertionError("optimize must not read report dicts")

    monkeypatch.setattr(report, "run_to_dict", gone)
    monkeypatch.setattr(report, "mover_to_dict", gone)
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=3)
    res = run(sc, tmp_path)
    m = res.baseline_run.movers[0]
    got = res.report["baseline"]["metrics"]
    assert got["swept_area"] == m.swept.area and got["path_length"] == m.path_length
    assert got["clearance"]["min"] == m.collision.clearance.min


def test_outputs_are_written_as_one_set(tmp_path, monkeypatch):
    from shapemotion import _io

    sets = []
    real = _io.write_outputs

    def record(outputs):
        sets.append(sorted(p.name for p in outputs))
        return real(outputs)

    monkeypatch.setattr(_io, "write_outputs", record)
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=3)
    run(sc, tmp_path)
    assert sets == [["best.toml", "optimize.json", "optimize.md", "optimize.png"]]


def test_summary_and_best_toml_speak_of_the_best_motion_when_the_baseline_collides(tmp_path):
    # two-posts as given hits the upper post: a feasible best is not an "improvement" of
    # it (its area may even be larger), and best.toml must not repeat the input's
    # description ("... it hits the upper one") as if it described the best motion.
    from conftest import SCENARIOS
    from shapemotion import optimize
    from shapemotion.scenario import load_scenario

    sc = load_scenario(SCENARIOS / "two-posts.toml")
    problem = optimize.problem_from(sc, budget=12)
    res = optimize.optimize(sc, out=tmp_path, problem=problem)
    assert res.best is not None and not res.baseline.feasible
    line = optimize.summary_line(res)
    assert "feasible where the baseline is not" in line and "improvement" not in line
    best = load_scenario(tmp_path / "best.toml")
    assert "hits" not in best.description and "'two-posts'" in best.description

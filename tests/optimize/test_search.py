"""optimize.search: known optima, feasibility, determinism, budget and Ctrl-C."""

from __future__ import annotations

import json
import math
import signal

import pytest

from optimize_cases import GAP, post, run, scenario
from shapemotion import optimize as opt
from shapemotion.pipeline import run_scenario
from shapemotion.scenario import load_scenario


def test_finds_a_collision_free_motion_and_best_toml_confirms_it(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)],
        obstacles=GAP,
        vary={"poses[1]": {"y": [0, 6]}},
        budget=30,
    )
    assert run_scenario(sc).collided  # the given motion hits the upper post
    res = run(sc, tmp_path)
    assert not res.baseline.feasible and res.baseline.index == 0
    assert res.best is not None and res.best.feasible and not res.best.collided
    out = tmp_path / "out"
    for name in ("best.toml", "optimize.json", "optimize.md", "optimize.png"):
        assert (out / name).is_file()
    again = run_scenario(load_scenario(out / "best.toml"))
    assert not again.collided
    m = again.movers[0]
    assert math.isclose(m.swept.area, res.best.objective, rel_tol=1e-12)
    assert math.isclose(m.collision.clearance.min, res.best.clearance, rel_tol=1e-12)
    rep = json.loads((out / "optimize.json").read_text())
    assert rep["best"]["feasible"] and rep["clearance_at_best"] == res.best.clearance
    assert rep["evaluations"] == len(rep["history"]) <= 30
    assert (out / "optimize.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_known_optimum_bent_path_has_a_v_shaped_minimum_at_zero(tmp_path):
    # Swept area of a plank aligned with its motion: 24 x 0.4 = 9.6 at y = 0, and
    # it grows at first order in |y| (a bent path tilts the direction of motion).
    sc = scenario(
        [(0, 0, 0), (10, 2, 0), (20, 0, 0)], vary={"poses[1]": {"y": [-3, 3]}}, budget=60, seed=3
    )
    res = run(sc, tmp_path)
    (y,) = res.best.x
    assert abs(y) < 1e-3
    assert math.isclose(res.best.objective, 9.6, rel_tol=1e-3)
    assert len(res.history) <= 60


def test_known_optimum_two_pose_translation_weights_change_nothing(tmp_path):
    # Pure translation: every weight gives the same segment, only reparametrised.
    sc = scenario([(0, 0, 0), (10, 5, 0)], vary={"weights": [0.1, 10]}, budget=12)
    res = run(sc, tmp_path)
    imp = res.report["improvement"]
    assert imp["within_error_bound"] is True
    assert imp["absolute"] == 0.0 and imp["relative"] == 0.0
    assert abs(imp["difference"]) <= imp["error_bound"]
    objs = [h.objective for h in res.history]
    assert max(objs) - min(objs) <= imp["error_bound"]
    assert "error_bound" in imp["note"]


def test_infeasible_candidates_are_never_chosen(tmp_path):
    # A post on the straight path: the smallest swept areas (y near 0) collide.
    sc = scenario(
        [(0, 0, 0), (10, 1, 0), (20, 0, 0)],
        obstacles=[post("post", 10, 0)],
        vary={"poses[1]": {"y": [-3, 3]}},
        budget=25,
        clearance=0.1,
    )
    res = run(sc, tmp_path)
    feasible = [h for h in res.history if h.feasible]
    infeasible = [h for h in res.history if not h.feasible]
    assert infeasible and feasible
    assert res.best.feasible and res.best.clearance >= 0.1
    assert res.best.objective == min(h.objective for h in feasible)
    # ... and some infeasible candidates scored better: the choice mattered.
    assert any(h.objective is not None and h.objective < res.best.objective for h in infeasible)
    assert all(h.clearance is None or h.clearance < 0.1 or h.collided for h in infeasible)


def test_vanishing_denominators_are_infeasible_and_recorded(tmp_path):
    # theta 0 -> 150 deg with e = 0.1: f_y peaks near 1.88, so weights[1] below about
    # 0.47 make W cross zero.
    sc = scenario(
        [(0, 0, 0), (10, 0, 150)],
        e=0.1,
        vary={"weights": [0.1, 10]},
        budget=12,
        objective="path_length",
    )
    res = run(sc, tmp_path)
    bad = [h for h in res.history if h.error is not None]
    assert bad and all("denominator" in h.error for h in bad)
    assert all(not h.feasible and h.objective is None for h in bad)
    assert res.best.feasible and res.best.error is None
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert any(h["error"] for h in rep["history"])
    load_scenario(tmp_path / "out" / "best.toml")  # the best always loads


def test_no_feasible_candidate_means_no_best(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 0, 0)],
        obstacles=[post("wall", 5, 0, 3.0)],
        vary={"weights": True},
        budget=6,
    )
    res = run(sc, tmp_path)
    assert res.best is None and res.best_scenario is None
    assert not (tmp_path / "out" / "best.toml").exists()
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["best"] is None and rep["improvement"]["absolute"] is None
    assert "no feasible" in opt.summary_line(res)


def test_same_seed_same_result(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)],
        obstacles=GAP,
        vary={"weights": True, "poses[1]": {"y": [0, 6]}},
        budget=12,
        seed=7,
        objective="path_length",
    )
    a = run(sc, tmp_path, "a")
    b = run(sc, tmp_path, "b")
    assert a.history == b.history
    assert a.best == b.best
    assert (tmp_path / "a" / "optimize.json").read_bytes() == (
        tmp_path / "b" / "optimize.json"
    ).read_bytes()
    c = opt.optimize(
        sc, out=tmp_path / "c", problem=opt.problem_from(sc, seed=8, budget=4), progress=False
    )
    assert [h.x for h in c.history[1:]] != [h.x for h in a.history[1:4]]


def test_same_result_whatever_the_worker_count(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)],
        obstacles=GAP,
        vary={"poses[1]": {"y": [0, 6]}},
        budget=14,
        seed=2,
        objective="object_norm_length",
    )
    one = run(sc, tmp_path, "one", workers=1)
    two = run(sc, tmp_path, "two", workers=2)
    assert one.history == two.history
    assert one.best == two.best


def test_budget_counts_every_evaluation_and_baseline_is_first(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": [0.2, 5], "e": [0.05, 1]}, budget=23
    )
    res = run(sc, tmp_path)
    assert len(res.history) <= 23
    assert [h.index for h in res.history] == list(range(len(res.history)))
    assert res.history[0].x == (1.0, 1.0, pytest.approx(0.1))
    for h in res.history[1:]:
        w1, w2, e = h.x
        assert 0.2 <= w1 <= 5 and 0.2 <= w2 <= 5 and 0.05 <= e <= 1
    one = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=1)
    assert len(run(one, tmp_path, "one").history) == 1


def test_ctrl_c_keeps_the_best_so_far_and_writes_outputs(tmp_path, monkeypatch):
    sc = scenario([(0, 0, 0), (10, 2, 0), (20, 0, 0)], vary={"poses[1]": {"y": [-3, 3]}}, budget=50)
    from shapemotion.optimize import search

    real = search.evaluate
    calls = []

    def interrupt_after_eight(problem, x=None):
        calls.append(x)
        if len(calls) > 8:
            raise KeyboardInterrupt
        return real(problem, x)

    monkeypatch.setattr(search, "evaluate", interrupt_after_eight)
    res = run(sc, tmp_path)
    assert res.interrupted and res.signal == signal.SIGINT and len(res.history) == 8
    assert res.best.objective == min(h.objective for h in res.history if h.feasible)
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["interrupted"] is True and rep["evaluations"] == 8
    assert rep["stop_reason"] == {"reason": "interrupted", "detail": "stopped by SIGINT"}
    assert (tmp_path / "out" / "best.toml").is_file()
    assert "interrupted" in opt.summary_line(res)

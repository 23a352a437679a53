"""Why an optimisation stopped (optimize.json's ``stop_reason``, .md, the summary line), and
what a run that finds nothing feasible leaves in its folder."""

from __future__ import annotations

import json

from optimize_cases import GAP, post, run, scenario
from shapemotion import optimize as opt


def test_a_search_that_uses_its_budget_says_so(tmp_path):
    sc = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)], obstacles=GAP, vary={"weights": True}, budget=12
    )
    res = run(sc, tmp_path)
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["evaluations"] == 12
    assert rep["stop_reason"] == {"reason": "budget", "detail": "all 12 evaluations were used"}
    assert "Stopped: **budget**" in (tmp_path / "out" / "optimize.md").read_text()
    assert "12/12 evaluations;" in opt.summary_line(res)


def test_a_search_that_converges_before_its_budget_says_by_which_criterion(tmp_path):
    """One variable on a smooth objective: Nelder–Mead's simplex shrinks below its xatol
    (1e-6 of the range, 2 here) long before 30 evaluations."""
    sc = scenario(
        [(0, 0, 0), (10, 2, 0), (20, 0, 0)], vary={"poses[1]": {"y": [1, 3]}}, budget=30, seed=1
    )
    res = run(sc, tmp_path)
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["evaluations"] < 30 and not rep["interrupted"]
    stop = rep["stop_reason"]
    assert stop["reason"] == "converged" and "at most 2e-06" in stop["detail"]
    assert (
        "Stopped: **converged** (Nelder–Mead converged"
        in (tmp_path / "out" / "optimize.md").read_text()
    )
    line = opt.summary_line(res)
    assert f"{rep['evaluations']}/30 evaluations (stopped early: Nelder–Mead converged" in line


def test_nothing_feasible_removes_the_previous_runs_best_toml(tmp_path):
    """The same folder, first a run with a feasible best, then one whose every candidate
    hits a wall across the path: the old best.toml (and best.gif) must not stay behind as
    if it were this run's answer."""
    free = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=2)
    first = run(free, tmp_path, gif=True)
    out = tmp_path / "out"
    assert first.best is not None and (out / "best.toml").is_file() and (out / "best.gif").is_file()
    wall = [post(f"w{i}", 10.0, y, r=1.0) for i, y in enumerate(range(-20, 21, 2))]
    blocked = scenario(
        [(0, 0, 0), (10, 4, 0), (20, 0, 0)], obstacles=wall, vary={"weights": True}, budget=2
    )
    second = run(blocked, tmp_path)
    assert second.best is None
    assert sorted(p.name for p in out.iterdir()) == ["optimize.json", "optimize.md", "optimize.png"]
    rep = json.loads((out / "optimize.json").read_text())
    assert rep["best"] is None and rep["outputs"] == [
        "optimize.json",
        "optimize.md",
        "optimize.png",
    ]

"""Planning on real OMPL planners: certified motions are clear under an independent
dense shapely check, plan.toml replays to the same report, bad inputs exit 2."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from plan_cases import circle_field, dense_clearance
from shapemotion.plan import OMPL_HINT

pytest.importorskip("ompl", reason=OMPL_HINT)

from shapemotion.cli import main
from shapemotion.plan import PlanError, plan_motion
from shapemotion.scenario import load_scenario, scenario_to_toml

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
SLOT = ROOT / "scenarios" / "slot-plank.toml"


def assert_clear(result) -> None:
    """What plan calls certified, a dense check finds clear by the clearance."""
    assert result.certified, result.why
    dense, step = dense_clearance(result.scenario)
    # the dense check sees every sample; between samples a point moves at most `step`
    assert dense >= result.problem.clearance - step / 2
    assert dense > 0
    # and both measure the same motion: playback's proven minimum within a step of it
    assert result.clearance == pytest.approx(dense, abs=step)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_circle_fields_certified_and_clear(seed):
    result = plan_motion(circle_field(seed))
    assert_clear(result)
    start, goal = result.problem.start, result.problem.goal
    first, last = result.scenario.movers[0].poses[0], result.scenario.movers[0].poses[-1]
    assert np.array(first) == pytest.approx(start, abs=0)  # end poses exact
    assert np.array(last[:2]) == pytest.approx(goal[:2], abs=0)
    # OMPL's SE(2) wraps yaw, so the goal's angle is reached up to whole turns
    turns = (last[2] - goal[2]) / (2 * math.pi)
    assert turns == pytest.approx(round(turns), abs=1e-12)
    for r in result.repairs:  # every repair says where it acted and why
        assert r["repair"] in ("split", "replan") and r["clearance"] is not None


def test_bspline_kind_certified_and_clear():
    result = plan_motion(circle_field(3), kind="bspline")
    assert result.scenario.movers[0].motion == "bspline"
    assert_clear(result)


def test_same_seed_same_plan():
    a = plan_motion(circle_field(4))
    b = plan_motion(circle_field(4))
    assert np.array_equal(a.raw, b.raw) and np.array_equal(a.keyframes, b.keyframes)
    c = plan_motion(circle_field(4), seed=99)
    assert not np.array_equal(a.raw, c.raw)


def test_shipped_slot_cli_certified_and_replays(tmp_path, capsys):
    out = tmp_path / "slot"
    assert main(["plan", str(SLOT), "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["plan.json", "plan.png", "plan.toml", "report.json", "report.md"]
    plan = json.loads((out / "plan.json").read_text())
    assert plan["certified"] and plan["clearance"] >= 0.05
    planned = load_scenario(out / "plan.toml")
    # the plank is upright somewhere while it crosses the wall's line y = 5
    dense, step = dense_clearance(planned)
    assert dense >= 0.05 - step / 2
    theta = np.degrees([p[2] for p in planned.movers[0].poses])
    assert np.abs(theta).max() > 45
    again = tmp_path / "again"
    assert main(["run", str(out / "plan.toml"), "--out", str(again), "--format", "none"]) == 0
    assert_same_report(out / "report.json", again / "report.json")


def assert_same_report(a, b) -> None:
    ra, rb = json.loads(a.read_text()), json.loads(b.read_text())
    ra.pop("source"), rb.pop("source")
    flat_a, flat_b = _flat(ra), _flat(rb)
    assert flat_a.keys() == flat_b.keys()
    for k, v in flat_a.items():
        if isinstance(v, float):
            assert flat_b[k] == pytest.approx(v, rel=1e-12, abs=1e-12), k
        else:
            assert flat_b[k] == v, k


def _flat(x, path=""):
    if isinstance(x, dict):
        return {k2: v for k, x2 in x.items() for k2, v in _flat(x2, f"{path}.{k}").items()}
    if isinstance(x, list):
        return {k2: v for i, x2 in enumerate(x) for k2, v in _flat(x2, f"{path}[{i}]").items()}
    return {path: x}


def _write(tmp_path, scenario) -> str:
    path = tmp_path / "in.toml"
    path.write_text(scenario_to_toml(scenario))
    return str(path)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "5,4,0"], None),  # filled in below: the post the start is on
        (["--goal", "30,4,0"], "--goal: (30, 4) is outside the bounds"),
        (["--start", "1,4"], "--start: expected X,Y,THETA"),
        (["--bounds", "0,0,-1,8"], "--bounds: need x0 < x1 and y0 < y1"),
        (["--time", "0"], "--time: must be in (0, 3600] s"),
        (["--mover", "nobody"], "--mover: no mover named 'nobody'"),
    ],
)
def test_bad_inputs_exit_2_and_write_nothing(tmp_path, capsys, args, message):
    sc = circle_field(0)
    post = sc.obstacles[0]
    if message is None:
        x, y = post.shape.center
        args = ["--start", f"{x},{y},0"]
        message = f"--start: the body at ({x:g}, {y:g}, 0 deg) collides with obstacle 'post0'"
    out = tmp_path / "out"
    assert main(["plan", _write(tmp_path, sc), "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0], err
    assert not out.exists()


@pytest.mark.parametrize("clearance", [None, "0"])
def test_a_goal_overlapping_a_polygon_is_refused_at_clearance_0(tmp_path, capsys, clearance):
    # polygons give distance 0 when they overlap: that is a collision, not a clearance of 0
    path = tmp_path / "in.toml"
    path.write_text(
        'name = "wall-goal"\n'
        "[[movers]]\n"
        'name = "plank"\n'
        'body = { type = "box", size = [0.6, 0.1] }\n'
        "poses = [[0.0, 0.0, 0.0], [3.0, 0.0, 90.0]]\n"
        "[[obstacles]]\n"
        'name = "block"\n'
        'type = "box"\n'
        "center = [3.5, 0.0]\n"
        "size = [1.0, 1.0]\n",
        encoding="utf-8",
    )
    out = tmp_path / "out"
    extra = [] if clearance is None else ["--clearance", clearance]
    assert main(["plan", str(path), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "goal" in err[0] and "collides with obstacle 'block'" in err[0]
    assert not out.exists()


def test_bad_plan_table_names_the_key(tmp_path, capsys):
    text = scenario_to_toml(circle_field(0)).replace('planner = "rrtconnect"', 'planner = "rrt*"')
    path = tmp_path / "x.toml"
    path.write_text(text)
    assert main(["plan", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "plan.planner: unknown planner 'rrt*'" in capsys.readouterr().err


def test_unreachable_goal_exits_1_with_why(tmp_path, capsys):
    sc = circle_field(0)
    # a closed ring of posts around the goal: no path, the time runs out
    from shapemotion.model import Circle, Obstacle

    ring = tuple(
        Obstacle(f"ring{k}", Circle((11 + 1.4 * math.cos(a), 4 + 1.4 * math.sin(a)), 0.25))
        for k, a in enumerate(np.linspace(0, 2 * math.pi, 24, endpoint=False))
    )
    sc = sc.replace(obstacles=ring)
    out = tmp_path / "out"
    assert main(["plan", _write(tmp_path, sc), "--out", str(out), "--time", "2"]) == 1
    plan = json.loads((out / "plan.json").read_text())
    assert not plan["certified"] and "found no path" in plan["why"]
    assert (out / "plan.png").exists()


def test_plan_table_round_trips():
    sc = circle_field(5)
    back = tomllib.loads(scenario_to_toml(sc))
    assert back["plan"]["bounds"] == [0.0, 0.0, 12.0, 8.0] and back["plan"]["seed"] == 5


def test_library_errors_are_plan_errors():
    with pytest.raises(PlanError, match="--planner: unknown planner 'astar'"):
        plan_motion(circle_field(0), planner="astar")

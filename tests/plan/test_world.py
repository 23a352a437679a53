"""The planner's geometry, without OMPL: distances by hand, the segment proof against a
dense check, angle wrapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion.model import Box, Circle, Mover, Obstacle
from shapemotion.plan.search import unwrap_from
from shapemotion.plan.world import World, segment_poses, wrap_angle

PLANK = Mover("p", Box((2.0, 0.4)), ((0, 0, 0), (1, 0, 0)), (1.0, 1.0))


def world(obstacles, look=10.0):
    return World.from_scenario(PLANK, obstacles, look)


def test_distance_to_a_circle_by_hand():
    w = world([Obstacle("c", Circle((3.0, 0.0), 0.5))])
    d, k = w.distances(np.array([[0, 0, 0], [0, 0, math.pi / 2], [3, 0, 0]]))
    # flat: the plank's end at x = 1; upright: its side at x = 0.2; on it: inside by 0.5
    assert d == pytest.approx([1.5, 2.3, -0.5], abs=1e-12)
    assert k.tolist() == [0, 0, 0]


def test_distance_to_a_box_and_the_look_cap():
    w = world([Obstacle("b", Box((1.0, 1.0), center=(0.0, 3.0)))], look=2.5)
    d, k = w.distances(np.array([[0, 0, 0], [0, -10, 0]]))
    assert d[0] == pytest.approx(3.0 - 0.5 - 0.2, abs=1e-12)  # top of the plank to the box
    assert (d[1], k[1]) == (2.5, -1)  # nothing within look: capped, no obstacle named


def test_many_obstacles_go_through_the_tree_and_agree():
    posts = [Obstacle(f"c{i}", Circle((float(i), 2.0 + 0.1 * i), 0.3)) for i in range(60)]
    w_tree = world(posts)
    w_direct = world(posts[:40])  # the nearest posts are among the first 40
    poses = np.array([[5.0, 0.0, 0.3], [10.0, -1.0, 1.0], [20.0, 0.5, 2.0]])
    assert w_tree.distances(poses)[0] == pytest.approx(w_direct.distances(poses)[0], abs=1e-12)


def test_wrap_and_unwrap():
    assert wrap_angle(np.array([math.pi, -math.pi, 3 * math.pi / 2])) == pytest.approx(
        [-math.pi, -math.pi, -math.pi / 2]
    )
    # OMPL turns the short way from 170° to -170°: +20°, from a start at 530°
    way = unwrap_from(np.radians([[0, 0, 170], [1, 0, -170], [2, 0, 0]]), math.radians(530))
    assert np.degrees(way[:, 2]) == pytest.approx([530, 550, 720])
    assert segment_poses([0, 0, 3.0], [2, 0, -3.0], [0.0, 1.0])[1, 2] == pytest.approx(
        2 * math.pi - 3.0
    )


OBST = [
    Obstacle("c", Circle((3.0, 1.0), 0.6)),
    Obstacle("b", Box((1.0, 2.0), center=(6.0, -1.0), angle=0.4)),
]


def dense_min(w, a, b, n=4001):
    return float(w.distances(segment_poses(a, b, np.linspace(0, 1, n)))[0].min())


pose = st.tuples(st.floats(-1, 9), st.floats(-3, 4), st.floats(-math.pi, math.pi)).map(np.array)


@given(pose, pose, st.floats(0.0, 0.5))
def test_segment_proof_agrees_with_a_dense_check(a, b, margin):
    w = world(OBST)
    res = 1e-3
    ok = w.segment_clear(a, b, margin, res)
    dense = dense_min(w, a, b)
    if ok:
        # proven but for pieces shorter than the resolution, accepted on their ends
        assert dense >= margin - res
    else:
        # refused only where a probe found the body closer than the margin
        assert dense < margin + 1e-9 or min(w.distances(np.stack([a, b]))[0]) < margin


def test_missing_ompl_is_bad_input_with_the_install_hint(monkeypatch, tmp_path, capsys):
    import sys

    from plan_cases import circle_field
    from shapemotion.cli import main
    from shapemotion.scenario import scenario_to_toml

    monkeypatch.setitem(sys.modules, "ompl", None)  # as on a Python without the wheel
    path = tmp_path / "f.toml"
    path.write_text(scenario_to_toml(circle_field(0)))
    assert main(["plan", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert 'pip install "shapemotion[plan]"' in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_start_equal_to_goal_is_refused():
    from plan_cases import circle_field
    from shapemotion.plan import PlanError, resolve_problem

    with pytest.raises(PlanError, match="--goal: the same pose as the start"):
        resolve_problem(circle_field(0), start=(1.0, 4.0, 0.0), goal=(1.0, 4.0, 0.0))
    with pytest.raises(PlanError, match=r"plan.bounds.*|--start: \(-5, 4\) is outside"):
        resolve_problem(circle_field(0), start=(-5.0, 4.0, 0.0))

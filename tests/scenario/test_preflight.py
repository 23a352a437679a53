"""The denominator preflight, as the loader and the [study] grid use it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenario.common import (
    loads,
    one_mover,
)
from shapemotion.errors import DenominatorError
from shapemotion.model import DEFAULTS, LIMITS, Box, Mover
from shapemotion.motion.casteljau import casteljau
from shapemotion.scenario import (
    ScenarioError,
    motion_problem,
    mover_problem,
    scenario_from_dict,
)


def test_denominator_error_names_the_pair():
    data = one_mover(poses=[[0, 0, 0], [10, 0, 150]], weights=[1, 0.25], e=0.1)
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == "movers[0].weights"
    assert "control poses 0 and 1" in info.value.message
    # Equal weights never make the denominator vanish; neither do nearby ones here.
    scenario_from_dict(one_mover(poses=[[0, 0, 0], [10, 0, 150]], e=0.1))
    scenario_from_dict(one_mover(poses=[[0, 0, 0], [10, 0, 150]], weights=[1, 0.8], e=0.1))


def test_denominator_check_takes_e_from_the_body():
    # f_y exceeds 1 only for e < 1: the plank (e = 0.1) fails, a square (e = 1) never does,
    # and a square body told e = 0.1 fails again (e is an override).
    poses, weights = [[0, 0, 0], [10, 0, 150]], [1, 0.25]
    square = {"type": "box", "size": [1, 1], "center": [0.3, -0.2], "angle": 10}
    assert not loads(one_mover(poses=poses, weights=weights))
    assert loads(one_mover(body=square, poses=poses, weights=weights))
    assert not loads(one_mover(body=square, poses=poses, weights=weights, e=0.1))


def _fine_grid_fails(control, e, weights) -> bool:
    """Second method: evaluate on 20x the preflight's grid and see whether it raises."""
    try:
        casteljau(control, np.linspace(0.0, 1.0, 20_001), e=e, weights=weights)
    except DenominatorError:
        return True
    return False


@pytest.mark.parametrize("turn", [120.0, 150.0, 170.0])
def test_motion_problem_agrees_with_a_twenty_times_finer_grid(turn):
    # Weights from equal (never vanishes) down to 1:20, across the point where the
    # running weight starts to cross zero for this turn and e = 0.1.
    control = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, math.radians(turn)]])
    outcomes = set()
    for w in np.geomspace(1.0, 0.05, 25):
        problem = motion_problem(control, e=0.1, weights=[1.0, w])
        fails = _fine_grid_fails(control, 0.1, [1.0, w])
        assert (problem is not None) == fails, w
        if problem:
            assert "rational denominator" in problem and "control poses 0 and 1" in problem
        outcomes.add(fails)
    assert outcomes == {True, False}  # the sweep crosses the boundary


def test_the_preflight_grid_is_finer_than_few_samples():
    # A mover with only 2 samples is still checked on DEFAULTS["denominator_samples"] s:
    # its samples s = 0 and 1 are both fine (W = w0 and w1 there), the middle is not.
    data = one_mover(poses=[[0, 0, 0], [10, 0, 150]], weights=[1, 0.25], e=0.1, samples=2)
    with pytest.raises(ScenarioError, match="rational denominator"):
        scenario_from_dict(data)
    assert DEFAULTS["denominator_samples"] >= 1001


def test_mover_problem_uses_the_body_e_unless_told():
    plank = Mover(
        "plank", Box((4.0, 0.4)), ((0.0, 0.0, 0.0), (10.0, 0.0, math.radians(150))), (1.0, 0.25)
    )
    square = Mover("sq", Box((1.0, 1.0)), plank.poses, plank.weights)
    assert mover_problem(plank) is not None  # body e = 0.1
    assert mover_problem(square) is None  # body e = 1: f_y <= 1, W never crosses 0
    assert mover_problem(square, e=0.1) is not None
    assert mover_problem(plank, weights=(1.0, 1.0)) is None


def test_the_study_limit_message_names_the_limit():
    # Issue 13, item 11: 10 e values x 26 weight lists = 260 > 256 motions.
    data = one_mover() | {
        "study": {
            "e": [0.1 * k for k in range(1, 11)],
            "weights": [[1, 1 + k, 1] for k in range(26)],
        }
    }
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == "study"
    assert info.value.message.startswith(
        f"describes 260 motions, more than the limit of {LIMITS['study_points']} motions per "
        f"study (the study-points limit)"
    )


def test_preflight_evaluates_the_movers_kind():
    # Two poses, degree 1, knots 0 0 1 1: the B-spline is the two-pose motion, so the
    # pole of test_denominator_error_names_the_pair is there too, named by its span.
    data = one_mover(
        poses=[[0, 0, 0], [10, 0, 150]], weights=[1, 0.25], e=0.1, motion="bspline", degree=1
    )
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == "movers[0].weights" and "span" in info.value.message
    # The same poses as keyframes: no weights, so no pole; the motion loads.
    ok = scenario_from_dict(one_mover(poses=[[0, 0, 0], [10, 0, 150]], e=0.1, motion="through"))
    assert ok.movers[0].motion == "through" and ok.movers[0].weights == (1.0, 1.0)


def test_motion_problem_through_refuses_weights():
    ctrl = np.array([[0.0, 0, 0], [5, 1, 0.2], [10, 0, 0.4]])
    assert motion_problem(ctrl, e=0.5, kind="through") is None
    assert motion_problem(ctrl, e=0.5, kind="through", weights=(1, 1, 1)) is None
    msg = motion_problem(ctrl, e=0.5, kind="through", weights=(1, 2, 1))
    assert 'motion "through" has no weights' in msg


def test_study_of_a_through_mover_refuses_weights():
    data = one_mover(motion="through")
    data["study"] = {"weights": [[1, 1, 1]]}
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == "study.weights" and "no weights" in info.value.message


def test_study_frames_of_a_bspline_mover_are_checked_as_bspline():
    poses = [[0, 0, 0], [4, 2, 20], [8, 0, 40], [12, 2, 60]]
    data = one_mover(poses=poses, motion="bspline")
    data["study"] = {"frames": ["start", "pair"]}
    assert scenario_from_dict(data).study.frames == ("start", "pair")

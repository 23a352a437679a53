"""The denominator preflight, as the loader and the [study] grid use it."""

from __future__ import annotations

import pytest

from scenario.common import (
    loads,
    one_mover,
)
from shapemotion.scenario import (
    ScenarioError,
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

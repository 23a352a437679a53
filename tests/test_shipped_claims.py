"""The numbers that the shipped scenarios' comments quote must be what a run gives."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import shapemotion as sm
from conftest import SCENARIOS

DEG = np.pi / 180


def _run(poses=None, weights=None, e=None):
    sc = sm.load_scenario(SCENARIOS / "two-posts.toml")
    m = sc.movers[0]
    m = replace(m, poses=poses or m.poses, weights=weights or m.weights,
                e=m.e if e is None else e)
    mr = sm.run_scenario(replace(sc, movers=(m,))).movers[0]
    return mr.collision.clearance.min, mr.swept.area


@pytest.mark.parametrize(
    ("middle", "weights", "e", "clearance", "area"),
    [
        (None, None, None, -0.70, 27.21),  # as given: it hits the upper post
        ((10.0, 2.0, 20 * DEG), None, None, 0.109, 20.77),
        ((10.0, 2.0, 20 * DEG), None, 1.0, 0.173, 16.11),
        ((10.0, 2.6, 25.6 * DEG), (1.0, 0.84, 1.35), 0.98, 0.093, 15.89),
    ],
)
def test_two_posts_comment_is_true(middle, weights, e, clearance, area):
    poses = None if middle is None else ((0.0, 0.0, 0.0), middle, (20.0, 0.0, -30 * DEG))
    got_clearance, got_area = _run(poses, weights, e)
    # the comment quotes three significant digits (two for -0.70) and two decimals
    assert round(got_clearance, 3 if abs(clearance) < 0.5 else 2) == clearance
    assert round(got_area, 2) == area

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
    m = replace(m, poses=poses or m.poses, weights=weights or m.weights, e=m.e if e is None else e)
    mr = sm.run_scenario(replace(sc, movers=(m,))).movers[0]
    return mr.collision.clearance.min, mr.swept.area


@pytest.mark.parametrize(
    ("middle", "weights", "e", "clearance", "area"),
    [
        (None, None, None, -0.70, 27.21),  # as given: it hits the upper post
        ((10.0, 2.0, 20 * DEG), None, None, 0.109, 20.77),
        ((10.0, 2.0, 20 * DEG), None, 1.0, 0.173, 16.11),
        ((10.0, 1.93, 19.2 * DEG), (1.0, 0.61, 0.358), 0.989, 0.206, 16.16),
    ],
)
def test_two_posts_comment_is_true(middle, weights, e, clearance, area):
    poses = None if middle is None else ((0.0, 0.0, 0.0), middle, (20.0, 0.0, -30 * DEG))
    got_clearance, got_area = _run(poses, weights, e)
    # the comment quotes three significant digits (two for -0.70) and two decimals
    assert round(got_clearance, 3 if abs(clearance) < 0.5 else 2) == clearance
    assert round(got_area, 2) == area


def test_slalom_keyframes_clear_where_the_bezier_and_bspline_hit():
    # The comment of slalom-keyframes.toml: through clears every post by 0.31 (post3);
    # the degree-7 Bézier motion and the cubic B-spline on the same eight poses hit the
    # five inner posts 1, 2, 3, 5, 6.
    sc = sm.load_scenario(SCENARIOS / "slalom-keyframes.toml")
    assert len(sc.movers[0].poses) >= 8 and sc.movers[0].motion == "through"
    found = {}
    for kind in ("through", "bspline", "bezier"):
        m = replace(sc.movers[0], motion=kind)
        found[kind] = sm.run_scenario(replace(sc, movers=(m,)), measures=False).movers[0]
    through, bspline, bezier = found["through"], found["bspline"], found["bezier"]
    assert not through.collision.collided
    assert round(through.collision.clearance.min, 2) == 0.31
    assert through.collision.clearance.with_ == "post3"
    assert bezier.motion.degree == 7 and bezier.collision.collided
    inner = [f"post{k}" for k in (1, 2, 3, 5, 6)]
    assert sorted({c.with_ for c in bezier.collision.contacts}) == inner
    assert sorted({c.with_ for c in bspline.collision.contacts}) == inner
    # the keyframe motion passes through its keyframes: 201 samples, keyframe i at 200i/7
    # is not a sample, so check the motion itself at s = i/7
    s = np.arange(8) / 7
    np.testing.assert_allclose(
        through.motion.body_poses_at(s), sc.movers[0].poses_array, atol=1e-12
    )


def test_u_turn_frames_start_hits_the_pillar_and_pair_clears_it():
    # The comment of u-turn-frames.toml: frame "start" cuts in (centroid 4.0 from the
    # centre at s = 1/2) and hits the pillar, clearance -0.21 at s = 0.36; frame
    # "pair" stays out (5.05) and clears it by 0.64. The [study] compares the two.
    sc = sm.load_scenario(SCENARIOS / "u-turn-frames.toml")
    assert sc.study.frames == ("start", "pair")
    runs = {
        f: sm.run_scenario(sc, sm.Overrides(frame=f), measures=False).movers[0]
        for f in sc.study.frames
    }
    start, pair = runs["start"], runs["pair"]
    assert start.collision.collided and not pair.collision.collided
    assert round(start.collision.clearance.min, 2) == -0.21
    assert round(start.collision.clearance.s, 2) == 0.36
    assert round(pair.collision.clearance.min, 2) == 0.64
    mid = start.s.size // 2
    assert round(float(np.hypot(*start.poses[mid, :2])), 1) == 4.0
    assert round(float(np.hypot(*pair.poses[mid, :2])), 2) == 5.05
    # both frames start and end on the end control poses
    for r in (start, pair):
        np.testing.assert_allclose(r.poses[[0, -1]], sc.movers[0].poses_array[[0, -1]], atol=1e-12)

"""Playback with a proven speed bound (Track.speed_bound, sim.bound.TravelBound)."""

from __future__ import annotations

import math
import os
import pickle

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.errors import DenominatorError
from shapemotion.motion.kind_enclosure import motion_enclosure, speed_bound
from shapemotion.sim import bound
from sim.helpers import R_SQ, SQUARE, TOL

CTRL = [[0.0, 0.0, 0.0], [3.0, 4.0, 1.5], [7.0, -1.0, -0.5], [10.0, 2.0, 2.0]]


def proven_track(kind="bezier", samples=11, **kw):
    kw = {"e": 0.2, "frame": "start", **kw}
    enc = motion_enclosure(kind, CTRL, **kw)
    return pb.Track(
        "sq",
        (SQUARE,),
        R_SQ,
        enc.poses_at,
        samples,
        TOL,
        speed_bound=lambda a, b, r: speed_bound(enc, a, b, r),
    )


def dense_travel(track, a, b, r, n=2000):
    """A chord sum on n sub-steps: a lower bound on the true travel over [a, b]."""
    p = track.poses_at(np.linspace(a, b, n + 1))
    return float(bound.chord_bound(p, r).sum())


@settings(max_examples=int(os.environ.get("SHAPEMOTION_MANY_EXAMPLES", "0")) or 25, deadline=None)
@given(
    st.sampled_from(["bezier", "bspline", "through"]),
    st.floats(0.0, 1.0),
    st.floats(1e-4, 0.6),
    st.integers(3, 40),
)
# A step of one ulp ending at s = 1: the exact motion travels 1.4e-15 there, but the two
# computed poses differ by 4e-15 (two ulps of x = 10): the bound must cover the rounding
# of the poses detection compares, not only the exact motion (sim.bound.POSE_RTOL).
@example("through", 0.9999999999999999, 0.5, 4)
def test_travel_bound_covers_any_step_of_the_grid_or_across_it(kind, a, width, samples):
    t = proven_track(kind, samples)
    grid = np.linspace(0.0, 1.0, samples)
    tb = bound.TravelBound(t, grid, R_SQ)
    b = min(a + width, 1.0)
    got = float(tb(np.array([a]), np.array([b]))[0])
    assert got >= dense_travel(t, a, b, R_SQ)
    # the first grid's own steps are never looser than what path_bound proves directly
    # (loose steps are split into pieces with their own bounds), and still bound the
    # travel of each step
    direct = bound.path_bound(t, grid[:-1], grid[1:], R_SQ)
    assert np.all(tb.steps <= direct * (1 + 1e-12))
    k = int(np.argmax(tb.steps))
    assert tb.steps[k] >= dense_travel(t, grid[k], grid[k + 1], R_SQ)


def test_a_fine_grid_asks_for_at_most_max_groups_enclosures():
    t = proven_track(samples=5001)
    asked = []
    counting = pb.Track(
        t.name,
        t.pieces,
        t.r_max,
        t.poses_at,
        t.samples,
        t.tolerance,
        speed_bound=lambda a, b, r: asked.append(len(a)) or t.speed_bound(a, b, r),
    )
    grid = np.linspace(0.0, 1.0, 5001)
    tb = bound.TravelBound(counting, grid, R_SQ)
    assert asked == [500]  # 5000 steps, ceil(5000 / 512) = 10 steps a group
    for k in (0, 1234, 4999):
        assert tb.steps[k] >= dense_travel(t, grid[k], grid[k + 1], R_SQ, 50)


def spike(center=0.5375, width=0.002, height=3.0):
    """y jumps up and back by ``height`` within a few ``width`` of ``center``."""

    def poses(s):
        s = np.asarray(s, dtype=np.float64)
        y = height * np.exp(-0.5 * ((s - center) / width) ** 2)
        return np.column_stack([4.0 * s - 2.0, y, 0.0 * s])

    # sup |y'| = height/width · e^(-1/2); x' = 4; no turn
    top = 4.0 + height / width * math.exp(-0.5)
    return poses, lambda a, b, r: np.full(len(a), top)


def test_the_estimate_misses_a_spike_between_samples_the_proven_bound_finds_it():
    # Samples every 0.1 and the estimate's sub-steps every 0.025 all see the spike's
    # tail below 1e-8, so its chords say the body only slides along y = 0; the
    # post at y = 2 is hit only at the spike's top (y = 3).
    poses, top = spike()
    post = model.Obstacle("post", model.Circle((0.15, 2.0), 0.2))
    guessed = pb.Track("sq", (SQUARE,), R_SQ, poses, 11, TOL)
    proven = pb.Track("sq", (SQUARE,), R_SQ, poses, 11, TOL, speed_bound=top)
    (est,) = pb.detect_contacts([guessed], [post])
    (got,) = pb.detect_contacts([proven], [post])
    assert not est.collided
    assert got.collided
    # the body's top edge (y + 0.25) reaches the post's bottom (1.8) at y = 1.55
    s_hit = 0.5375 - 0.002 * math.sqrt(-2.0 * math.log(1.55 / 3.0))
    x_at = 4.0 * s_hit - 2.0
    assert abs(x_at - 0.15) < 0.4  # beside the post, so it is the spike that hits it
    assert got.first_contact_s == pytest.approx(s_hit, abs=2e-4)


def test_a_denominator_the_bound_cannot_exclude_names_its_interval():
    enc = motion_enclosure(
        "bezier", [[0, 0, 0], [10, 0, np.deg2rad(170)]], e=0.05, weights=[1.0, 0.2], frame="pair"
    )
    t = pb.Track(
        "sq",
        (SQUARE,),
        R_SQ,
        lambda s: np.column_stack([s, 0 * s, 0 * s]),
        5,
        TOL,
        speed_bound=lambda a, b, r: speed_bound(enc, a, b, r),
    )
    with pytest.raises(DenominatorError) as info:
        pb.detect_contacts([t], [model.Obstacle("o", model.Circle((0.0, 5.0), 0.5))])
    lo, hi = info.value.s_interval
    assert lo <= info.value.s <= hi
    # one line naming the mover and the interval, and all of it survives a pickle
    text = str(info.value)
    assert "mover 'sq'" in text and f"s in [{lo:.9g}, {hi:.9g}]" in text and "\n" not in text
    again = pickle.loads(pickle.dumps(info.value))
    assert str(again) == text and again.s_interval == (lo, hi)


def test_step_travel_is_the_proven_bound_on_any_grid():
    t = proven_track("through", frame="pair")
    s = np.linspace(0.0, 1.0, 7)
    st_ = bound.step_travel(t, s)
    for k in range(6):
        assert st_[k] >= dense_travel(t, s[k], s[k + 1], R_SQ)


def test_loose_steps_are_split_until_the_bound_is_tight():
    # u-turn-frames turns 180° in frame "pair", whose enclosure is loose on wide steps
    # (over 200x the travel on one default step). The first grid's bound must stay a
    # bound on every step and come within 1.5x of the densely measured travel.
    from conftest import SCENARIOS
    from shapemotion.pipeline import prepare_mover
    from shapemotion.scenario import load_scenario

    p = prepare_mover(load_scenario(SCENARIOS / "u-turn-frames.toml").movers[0])
    m = p.motion
    enc = m.enclosure
    track = pb.Track(
        p.name,
        p.body.pieces,
        p.body.r_max,
        m.poses_at,
        m.samples,
        1e-3,
        speed_bound=lambda a, b, r: speed_bound(enc, a, b, r),
    )
    grid = np.linspace(0.0, 1.0, m.samples)
    tb = bound.TravelBound(track, grid, p.body.r_max)
    for k in range(0, m.samples - 1, 7):
        true = dense_travel(track, grid[k], grid[k + 1], p.body.r_max, 400)
        assert true <= tb.steps[k] <= 1.5 * true + 1e-12

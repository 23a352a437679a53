"""Tests of shapemotion.motion.kind_enclosure: every kind and frame is enclosed.

The true derivatives come from a second route, the engine's forward mode
(``motion_poses(..., order=2)``, itself checked against finite differences in
tests/motion/test_derivatives.py), evaluated densely over each step. The same
check (``violations``) must catch a bound narrowed on purpose by 1 %.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion.errors import DenominatorError, InputError
from shapemotion.motion.dispatch import motion_poses
from shapemotion.motion.enclosure import CasteljauEnclosure
from shapemotion.motion.kind_enclosure import MotionEnclosure, motion_enclosure, speed_bound

#: SHAPEMOTION_MANY_EXAMPLES=N runs the containment properties with N examples (slow)
MANY = int(os.environ.get("SHAPEMOTION_MANY_EXAMPLES", "0"))

KINDS_FRAMES = [
    (k, f) for k in ("bezier", "bspline", "through") for f in ("start", "world", "pair")
]


def true_derivatives(m, s):
    """``(|d'|, |θ'|, |d''|, |θ''|)`` at s from the engine's exact forward mode."""
    kind, ctrl, kw = m
    d = motion_poses(kind, ctrl, s, order=2, **kw)
    return (
        np.hypot(d[1, :, 0], d[1, :, 1]),
        np.abs(d[1, :, 2]),
        np.hypot(d[2, :, 0], d[2, :, 1]),
        np.abs(d[2, :, 2]),
    )


def violations(bd, m, points=101):
    """(field, step) where a densely sampled derivative exceeds its bound beyond rounding."""
    bad = []
    for k in range(len(bd.a)):
        if not np.isfinite(bd.d1[k]):
            continue
        s = np.linspace(bd.a[k], bd.b[k], points)
        got = true_derivatives(m, s)
        # the engine's own rounding: a few ulps of the values it combines, amplified by
        # the weight ratio (two control poses at x = 3, weights 0.018 and 7.4, degree 1:
        # the float forward mode gives |x''| ~ 1e-9 where the exact motion has 0)
        w = np.asarray(m[2].get("weights", [1.0]), dtype=np.float64)
        slack = 1e-9 * float(w.max() / w.min())
        for name, g, bound in zip(
            ("d1", "t1", "d2", "t2"), got, (bd.d1[k], bd.t1[k], bd.d2[k], bd.t2[k]), strict=True
        ):
            if np.any(g > bound * (1 + 1e-9) + slack):
                bad.append((name, k))
    return bad


poses = st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-3, 3))


@st.composite
def motions(draw, kind=None, frame=None):
    kind = kind or draw(st.sampled_from(["bezier", "bspline", "through"]))
    frame = frame or draw(st.sampled_from(["start", "world", "pair"]))
    degree = draw(st.integers(1, 6))
    count = degree + 1 + (draw(st.integers(0, 3)) if kind == "bspline" else 0)
    if kind == "through":
        count = draw(st.integers(2, 5))
    ctrl = np.array(draw(st.lists(poses, min_size=count, max_size=count)))
    kw = {"e": draw(st.floats(0.05, 1.0)), "frame": frame}
    if kind != "through":
        # log-weights within ±ln(1e4)/2: ratios up to the supported 1e4
        kw["weights"] = np.exp(draw(st.lists(st.floats(-4.6, 4.6), min_size=count, max_size=count)))
    if kind == "bspline":
        kw["degree"] = degree
    a = draw(st.floats(0.0, 0.95))
    width = draw(st.sampled_from([1e-3, 1e-2, 0.05, 0.3]))
    return (kind, ctrl, kw), a, min(a + width, 1.0)


@pytest.mark.parametrize(("kind", "frame"), KINDS_FRAMES)
@settings(max_examples=MANY or 12, deadline=None)
@given(data=st.data())
def test_every_kind_and_frame_holds_its_true_derivatives(kind, frame, data):
    m, a, b = data.draw(motions(kind, frame))
    kind, ctrl, kw = m
    try:
        motion_poses(kind, ctrl, np.linspace(a, b, 101), **kw)
        enc = motion_enclosure(kind, ctrl, **kw)
    except InputError:
        return  # no motion to bound (a vanishing weight, an impossible tangent)
    steps = np.linspace(a, b, 4)
    bd = enc.bounds(steps[:-1], steps[1:])
    assert violations(bd, m) == []


@pytest.mark.parametrize(("kind", "frame"), KINDS_FRAMES)
def test_a_bound_narrowed_by_one_percent_is_caught(kind, frame):
    # Fine steps, where the enclosure is within a fraction of a percent of the
    # true supremum: the same check must then find the narrowed bound wrong.
    ctrl = np.array([[0.0, 0.0, 0.0], [4.0, 3.0, 0.6], [9.0, 1.0, 1.2], [12.0, 5.0, 0.4]])
    kw = {"e": 0.3, "frame": frame}
    if kind != "through":
        kw["weights"] = [1.0, 2.0, 0.5, 1.0]
    if kind == "bspline":
        kw["degree"] = 2
    m = (kind, ctrl, kw)
    enc = motion_enclosure(kind, ctrl, **kw)
    s = np.linspace(0.41, 0.4102, 3)
    bd = enc.bounds(s[:-1], s[1:])
    assert violations(bd, m) == []
    for field in ("d1", "t1"):
        narrowed = type(bd)(**{**bd.__dict__, field: 0.99 * getattr(bd, field)})
        assert any(v[0] == field for v in violations(narrowed, m)), field


def test_a_step_over_a_knot_takes_the_larger_span():
    # Degree 1, knots 0, 0.5, 1: speed |P1 − P0|/0.5 = 2 on the first span and
    # |P2 − P1|/0.5 = 10 on the second (straight lines, e = 1, no turn).
    enc = MotionEnclosure("bspline", [[0, 0, 0], [1, 0, 0], [6, 0, 0]], e=1.0, degree=1)
    bd = enc.bounds([0.1, 0.1, 0.6], [0.4, 0.9, 0.9])
    assert np.allclose(bd.d1, [2.0, 10.0, 10.0], rtol=1e-12)
    assert enc.breaks.tolist() == [0.5]


def test_through_segments_scale_by_the_keyframe_count():
    # Keyframes 0, 4, 8 on a line with Catmull-Rom tangents: dP/du = 4 per segment,
    # dP/ds = m·dP/du = 8 throughout (e = 1: the segments are straight Béziers).
    # Narrow steps (the interval bound of a wide one is looser): near the
    # ends and across the join at s = 1/2.
    enc = motion_enclosure("through", [[0, 0, 0], [4, 0, 0], [8, 0, 0]], e=1.0, frame="pair")
    a = np.array([0.0, 0.2, 0.4995, 0.999])
    bd = enc.bounds(a, a + 1e-3)
    assert np.all((bd.d1 >= 8.0) & (bd.d1 <= 8.0 * 1.001)), bd.d1


def test_bezier_in_start_and_world_is_the_casteljau_enclosure():
    ctrl = [[0, 0, 0], [3, 1, 0.5], [6, 0, 1.0]]
    enc = motion_enclosure("bezier", ctrl, e=0.4, weights=[1, 2, 1], frame="world")
    assert isinstance(enc, CasteljauEnclosure)
    # the generic class computes the same enclosure by the same operations
    gen = MotionEnclosure("bezier", ctrl, e=0.4, weights=[1, 2, 1], frame="world")
    s = np.linspace(0, 1, 9)
    assert np.allclose(gen.bounds(s[:-1], s[1:]).d1, enc.bounds(s[:-1], s[1:]).d1, rtol=1e-9)


def test_speed_bound_splits_near_a_vanishing_weight_and_reports_the_interval():
    # Two poses turned by 170° at e = 0.05: f_y peaks far above 1, and a small
    # second weight drives the y running weight to zero inside the motion.
    # With w = (1, 0.81) the weight stays positive (the motion lives) but the
    # enclosure of the second half-step cannot exclude zero: it must be split.
    ctrl = [[0, 0, 0], [10, 0, np.deg2rad(170)]]
    w_ok = [1.0, 0.81]
    enc = motion_enclosure("bezier", ctrl, e=0.05, weights=w_ok, frame="pair")
    s = np.linspace(0, 1, 3)
    assert not np.isfinite(enc.bounds(s[:-1], s[1:]).d1[1])
    sp = speed_bound(enc, s[:-1], s[1:], 1.0)
    assert np.all(np.isfinite(sp))
    dense = np.linspace(0, 1, 4001)
    d = motion_poses("bezier", ctrl, dense, e=0.05, weights=w_ok, frame="pair", order=1)[1]
    true = np.hypot(d[:, 0], d[:, 1]) + np.abs(d[:, 2])
    k = np.clip(np.searchsorted(s, dense, side="right") - 1, 0, 1)
    assert np.all(true <= sp[k] * (1 + 1e-9))
    bad = motion_enclosure("bezier", ctrl, e=0.05, weights=[1.0, 0.2], frame="pair")
    with pytest.raises(DenominatorError) as info:
        speed_bound(bad, s[:-1], s[1:], 1.0)
    lo, hi = info.value.s_interval
    assert 0.0 <= lo <= info.value.s <= hi <= 1.0


def test_unknown_kind_and_unused_arguments_are_named():
    with pytest.raises(InputError, match="kind"):
        motion_enclosure("spline", [[0, 0, 0], [1, 0, 0]], e=1.0)
    with pytest.raises(InputError, match="knots"):
        motion_enclosure("bezier", [[0, 0, 0], [1, 0, 0]], e=1.0, knots=[0, 0, 1, 1])

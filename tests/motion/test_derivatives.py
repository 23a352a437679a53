"""Exact derivatives (forward mode, docs/math.md "Derivatives") against finite differences."""

import numpy as np
import pytest

from motion._motion_helpers import (
    FRAMES,
    assert_rel,
    central_diff,
    forward_diff,
    random_control,
    random_knots,
)
from shapemotion.motion import bspline, casteljau, interpolants, motion_poses, through

H = 5e-5  # 4th-order differences: truncation ~(H/L)⁴ for spans L >= 0.05 (2e-4 fails at
# 1e-7, which shows the error is truncation, not the derivatives), rounding ~1e-16/H


def kinds(rng):
    """(name, f(s, order), breakpoints) for one random motion of every kind."""
    ctrl = random_control(rng, 9, turn=1.0)
    w = rng.uniform(0.5, 2.0, 9)
    knots = random_knots(rng, 9, 3, min_gap=0.05)
    e = float(rng.uniform(0.1, 0.9))
    for frame in FRAMES:
        yield (
            f"casteljau-{frame}",
            lambda s, o, fr=frame: casteljau(ctrl[:5], s, e=e, weights=w[:5], frame=fr, order=o),
            np.array([]),
        )
        yield (
            f"bspline-{frame}",
            lambda s, o, fr=frame: bspline(ctrl, s, e=e, weights=w, knots=knots, frame=fr, order=o),
            np.unique(knots[4:-4]),
        )
        yield (
            f"through-{frame}",
            lambda s, o, fr=frame: through(ctrl[:6], s, e=e, frame=fr, order=o),
            np.arange(1, 5) / 5,
        )


def value(f):
    return lambda s: f(s, 0)


def first(f):
    return lambda s: f(s, 1)[1]


@pytest.mark.parametrize("seed", range(10))
def test_derivatives_equal_finite_differences(seed):
    rng = np.random.default_rng(seed)
    for name, f, breaks in kinds(rng):
        s = rng.uniform(3 * H, 1 - 5 * H, 200)
        if breaks.size:  # keep 4H away from knots and joins, tested separately below
            s = s[np.abs(s[:, None] - breaks[None, :]).min(axis=1) > 5 * H]
        d = f(s, 2)
        assert_rel(d[1], central_diff(value(f), s, H), 1e-7, f"{name} d/ds")
        assert_rel(d[2], central_diff(first(f), s, H), 1e-7, f"{name} d2/ds2")
        # order 1 and 2 give the same pose and velocity as order 0 and 1
        np.testing.assert_array_equal(f(s, 1), d[:2])
        np.testing.assert_array_equal(f(s, 0), d[0])


@pytest.mark.parametrize("seed", range(10))
def test_derivatives_at_knots_joins_and_ends(seed):
    # At a knot the returned derivatives are those of the span to the right: compare with
    # one-sided differences. At a join of `through` the first derivative is continuous,
    # so the left-sided difference (step −H) must give it too; the second is right-sided.
    rng = np.random.default_rng(seed)
    for name, f, breaks in kinds(rng):
        pts = np.r_[0.0, breaks]
        d = f(pts, 2)
        assert_rel(d[1], forward_diff(value(f), pts, H), 1e-7, f"{name} d/ds right")
        assert_rel(d[2], forward_diff(first(f), pts, H), 1e-7, f"{name} d2/ds2 right")
        if name.startswith("through"):
            assert_rel(d[1][1:], forward_diff(value(f), breaks, -H), 1e-7, f"{name} C1")
        end = f(np.array([1.0]), 2)
        # at s = 1 the left-sided difference (step −H)
        assert_rel(end[1], forward_diff(value(f), np.array([1.0]), -H), 1e-7, f"{name} end")


def test_two_pose_derivative_closed_form():
    # Second method: Eq. (27) in the world frame, x = x0 + w1 f (x1 − x0) / W with
    # W = w0 (1 − f) + w1 f, so dx/ds = w0 w1 (x1 − x0) f'(s) / W², where, with
    # g = (e² + s² c)/(e² + c), f = s √g gives f' = √g + s² c / ((e² + c) √g).
    p0, p1 = np.array([2.0, 4.0, 0.0]), np.array([20.0, 10.0, -np.pi / 3])
    w0, w1, e = 1.0, 5.0, 0.1
    s = np.linspace(0.01, 0.99, 37)
    c = (1 - e * e) * np.sin(-np.pi / 6) ** 2
    gx = (e * e + s * s * c) / (e * e + c)
    gy = (1 - s * s * c) / (1 - c)
    dfx = np.sqrt(gx) + s * s * c / ((e * e + c) * np.sqrt(gx))
    dfy = np.sqrt(gy) - s * s * c / ((1 - c) * np.sqrt(gy))
    fx, fy = interpolants(s, -np.pi / 3, e)
    wx, wy, wt = (w0 * (1 - f) + w1 * f for f in (fx, fy, s))
    want = np.column_stack(
        [
            w0 * w1 * (p1[0] - p0[0]) * dfx / wx**2,
            w0 * w1 * (p1[1] - p0[1]) * dfy / wy**2,
            w0 * w1 * (p1[2] - p0[2]) / wt**2,
        ]
    )
    for frame in FRAMES:  # θ0 = 0: all three frames coincide for two poses
        got = casteljau([p0, p1], s, e=e, weights=[w0, w1], frame=frame, order=1)[1]
        np.testing.assert_allclose(got, want, rtol=1e-12)


def test_scalar_s_shapes_and_dispatcher():
    ctrl = [[0, 0, 0], [1, 2, 0.3], [3, 1, 0.6], [4, 0, 0.2]]
    assert casteljau(ctrl, 0.3, e=0.5, order=2).shape == (3, 3)
    assert bspline(ctrl, [0.1, 0.2], e=0.5, order=1).shape == (2, 2, 3)
    assert through(ctrl, 0.3, e=0.5).shape == (3,)
    np.testing.assert_array_equal(
        motion_poses("bspline", ctrl, [0.3], e=0.5, order=1), bspline(ctrl, [0.3], e=0.5, order=1)
    )
    np.testing.assert_array_equal(
        motion_poses("through", ctrl, [0.3], e=0.5), through(ctrl, [0.3], e=0.5)
    )
    with pytest.raises(ValueError, match="order: must be 0, 1 or 2"):
        casteljau(ctrl, 0.3, e=0.5, order=3)
    with pytest.raises(ValueError, match="kind: must be one of"):
        motion_poses("spline", ctrl, 0.3, e=0.5)
    with pytest.raises(ValueError, match="weights: not used by motion kind 'through'"):
        motion_poses("through", ctrl, 0.3, e=0.5, weights=[1, 1, 1, 1])
    with pytest.raises(ValueError, match="knots: not used by motion kind 'bezier'"):
        motion_poses("bezier", ctrl, 0.3, e=0.5, knots=np.r_[np.zeros(4), np.ones(4)])

"""The three blending frames (docs/math.md, "Frames")."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from motion._motion_helpers import random_control
from shapemotion.errors import DenominatorError
from shapemotion.motion import casteljau, compose, interpolants, rational_bezier


@given(st.integers(2, 7), st.floats(0.05, 1.0), st.integers(0, 2**32 - 1))
def test_pair_is_invariant_under_rigid_transforms(count, e, seed):
    rng = np.random.default_rng(seed)
    ctrl = random_control(rng, count, turn=1.5)
    w = rng.uniform(0.5, 2.0, count)
    T = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-4, 4)])
    s = rng.uniform(0, 1, 40)
    try:
        a = casteljau(compose(T, ctrl), s, e=e, weights=w, frame="pair", order=1)
    except DenominatorError:
        return
    b = casteljau(ctrl, s, e=e, weights=w, frame="pair", order=1)
    scale = np.abs(a[0, :, :2]).max()
    np.testing.assert_allclose(a[0], compose(T, b[0]), rtol=0, atol=1e-12 * scale)
    # velocities rotate with the frame
    c, sn = np.cos(T[2]), np.sin(T[2])
    vx = c * b[1, :, 0] - sn * b[1, :, 1]
    vy = sn * b[1, :, 0] + c * b[1, :, 1]
    vscale = np.abs(b[1]).max()
    np.testing.assert_allclose(a[1, :, 0], vx, atol=1e-11 * vscale)
    np.testing.assert_allclose(a[1, :, 1], vy, atol=1e-11 * vscale)
    np.testing.assert_allclose(a[1, :, 2], b[1, :, 2], atol=1e-11 * vscale)


@given(st.floats(0.05, 1.0), st.integers(0, 2**32 - 1))
def test_pair_equals_start_for_two_poses(e, seed):
    rng = np.random.default_rng(seed)
    ctrl = random_control(rng, 2, turn=2.5)
    w = rng.uniform(0.5, 2.0, 2)
    s = rng.uniform(0, 1, 50)
    try:
        want = casteljau(ctrl, s, e=e, weights=w, frame="start", order=2)
    except DenominatorError:
        return
    got = casteljau(ctrl, s, e=e, weights=w, frame="pair", order=2)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_pair_eq27_by_hand():
    # Two poses, second pose 60° turned: in P0's frame the offset (du, dv) = (6, 8)
    # blends as u = w1 f_x du / (w0 (1 − f_x) + w1 f_x), v likewise with f_y.
    p0 = np.array([1.0, 2.0, 0.4])
    c, s_ = np.cos(0.4), np.sin(0.4)
    p1 = np.array([1 + 6 * c - 8 * s_, 2 + 6 * s_ + 8 * c, 0.4 + np.pi / 3])
    w0, w1, e, s = 1.0, 2.0, 0.3, 0.35
    fx, fy = (f[0] for f in interpolants([s], np.pi / 3, e))
    u = w1 * fx * 6 / (w0 * (1 - fx) + w1 * fx)
    v = w1 * fy * 8 / (w0 * (1 - fy) + w1 * fy)
    th = (w0 * 0.4 * (1 - s) + w1 * p1[2] * s) / (w0 * (1 - s) + w1 * s)
    want = [1 + c * u - s_ * v, 2 + s_ * u + c * v, th]
    got = casteljau([p0, p1], s, e=e, weights=[w0, w1], frame="pair")
    np.testing.assert_allclose(got, want, rtol=1e-14)


@given(st.integers(2, 7), st.integers(0, 2**32 - 1))
def test_pair_at_e_one_is_the_rational_bezier(count, seed):
    # One weight per pose, updated like θ's: at e = 1 that is the classical rational
    # de Casteljau of the whole pose, whatever the frames turn.
    rng = np.random.default_rng(seed)
    ctrl = random_control(rng, count, turn=2.0)
    w = rng.uniform(0.3, 3.0, count)
    s = np.linspace(0, 1, 41)
    np.testing.assert_allclose(
        casteljau(ctrl, s, e=1.0, weights=w, frame="pair"),
        rational_bezier(ctrl, s, w),
        rtol=1e-12,
        atol=1e-12 * 30,
    )


def test_pair_differs_from_start_when_the_motion_turns():
    # A half turn over seven poses: the start frame says nothing about the body at the
    # end, so the two frames must give different motions (by a visible amount).
    ctrl = np.column_stack(
        [np.linspace(0, 12, 7), np.sin(np.linspace(0, 3, 7)) * 3, np.linspace(0, np.pi, 7)]
    )
    s = np.linspace(0, 1, 201)
    a = casteljau(ctrl, s, e=0.1, frame="start")
    b = casteljau(ctrl, s, e=0.1, frame="pair")
    assert np.abs(a[:, :2] - b[:, :2]).max() > 0.05
    np.testing.assert_allclose(a[:, 2], b[:, 2], atol=1e-12)  # θ does not see the frame

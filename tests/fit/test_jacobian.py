"""The forward-mode control Jacobian of shapemotion.fit._jacobian.

It runs the motion engine's blend triangle on dual numbers, so it is checked against the
motion package twice: its poses against bspline/casteljau (the same numbers), its
derivatives against central differences of bspline (an independent method).
"""

from __future__ import annotations

import numpy as np
import pytest

from shapemotion.fit._jacobian import pose_jacobian
from shapemotion.motion import bspline, casteljau

FRAMES = ("start", "world", "pair")


def _case(rng, count, degree):
    ctrl = np.column_stack(
        [
            np.cumsum(rng.uniform(0.5, 2.0, count)),
            rng.uniform(-2, 2, count),
            np.cumsum(rng.uniform(-1, 1, count)),
        ]
    )
    w = rng.uniform(0.5, 2.0, count)
    inner = np.sort(rng.uniform(0.05, 0.95, count - degree - 1))
    knots = np.r_[np.zeros(degree + 1), inner, np.ones(degree + 1)]
    # random s plus every interior knot and both ends (span changes happen there)
    s = np.r_[rng.uniform(0, 1, 40), inner, 0.0, 1.0]
    return ctrl, w, knots, s


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_poses_equal_bspline_and_derivatives_equal_central_differences(frame, degree):
    rng = np.random.default_rng(10 * degree + FRAMES.index(frame))
    count, e = 8, 0.25
    ctrl, w, knots, s = _case(rng, count, degree)
    poses, jac = pose_jacobian(ctrl, s, e=e, weights=w, degree=degree, knots=knots, frame=frame)

    def f(c, ww):
        return bspline(c, s, e=e, weights=ww, degree=degree, knots=knots, frame=frame)

    np.testing.assert_allclose(poses, f(ctrl, w), rtol=0, atol=1e-12)
    h = 1e-6  # central differences: error ~ h² |f'''| + eps/h ~ 1e-9 here
    fd = np.zeros_like(jac)
    for j in range(count):
        for q in range(4):
            cp, cm, wp, wm = ctrl.copy(), ctrl.copy(), w.copy(), w.copy()
            if q < 3:
                cp[j, q] += h
                cm[j, q] -= h
            else:
                wp[j] += h
                wm[j] -= h
            fd[:, :, j, q] = (f(cp, wp) - f(cm, wm)) / (2 * h)
    np.testing.assert_allclose(jac, fd, rtol=0, atol=2e-7 * np.abs(fd).max())


def test_local_support_only_degree_plus_one_poses_move_a_sample():
    """De Boor on span k uses control poses k−p … k only (frame "world": no shared
    start frame), so every other column of that sample's Jacobian is exactly zero."""
    rng = np.random.default_rng(3)
    ctrl, w, knots, _ = _case(rng, 9, 3)
    s = np.array([0.5 * (knots[5] + knots[6])])  # inside span 5
    _, jac = pose_jacobian(ctrl, s, e=0.4, weights=w, degree=3, knots=knots, frame="world")
    nonzero = np.flatnonzero(np.abs(jac[0]).sum(axis=(0, 2)))
    assert nonzero.tolist() == [2, 3, 4, 5]


@pytest.mark.parametrize("frame", FRAMES)
def test_bezier_knots_give_casteljau(frame):
    rng = np.random.default_rng(7)
    ctrl, w, _, _ = _case(rng, 5, 4)
    s = rng.uniform(0, 1, 30)
    knots = np.r_[np.zeros(5), np.ones(5)]
    poses, _ = pose_jacobian(ctrl, s, e=0.3, weights=w, degree=4, knots=knots, frame=frame)
    np.testing.assert_allclose(
        poses, casteljau(ctrl, s, e=0.3, weights=w, frame=frame), rtol=0, atol=1e-12
    )


def test_start_frame_is_equivariant_so_moving_all_poses_rigidly_moves_the_motion():
    """For frame "start", translating every control pose by (1, 0) translates the
    motion: the x-columns summed over all poses are (1, 0, 0) for each sample."""
    rng = np.random.default_rng(5)
    ctrl, w, knots, s = _case(rng, 7, 3)
    _, jac = pose_jacobian(ctrl, s, e=0.2, weights=w, degree=3, knots=knots, frame="start")
    total = jac[:, :, :, 0].sum(axis=2)
    np.testing.assert_allclose(total, np.tile([1.0, 0.0, 0.0], (s.size, 1)), atol=1e-12)


@pytest.mark.parametrize("frame", FRAMES)
def test_empty_spans_and_the_last_knot_take_the_spans_bspline_takes(frame):
    """A repeated interior knot leaves an empty span; s on it, and s = 1, must blend the
    same poses as bspline does (a wrong span would move the pose by O(1))."""
    rng = np.random.default_rng(11)
    ctrl, w, _, _ = _case(rng, 7, 3)
    knots = np.r_[np.zeros(4), 0.3, 0.3, 0.7, np.ones(4)]
    s = np.array([0.0, 0.3, 0.3 + 1e-12, 0.7, 1.0 - 1e-12])
    poses, jac = pose_jacobian(ctrl, s, e=0.35, weights=w, degree=3, knots=knots, frame=frame)
    want = bspline(ctrl, s, e=0.35, weights=w, degree=3, knots=knots, frame=frame)
    np.testing.assert_allclose(poses, want, rtol=0, atol=1e-12)
    assert np.isfinite(jac).all()


def test_many_samples_are_blocked_without_changing_a_number():
    """Over a block's worth of samples, each sample's Jacobian is its own: the same as
    one sample at a time (and the poses those of bspline)."""
    rng = np.random.default_rng(13)
    ctrl, w, knots, _ = _case(rng, 8, 3)
    s = rng.uniform(0, 1, 700)
    args = {"e": 0.3, "weights": w, "degree": 3, "knots": knots, "frame": "pair"}
    poses, jac = pose_jacobian(ctrl, s, **args)
    pick = [0, 255, 256, 511, 699]
    for k in pick:
        one_p, one_j = pose_jacobian(ctrl, s[k : k + 1], **args)
        np.testing.assert_allclose(jac[k], one_j[0], rtol=0, atol=1e-12 * np.abs(jac).max())
        np.testing.assert_allclose(poses[k], one_p[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses, bspline(ctrl, s, **args), rtol=0, atol=1e-12)

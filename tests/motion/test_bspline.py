import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from motion._motion_helpers import FRAMES, random_control, random_knots
from shapemotion.errors import DenominatorError
from shapemotion.motion import bspline, casteljau, clamped_uniform_knots, compose
from shapemotion.motion.bspline import check_knots

DEG = np.pi / 180


@given(st.integers(1, 6), st.floats(0.05, 1.0), st.integers(0, 2**32 - 1), st.sampled_from(FRAMES))
def test_bezier_knots_give_casteljau(n, e, seed, frame):
    # degree n, n + 1 zeros and ones: every de Boor parameter is alpha = s, so the
    # triangle is de Casteljau's, for every e, weights and frame (and derivatives).
    rng = np.random.default_rng(seed)
    ctrl = random_control(rng, n + 1)
    w = rng.uniform(0.5, 2.0, n + 1)
    knots = np.r_[np.zeros(n + 1), np.ones(n + 1)]
    s = np.r_[0.0, rng.uniform(0, 1, 30), 1.0]
    try:
        want = casteljau(ctrl, s, e=e, weights=w, frame=frame, order=2)
    except DenominatorError:
        return
    got = bspline(ctrl, s, e=e, weights=w, degree=n, knots=knots, frame=frame, order=2)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def rational_reference(ctrl, w, knots, degree, s, nu=0):
    """Rational B-spline of (x, y, θ) by scipy on homogeneous coordinates (w·P, w)."""
    spl = BSpline(knots, np.column_stack([ctrl * w[:, None], w]), degree)
    h, h1 = spl(s), spl.derivative(1)(s)
    val = h[:, :3] / h[:, 3:]
    if nu == 0:
        return val
    return (h1[:, :3] - val * h1[:, 3:]) / h[:, 3:]  # quotient rule


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("frame", FRAMES)
def test_e_one_is_scipys_rational_bspline(degree, frame):
    rng = np.random.default_rng(degree)
    for _ in range(5):
        count = degree + 1 + int(rng.integers(0, 8))
        ctrl = random_control(rng, count)
        w = rng.uniform(0.3, 3.0, count)
        knots = random_knots(rng, count, degree)
        s = np.r_[rng.uniform(0, 1, 200), knots]
        got = bspline(ctrl, s, e=1.0, weights=w, degree=degree, knots=knots, frame=frame, order=1)
        np.testing.assert_allclose(
            got[0], rational_reference(ctrl, w, knots, degree, s), rtol=1e-12, atol=1e-11
        )
        # At interior knots the right-hand derivative is returned; scipy evaluates a
        # knot in the span to its right too, so compare away from the ends only.
        inner = s < 1.0
        np.testing.assert_allclose(
            got[1][inner],
            rational_reference(ctrl, w, knots, degree, s[inner], nu=1),
            rtol=1e-9,
            atol=1e-9 * np.abs(got[1]).max(),
        )


@pytest.mark.parametrize("frame", FRAMES)
def test_local_control(frame):
    # Control pose j supports the spans between knots t_j and t_{j+p+1}; elsewhere the
    # motion must not change at all. In frame "start" moving pose 0 moves the frame
    # itself (and so everything), so that frame is tested for j >= 1.
    rng = np.random.default_rng(7)
    p, count = 3, 12
    ctrl = random_control(rng, count)
    knots = random_knots(rng, count, p)
    s = np.linspace(0, 1, 2001)
    base = bspline(ctrl, s, e=0.2, knots=knots, frame=frame)
    for j in range(1 if frame == "start" else 0, count):
        moved = ctrl.copy()
        moved[j] += [0.7, -0.4, 0.3]
        out = bspline(moved, s, e=0.2, knots=knots, frame=frame)
        outside = (s < knots[j]) | (s > knots[j + p + 1])
        np.testing.assert_array_equal(out[outside], base[outside])
        inside = (s > knots[j]) & (s < knots[j + p + 1])
        assert np.all(np.abs(out[inside] - base[inside]).max(axis=1) > 0)


@given(st.floats(0.05, 1.0), st.integers(0, 2**32 - 1))
def test_continuous_at_knots_and_pair_invariant(e, seed):
    rng = np.random.default_rng(seed)
    ctrl = random_control(rng, 8)
    knots = random_knots(rng, 8, 3)
    inner = knots[4:-4]
    for frame in FRAMES:
        left = bspline(ctrl, np.nextafter(inner, 0), e=e, knots=knots, frame=frame)
        right = bspline(ctrl, inner, e=e, knots=knots, frame=frame)
        np.testing.assert_allclose(left, right, atol=1e-12 * np.abs(ctrl).max())
    T = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-np.pi, np.pi)])
    s = rng.uniform(0, 1, 50)
    for frame in ("start", "pair"):
        a = bspline(compose(T, ctrl), s, e=e, knots=knots, frame=frame)
        b = compose(T, bspline(ctrl, s, e=e, knots=knots, frame=frame))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(a[:, :2]).max())


def velocity_jumps(ctrl, knots, e, frame="start"):
    """Relative jump of the body's centroid speed vector at each interior knot."""
    inner = knots[4:-4]
    left = bspline(ctrl, np.nextafter(inner, 0), e=e, knots=knots, frame=frame, order=1)[1]
    right = bspline(ctrl, inner, e=e, knots=knots, frame=frame, order=1)[1]
    jump = np.linalg.norm(right[:, :2] - left[:, :2], axis=1)
    return jump / np.linalg.norm(right[:, :2], axis=1)


def test_velocity_jumps_at_knots_for_e_below_one():
    # Not C1: the left and right spans blend with different interpolants. The jump
    # vanishes at e = 1 (the classical spline is C^{p-1}); below it, measured here
    # (docs/math.md records the distribution), it is clearly nonzero.
    rng = np.random.default_rng(3)
    jumps = {e: [] for e in (0.1, 0.3, 0.5, 1.0)}
    for _ in range(40):
        ctrl = random_control(rng, 8, turn=1.0)
        knots = clamped_uniform_knots(8, 3)
        for e in jumps:
            jumps[e].extend(velocity_jumps(ctrl, knots, e))
    assert max(jumps[1.0]) < 1e-9
    for e in (0.1, 0.3, 0.5):
        assert np.median(jumps[e]) > 1e-4
        assert max(jumps[e]) < 1.0  # a jump, not a breakdown


def test_denominator_error_names_span_level_and_pair():
    # f_y peaks near 1.88 for a 150° turn at e = 0.1 (docs/math.md); with weights 1 and
    # 0.25, W_y = 1 − 0.75 f_y crosses zero once f_y > 4/3. Degree 1, so the blend of
    # control poses 1 and 2 happens at level 1 in span 2 only.
    ctrl = [[0, 0, 0], [1, 0, 0], [5, 5, 150 * DEG]]
    with pytest.raises(DenominatorError, match="control poses 1 and 2 at level 1 in knot span 2"):
        bspline(ctrl, np.linspace(0, 1, 101), e=0.1, weights=[1, 1, 0.25], degree=1)
    # The same pair is fine at the other span's samples.
    bspline(ctrl, np.linspace(0, 0.5, 11), e=0.1, weights=[1, 1, 0.25], degree=1)


@pytest.mark.parametrize(
    ("knots", "match"),
    [
        ([0, 0, 0, 0, 0.5, 1, 1, 1], r"knots: expected 9 knots"),
        ([0, 0, 0, 0, 0.6, 0.5, 1, 1, 1, 1], r"knots\[5\]: knots must not decrease, got 0.5"),
        ([0, 0, 0, 0.2, 0.5, 0.7, 1, 1, 1], r"knots\[3\]: the first and last 4 knots"),
        ([0, 0, 0, 0, 0, 0.5, 1, 1, 1], r"knots\[4\]: interior knots must lie strictly"),
        ([0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 1, 1, 1, 1], r"knots\[7\]: the knot 0.5 is repeated"),
        ([0, 0, 0, 0, np.nan, 1, 1, 1, 1], r"knots\[4\]: must be finite"),
    ],
)
def test_bad_knots_name_index_and_value(knots, match):
    count = len(knots) - 4 if len(knots) != 8 else 5
    with pytest.raises(ValueError, match=match):
        check_knots(knots, count, 3)


def test_bad_degree_and_too_few_poses():
    with pytest.raises(ValueError, match="degree: must be an integer >= 1, got 0"):
        bspline([[0, 0, 0], [1, 0, 0]], 0.5, e=0.5, degree=0)
    with pytest.raises(ValueError, match="degree 3 needs at least 4 control poses, got 3"):
        bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], 0.5, e=0.5)

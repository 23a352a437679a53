import itertools

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st

from shapemotion.motion.casteljau import DenominatorError, casteljau, rational_bezier
from shapemotion.motion.interpolants import interpolants
from shapemotion.motion.poses import compose

DEG = np.pi / 180
coord = st.floats(-30, 30)
angle = st.floats(-3.0, 3.0)
weight = st.floats(0.2, 5.0)
e_st = st.floats(0.05, 1.0)


def control_st(n_min=2, n_max=7):
    return st.lists(st.tuples(coord, coord, angle), min_size=n_min, max_size=n_max).map(np.array)


def eq31(P, w, s, e):
    """Closed form Eq. (31) for three control poses, written out independently.

    f_01, f_12 use the control angles; f^1_01 uses the level-1 angles of Eqs. (27)-(28).
    """
    (x0, y0, t0), (x1, y1, t1), (x2, y2, t2) = P
    w0, w1, w2 = w
    f01x, f01y = interpolants(s, t1 - t0, e)
    f12x, f12y = interpolants(s, t2 - t1, e)
    th01 = (w0 * t0 * (1 - s) + w1 * t1 * s) / (w0 * (1 - s) + w1 * s)
    th11 = (w1 * t1 * (1 - s) + w2 * t2 * s) / (w1 * (1 - s) + w2 * s)
    g_x, g_y = interpolants(s, th11 - th01, e)

    def comp(d0, d1, d2, f01, f12, g):
        num = (
            w0 * d0 * (1 - g) * (1 - f01)
            + w1 * d1 * ((1 - g) * f01 + g * (1 - f12))
            + w2 * d2 * g * f12
        )
        den = w0 * (1 - g) * (1 - f01) + w1 * ((1 - g) * f01 + g * (1 - f12)) + w2 * g * f12
        return num / den

    x = comp(x0, x1, x2, f01x, f12x, g_x)
    y = comp(y0, y1, y2, f01y, f12y, g_y)
    th = (w0 * t0 * (1 - s) ** 2 + 2 * w1 * t1 * (1 - s) * s + w2 * t2 * s**2) / (
        w0 * (1 - s) ** 2 + 2 * w1 * (1 - s) * s + w2 * s**2
    )
    return np.stack([x, y, th], axis=1)


@given(control_st(3, 3), st.tuples(weight, weight, weight), e_st)
def test_recursion_matches_closed_form_eq31(P, w, e):
    s = np.linspace(0, 1, 41)
    try:
        got = casteljau(P, s, e=e, weights=w, frame="world")
    except DenominatorError:
        assume(False)
    np.testing.assert_allclose(got, eq31(P, w, s, e), rtol=1e-9, atol=1e-9)


@given(control_st(1 + 1, 7), st.data())
def test_e_one_is_the_rational_bezier(P, data):
    # At e = 1, f_x = f_y = s and the recursion is the classical rational de Casteljau,
    # which must equal the Bernstein form for degrees 1-6.
    w = data.draw(st.lists(weight, min_size=len(P), max_size=len(P)))
    s = np.linspace(0, 1, 33)
    for frame in ("start", "world"):
        np.testing.assert_allclose(
            casteljau(P, s, e=1.0, weights=w, frame=frame),
            rational_bezier(P, s, w),
            rtol=1e-9,
            atol=1e-9,
        )


def test_rational_bezier_quadratic_by_hand():
    # Weights (1, 2, 1) at s = 1/2: Bernstein basis (1/4, 1/2, 1/4) -> weighted (1/4, 1, 1/4),
    # sum 3/2. x = (0·1/4 + 1·1 + 2·1/4)/(3/2) = 1, y = (0 + 2·1 + 0)/(3/2) = 4/3.
    out = rational_bezier([[0, 0, 0], [1, 2, 0], [2, 0, 0]], 0.5, [1, 2, 1])
    np.testing.assert_allclose(out, [1.0, 4 / 3, 0.0], atol=1e-15)


@given(control_st(2, 7), e_st, st.sampled_from(["start", "world"]), st.data())
def test_end_conditions(P, e, frame, data):
    w = data.draw(st.lists(weight, min_size=len(P), max_size=len(P)))
    try:
        out = casteljau(P, [0.0, 1.0], e=e, weights=w, frame=frame)
    except DenominatorError:
        assume(False)
    np.testing.assert_array_equal(out[0], P[0])
    np.testing.assert_array_equal(out[1], P[-1])


@given(control_st(2, 6), e_st, st.tuples(coord, coord, angle))
def test_start_frame_is_invariant_under_rigid_transforms(P, e, T):
    s = np.linspace(0, 1, 17)
    try:
        moved_then_run = casteljau(compose(T, P), s, e=e)
    except DenominatorError:
        assume(False)
    run_then_moved = compose(T, casteljau(P, s, e=e))
    np.testing.assert_allclose(moved_then_run, run_then_moved, atol=1e-8)


@given(control_st(2, 6), e_st)
def test_start_equals_world_when_first_angle_is_zero(P, e):
    P = P.copy()
    P[0, 2] = 0.0
    s = np.linspace(0, 1, 17)
    try:
        a = casteljau(P, s, e=e, frame="start")
    except DenominatorError:
        assume(False)
    np.testing.assert_allclose(a, casteljau(P, s, e=e, frame="world"), atol=1e-9)


def test_world_frame_depends_on_the_world_when_first_angle_is_not_zero(paper_two):
    # The literal reading is frame-dependent: the same motion turned by 40° differs.
    T = np.array([0.0, 0.0, 40 * DEG])
    s = np.linspace(0, 1, 11)
    a = casteljau(compose(T, paper_two), s, e=0.1, frame="world")
    b = compose(T, casteljau(paper_two, s, e=0.1, frame="world"))
    assert np.abs(a - b).max() > 0.1


def test_two_pose_motion_is_eq25_by_hand(paper_two):
    # Degree 1, unit weights: x = x0 + f_x(s)(x1 - x0), y = y0 + f_y(s)(y1 - y0) (Eq. 21).
    s = np.linspace(0, 1, 9)
    fx, fy = interpolants(s, -60 * DEG, 0.3)
    want = np.stack([2 + 18 * fx, 4 + 6 * fy, -60 * DEG * s], axis=1)
    np.testing.assert_allclose(casteljau(paper_two, s, e=0.3), want, atol=1e-12)


def _max_offset_from_chord(path, p0, p1):
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    rel = path - p0
    return np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]).max()


def test_smaller_e_deviates_further_from_the_line(paper_two):
    s = np.linspace(0, 1, 501)
    dev = [
        _max_offset_from_chord(
            casteljau(paper_two, s, e=e)[:, :2], paper_two[0, :2], paper_two[1, :2]
        )
        for e in (0.1, 0.3, 0.5, 0.8, 1.0)
    ]
    assert all(a > b for a, b in itertools.pairwise(dev))
    assert dev[-1] < 1e-12  # e = 1: the straight line


def test_larger_weight_pulls_toward_its_pose(paper_two, paper_three):
    # Two poses: at every interior s the point is nearer P1 when w1 grows.
    s = np.linspace(0.05, 0.95, 19)
    dist = {
        w1: np.linalg.norm(
            casteljau(paper_two, s, e=0.1, weights=[1, w1])[:, :2] - paper_two[1, :2], axis=1
        )
        for w1 in (0.25, 1.0, 5.0)
    }
    assert np.all(dist[5.0] < dist[1.0]) and np.all(dist[1.0] < dist[0.25])
    # Three poses: the path passes nearer the middle pose as w1 grows.
    s = np.linspace(0, 1, 2001)
    near = [
        np.linalg.norm(
            casteljau(paper_three, s, e=0.1, weights=[1, w, 1])[:, :2] - paper_three[1, :2], axis=1
        ).min()
        for w in (0.25, 1.0, 5.0)
    ]
    assert near[0] > near[1] > near[2]


@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.8, 1.0])
def test_path_stays_inside_the_curved_control_triangle(paper_three, e):
    # Fig. 6(b): the sides are the two-pose shape-dependent motions P0-P1, P1-P2, P0-P2.
    P = paper_three
    s = np.linspace(0, 1, 401)
    c01 = casteljau(P[[0, 1]], s, e=e)[:, :2]
    c12 = casteljau(P[[1, 2]], s, e=e)[:, :2]
    c02 = casteljau(P[[0, 2]], s, e=e)[:, :2]
    tri = shapely.Polygon(np.vstack([c01, c12[1:], c02[::-1][1:]]))
    assert tri.is_valid
    path = casteljau(P, s[1:-1], e=e)[:, :2]
    assert shapely.contains(tri, shapely.points(path)).all()


def test_curved_triangle_property_fails_for_a_small_middle_weight(paper_three):
    # Not a general property: with w = (1, 0.25, 1) and e = 0.1 the path leaves the
    # curved triangle (found numerically; the paper states it for equal weights only).
    P = paper_three
    s = np.linspace(0, 1, 401)
    w = [1, 0.25, 1]
    c01 = casteljau(P[[0, 1]], s, e=0.1, weights=w[:2])[:, :2]
    c12 = casteljau(P[[1, 2]], s, e=0.1, weights=w[1:])[:, :2]
    c02 = casteljau(P[[0, 2]], s, e=0.1, weights=[1, 1])[:, :2]
    tri = shapely.Polygon(np.vstack([c01, c12[1:], c02[::-1][1:]]))
    path = casteljau(P, s[1:-1], e=0.1, weights=w)[:, :2]
    assert not shapely.contains(tri, shapely.points(path)).all()


def test_vanishing_denominator_names_pair_level_and_s():
    # θ12 = 150°, e = 0.1: f_y peaks near 1.88 (docs/math.md). W_y = 1 + (0.25 − 1) f_y reaches 0
    # where f_y = 4/3, so weights (1, 0.25) make the y denominator vanish at level 1.
    P = np.array([[0, 0, 0], [10, 10, 150 * DEG]])
    s = np.linspace(0, 1, 1001)
    with pytest.raises(DenominatorError) as info:
        casteljau(P, s, e=0.1, weights=[1, 0.25])
    err = info.value
    assert (err.component, err.level, err.pair) == ("y", 1, (0, 1))
    _, fy = interpolants(err.s, 150 * DEG, 0.1)
    assert fy[0] >= 4 / 3 - 1e-9  # the first sampled s past the zero crossing
    assert "control poses 0 and 1" in str(err) and "level 1" in str(err)
    # Equal weights keep W_y = 1: no error.
    assert np.isfinite(casteljau(P, s, e=0.1)).all()


@given(control_st(2, 6), e_st, st.data())
def test_never_returns_nan_or_inf(P, e, data):
    w = data.draw(st.lists(st.floats(0.01, 100), min_size=len(P), max_size=len(P)))
    try:
        out = casteljau(P, np.linspace(0, 1, 65), e=e, weights=w)
    except DenominatorError:
        return
    assert np.isfinite(out).all()


def test_scalar_s_returns_one_pose(paper_three):
    out = casteljau(paper_three, 0.5, e=0.1)
    assert out.shape == (3,)
    np.testing.assert_array_equal(out, casteljau(paper_three, [0.5], e=0.1)[0])


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"weights": [1, 0]}, r"weights\[1\]: must be > 0, got 0"),
        ({"weights": [1, -2]}, r"weights\[1\]: must be > 0, got -2"),
        ({"weights": [1, np.inf]}, r"weights\[1\]: must be finite"),
        ({"weights": [1, 1, 1]}, "expected 2 weights"),
        ({"weights": [1, 1e5]}, "the largest weight is 1e[+]05 times the smallest; at most"),
        ({"e": 1.2}, "axes are swapped"),
        ({"e": -0.1}, r"e: must be in \(0, 1\]"),
        ({"s": [0.2, 1.5]}, r"s\[1\]: must be in \[0, 1\], got 1.5"),
        ({"control": [[0, 0, 0]]}, "at least 2 control poses"),
        ({"control": [[0, 0], [1, 1]]}, r"control: expected shape \(N, 3\)"),
        ({"control": [[0, 0, 0], [1, np.nan, 0]]}, r"control\[1\]\[1\]: must be finite"),
        ({"frame": "local"}, "frame: must be one of 'start', 'world', 'pair', got 'local'"),
    ],
)
def test_bad_input_names_argument_and_value(kw, match):
    args = {
        "control": [[0, 0, 0], [1, 1, 1]],
        "s": [0.5],
        "e": 0.5,
        "weights": None,
        "frame": "start",
    } | kw
    with pytest.raises(ValueError, match=match):
        casteljau(
            args["control"], args["s"], e=args["e"], weights=args["weights"], frame=args["frame"]
        )

"""Issue 12, item 6: finite numbers only, for every motion function."""

import warnings

import numpy as np
import pytest

from shapemotion.errors import DenominatorError
from shapemotion.motion import bspline, casteljau, motion_poses, rational_bezier, through

KINDS = ("bezier", "bspline", "through")


def call(kind, control, **kw):
    degree = {"degree": 1} if kind == "bspline" else {}
    return motion_poses(kind, control, np.linspace(0, 1, 3), e=0.1, **degree, **kw)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(
    ("control", "match"),
    [
        # the reproduction of issue 12: 1e308 gave -inf and nan with RuntimeWarnings
        ([[1e308, 4, 0], [-1e308, 10, -1.047]], r"\[0\]\[0\]: magnitude at most 1e\+09"),
        ([[0, 4, 0], [1, 2e9, 0]], r"\[1\]\[1\]: magnitude at most 1e\+09, got 2e\+09"),
        ([[0, 0, 0], [1, 2, 1e300]], r"\[1\]\[2\]: angle magnitude at most 1e\+06 degrees"),
        ([[0, 0, np.inf], [1, 2, 0]], r"\[0\]\[2\]: must be finite"),
    ],
)
def test_out_of_range_control_is_refused(kind, control, match):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning may escape either
        with pytest.raises(ValueError, match=match):
            call(kind, control)


def test_limit_values_themselves_are_accepted():
    lim_angle = np.deg2rad(1e6)
    out = casteljau([[1e9, -1e9, lim_angle], [-1e9, 1e9, lim_angle - 1.0]], [0.5], e=0.1)
    assert np.all(np.isfinite(out))


@pytest.mark.parametrize(
    ("weights", "match"),
    [
        ([1, 2e9], r"weights\[1\]: must be in \[1e-09, 1e\+09\], got 2e\+09"),
        ([1e-10, 1e-10], r"weights\[0\]: must be in \[1e-09, 1e\+09\]"),
        ([1, 2e4], "the largest weight is 2e\\+04 times the smallest"),
        ([1, np.nan], r"weights\[1\]: must be finite"),
    ],
)
@pytest.mark.parametrize("fn", [casteljau, rational_bezier])
def test_out_of_range_weights_are_refused(weights, match, fn):
    kw = {"e": 0.5} if fn is casteljau else {}
    with pytest.raises(ValueError, match=match):
        fn([[0, 0, 0], [1, 1, 0]], [0.5], weights=weights, **kw)


def test_limits_follow_model_limits(set_limit):
    set_limit("abs_value", 10.0)
    with pytest.raises(ValueError, match=r"control\[1\]\[0\]: magnitude at most 10, got 11"):
        casteljau([[0, 0, 0], [11, 0, 0]], 0.5, e=0.5)


@pytest.mark.parametrize("fn", [casteljau, bspline])
def test_vanishing_denominator_raises_without_warnings(fn):
    # A 150° turn at e = 0.1 with weights (1, 0.25): W_y = 1 − 0.75 f_y crosses zero.
    ctrl = [[0, 0, 0], [10, 0, np.deg2rad(150)]]
    kw = {"degree": 1} if fn is bspline else {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DenominatorError):
            fn(ctrl, np.linspace(0, 1, 201), e=0.1, weights=[1, 0.25], **kw)


def test_tiny_e_gives_finite_poses_or_an_error():
    # e = 1e-200 squares to zero: Eq. (25) would be 0/0 at θ12 = 0. The e check refuses
    # it by name instead of returning NaN.
    with pytest.raises(ValueError, match=r"e: .*e² underflows"):
        through([[0, 0, 0], [1, 0, 0]], 0.5, e=1e-200)


def test_pair_frame_checks_its_v_denominators():
    # Two poses: "pair" is Eq. (27), so the 150° turn with weights (1, 0.25) at e = 0.1
    # must fail there exactly as in "start", naming the control pair.
    ctrl = [[0, 0, 0], [10, 0, np.deg2rad(150)]]
    with pytest.raises(DenominatorError, match="control poses 0 and 1 at level 1"):
        casteljau(ctrl, np.linspace(0, 1, 201), e=0.1, weights=[1, 0.25], frame="pair")


def test_through_refuses_inner_poses_beyond_the_limits():
    # No turn, so κ_x = 1 and Q1 = K0 + T/3 = 9.9e8 + 3e8 in x: beyond the 1e9 limit,
    # although every keyframe and tangent is within it.
    keys = [[9.9e8, 0, 0], [9.95e8, 0, 0]]
    with pytest.raises(ValueError, match=r"tangents\[0\]: segment 0 needs inner control poses"):
        through(keys, 0.5, e=0.5, tangents=[[9e8, 0, 0], [0, 0, 0]])

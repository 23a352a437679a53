import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion.motion.interpolants import interpolants

e_st = st.floats(0.01, 1.0)
theta_st = st.floats(-6.0, 6.0)


def eq22(t, theta12, e):
    """Eq. (22) with θ1 = 0: the interpolants in t, before the change to s."""
    half, thalf = theta12 / 2, t * theta12 / 2
    fx = (np.sin(thalf) * np.sqrt(e**2 * np.cos(thalf) ** 2 + np.sin(thalf) ** 2)) / (
        np.sin(half) * np.sqrt(e**2 * np.cos(half) ** 2 + np.sin(half) ** 2)
    )
    fy = (np.sin(thalf) * np.sqrt(e**2 * np.sin(thalf) ** 2 + np.cos(thalf) ** 2)) / (
        np.sin(half) * np.sqrt(e**2 * np.sin(half) ** 2 + np.cos(half) ** 2)
    )
    return fx, fy


@given(st.floats(0.0, 1.0), st.floats(0.1, 3.0), e_st)
def test_eq25_equals_eq22_under_eq24(t, theta12, e):
    # Eq. (24): s = sin(tθ/2)/sin(θ/2) turns Eq. (22) into Eq. (25).
    s = np.sin(t * theta12 / 2) / np.sin(theta12 / 2)
    fx, fy = interpolants(s, theta12, e)
    gx, gy = eq22(t, theta12, e)
    np.testing.assert_allclose([fx[0], fy[0]], [gx, gy], rtol=1e-9, atol=1e-12)


@given(theta_st, e_st)
def test_end_conditions(theta12, e):
    fx, fy = interpolants([0.0, 1.0], theta12, e)
    np.testing.assert_allclose(fx, [0, 1], atol=1e-14)
    np.testing.assert_allclose(fy, [0, 1], atol=1e-14)


@given(st.lists(st.floats(0, 1), min_size=1, max_size=20), theta_st)
def test_e_one_is_linear(s, theta12):
    fx, fy = interpolants(s, theta12, 1.0)
    np.testing.assert_array_equal(fx, s)
    np.testing.assert_array_equal(fy, s)


def test_no_special_case_at_zero_turn():
    # θ12 = 0: c = 0 and both reduce to s exactly (no 0/0).
    fx, fy = interpolants([0.25, 0.5], 0.0, 0.1)
    np.testing.assert_allclose(fx, [0.25, 0.5])
    np.testing.assert_allclose(fy, [0.25, 0.5])


def test_fy_exceeds_one_with_the_predicted_peak():
    # docs/math.md: θ12 = 150°, e = 0.1: c = 0.99·sin²(75°) ≈ 0.9237 > 1/2, so f_y peaks at
    # 1/sqrt(4c(1−c)) ≈ 1.88 for s* = 1/sqrt(2c).
    theta12, e = np.deg2rad(150), 0.1
    c = (1 - e**2) * np.sin(theta12 / 2) ** 2
    s = np.linspace(0, 1, 200001)
    _, fy = interpolants(s, theta12, e)
    assert fy.max() == pytest.approx(1 / np.sqrt(4 * c * (1 - c)), rel=1e-8)
    assert s[np.argmax(fy)] == pytest.approx(1 / np.sqrt(2 * c), abs=1e-5)
    assert 1.87 < fy.max() < 1.89


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"e": 1.5}, "axes are swapped"),
        ({"e": 0.0}, r"e: must be in \(0, 1\], got 0.0"),
        ({"e": float("nan")}, "e: must be finite"),
        ({"s": 1.2}, r"s\[0\]: must be in \[0, 1\], got 1.2"),
        ({"s": [0.5, -0.1]}, r"s\[1\]"),
        ({"theta12": float("inf")}, "theta12: must be finite"),
    ],
)
def test_bad_input(kw, match):
    args = {"s": 0.5, "theta12": 1.0, "e": 0.5} | kw
    with pytest.raises(ValueError, match=match):
        interpolants(args["s"], args["theta12"], args["e"])

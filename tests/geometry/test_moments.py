"""Tests of shapemotion.geometry.moments: exact moments and the inertia ellipse (Eq. 4, 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from geometry.polygons import L_SHAPE, SETTINGS, fan_mean, rotation, star_polygons
from shapemotion import geometry as g
from shapemotion.motion.poses import compose, inverse, transform_points


@pytest.mark.parametrize("reverse", [False, True])
def test_moments_rectangle(reverse):
    # w × h rectangle centred on (cx, cy): mean x² about the centroid is
    # (1/w) ∫_{-w/2}^{w/2} x² dx = w²/12, likewise h²/12, and mean xy = 0.
    w, h, cx, cy = 3.0, 0.5, -2.0, 7.0
    v = g.box_vertices(w, h, (cx, cy))
    area, c, cov = g.polygon_moments(v[::-1] if reverse else v)
    assert area == pytest.approx(w * h, rel=1e-14)
    np.testing.assert_allclose(c, [cx, cy], rtol=1e-14)
    np.testing.assert_allclose(cov, [[w**2 / 12, 0], [0, h**2 / 12]], rtol=1e-13, atol=1e-15)


def test_moments_right_triangle():
    # Legs p along x and q along y at the origin: area pq/2, centroid (p/3, q/3).
    # About the origin, ∫x² = p³q/12, so mean x² = p²/6 and the central value is
    # p²/6 − (p/3)² = p²/18; likewise q²/18. ∫xy = p²q²/24, mean pq/12, central
    # pq/12 − pq/9 = −pq/36.
    p, q = 3.0, 2.0
    area, c, cov = g.polygon_moments([(0, 0), (p, 0), (0, q)])
    assert area == pytest.approx(p * q / 2, rel=1e-14)
    np.testing.assert_allclose(c, [p / 3, q / 3], rtol=1e-14)
    np.testing.assert_allclose(
        cov, [[p**2 / 18, -p * q / 36], [-p * q / 36, q**2 / 18]], rtol=1e-13
    )


def test_moments_l_shape_parallel_axis():
    # L = R1 ∪ R2 with R1 = [0,2]×[0,1] (area 2, centroid (1, 1/2), own
    # variances 4/12 and 1/12) and R2 = [0,1]×[1,2] (area 1, centroid (1/2, 3/2),
    # own variances 1/12, 1/12). Centroid: (2·(1, 1/2) + (1/2, 3/2))/3 = (5/6, 5/6).
    # Offsets: R1 (1/6, −1/3), R2 (−1/3, 2/3). Parallel axis theorem:
    #   xx = [2(1/3 + 1/36) + (1/12 + 1/9)]/3 = 11/36
    #   yy = [2(1/12 + 1/9) + (1/12 + 4/9)]/3 = 11/36
    #   xy = [2(1/6)(−1/3) + (−1/3)(2/3)]/3 = −1/9
    area, c, cov = g.polygon_moments(L_SHAPE)
    assert area == pytest.approx(3.0, rel=1e-14)
    np.testing.assert_allclose(c, [5 / 6, 5 / 6], rtol=1e-14)
    np.testing.assert_allclose(cov, [[11 / 36, -1 / 9], [-1 / 9, 11 / 36]], rtol=1e-13)
    # far away: the result must not lose digits to ∫x²/A − cx²
    area, c, cov2 = g.polygon_moments(np.add(L_SHAPE, [1e7, -3e6]))
    np.testing.assert_allclose(cov2, cov, rtol=1e-9)
    # eigenvalues 11/36 ± 4/36, major axis along (1, −1)
    ell = g.inertia_ellipse(L_SHAPE)
    assert ell.a == pytest.approx(2 * math.sqrt(15 / 36), rel=1e-13)
    assert ell.b == pytest.approx(2 * math.sqrt(7 / 36), rel=1e-13)
    assert ell.angle == pytest.approx(-math.pi / 4, abs=1e-13)


def test_moments_reject_degenerate():
    with pytest.raises(ValueError, match="zero area"):
        g.polygon_moments([(0, 0), (1, 1), (2, 2)])
    with pytest.raises(ValueError, match="at least 3"):
        g.polygon_moments([(0, 0), (1, 1)])
    with pytest.raises(ValueError, match=r"vertices\[1\]\[0\]"):
        g.polygon_moments([(0, 0), (np.nan, 1), (2, 0)])


# --------------------------------------------------------------------------- inertia ellipse


def test_inertia_ellipse_thin_box():
    # 4 × 0.4 box: mean u² = 16/12, mean v² = 0.16/12, so a = 2·sqrt(16/12) and
    # b = 2·sqrt(0.16/12); e = b/a = 0.4/4 = 0.1.
    ell = g.inertia_ellipse(g.box_vertices(4.0, 0.4))
    assert ell.a == pytest.approx(2 * math.sqrt(16 / 12), rel=1e-14)
    assert ell.b == pytest.approx(2 * math.sqrt(0.16 / 12), rel=1e-13)
    assert ell.e == pytest.approx(0.1, rel=1e-13)
    assert ell.angle == 0.0
    assert ell.area == pytest.approx(1.6, rel=1e-14)
    np.testing.assert_allclose(ell.offset, [0, 0, 0], atol=1e-15)


@pytest.mark.parametrize(
    ("theta", "expected"),
    [(0.7, 0.7), (-1.2, -1.2), (2.0, 2.0 - math.pi), (math.pi, 0.0), (-math.pi / 2, math.pi / 2)],
)
def test_inertia_ellipse_rotated_box_angle(theta, expected):
    ell = g.inertia_ellipse(g.box_vertices(3.0, 1.0, center=(5.0, -1.0), angle=theta))
    assert ell.angle == pytest.approx(expected, abs=1e-12)
    assert -math.pi / 2 < ell.angle <= math.pi / 2
    np.testing.assert_allclose(ell.centroid, [5.0, -1.0], rtol=1e-14)
    assert ell.a == pytest.approx(2 * math.sqrt(9 / 12), rel=1e-13)
    assert ell.b == pytest.approx(2 * math.sqrt(1 / 12), rel=1e-13)


def test_inertia_ellipse_tall_box_is_half_pi_not_minus():
    # mean x² < mean y² with xy = 0: atan2(±0, negative) is ±π; the angle must be +π/2
    for v in (g.box_vertices(1.0, 2.0), g.box_vertices(1.0, 2.0)[::-1]):
        assert g.inertia_ellipse(v).angle == math.pi / 2


@pytest.mark.parametrize("turn", [0.0, 0.3, -1.0])
def test_inertia_ellipse_isotropic_angle_is_zero(turn):
    # A square and a regular polygon have equal eigenvalues: angle is exactly 0.0
    for v in (g.box_vertices(2.0, 2.0, angle=turn), g.ellipse_vertices(1.0, 1.0, 7, angle=turn)):
        ell = g.inertia_ellipse(v)
        assert ell.angle == 0.0
        assert 1 - 1e-9 <= ell.e <= 1.0
    assert g.inertia_ellipse(g.box_vertices(2.0, 2.0)).a == pytest.approx(2 * math.sqrt(4 / 12))


def test_inertia_ellipse_of_an_ellipse_polygon():
    # For a solid ellipse mean u² = a²/4, so the inertia ellipse is the ellipse itself.
    ell = g.inertia_ellipse(g.ellipse_vertices(3.0, 1.2, 2048, center=(1, 2), angle=0.4))
    assert ell.a == pytest.approx(3.0, rel=1e-10)
    assert ell.b == pytest.approx(1.2, rel=1e-10)
    assert ell.e == pytest.approx(0.4, rel=1e-12)
    assert ell.angle == pytest.approx(0.4, abs=1e-12)
    assert ell.area == pytest.approx(math.pi * 3.0 * 1.2, rel=1e-12)
    # even a coarse area-preserving polygon is close: the error is O(n^-4)
    coarse = g.inertia_ellipse(g.ellipse_vertices(3.0, 1.2, 64))
    assert coarse.a == pytest.approx(3.0, rel=1e-6)


def test_inertia_ellipse_keeps_precision_for_very_thin_shapes():
    # b/a = 1e-6 rotated by 30°: λmin = λmax·1e-12 is below the rounding of λmax
    ell = g.inertia_ellipse(g.box_vertices(1.0, 1e-6, center=(3, 4), angle=math.pi / 6))
    assert ell.b == pytest.approx(2 * math.sqrt(1e-12 / 12), rel=1e-6)
    assert ell.e == pytest.approx(1e-6, rel=1e-6)


def test_principal_frame_and_offset():
    v = np.array(L_SHAPE, dtype=float) * [1.0, 0.5] + [3, -2]
    ell = g.inertia_ellipse(v)
    pv = ell.principal_vertices(v)
    np.testing.assert_array_equal(pv, g.to_principal(v, ell))
    _, c, cov = g.polygon_moments(pv)
    np.testing.assert_allclose(c, [0, 0], atol=1e-14)
    np.testing.assert_allclose(cov, np.diag([ell.a**2 / 4, ell.b**2 / 4]), atol=1e-14)
    # the offset places the principal frame in the vertex frame ...
    np.testing.assert_allclose(transform_points(ell.offset, pv)[0], v, atol=1e-14)
    # ... so a vertex-frame pose V is the principal pose compose(V, offset)
    V = np.array([1.0, 2.0, 0.8])
    P = compose(V, ell.offset)
    np.testing.assert_allclose(transform_points(P, pv)[0], transform_points(V, v)[0], atol=1e-13)
    np.testing.assert_allclose(compose(P, inverse(ell.offset)), V, atol=1e-14)


@SETTINGS
@given(star_polygons(), st.floats(-2 * np.pi, 2 * np.pi), st.floats(-5, 5), st.floats(-5, 5))
def test_eq5_mean_squared_displacement_any_shape(poly, theta, tx, ty):
    # docs/math.md: Eq. (3)/(5) holds for any shape. Move the body by p -> R p + t and
    # integrate |Δp|² over it exactly on a fan triangulation (no Green's theorem).
    v, center = poly
    R, t = rotation(theta), np.array([tx, ty])

    def sq_disp(p):
        dp = p @ R.T + t - p
        return np.sum(dp * dp, axis=1)

    measured = fan_mean(v, center, sq_disp)
    ell = g.inertia_ellipse(v)
    c = np.array(ell.centroid)
    d = R @ c + t - c
    predicted = d @ d + (ell.a**2 + ell.b**2) * math.sin(theta / 2) ** 2
    assert measured == pytest.approx(predicted, rel=1e-9, abs=1e-12)
    assert 0 < ell.e <= 1
    assert ell.b <= ell.a
    assert -math.pi / 2 < ell.angle <= math.pi / 2


@SETTINGS
@given(star_polygons())
def test_moments_match_fan_integration(poly):
    v, center = poly
    area, c, cov = g.polygon_moments(v)
    mean_x = fan_mean(v, center, lambda p: p[:, 0])
    mean_y = fan_mean(v, center, lambda p: p[:, 1])
    np.testing.assert_allclose(c, [mean_x, mean_y], atol=1e-12)
    xx = fan_mean(v, center, lambda p: (p[:, 0] - c[0]) ** 2)
    xy = fan_mean(v, center, lambda p: (p[:, 0] - c[0]) * (p[:, 1] - c[1]))
    yy = fan_mean(v, center, lambda p: (p[:, 1] - c[1]) ** 2)
    np.testing.assert_allclose(cov, [[xx, xy], [xy, yy]], atol=1e-12)
    assert area == pytest.approx(abs(g.polygon_area(v)), rel=1e-12)


@SETTINGS
@given(star_polygons(), st.floats(-np.pi, np.pi), st.floats(-100, 100), st.floats(-100, 100))
def test_inertia_ellipse_rigid_invariance(poly, theta, tx, ty):
    v, _ = poly
    ell = g.inertia_ellipse(v)
    moved = v @ rotation(theta).T + [tx, ty]
    ell2 = g.inertia_ellipse(moved)
    np.testing.assert_allclose(
        ell2.centroid, rotation(theta) @ np.array(ell.centroid) + [tx, ty], atol=1e-9
    )
    assert ell2.a == pytest.approx(ell.a, rel=1e-9)
    assert ell2.b == pytest.approx(ell.b, rel=1e-9)
    assert ell2.area == pytest.approx(ell.area, rel=1e-9)
    if ell.e < 0.99:  # the major axis is well defined: it turns with the body (mod π)
        diff = (ell2.angle - ell.angle - theta) % math.pi
        assert min(diff, math.pi - diff) < 1e-6
    # reversing the winding changes nothing
    ell3 = g.inertia_ellipse(v[::-1])
    assert (ell3.a, ell3.b, ell3.area) == pytest.approx((ell.a, ell.b, ell.area), rel=1e-12)
    if ell.e < 0.99:
        assert ell3.angle == pytest.approx(ell.angle, abs=1e-9)


def test_radius_max():
    assert g.radius_max([(3, 4), (1, 0)]) == 5.0
    assert g.radius_max([(3, 4), (1, 0)], center=(1, 0)) == pytest.approx(math.hypot(2, 4))
    assert g.radius_max(g.box_vertices(2, 2)) == pytest.approx(math.sqrt(2))
    with pytest.raises(ValueError, match=r"^center"):
        g.radius_max([(0, 0)], center=(np.nan, 0))

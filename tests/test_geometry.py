"""Tests of shapemotion.geometry: moments, the inertia ellipse, validation and convex pieces."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion import geometry as g
from shapemotion.model import LIMITS, Box, Circle, Ellipse, PolygonShape, Segment
from shapemotion.motion.poses import compose, inverse, transform_points

L_SHAPE = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
SETTINGS = settings(max_examples=60, deadline=None)


def rotation(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def star(weights, radii, phase=0.0, center=(0.0, 0.0)) -> np.ndarray:
    """A polygon that is star-shaped about ``center`` (every angular gap < π)."""
    w = np.asarray(weights, dtype=float)
    ang = phase + 2 * np.pi * np.cumsum(w) / w.sum()
    r = np.asarray(radii, dtype=float)
    return np.column_stack([center[0] + r * np.cos(ang), center[1] + r * np.sin(ang)])


@st.composite
def star_polygons(draw, max_n: int = 24):
    """Random star-shaped polygons, mostly concave, with the kernel point they were built on.

    Gap weights in [0.6, 1] keep every angular gap below π for n ≥ 3, so the
    fan from the center is a triangulation and the polygon is simple.
    """
    n = draw(st.integers(3, max_n))
    weights = draw(st.lists(st.floats(0.6, 1.0), min_size=n, max_size=n))
    radii = draw(st.lists(st.floats(0.2, 2.0), min_size=n, max_size=n))
    phase = draw(st.floats(0, 2 * np.pi))
    center = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    return star(weights, radii, phase, center), center


def fan_mean(vertices, center, f) -> float:
    """Exact mean of a quadratic ``f(points (K, 2)) -> (K,)`` over a star polygon.

    Independent of Green's theorem: the fan of triangles from the kernel point,
    each integrated by the edge-midpoint rule, which is exact for degree 2.
    """
    v = np.asarray(vertices, dtype=float)
    c = np.asarray(center, dtype=float)
    p, q = v, np.roll(v, -1, axis=0)
    area = 0.5 * ((p[:, 0] - c[0]) * (q[:, 1] - c[1]) - (p[:, 1] - c[1]) * (q[:, 0] - c[0]))
    assert np.all(area > 0)
    mids = [(c + p) / 2, (p + q) / 2, (q + c) / 2]
    tri_mean = sum(f(m) for m in mids) / 3
    return float(np.sum(area * tri_mean) / np.sum(area))


def turn_sines(piece) -> np.ndarray:
    p = np.asarray(piece)
    e = np.roll(p, -1, axis=0) - p
    ep = np.roll(e, 1, axis=0)
    cross = ep[:, 0] * e[:, 1] - ep[:, 1] * e[:, 0]
    return cross / (np.linalg.norm(ep, axis=1) * np.linalg.norm(e, axis=1))


# --------------------------------------------------------------------------- area, moments


def test_polygon_area_sign_and_closing_vertex():
    assert g.polygon_area([(0, 0), (3, 0), (3, 2), (0, 2)]) == 6.0
    assert g.polygon_area([(0, 0), (0, 2), (3, 2), (3, 0)]) == -6.0
    assert g.polygon_area([(0, 0), (3, 0), (3, 2), (0, 2), (0, 0)]) == 6.0
    # far from the origin the shoelace terms are ~1e12 each: no cancellation
    assert g.polygon_area(np.array(L_SHAPE) + 1e6) == pytest.approx(3.0, rel=1e-12)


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
    # MATH.md: Eq. (3)/(5) holds for any shape. Move the body by p -> R p + t and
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


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("vertices", "message"),
    [
        (
            [(0, 0), (1, 1), (1, 0), (0, 1)],
            r"^vertices: self-intersecting \(edge 0-1 crosses edge 2-3\)$",
        ),
        ([(0, 0), (2, 0), (2, 2), (3, 1), (0, 1)], r"edge 1-2 crosses edge 3-4"),
        ([(0, 0), (4, 0), (4, 4), (2, 0), (0, 4)], r"edge 0-1 touches edge 2-3"),
        ([(0, 0), (2, 0), (1, 0), (1, 1)], r"edge 0-1 folds back onto edge 1-2"),
        (
            [(0, 0), (4, 0), (4, 4), (4, 0), (0, 4)],
            r"^vertices\[3\]: repeats vertex 1 \(4\.0, 0\.0\)$",
        ),
        ([(0, 0), (1, 0), (1, 1), (1, 0)], r"^vertices\[3\]: repeats vertex 1"),
        ([(0, 0), (1, 0), (1, 0), (2, 1)], r"^vertices\[2\]: repeats vertex 1"),
        ([(0, 0), (1, 1), (2, 2), (3, 3)], r"^vertices: zero area$"),
        ([(0, 0), (1, 0), (2, 1e-14)], r"^vertices: zero area$"),
        ([(0, 0), (1, 0)], r"at least 3 vertices, got 2"),
        ([(0, 0), (1, 0), (0, 0)], r"at least 3 vertices, got 2"),
        ([(0, 0), (1, 0), (1, 0), (0, 0), (1, 0)], r"at least 3 distinct vertices, got 2"),
        ([(0, 0), (1, np.nan), (0, 1)], r"^vertices\[1\]\[1\]: must be finite"),
        ([(0, 0), (1, np.inf), (0, 1)], r"^vertices\[1\]\[1\]: must be finite"),
        ([0, 1, 2], r"expected shape \(M, 2\), got \(3,\)"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], r"expected shape \(M, 2\), got \(3, 3\)"),
        ("abc", r"^vertices: expected numbers"),
    ],
)
def test_validate_polygon_rejects(vertices, message):
    with pytest.raises(ValueError, match=message):
        g.validate_polygon(vertices)


def test_validate_polygon_names_the_argument():
    with pytest.raises(ValueError, match=r"^body: self-intersecting"):
        g.validate_polygon([(0, 0), (1, 1), (1, 0), (0, 1)], name="body")
    with pytest.raises(ValueError, match=r"^body\[2\]: repeats vertex 0"):
        g.validate_polygon([(0, 0), (1, 0), (0, 0), (0, 1)], name="body")


def test_validate_polygon_windings():
    ccw = [(0, 0), (2, 0), (2, 1), (0, 1)]
    cw = [(0, 0), (0, 1), (2, 1), (2, 0)]
    np.testing.assert_array_equal(g.validate_polygon(ccw), ccw)
    out = g.validate_polygon([*cw, (0, 0)])  # closed and clockwise
    assert out.dtype == np.float64 and out.shape == (4, 2)
    assert g.polygon_area(out) > 0
    np.testing.assert_array_equal(out, ccw)  # reversed, vertex 0 kept first
    # collinear vertices are kept; a copy is returned
    arr = np.array([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)], dtype=float)
    res = g.validate_polygon(arr)
    assert len(res) == 5
    res[0] = 99
    assert arr[0, 0] == 0


def test_validate_polygon_thin_but_valid():
    # a 1000 × 1e-6 sliver has relative area 1e-9: valid
    v = g.validate_polygon([(0, 0), (1000, 0), (1000, 1e-6), (0, 1e-6)])
    assert g.polygon_area(v) == pytest.approx(1e-3)


def test_validate_polygon_large():
    rng = np.random.default_rng(3)
    n = LIMITS["vertices"]
    v = star(rng.uniform(0.6, 1, n), rng.uniform(0.5, 1.5, n))
    t0 = time.perf_counter()
    out = g.validate_polygon(v[::-1])
    assert time.perf_counter() - t0 < 2.0  # ~0.15 s here
    assert g.polygon_area(out) > 0
    # one vertex pulled across the polygon makes it self-intersecting
    bad = v.copy()
    bad[n // 2] = -3.5 * bad[n // 2]  # beyond the far side (radii <= 1.5)
    with pytest.raises(ValueError, match=r"^vertices: self-intersecting \(edge \d+-\d+"):
        g.validate_polygon(bad)


# --------------------------------------------------------------------------- convexity


def test_is_convex():
    sq = [(0, 0), (1, 0), (1, 1), (0, 1)]
    assert g.is_convex(sq) and g.is_convex(sq[::-1]) and g.is_convex([*sq, (0, 0)])
    assert g.is_convex([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)])  # collinear vertex
    assert g.is_convex(g.ellipse_vertices(5.0, 0.01, LIMITS["segments"]))
    assert not g.is_convex(L_SHAPE)
    assert not g.is_convex([(0, 0), (1, 1), (1, 0), (0, 1)])  # bow-tie
    pentagram = [(math.cos(t), math.sin(t)) for t in np.arange(5) * 4 * math.pi / 5]
    assert not g.is_convex(pentagram)  # every turn is left, but it winds twice
    assert not g.is_convex([(0, 0), (1, 0), (2, 0)])
    assert not g.is_convex([(0, 0), (2, 0), (1, 0), (1, 1)])  # folds back
    assert not g.is_convex([(0, 0), (1, 0), (1, 0), (1, 1)])  # zero-length edge
    assert not g.is_convex([(0, 0), (1, 0)])
    with pytest.raises(ValueError, match="finite"):
        g.is_convex([(0, 0), (1, np.nan), (0, 1)])


# --------------------------------------------------------------------------- convex pieces


def check_pieces(vertices, pieces):
    """Pieces are strictly convex, CCW, tile the polygon exactly and do not overlap."""
    poly = shapely.Polygon(g.validate_polygon(vertices))
    total = 0.0
    for p in pieces:
        assert p.dtype == np.float64 and p.ndim == 2 and p.shape[1] == 2 and len(p) >= 3
        assert g.is_convex(p)
        assert np.all(turn_sines(p) > 1e-12)  # strictly: no collinear vertex for pymunk
        assert len(np.unique(p, axis=0)) == len(p)
        a = g.polygon_area(p)
        assert a > 0  # counter-clockwise
        total += a
    assert total == pytest.approx(poly.area, rel=1e-12)
    shapes = [shapely.Polygon(p) for p in pieces]
    assert shapely.union_all(shapes).symmetric_difference(poly).area <= 1e-12 * poly.area
    if len(shapes) <= 40:
        for i in range(len(shapes)):
            for j in range(i + 1, len(shapes)):
                assert shapes[i].intersection(shapes[j]).area <= 1e-12 * poly.area


def test_convex_pieces_l_shape():
    pieces = g.convex_pieces(L_SHAPE)
    assert len(pieces) == 2
    check_pieces(L_SHAPE, pieces)
    assert sorted(g.polygon_area(p) for p in pieces) in ([1.0, 2.0], [1.5, 1.5])


def test_convex_pieces_l_shape_with_collinear_vertices():
    # midpoints on three edges; pieces must not keep them where they are straight
    v = [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2), (0, 1)]
    pieces = g.convex_pieces(v[::-1])
    assert len(pieces) == 2
    check_pieces(v, pieces)


def test_hertel_mehlhorn_prefers_strict_merges():
    # A fan triangulation of the L from its reflex vertex 3, with the diagonal
    # 3-0 first: merging it first would leave 3 straight in (3, 5, 0, 1) and
    # block both other merges (3 pieces). Strict merges first give 2.
    v = np.array(L_SHAPE, dtype=float)
    tris = np.array([(3, 0, 1), (3, 5, 0), (3, 4, 5), (3, 1, 2)])
    faces = g._hertel_mehlhorn(v, tris)
    assert len(faces) == 2
    assert sorted(len(f) for f in faces) == [4, 4]


def test_convex_pieces_convex_input_is_one_piece():
    v = g.ellipse_vertices(2.0, 1.0, 50, center=(3, 3), angle=1.0)
    (piece,) = g.convex_pieces(v)
    np.testing.assert_array_equal(piece, v)
    (piece,) = g.convex_pieces(v[::-1])
    np.testing.assert_array_equal(piece, g.validate_polygon(v[::-1]))
    # a straight-on vertex is dropped: pymunk wants strictly convex input
    (piece,) = g.convex_pieces([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)])
    np.testing.assert_array_equal(piece, [(0, 0), (2, 0), (2, 1), (0, 1)])


def test_convex_pieces_validates():
    with pytest.raises(ValueError, match="self-intersecting"):
        g.convex_pieces([(0, 0), (1, 1), (1, 0), (0, 1)])


@SETTINGS
@given(star_polygons(max_n=30))
def test_convex_pieces_random_star_polygons(poly):
    v, _ = poly
    pieces = g.convex_pieces(v)
    check_pieces(v, pieces)
    reflex = int(np.sum(turn_sines(g.validate_polygon(v)) < 0))
    assert len(pieces) <= 2 * reflex + 1  # the Hertel–Mehlhorn bound
    if reflex == 0:
        assert len(pieces) == 1


def test_convex_pieces_comb_with_collinear_runs():
    # a comb of 20 teeth [i, i + 1/2] × [0.2, 1] on a base [0, 20] × [0, 0.2], with
    # extra vertices on the base edge; tips and gap floors line up
    top = []
    for i in range(19, -1, -1):
        top += [(i + 1.0, 0.2), (i + 0.5, 0.2), (i + 0.5, 1.0), (float(i), 1.0)]
    v = [(0.0, 0.0), (5.0, 0.0), (10.0, 0.0), (20.0, 0.0), *top]
    pieces = g.convex_pieces(v)
    check_pieces(v, pieces)
    # 40 reflex vertices (two at each gap floor, including the last one); the
    # 20 teeth need a piece each, plus the base
    assert 21 <= len(pieces) <= 2 * 40 + 1


def test_convex_pieces_large():
    rng = np.random.default_rng(7)
    n = LIMITS["vertices"]
    v = star(rng.uniform(0.6, 1, n), rng.uniform(0.5, 1.5, n))
    t0 = time.perf_counter()
    pieces = g.convex_pieces(v)
    assert time.perf_counter() - t0 < 3.0  # ~0.35 s here
    assert sum(g.polygon_area(p) for p in pieces) == pytest.approx(g.polygon_area(v), rel=1e-12)
    assert all(np.all(turn_sines(p) > 0) for p in pieces)


# --------------------------------------------------------------------------- shapes


def test_box_vertices():
    v = g.box_vertices(4.0, 2.0, center=(1.0, -1.0), angle=math.pi / 2)
    np.testing.assert_allclose(v, [(2, -3), (2, 1), (0, 1), (0, -3)], atol=1e-14)
    assert g.polygon_area(v) == pytest.approx(8.0)
    with pytest.raises(ValueError, match=r"^w: must be a finite number > 0"):
        g.box_vertices(0.0, 1.0)
    with pytest.raises(ValueError, match=r"^h:"):
        g.box_vertices(1.0, np.nan)
    with pytest.raises(ValueError, match=r"^center:"):
        g.box_vertices(1.0, 1.0, center=(1, 2, 3))
    with pytest.raises(ValueError, match=r"^angle:"):
        g.box_vertices(1.0, 1.0, angle=np.inf)


@pytest.mark.parametrize("n", [3, 4, 7, 64, LIMITS["segments"]])
def test_ellipse_vertices_area_preserving(n):
    a, b = 2.5, 0.7
    v = g.ellipse_vertices(a, b, n, center=(1, 2), angle=0.3)
    assert v.shape == (n, 2)
    assert g.polygon_area(v) == pytest.approx(math.pi * a * b, rel=1e-12)  # > 0: CCW
    # vertex 0 on the +a axis, at the scaled radius sqrt((2π/n)/sin(2π/n))·a
    k = math.sqrt((2 * math.pi / n) / math.sin(2 * math.pi / n))
    np.testing.assert_allclose(v[0], [1 + k * a * math.cos(0.3), 2 + k * a * math.sin(0.3)])
    if n >= 4:  # an affine image of a regular n-gon: e is exactly b/a
        assert g.inertia_ellipse(v).e == pytest.approx(b / a, rel=1e-12)


def test_ellipse_vertices_rejects():
    with pytest.raises(ValueError, match=r"^segments: must be in \[3, 4096\], got 2"):
        g.ellipse_vertices(1, 1, 2)
    with pytest.raises(ValueError, match=r"^segments:"):
        g.ellipse_vertices(1, 1, LIMITS["segments"] + 1)
    with pytest.raises(ValueError, match=r"^segments: must be an integer"):
        g.ellipse_vertices(1, 1, 8.0)
    with pytest.raises(ValueError, match=r"^b:"):
        g.ellipse_vertices(1, -1)


def test_outline_box_ellipse_polygon_circle():
    np.testing.assert_allclose(
        g.outline(Box((2.0, 1.0), center=(1.0, 1.0), angle=0.5)),
        g.box_vertices(2.0, 1.0, (1.0, 1.0), 0.5),
    )
    ell = g.outline(Ellipse(3.0, 1.0, segments=10, center=(0, 1), angle=0.2))
    assert ell.shape == (10, 2)  # the ellipse's own segments, not outline's
    assert g.polygon_area(ell) == pytest.approx(3 * math.pi)
    poly = g.outline(PolygonShape(((0, 0), (0, 1), (1, 1), (1, 0))))  # clockwise
    np.testing.assert_array_equal(poly, [(0, 0), (1, 0), (1, 1), (0, 1)])
    with pytest.raises(ValueError, match=r"^PolygonShape\.vertices: self-intersecting"):
        g.outline(PolygonShape(((0, 0), (1, 1), (1, 0), (0, 1))))
    circ = g.outline(Circle((2.0, 3.0), 0.5), segments=12)
    assert circ.shape == (12, 2)
    assert g.polygon_area(circ) == pytest.approx(math.pi * 0.25, rel=1e-12)
    assert g.inertia_ellipse(circ).centroid == pytest.approx((2.0, 3.0))
    with pytest.raises(ValueError, match=r"^Circle\.radius"):
        g.outline(Circle((0, 0), 0.0))


def test_outline_segment_capsule():
    # A capsule of length L and radius r: area π r² + 2 r L (half-discs + rectangle).
    # The caps are halves of the area-preserving 2m-gon, so the half-width is r·k.
    r, L, n = 0.5, 3.0, 64
    a, b = np.array([1.0, 1.0]), np.array([1.0 + L * math.cos(0.4), 1.0 + L * math.sin(0.4)])
    cap = g.outline(Segment(tuple(a), tuple(b), r), segments=n)
    k = math.sqrt((2 * math.pi / n) / math.sin(2 * math.pi / n))
    assert cap.shape == (n + 2, 2)
    assert g.polygon_area(cap) == pytest.approx(math.pi * r**2 + 2 * r * k * L, rel=1e-12)
    assert g.is_convex(cap) and np.all(turn_sines(cap) > 0)
    assert g.radius_max(cap, a) == pytest.approx(L + r * k)
    assert g.inertia_ellipse(cap).angle == pytest.approx(0.4, abs=1e-12)
    assert g.inertia_ellipse(cap).centroid == pytest.approx(tuple((a + b) / 2))
    # a point-like segment is a disc
    dot = g.outline(Segment((1.0, 2.0), (1.0, 2.0), 1.0), segments=16)
    assert g.polygon_area(dot) == pytest.approx(math.pi)
    with pytest.raises(ValueError, match=r"^Segment\.radius: .*no area"):
        g.outline(Segment((0, 0), (1, 0), 0.0))
    with pytest.raises(TypeError, match=r"^shape:"):
        g.outline("box")


def test_radius_max():
    assert g.radius_max([(3, 4), (1, 0)]) == 5.0
    assert g.radius_max([(3, 4), (1, 0)], center=(1, 0)) == pytest.approx(math.hypot(2, 4))
    assert g.radius_max(g.box_vertices(2, 2)) == pytest.approx(math.sqrt(2))
    with pytest.raises(ValueError, match=r"^center"):
        g.radius_max([(0, 0)], center=(np.nan, 0))

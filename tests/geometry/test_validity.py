"""Tests of shapemotion.geometry.validity: signed area and simple-polygon checks."""

from __future__ import annotations

import time

import numpy as np
import pytest

from geometry.polygons import L_SHAPE, star
from shapemotion import geometry as g
from shapemotion.model import LIMITS


def test_polygon_area_sign_and_closing_vertex():
    assert g.polygon_area([(0, 0), (3, 0), (3, 2), (0, 2)]) == 6.0
    assert g.polygon_area([(0, 0), (0, 2), (3, 2), (3, 0)]) == -6.0
    assert g.polygon_area([(0, 0), (3, 0), (3, 2), (0, 2), (0, 0)]) == 6.0
    # far from the origin the shoelace terms are ~1e12 each: no cancellation
    assert g.polygon_area(np.array(L_SHAPE) + 1e6) == pytest.approx(3.0, rel=1e-12)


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

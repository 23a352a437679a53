"""Tests of shapemotion.geometry.shapes: outlines of the model shapes and the dispatch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.polygons import turn_sines
from shapemotion import geometry as g
from shapemotion.model import LIMITS, Box, Circle, Ellipse, PolygonShape, Segment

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

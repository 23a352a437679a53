"""Tests of shapemotion.geometry.shapes: outlines of the model shapes and the dispatch."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from geometry.polygons import L_SHAPE, turn_sines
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


# --------------------------------------------------------------------------- the dispatch

SHAPES = {
    "box": Box((2.0, 1.0), (1.0, 2.0), 0.3),
    "polygon": PolygonShape(tuple(L_SHAPE)),
    "ellipse": Ellipse(2.0, 1.0, 32, (0.5, 0.0), 0.2),
    "circle": Circle((3.0, 4.0), 0.5),
    "segment": Segment((0.0, 0.0), (4.0, 0.0), 0.25),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_type_name_is_the_scenario_file_name(name):
    # Issue 13, item 6: `check` printed "polygonshape"; the file calls it "polygon".
    assert g.type_name(SHAPES[name]) == name


def test_type_name_refuses_what_is_not_a_shape():
    with pytest.raises(TypeError, match="expected Box, PolygonShape"):
        g.type_name((0.0, 0.0))


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_bounds_contain_the_outline(name):
    shape = SHAPES[name]
    x0, y0, x1, y1, px, py = g.shape_bounds(shape)
    v = g.outline(shape)  # 64 segments for the round shapes
    eps = 1e-12 * max(map(abs, (x0, y0, x1, y1)))  # cos/sin rounding of a turned box
    assert (v[:, 0] >= x0 - eps).all() and (v[:, 0] <= x1 + eps).all()
    assert (v[:, 1] >= y0 - eps).all() and (v[:, 1] <= y1 + eps).all()
    assert x0 <= px <= x1 and y0 <= py <= y1


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_convex_parts_tile_the_outline(name):
    # Independent second method: shapely's area of the outline polygon.
    shape = SHAPES[name]
    parts = g.convex_parts(shape)
    assert all(g.is_convex(p) for p in parts)
    assert sum(g.polygon_area(p) for p in parts) == pytest.approx(
        shapely.Polygon(g.outline(shape)).area, rel=1e-12
    )
    assert g.piece_count(shape) == (1 if name in ("circle", "segment") else len(parts))


def test_pymunk_shapes_match_the_kind():
    import pymunk

    body = pymunk.Body(body_type=pymunk.Body.STATIC)
    (c,) = g.pymunk_shapes(SHAPES["circle"], body)
    assert isinstance(c, pymunk.Circle) and c.radius == 0.5 and tuple(c.offset) == (3.0, 4.0)
    (s,) = g.pymunk_shapes(SHAPES["segment"], body)
    assert isinstance(s, pymunk.Segment) and s.radius == 0.25
    polys = g.pymunk_shapes(SHAPES["polygon"], body)
    assert len(polys) == 2 and all(isinstance(p, pymunk.Poly) for p in polys)
    # the L's area (3) is kept: Poly would have taken the hull (3.5) of the whole L
    assert sum(p.area for p in polys) == pytest.approx(3.0)


def test_shapely_geometry_areas():
    # Box 2 x 1 = 2; a circle of radius 0.5 with area-preserving vertices = π/4;
    # a capsule of length 4 and radius 0.25: 4·0.5 + π·0.25², but its sides sit at the
    # caps' scaled radius r·(1 + ~2e-7) for 4096 vertices, so within 1e-6 relative;
    # a radius-0 segment has no area.
    assert g.shapely_geometry(SHAPES["box"]).area == pytest.approx(2.0, rel=1e-12)
    assert g.shapely_geometry(SHAPES["circle"]).area == pytest.approx(math.pi / 4, rel=1e-9)
    assert g.shapely_geometry(SHAPES["segment"]).area == pytest.approx(
        2.0 + math.pi * 0.0625, rel=1e-6
    )
    line = g.shapely_geometry(Segment((0.0, 0.0), (3.0, 4.0)))
    assert line.geom_type == "LineString" and line.length == pytest.approx(5.0)
    assert g.shapely_geometry(Segment((1.0, 1.0), (1.0, 1.0), 0.0)).geom_type == "Point"


def test_a_polygon_is_validated_once_and_its_outline_is_read_only(monkeypatch):
    from shapemotion.geometry import shapes

    calls = []
    real = shapes.validate_polygon
    monkeypatch.setattr(shapes, "validate_polygon", lambda v, n: calls.append(n) or real(v, n))
    shape = PolygonShape(((0.0, 0.0), (5.0, 0.0), (5.0, 1.0), (1.0, 1.0), (1.0, 7.0), (0.0, 7.0)))
    first = g.outline(shape)
    for _ in range(3):
        assert g.outline(shape) is first
        g.convex_parts(shape)
        g.shapely_geometry(shape)
    assert len(calls) == 1
    with pytest.raises(ValueError, match="read-only"):
        first[0, 0] = 1.0


def test_body_frame_is_computed_once_per_body():
    body = Box((4.0, 0.4), (1.0, 0.0), 0.5)
    bf = g.body_frame(body)
    assert g.body_frame(Box((4.0, 0.4), (1.0, 0.0), 0.5)) is bf  # an equal shape: same entry
    # principal frame of a 4 x 0.4 box: e = 0.1, centroid at its center, angle 0.5
    assert bf.ellipse.e == pytest.approx(0.1, rel=1e-12)
    assert bf.ellipse.centroid == pytest.approx((1.0, 0.0), abs=1e-12)
    assert bf.ellipse.angle == pytest.approx(0.5, abs=1e-12)
    assert bf.r_max == pytest.approx(math.hypot(2.0, 0.2), rel=1e-12)
    assert sum(g.polygon_area(p) for p in bf.pieces) == pytest.approx(1.6, rel=1e-12)


def test_an_unhashable_shape_is_computed_without_the_cache():
    shape = PolygonShape([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])  # lists: not hashable
    assert g.outline(shape).tolist() == [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]


def test_geometry_imports_no_pymunk():
    import subprocess
    import sys

    code = "import sys, shapemotion.geometry; print('pymunk' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"

"""Polygons with holes and map cell blocks: exact covers, convex pieces, holes kept."""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath

from shapemotion import geometry
from shapemotion.errors import InputError
from shapemotion.geometry.cells import cell_blocks
from shapemotion.geometry.holes import holed_pieces, keyhole_ring
from shapemotion.model import CellBlock, PolygonWithHoles

# --------------------------------------------------------------------------- random polygons


def _star(center, radii, angles):
    """A star-shaped polygon about ``center``: simple for distinct sorted angles, radii > 0."""
    cx, cy = center
    pairs = zip(radii, angles, strict=True)
    return [(cx + r * math.cos(a), cy + r * math.sin(a)) for r, a in pairs]


@st.composite
def holed(draw):
    # n >= 8 vertices, each within a quarter step of its even angle, radii in [5, 10]:
    # two neighbours are at most 1.5 steps apart, so the shell holds the disc of radius
    # 5 cos(1.5 π / 8) = 4.16 about the origin
    n = draw(st.integers(8, 16))
    step = 2 * math.pi / n
    angles = [step * (k + draw(st.floats(-0.25, 0.25))) for k in range(n)]
    shell = _star((0, 0), draw(st.lists(st.floats(5, 10), min_size=n, max_size=n)), angles)
    # holes at up to four of the points (±2, ±2), radius under 0.9: inside (the shell's
    # radius is at least 5) and apart from each other
    spots = draw(st.lists(st.sampled_from([(2, 2), (-2, 2), (-2, -2), (2, -2)]), unique=True))
    holes = []
    for c in spots:
        m = draw(st.integers(3, 8))
        a = [2 * math.pi * k / m + draw(st.floats(0, 0.5)) for k in range(m)]
        holes.append(_star(c, draw(st.lists(st.floats(0.2, 0.9), min_size=m, max_size=m)), a))
    if draw(st.booleans()):
        holes = [h[::-1] for h in holes]  # either winding
    return shell, holes


@settings(max_examples=150, deadline=None)
@given(holed())
def test_convex_pieces_of_a_polygon_with_holes_cover_it_exactly(poly):
    shell, holes = poly
    exact = shapely.Polygon(shell, holes)
    pieces = holed_pieces(shell, holes)
    shapes = [shapely.Polygon(p) for p in pieces]
    union = shapely.union_all(shapes)
    scale = exact.area
    assert sum(s.area for s in shapes) == pytest.approx(scale, rel=1e-12)  # no overlaps
    assert shapely.symmetric_difference(union, exact).area <= 1e-12 * scale  # no gaps
    for p in pieces:
        assert geometry.is_convex(p)
        assert geometry.polygon_area(p) > 0  # counter-clockwise, as pymunk.Poly needs
        assert len(pymunk.Poly(None, [tuple(q) for q in p.tolist()]).get_vertices()) == len(p)
    # no piece covers a point of a hole
    for h in holes:
        inside = shapely.Polygon(h).representative_point()
        assert not any(s.contains(inside) for s in shapes)


@settings(max_examples=60, deadline=None)
@given(holed())
def test_the_keyhole_ring_fills_the_polygon_and_leaves_the_holes(poly):
    shell, holes = poly
    ring = keyhole_ring(shell, holes)
    exact = shapely.Polygon(shell, holes)
    # the bridges run both ways and add no area
    assert geometry.polygon_area(ring) == pytest.approx(exact.area, rel=1e-12)
    path = MplPath(ring)
    for h in holes:
        c = shapely.Polygon(h).representative_point()
        assert not path.contains_point((c.x, c.y))
    inner = exact.representative_point()
    assert path.contains_point((inner.x, inner.y))


def test_a_square_with_a_square_hole_by_hand():
    sq = PolygonWithHoles(((0, 0), (3, 0), (3, 3), (0, 3)), (((1, 1), (2, 1), (2, 2), (1, 2)),))
    assert geometry.shapely_geometry(sq).area == 8.0
    assert geometry.piece_count(sq) == 4  # four trapezoids: no fewer convex pieces exist
    assert geometry.piece_bound(sq) >= geometry.piece_count(sq)
    assert geometry.shape_bounds(sq)[:4] == (0.0, 0.0, 3.0, 3.0)
    # a pymunk point query in the hole finds nothing, one in the frame finds a piece
    space = pymunk.Space()
    space.add(*geometry.pymunk_shapes(sq, space.static_body))
    assert space.point_query_nearest((1.5, 1.5), 0, pymunk.ShapeFilter()) is None
    assert space.point_query_nearest((0.5, 1.5), 0, pymunk.ShapeFilter()) is not None


@pytest.mark.parametrize(
    ("shell", "holes", "reason"),
    [
        ([(0, 0), (3, 3), (3, 0), (0, 2)], [], "Self-intersection"),
        ([(0, 0), (4, 0), (4, 4), (0, 4)], [[(5, 5), (6, 5), (6, 6)]], "Hole lies outside shell"),
        ([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (2, 1), (3, 1)]], "zero area"),
    ],
)
def test_invalid_polygons_with_holes_are_refused_with_the_reason(shell, holes, reason):
    with pytest.raises(InputError, match=reason):
        holed_pieces(shell, holes)


# --------------------------------------------------------------------------- cell blocks


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 12), st.integers(1, 12), st.data())
def test_cell_blocks_cover_exactly_the_true_cells_once(h, w, data):
    bits = data.draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    mask = np.array(bits, dtype=bool).reshape(h, w)
    count = np.zeros((h, w), dtype=int)
    for i0, j0, i1, j1 in cell_blocks(mask).tolist():
        assert 0 <= i0 < i1 <= w and 0 <= j0 < j1 <= h
        count[j0:j1, i0:i1] += 1
    assert np.array_equal(count, mask.astype(int))


def test_a_wall_and_a_room_border_are_few_blocks():
    mask = np.zeros((100, 200), dtype=bool)
    mask[0, :] = mask[-1, :] = mask[:, 0] = mask[:, -1] = True
    mask[:, 100] = True
    mask[40:60, 100] = False  # a door
    mask[70:80, 150:170] = True  # a crate
    assert len(cell_blocks(mask)) == 2 + 2 + 2 + 1  # bottom, top, sides, wall halves, crate


def test_cell_corners_by_hand():
    # yaw 90 degrees: (i, j) · res -> (-j, i) · res from the origin
    b = CellBlock((2, 1, 3, 2), origin=(1.0, 2.0), yaw=math.pi / 2, resolution=0.5)
    c = geometry.cell_corners(b)
    assert c[0] == pytest.approx((1.0 - 0.5, 2.0 + 1.0), abs=1e-15)
    assert c[2] == pytest.approx((1.0 - 1.0, 2.0 + 1.5), abs=1e-15)
    assert geometry.polygon_area(c) == pytest.approx(0.25, rel=1e-14)
    assert geometry.convex_parts(b)[0].tolist() == c.tolist()
    with pytest.raises(InputError, match="i0 < i1"):
        geometry.cell_corners(CellBlock((2, 1, 2, 2)))

"""Tests of shapemotion.geometry.convex: convexity and the convex pieces for pymunk."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import shapely
from hypothesis import given

from geometry.polygons import L_SHAPE, SETTINGS, star, star_polygons, turn_sines
from shapemotion import geometry as g
from shapemotion.geometry import convex
from shapemotion.model import LIMITS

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
    faces = convex._hertel_mehlhorn(v, tris)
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

"""Tests of shapemotion.measure.overlap against areas worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from measure.cases import linear, rect
from shapemotion.measure import (
    ROUND_SEGMENTS,
    obstacle_geometry,
    swept_overlap_area,
    swept_region,
)
from shapemotion.model import Box, Circle, Ellipse, PolygonShape, Segment

# --------------------------------------------------------------------------- obstacles


def test_swept_overlap_area_of_a_translated_square():
    # Unit square from x = 0 to x = 4: the strip [−0.5, 4.5] × [−0.5, 0.5].
    region = swept_region(rect(1, 1), linear([0, 0, 0], [4, 0, 0]))
    obstacles = [
        obstacle_geometry(Box((1.0, 1.0), center=(2.0, 0.8))),  # [1.5,2.5]×[0.3,1.3]: 1 × 0.2
        obstacle_geometry(Box((1.0, 1.0), center=(2.0, 0.8))),  # the same again: counted once
        obstacle_geometry(Circle((3.5, 0.5), 0.5)),  # lower half disc: π/8
        obstacle_geometry(Segment((0.0, -1.0), (0.0, 1.0), 0.25)),  # |x| <= .25, |y| <= .5: 0.5
        obstacle_geometry(Segment((0.0, -1.0), (1.0, 1.0))),  # a line: no area
        obstacle_geometry(Box((1.0, 1.0), center=(10.0, 0.0))),  # far away
    ]
    expected = 0.2 + math.pi / 8 + 0.5
    assert swept_overlap_area(region, obstacles) == pytest.approx(expected, rel=1e-6)
    assert swept_overlap_area(region.geometry, obstacles) == pytest.approx(expected, rel=1e-6)
    assert swept_overlap_area(region, []) == 0.0
    # model shapes are accepted too
    assert swept_overlap_area(region, [Box((1.0, 1.0), center=(2.0, 0.8))]) == pytest.approx(0.2)


def test_obstacle_geometry_accuracy():
    c = obstacle_geometry(Circle((1.0, -2.0), 0.7))
    assert c.area == pytest.approx(math.pi * 0.49, rel=1e-12)  # area-preserving polygon
    assert shapely.get_num_coordinates(c) == ROUND_SEGMENTS + 1
    # vertices just outside the circle, edge midpoints just inside: within 2.1e-7·r
    v = np.asarray(c.exterior.coords) - (1.0, -2.0)
    mid = 0.5 * (v[1:] + v[:-1])
    for p in (v, mid):
        assert np.max(np.abs(np.hypot(p[:, 0], p[:, 1]) - 0.7)) <= 2.1e-7 * 0.7

    cap = obstacle_geometry(Segment((0.0, 0.0), (3.0, 4.0), 0.5))  # 2rL + πr²
    assert cap.area == pytest.approx(2 * 0.5 * 5 + math.pi * 0.25, rel=1e-6)
    dot = obstacle_geometry(Segment((1.0, 1.0), (1.0, 1.0), 0.5))
    assert dot.area == pytest.approx(math.pi * 0.25, rel=1e-12)

    box = obstacle_geometry(Box((2.0, 1.0), center=(1.0, 1.0), angle=math.pi / 2))
    assert box.area == pytest.approx(2.0)
    assert box.bounds == pytest.approx((0.5, 0.0, 1.5, 2.0))

    poly = obstacle_geometry(PolygonShape(((0, 0), (0, 2), (1, 2), (1, 1), (2, 1), (2, 0))))
    assert poly.area == pytest.approx(3.0) and poly.exterior.is_ccw

    ell = obstacle_geometry(Ellipse(2.0, 1.0, segments=32))
    assert shapely.get_num_coordinates(ell) == 33
    assert ell.area == pytest.approx(2 * math.pi)

    line = obstacle_geometry(Segment((0.0, 0.0), (1.0, 0.0)))
    assert line.geom_type == "LineString" and line.area == 0.0
    assert obstacle_geometry(Segment((1.0, 1.0), (1.0, 1.0))).geom_type == "Point"


def test_bad_obstacles_name_the_argument():
    with pytest.raises(ValueError, match="shape"):
        obstacle_geometry("a box")
    with pytest.raises(ValueError, match=r"Segment\.radius"):
        obstacle_geometry(Segment((0.0, 0.0), (1.0, 0.0), -1.0))
    with pytest.raises(ValueError, match=r"Circle\.radius"):
        obstacle_geometry(Circle((0.0, 0.0), 0.0))
    region = swept_region(rect(1, 1), [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    with pytest.raises(ValueError, match="region"):
        swept_overlap_area(42, [])
    with pytest.raises(ValueError, match=r"obstacle_geoms\[1\]"):
        swept_overlap_area(region, [shapely.box(0, 0, 1, 1), 7])
    with pytest.raises(ValueError, match="obstacle_geoms"):
        swept_overlap_area(region, shapely.box(0, 0, 1, 1))

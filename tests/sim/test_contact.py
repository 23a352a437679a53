"""Contact geometry (sim.contact): point on the other, mover_point on the mover, exact depth.

Hand-worked cases through playback, then random overlaps of convex polygons
checked against shapely: the points on the boundaries, and the depth against
the Minkowski difference built by shapely's convex hull (an independent method).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import shapely.affinity
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.geometry import box_vertices
from shapemotion.sim.contact import convex_contact
from sim.helpers import TOL, obstacle, straight

UNIT = box_vertices(1.0, 1.0)  # the unit square, centred: r_max = sqrt(2)/2
R_UNIT = math.sqrt(0.5)


def _unit(name, p0, p1, samples=11):
    return pb.Track(name, (UNIT,), R_UNIT, straight(p0, p1), samples, TOL)


def _capsule_gap(p, a, b, r):
    """Distance from p to the boundary of the capsule (a, b, r)."""
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    d = b - a
    t = 0.0 if not d.any() else float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
    return abs(float(np.hypot(*(p - a - t * d))) - r)


def test_box_into_wall():
    # The unit square slides from x = -3 to x = 0.3 into the wall [0.5, 0.6] × [-2, 2]
    # and stops there: deepest at s = 1, where its right edge x = 0.8 is 0.3 past the
    # wall's left face (out the other way: 0.6 − (−0.2) = 0.8; up or down: 2.5). So
    # depth 0.3 along +x, point on the face x = 0.5, mover_point on the edge x = 0.8,
    # both at y = 0, the middle of the stretch |y| <= 0.5 where the two faces meet.
    t = _unit("box", (-3, 0, 0), (0.3, 0, 0))
    wall = obstacle("wall", model.Box((0.1, 4.0), center=(0.55, 0.0)))
    (c,) = pb.play([t], [wall]).movers[0].contacts
    assert c.s_max_depth == pytest.approx(1.0, abs=1e-6)
    x = -3 + 3.3 * c.s_max_depth
    assert c.max_depth == pytest.approx(x, abs=1e-12)
    assert c.normal == (1.0, 0.0)
    assert c.point == pytest.approx((0.5, 0.0), abs=1e-12)
    assert c.mover_point == pytest.approx((x + 0.5, 0.0), abs=1e-12)


def test_box_onto_circle():
    # The unit square, still at the origin, under a circle of radius 0.5 at (0, 0.9):
    # the circle's bottom (0.4) is 0.1 below the square's top (0.5); the nearest way
    # out is straight down. point = centre − r·(0, 1) = (0, 0.4), mover_point (0, 0.5).
    t = _unit("box", (0, 0, 0), (0, 0, 0), samples=2)
    m = pb.play([t], [obstacle("post", model.Circle((0.0, 0.9), 0.5))]).movers[0]
    (c,) = m.contacts
    assert c.max_depth == pytest.approx(0.1, abs=1e-12)
    assert c.normal == pytest.approx((0.0, 1.0), abs=1e-12)
    assert c.point == pytest.approx((0.0, 0.4), abs=1e-12)
    assert c.mover_point == pytest.approx((0.0, 0.5), abs=1e-12)
    assert m.clearance.min == -c.max_depth  # the clearance there is the exact depth


def test_corner_into_thin_segment():
    # The unit square turned 45° (a diamond, corners sqrt(1/2) from its centre) at
    # (0, 0.6): its bottom corner (0, 0.6 − sqrt(1/2)) is 0.1071 below the segment
    # y = 0, x in [-2, 2] (radius 0). Out upwards costs 0.1071, downwards 1.3071, and
    # sideways more than 2: depth sqrt(1/2) − 0.6, normal (0, −1) (from the mover down
    # into the segment), point (0, 0) on the segment, mover_point the corner.
    t = _unit("diamond", (0, 0.6, math.pi / 4), (0, 0.6, math.pi / 4), samples=2)
    seg = obstacle("seg", model.Segment((-2.0, 0.0), (2.0, 0.0), 0.0))
    (c,) = pb.play([t], [seg]).movers[0].contacts
    depth = math.sqrt(0.5) - 0.6
    assert c.max_depth == pytest.approx(depth, abs=1e-12)
    assert c.normal == pytest.approx((0.0, -1.0), abs=1e-12)
    assert c.point == pytest.approx((0.0, 0.0), abs=1e-12)
    assert c.mover_point == pytest.approx((0.0, -depth), abs=1e-12)


def test_movers_see_each_other_with_points_swapped():
    # A along x, B along y, centred on each other at s = 0.5 (see test_detect): each
    # reports the other's boundary as point and its own as mover_point.
    A = pb.Track("A", (UNIT,), R_UNIT, straight((-3, 0, 0), (3, 0, 0)), 4, TOL)
    B = pb.Track("B", (UNIT,), R_UNIT, straight((0, -3, 0), (0, 3, 0)), 4, TOL)
    ma, mb = pb.play([A, B]).movers
    (ca,), (cb,) = ma.contacts, mb.contacts
    assert ca.point == cb.mover_point and ca.mover_point == cb.point
    assert ca.normal == (-cb.normal[0] + 0.0, -cb.normal[1] + 0.0)
    assert math.dist(ca.point, ca.mover_point) == pytest.approx(ca.max_depth, abs=1e-12)


def test_thin_wall_scenario_point_is_on_the_wall(tmp_path):
    # issue 12: the report gave point (6.22447, 0.562421) for a wall spanning
    # x in [5.945, 5.955]; the point must be on the wall's boundary.
    from shapemotion import pipeline, scenario

    sc = scenario.load_scenario("scenarios/thin-wall.toml")
    (wall,) = sc.obstacles
    (c,) = pipeline.run_scenario(sc, measures=False).movers[0].collision.contacts
    box = shapely.box(5.945, 0.5 - 3.0, 5.955, 0.5 + 3.0)
    assert wall.shape == model.Box((0.01, 6.0), center=(5.95, 0.5))
    assert box.exterior.distance(shapely.Point(c.point)) < 1e-9
    assert math.dist(c.point, c.mover_point) == pytest.approx(c.max_depth, abs=1e-12)


# --------------------------------------------------------------------------- random


def _convex(rng_points):
    """A convex polygon (hull of the points) as vertices, or None when degenerate."""
    hull = shapely.MultiPoint(rng_points).convex_hull
    if hull.geom_type != "Polygon" or hull.area < 1e-3:
        return None
    return np.asarray(hull.exterior.coords)[:-1]


def _moved(poly, normal, length):
    """The polygon translated by −length·normal."""
    return shapely.affinity.translate(poly, -length * normal[0], -length * normal[1])


def _minkowski_depth(P, Q):
    """Penetration depth by a second method: the distance from the origin to the
    boundary of the Minkowski difference P − Q, the hull of all vertex differences."""
    diff = (P[:, None, :] - Q[None, :, :]).reshape(-1, 2)
    return shapely.MultiPoint(diff).convex_hull.exterior.distance(shapely.Point(0.0, 0.0))


# coordinates on a 1e-6 grid: GEOS's convex hull (the second method) misjudges
# orientations of points 1e-150 apart, which is no test of the code under test
coord = st.floats(-1, 1).map(lambda v: round(v, 6))
points = st.lists(st.tuples(coord, coord), min_size=3, max_size=8)


@settings(max_examples=80, deadline=None)
@given(a=points, b=points, shift=st.tuples(coord, coord))
def test_random_polygon_overlaps_match_shapely(a, b, shift):
    P, Q = _convex(a), _convex(b)
    if P is None or Q is None:
        return
    Q = Q + np.asarray(shift)
    sp, sq = shapely.Polygon(P), shapely.Polygon(Q)
    if sp.intersection(sq).area < 1e-6:
        return
    g = convex_contact(P, Q)
    depth = -g.signed_distance
    assert depth == pytest.approx(_minkowski_depth(P, Q), abs=1e-9)
    assert sq.exterior.distance(shapely.Point(g.point)) < 1e-9
    assert sp.exterior.distance(shapely.Point(g.mover_point)) < 1e-9
    assert math.dist(g.point, g.mover_point) == pytest.approx(depth, abs=1e-9)
    assert math.hypot(*g.normal) == pytest.approx(1.0, abs=1e-12)
    # a hair more than −depth·normal separates them, a hair less does not (a hair
    # either side: GEOS overlays misjudge polygons that touch along an edge)
    assert _moved(sp, g.normal, depth + 1e-7).distance(sq) > 0.0
    assert _moved(sp, g.normal, depth - 1e-7).distance(sq) == 0.0


@settings(max_examples=80, deadline=None)
@given(
    a=points,
    c=st.tuples(coord, coord),
    d=st.tuples(coord, coord),
    r=st.floats(0.0, 0.5),
    point_core=st.booleans(),
)
def test_random_capsule_and_circle_overlaps(a, c, d, r, point_core):
    P = _convex(a)
    if P is None:
        return
    core = np.array([c]) if point_core else np.array([c, d])
    if (r < 0.01) if point_core else (math.dist(c, d) < 1e-3):
        return  # not a shape: a circle of radius 0 or a segment of length 0
    g = convex_contact(P, core, r)
    sp = shapely.Polygon(P)
    if g.signed_distance > -1e-6:
        return
    depth = -g.signed_distance
    assert _capsule_gap(g.point, core[0], core[-1], r) < 1e-9
    assert sp.exterior.distance(shapely.Point(g.mover_point)) < 1e-9
    assert math.dist(g.point, g.mover_point) == pytest.approx(depth, abs=1e-9)
    # the capsule is everything within r of its core: a hair more than −depth·normal
    # puts the mover farther than r from the core, a hair less does not
    core_geom = shapely.LineString(core) if len(core) == 2 else shapely.Point(c)
    assert _moved(sp, g.normal, depth + 1e-7).distance(core_geom) > r
    assert _moved(sp, g.normal, depth - 1e-7).distance(core_geom) < r + 1e-12  # r = 0: 0

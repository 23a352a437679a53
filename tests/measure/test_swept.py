"""Tests of shapemotion.measure.swept against closed forms worked out by hand (in the comments)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from measure.cases import (
    L_SHAPE,
    PLANK,
    SQUARE,
    SQUARE_45,
    SQUARE_90_PLUS,
    linear,
    naive_area,
    plank_spin_area,
    polygon_disc,
    rect,
    spin,
    wavy,
    wiggle,
)
from shapemotion.measure import SweptRegion, swept_area, swept_region
from shapemotion.motion.poses import compose, vertices_at

# --------------------------------------------------------------------------- closed forms


# --------------------------------------------------------------------------- translation


@pytest.mark.parametrize(
    ("vertices", "start", "end", "expected"),
    [
        # 2 × 1 rectangle along x by 5: area 2 + 5 × height 1 = 7.
        (rect(2, 1), (0, 0, 0), (5, 0, 0), 7.0),
        # Along (3, 4), length 5: width perpendicular to (0.6, 0.8) is
        # 2·0.8 + 1·0.6 = 2.2, so 2 + 5 × 2.2 = 13.
        (rect(2, 1), (1, -2, 0), (4, 2, 0), 13.0),
        # Turned by 30° and moved along x by 5: its height is 2·sin30° + cos30°.
        (rect(2, 1), (0, 0, math.pi / 6), (5, 0, math.pi / 6), 2 + 5 * (1 + math.sqrt(3) / 2)),
        # Triangle (0,0), (2,0), (0,1) (area 1) along (2, 2), length 2√2: the
        # vertices project on n = (−1, 1)/√2 to 0, −√2, 1/√2, width 3/√2, so
        # 1 + 2√2 · 3/√2 = 7.
        ([(0, 0), (2, 0), (0, 1)], (0, 0, 0), (2, 2, 0), 7.0),
    ],
)
def test_translated_convex_polygon(vertices, start, end, expected):
    r = swept_region(vertices, linear(start, end))
    assert r.area == pytest.approx(expected, rel=1e-12)
    assert r.error_bound <= 1e-9 * expected  # chords of straight paths are exact
    assert r.geometry.is_valid


@pytest.mark.parametrize(
    ("d", "expected"),
    [
        # Slice along the lines x + y = c (parallel to d ∝ (1, −1)), q = c/√2
        # across, 0 <= q <= 3/√2. For 2 < c < 3 the slice is two intervals with a
        # gap g = (c − 2)√2 across the notch. Each swept slice is the slice
        # extent + D − max(0, g − D); ∫ extent dq = 3 + 1/2 (the L and the notch
        # triangle x, y >= 1, x + y <= 3), ∫ D dq = 3D/√2.
        # D = 2√2 > max g = √2: no loss, 3.5 + 6 = 9.5 (not 3 + D·3/√2 = 9).
        ((2.0, -2.0), 9.5),
        # D = √2/2: g > D for c > 2.5, loss ∫_{2.5}^{3} (c − 2.5) dc = 1/8:
        # 3.5 + 1.5 − 0.125 = 4.875.
        ((0.5, -0.5), 4.875),
        # Along x by 3, row by row: y in [0,1]: [0,2] -> [0,5]; y in [1,2]:
        # [0,1] -> [0,4]; 5 + 4 = 9.
        ((3.0, 0.0), 9.0),
    ],
)
def test_translated_l_shape(d, expected):
    r = swept_region(L_SHAPE, linear([0, 0, 0], [d[0], d[1], 0]))
    assert r.area == pytest.approx(expected, rel=1e-12)
    assert r.geometry.is_valid


@settings(max_examples=25, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=3, max_size=12),
    dx=st.floats(-5, 5),
    dy=st.floats(-5, 5),
    theta=st.floats(-math.pi, math.pi),
)
def test_translated_random_convex_polygon(pts, dx, dy, theta):
    hull = shapely.MultiPoint(pts).convex_hull
    if hull.geom_type != "Polygon" or hull.area < 0.05 or math.hypot(dx, dy) < 1e-3:
        return
    v = np.asarray(hull.exterior.coords)[:-1]
    # area + length × width perpendicular to the motion (after turning by theta)
    length = math.hypot(dx, dy)
    n = np.array([-dy, dx]) / length
    c, s = math.cos(theta), math.sin(theta)
    proj = (v @ np.array([[c, s], [-s, c]])) @ n
    expected = hull.area + length * (proj.max() - proj.min())
    r = swept_region(v, linear([0, 0, theta], [dx, dy, theta]))
    assert r.area == pytest.approx(expected, rel=1e-9)


# --------------------------------------------------------------------------- rotation


def test_spinning_plank_quarter_turn():
    exact = plank_spin_area()
    r = swept_region(PLANK, spin(math.pi / 2))
    assert abs(r.area - exact) <= 1e-4 * exact
    assert abs(r.area - exact) <= r.error_bound  # the bound is honest
    assert r.error_bound <= 1e-3 * exact  # and not absurdly loose


def test_step_hulls_would_overcount_the_spinning_plank():
    # Why not the union of convex hulls of consecutive poses: for a thin
    # turning body it fills triangles outside the body that shrink only like h.
    exact = plank_spin_area()
    poses = spin(math.pi / 2)(np.linspace(0, 1, 101))
    W = vertices_at(poses, PLANK)
    hulls = shapely.union_all(
        [shapely.MultiPoint(np.r_[W[k], W[k + 1]]).convex_hull for k in range(len(W) - 1)]
    ).area
    ours = swept_area(PLANK, poses)
    assert hulls - exact > 100 * abs(ours - exact)


@pytest.mark.parametrize(
    ("turn", "expected"),
    [(math.pi / 4, SQUARE_45), (math.pi / 2, SQUARE_90_PLUS), (math.pi, SQUARE_90_PLUS)],
)
def test_square_turning_about_its_centre(turn, expected):
    r = swept_region(SQUARE, spin(turn))
    assert abs(r.area - expected) <= 1e-4 * expected
    assert abs(r.area - expected) <= r.error_bound


def test_more_than_a_full_turn_gives_the_disc():
    # Through 3π the plank covers the disc of radius hypot(2, 0.1).
    expected = math.pi * (2.0**2 + 0.1**2)
    r = swept_region(PLANK, spin(3 * math.pi))
    assert abs(r.area - expected) <= 1e-4 * expected
    assert abs(r.area - expected) <= r.error_bound


def test_disc_on_an_arc():
    # A closed form (docs/math.md): a disc of radius r whose centre moves on an arc of radius R
    # through φ sweeps 2φRr + πr². Here an n-gon inscribed in the disc, turning
    # with the arc, vertex 0 pointing away from the arc's centre. Its vertices
    # 0 and n/2 stay on the radial line through its centre, at R ± r, and the
    # polygon lies inside the annulus R − r <= ρ <= R + r (as the disc does):
    # the annular sector is exactly φ/2·((R+r)² − (R−r)²) = 2φRr. The radial
    # line halves the polygon, so the two ends add A_n/2 each:
    # exactly 2φRr + A_n with A_n = (n/2) r² sin(2π/n).
    n, r, big_r, phi = 256, 0.5, 3.0, 1.0
    a_n = 0.5 * n * r * r * math.sin(2 * math.pi / n)

    def arc(s):
        return np.column_stack([big_r * np.cos(phi * s), big_r * np.sin(phi * s), phi * s])

    res = swept_region(polygon_disc(r, n), arc)
    assert abs(res.area - (2 * phi * big_r * r + a_n)) <= res.error_bound
    # Against the disc itself, up to the polygonisation πr² − A_n (~2.5e-4 r²).
    disc = 2 * phi * big_r * r + math.pi * r * r
    assert abs(res.area - disc) <= (math.pi * r * r - a_n) + res.error_bound


def test_disc_on_an_arc_without_turning():
    # The same disc translated along the arc (θ = 0): the disc's formula holds,
    # the polygon differs by at most its radial shortfall r(1 − cos(π/n)) along
    # both sides of the sector plus πr² − A_n at the ends.
    n, r, big_r, phi = 256, 0.5, 3.0, 1.0
    a_n = 0.5 * n * r * r * math.sin(2 * math.pi / n)

    def arc(s):
        return np.column_stack([big_r * np.cos(phi * s), big_r * np.sin(phi * s), 0 * s])

    res = swept_region(polygon_disc(r, n), arc)
    disc = 2 * phi * big_r * r + math.pi * r * r
    slack = 2 * phi * (big_r + r) * r * (1 - math.cos(math.pi / n)) + (math.pi * r * r - a_n)
    assert abs(res.area - disc) <= slack + res.error_bound


def test_orbit_leaves_a_hole():
    # A 0.5 × 0.5 square centred 3 from the origin goes once around it, turning
    # with the orbit. Its nearest point is the middle of the inner side (2.75),
    # its farthest the outer corners, hypot(3.25, 0.25); every direction is
    # visited, so the region is the annulus: π(3.25² + 0.25² − 2.75²) = 3.0625π.
    def orbit(s):
        a = 2 * np.pi * s
        return np.column_stack([3 * np.cos(a), 3 * np.sin(a), a])

    r = swept_region(rect(0.5, 0.5), orbit)
    expected = 3.0625 * math.pi
    assert abs(r.area - expected) <= max(r.error_bound, 1e-4 * expected)
    assert r.geometry.geom_type == "Polygon" and len(r.geometry.interiors) == 1
    assert r.geometry.is_valid


# --------------------------------------------------------------------------- convergence


@pytest.mark.parametrize(
    ("vertices", "motion"),
    [(PLANK, spin(math.pi / 2)), (rect(4, 0.4), wavy), (L_SHAPE, linear([0, 0, 0], [3, 1, 2.0]))],
)
def test_doubling_changes_the_area_by_less_than_the_bound(vertices, motion):
    for k in (33, 65):
        coarse = swept_region(vertices, motion, samples=k)
        fine = swept_region(vertices, motion, samples=2 * k - 1)
        assert coarse.samples == k and fine.samples == 2 * k - 1
        assert abs(fine.area - coarse.area) <= coarse.error_bound


def test_default_area_is_within_its_bound_of_a_much_finer_one():
    coarse = swept_region(rect(4, 0.4), wavy)
    fine = swept_region(rect(4, 0.4), wavy, rtol=1e-7)
    assert fine.samples > coarse.samples
    assert abs(fine.area - coarse.area) <= coarse.error_bound
    assert abs(fine.area - coarse.area) <= 1e-4 * fine.area


@pytest.mark.parametrize(("k", "factor"), [(21, 2), (101, 10)])
def test_more_accurate_than_the_naive_union_of_samples(k, factor):
    # The naive union misses a sliver between consecutive poses at every step:
    # its error falls like h; ours like h², so the gap widens with k.
    exact = plank_spin_area()
    poses = spin(math.pi / 2)(np.linspace(0, 1, k))
    ours = swept_area(PLANK, poses)
    assert abs(ours - exact) < abs(naive_area(PLANK, poses) - exact) / factor

    # and for the disc on an arc (exact for the polygon, see above)
    n, r, big_r, phi = 64, 0.5, 3.0, 1.0
    s = np.linspace(0, 1, k)
    arc = np.column_stack([big_r * np.cos(phi * s), big_r * np.sin(phi * s), phi * s])
    exact = 2 * phi * big_r * r + 0.5 * n * r * r * math.sin(2 * math.pi / n)
    ours = swept_area(polygon_disc(r, n), arc)
    assert abs(ours - exact) < abs(naive_area(polygon_disc(r, n), arc) - exact) / factor


def test_rigid_change_of_world_frame():
    # The region of a motion seen from another world frame is the same region, moved.
    g = np.array([3.0, -1.0, 0.7])
    poses = wiggle(np.linspace(0, 1, 151))
    a = swept_region(L_SHAPE, poses)
    b = swept_region(L_SHAPE, compose(g, poses))
    assert b.area == pytest.approx(a.area, rel=1e-9)
    assert b.error_bound == pytest.approx(a.error_bound, rel=1e-3, abs=1e-9 * a.area)


def test_samples_and_fields():
    poses = spin(1.0)(np.linspace(0, 1, 40))  # even: the half grid keeps the last pose
    r = swept_region(PLANK, poses)
    assert isinstance(r, SweptRegion) and r.samples == 40
    assert r.area == pytest.approx(r.geometry.area)
    assert swept_area(PLANK, poses) == r.area
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.area = 0.0  # type: ignore[misc]
    assert swept_region(PLANK, spin(1.0), samples=7).samples == 7


def test_one_and_two_poses():
    one = swept_region(L_SHAPE, [[1.0, 2.0, 0.3]])
    assert one.area == pytest.approx(3.0) and one.error_bound == 0.0 and one.samples == 1
    two = swept_region(L_SHAPE, [[0, 0, 0], [3, 0, 0]])
    assert two.area == pytest.approx(9.0)
    assert two.error_bound == math.inf  # nothing coarser to compare with


def test_clockwise_body_and_closing_vertex_are_accepted():
    cw = [(0, 0), (0, 1), (2, 1), (2, 0), (0, 0)]
    assert swept_area(cw, linear([0, 0, 0], [5, 0, 0])) == pytest.approx(7.0)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"vertices": [(0, 0, 0), (1, 0, 0), (1, 1, 0)]}, "vertices"),
        ({"vertices": [(0, 0), (1, 0), (math.nan, 1)]}, "vertices"),
        ({"vertices": [(0, 0), (1, 1), (1, 0), (0, 1)]}, "vertices"),  # bow-tie
        ({"vertices": [(0, 0), (1, 0)]}, "vertices"),
        ({"poses_at": np.zeros((4, 2))}, "poses_at"),
        ({"poses_at": [[0, 0, 0], [1, math.nan, 0]]}, "poses_at"),
        ({"poses_at": "fast"}, "poses_at"),
        ({"poses_at": lambda s: np.zeros((len(s), 2))}, "poses_at"),
        ({"poses_at": lambda s: np.zeros((3, 3))}, "poses_at"),
        ({"poses_at": lambda s: np.full((len(s), 3), np.inf)}, "poses_at"),
        ({"samples": 1}, "samples"),
        ({"samples": 2.5}, "samples"),
        ({"samples": True}, "samples"),
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": math.nan}, "rtol"),
        ({"poses_at": np.zeros((3, 3)), "samples": 5}, "samples"),
    ],
)
def test_bad_input_names_the_argument(kwargs, name):
    args = {"vertices": rect(1, 1), "poses_at": spin(1.0)} | kwargs
    with pytest.raises(ValueError, match=name):
        swept_region(**args)

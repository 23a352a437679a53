"""Detection (sim.detect, sim.refine, sim.intervals): contacts never missed between samples.

Every expected value is worked out by hand in the comment next to it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.geometry import box_vertices
from sim.helpers import TOL, obstacle, square, straight


def test_square_through_thin_wall_between_samples():
    # x goes from -5 to 5 over s; 10 samples are 10/9 ≈ 1.11 apart, more than the
    # square (0.5) plus the wall (0.01): no sample overlaps the wall, e.g. s = 4/9
    # puts the square on [-0.806, -0.306] and s = 5/9 on [0.306, 0.806].
    t = square("sq", (-5, 0, 0), (5, 0, 0), samples=10)
    wall = obstacle("wall", model.Box((0.01, 4.0)))  # x in [-0.005, 0.005]
    for s in np.linspace(0, 1, 10):
        x = -5 + 10 * s
        assert x + 0.25 < -0.005 or x - 0.25 > 0.005
    m = pb.play([t], [wall]).movers[0]
    assert m.collided
    # right edge x + 0.25 reaches -0.005 at x = -0.255: s = (5 - 0.255) / 10 = 0.4745
    assert m.first_contact_s == pytest.approx(0.4745, abs=1e-6)
    (c,) = m.contacts
    assert (c.with_, c.kind) == ("wall", "obstacle")
    # left edge x - 0.25 leaves 0.005 at x = 0.255: s = 0.5255
    assert c.s_end == pytest.approx(0.5255, abs=1e-6)
    # in contact for 0.51 of 10 units of travel
    assert m.contact_fraction == pytest.approx(0.051, abs=2e-6)
    # deepest when centred (s = 0.5): either way out is 0.25 + 0.005 = 0.255
    assert c.max_depth == pytest.approx(0.255, abs=TOL)
    assert c.s_max_depth == pytest.approx(0.5, abs=1e-3)
    assert m.max_depth == c.max_depth
    assert m.clearance.min == pytest.approx(-0.255, abs=TOL)


def test_spinning_plank_hits_post_between_two_samples():
    # A 2 × 0.1 plank turns in place from 0 to 90° (θ = s·π/2), sampled only at
    # both ends. A post of radius 0.05 sits 0.9 from the pivot at 45°. The long
    # face (0.05 from the centre line) touches the post when the post centre is
    # 0.05 + 0.05 = 0.1 from the centre line: 0.9·sin(45° − θ) = 0.1, so
    # θ* = π/4 − asin(1/9) and s* = θ*/(π/2) = 0.5 − (2/π)·asin(1/9) ≈ 0.429118.
    # The contact is on the face, not the corner: 0.9·cos(asin(1/9)) ≈ 0.894 < 1.
    plank = box_vertices(2.0, 0.1)
    rm = math.hypot(1.0, 0.05)
    t = pb.Track("plank", (plank,), rm, straight((0, 0, 0), (0, 0, math.pi / 2)), 2, TOL)
    post = obstacle(
        "post", model.Circle((0.9 * math.cos(math.pi / 4), 0.9 * math.sin(math.pi / 4)), 0.05)
    )
    # both samples are clear: 0.9·sin(45°) ≈ 0.636 from the centre line
    m = pb.play([t], [post]).movers[0]
    assert m.collided
    s_star = 0.5 - 2.0 / math.pi * math.asin(1.0 / 9.0)
    assert m.first_contact_s == pytest.approx(s_star, abs=1e-6)
    # leaves symmetrically at 0.5 + (2/π)·asin(1/9)
    assert m.contacts[0].s_end == pytest.approx(1.0 - s_star, abs=1e-6)


def _l_pieces():
    # L = [0,2]×[0,0.5] ∪ [0,0.5]×[0.5,2]; centroid ((1·1 + 0.75·0.25)/1.75,
    # (1·0.25 + 0.75·1.25)/1.75) = (0.678571…, 0.678571…).
    c = np.array([1.1875, 1.1875]) / 1.75
    a = np.array([(0, 0), (2, 0), (2, 0.5), (0, 0.5)], dtype=float) - c
    b = np.array([(0, 0.5), (0.5, 0.5), (0.5, 2), (0, 2)], dtype=float) - c
    return c, a, b


def test_l_shape_notch_holds_post_but_hull_collides():
    c, a, b = _l_pieces()
    rm = float(max(np.hypot(*p.T).max() for p in (a, b)))
    motion = straight((c[0], c[1], 0), (c[0] + 0.2, c[1], 0))  # slides 0.2 along +x
    # post centre (1.2, 1.2), radius 0.3: in the notch, 0.7 above the bottom arm
    # and 1.2 - 0.5 = 0.7 right of the upright; after sliding 0.2 the gap to the
    # upright is 0.7 - 0.2 - 0.3 = 0.2 (the smallest), to the arm 0.7 - 0.3 = 0.4.
    post = obstacle("post", model.Circle((1.2, 1.2), 0.3))
    L = pb.Track("L", (a, b), rm, motion, 11, TOL)
    m = pb.play([L], [post]).movers[0]
    assert not m.collided
    assert m.clearance.min == pytest.approx(0.2, abs=TOL)
    assert m.clearance.s == pytest.approx(1.0, abs=1e-3)
    # The hull adds the triangle up to x + y = 2.5; the post centre has x + y = 2.4.
    hull = np.array([(0, 0), (2, 0), (2, 0.5), (0.5, 2), (0, 2)], dtype=float) - c
    H = pb.Track("hull", (hull,), rm, motion, 11, TOL)
    assert pb.play([H], [post]).movers[0].collided


def test_movers_crossing_paths_collide_and_both_report_it():
    # A along x, B along y, both through the origin at s = 0.5; 4 samples (s = 0,
    # 1/3, 2/3, 1) keep them apart. Boxes overlap when |3 - 6s| <= 0.5 in both
    # axes: s in [5/12, 7/12].
    A = square("A", (-3, 0, 0), (3, 0, 0), samples=4)
    B = square("B", (0, -3, 0), (0, 3, 0), samples=4)
    ma, mb = pb.play([A, B]).movers
    for m, other in ((ma, "B"), (mb, "A")):
        assert m.collided
        (c,) = m.contacts
        assert (c.with_, c.kind) == (other, "mover")
        assert m.first_contact_s == pytest.approx(5 / 12, abs=1e-6)
        assert c.s_end == pytest.approx(7 / 12, abs=1e-6)
        # centred on each other at s = 0.5: 0.5 of travel separates them
        assert c.max_depth == pytest.approx(0.5, abs=TOL)
    # normals point from each mover to the other: opposite
    assert np.allclose(ma.contacts[0].normal, -np.asarray(mb.contacts[0].normal))


def test_movers_passing_at_a_distance_do_not_collide():
    # B runs along x = 2. A(s) - B(s) = (-5 + 6s, 3 - 6s) is closest at s = 2/3:
    # (-1, -1), i.e. gaps of 1 - 0.5 = 0.5 in x and y, distance sqrt(0.5) ≈ 0.7071.
    A = square("A", (-3, 0, 0), (3, 0, 0), samples=4)
    B = square("B", (2, -3, 0), (2, 3, 0), samples=4)
    ma, mb = pb.play([A, B]).movers
    assert not ma.collided and not mb.collided
    for m, other in ((ma, "B"), (mb, "A")):
        assert m.clearance.with_ == other
        assert m.clearance.min == pytest.approx(math.sqrt(0.5), abs=TOL)
        assert m.clearance.s == pytest.approx(2 / 3, abs=2e-3)


def test_nothing_else_in_the_scene():
    m = pb.play([square("sq", (0, 0, 0), (1, 0, 0))]).movers[0]
    assert not m.collided and m.first_contact_s is None and m.contact_fraction == 0.0
    assert m.clearance == pb.Clearance(None, None, None)
    assert m.queries == 0


def test_determinism():
    t = square("sq", (-3, 0, 0.0), (3, 0.3, 1.0), samples=7)
    u = square("u", (0, -2, 0), (0.2, 2, -2.0), samples=5)
    obstacles = [
        obstacle("post", model.Circle((0, 0.6), 0.3)),
        obstacle("wall", model.Box((0.1, 1.0), center=(2.0, 0.0), angle=0.3)),
    ]
    props = [model.Prop("crate", model.Box((0.4, 0.4), center=(-1.0, 0.2)))]
    r1 = pb.play([t, u], obstacles, props)
    r2 = pb.play([t, u], obstacles, props)
    assert r1 == r2
    assert r1.movers[0].collided


def _square_circle_gap(p0, p1, c, h=0.25):
    """Smallest gap between the axis-aligned square (half side h) on p0 -> p1 and
    the point c: ||max(|c - p(t)| - h, 0)|| is convex in t; golden-section."""
    p0, p1, c = (np.asarray(v, dtype=float) for v in (p0, p1, c))

    def f(t):
        return float(np.hypot(*np.maximum(np.abs(c - (p0 + t * (p1 - p0))) - h, 0.0)))

    a, b = 0.0, 1.0
    g = (math.sqrt(5) - 1) / 2
    for _ in range(100):
        x1, x2 = b - g * (b - a), a + g * (b - a)
        if f(x1) <= f(x2):
            b = x2
        else:
            a = x1
    return min(f(0.0), f(1.0), f(0.5 * (a + b)))


coord = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(x0=coord, y0=coord, x1=coord, y1=coord, r=st.floats(0.05, 1.0), samples=st.integers(2, 12))
def test_straight_translation_past_circle_matches_analytic(x0, y0, x1, y1, r, samples):
    # Collision iff the gap from the circle centre to the moving square drops
    # below the radius; within ±TOL of the boundary either answer is allowed.
    t = square("sq", (x0, y0, 0.0), (x1, y1, 0.0), samples=samples)
    m = pb.play([t], [obstacle("post", model.Circle((0.0, 0.0), r))]).movers[0]
    gap = _square_circle_gap((x0, y0), (x1, y1), (0.0, 0.0)) - r
    if abs(gap) > TOL:
        assert m.collided == (gap < 0)
    # the clearance is the same gap (negative: a depth), exact to the tolerance
    if gap > 0:
        assert gap - 1e-7 <= m.clearance.min <= gap + TOL


def test_union_length_counts_overlaps_once():
    # [0, 0.5] ∪ [0.25, 1] = [0, 1], plus [2, 2.5] and [2.1, 2.2] inside it: 1.5
    from shapemotion.sim.detect import union_length

    assert union_length([(2.0, 2.5), (0.25, 1.0), (0.0, 0.5), (2.1, 2.2)]) == 1.5
    assert union_length([]) == 0.0

"""Playback: guaranteed collision detection, clearance, props and limits.

Every expected value is worked out by hand in the comment next to it. Movers
are built by hand with straight (analytic) motions.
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

SQUARE = box_vertices(0.5, 0.5)  # side 0.5, centred: r_max = sqrt(2)/4
R_SQ = math.hypot(0.25, 0.25)
TOL = 1e-3  # absolute tolerance used throughout (about 0.0014 × the square's size)


def straight(p0, p1):
    """Constant-speed motion from pose p0 to pose p1 (theta blended linearly)."""
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    return lambda s: a + np.asarray(s, dtype=np.float64)[:, None] * (b - a)


def square(name, p0, p1, samples=11, tol=TOL):
    return pb.Track(name, (SQUARE,), R_SQ, straight(p0, p1), samples, tol)


def obstacle(name, shape):
    return model.Obstacle(name, shape)


# --------------------------------------------------------------------------- detection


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
    post = obstacle("post", model.Circle((0.9 * math.cos(math.pi / 4),
                                          0.9 * math.sin(math.pi / 4)), 0.05))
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


def test_clearance_of_box_passing_circle():
    # The square runs along y = 0 under a circle of radius 0.3 at (0, 1): the
    # closest gap is 1 - 0.25 - 0.3 = 0.45 (top edge under the circle, |x| <= 0.25).
    # 8 samples (s = k/7) never put the square right under the circle's centre.
    t = square("sq", (-3, 0, 0), (3, 0, 0), samples=8)
    m = pb.play([t], [obstacle("post", model.Circle((0, 1), 0.3))]).movers[0]
    assert not m.collided
    assert m.clearance.with_ == "post"
    assert 0.45 - 1e-7 <= m.clearance.min <= 0.45 + TOL  # 1e-7: the 1e-8 rad turn
    # flat minimum for x in [-0.25, 0.25]: s in [2.75/6, 3.25/6]
    assert 2.75 / 6 - 1e-3 <= m.clearance.s <= 3.25 / 6 + 1e-3


def test_clearance_negative_when_penetrating_equals_depth():
    # Circle (0, 0.4), radius 0.3: its bottom at 0.1 is 0.15 below the top edge
    # (0.25); pushing down 0.15 is the shortest way out, so depth 0.15.
    t = square("sq", (-3, 0, 0), (3, 0, 0), samples=8)
    m = pb.play([t], [obstacle("post", model.Circle((0, 0.4), 0.3))]).movers[0]
    assert m.collided
    (c,) = m.contacts
    assert c.max_depth == pytest.approx(0.15, abs=TOL)
    assert m.clearance.min == pytest.approx(-c.max_depth, abs=1e-12)
    # the normal points from the mover (below) up to the circle
    assert c.normal == pytest.approx((0.0, 1.0), abs=1e-6)
    # contact while the corner x ± 0.25 is within sqrt(0.3² - 0.15²) ≈ 0.2598 of
    # x = 0: |x| <= 0.5098, s = (3 ± 0.5098)/6 → [0.41503, 0.58497]
    half = 0.25 + math.sqrt(0.3**2 - 0.15**2)
    assert c.s_start == pytest.approx((3 - half) / 6, abs=1e-6)
    assert c.s_end == pytest.approx((3 + half) / 6, abs=1e-6)


def test_segment_obstacle_and_collinear_edges():
    # pymunk 7.3's GJK misjudges a segment collinear with a box edge; the query
    # copies are turned by 1e-8 rad to avoid it. The square (still, at x = 0)
    # has its right edge on x = 0.25, like the segment x = 0.25, y in [-5, -3]
    # of radius 0.1: the true gap is 3 - 0.25 - 0.1 = 2.65.
    t = square("sq", (0, 0, 0), (0, 0, 0), samples=2)
    seg = obstacle("seg", model.Segment((0.25, -3.0), (0.25, -5.0), 0.1))
    m = pb.play([t], [seg]).movers[0]
    assert not m.collided
    assert m.clearance.min == pytest.approx(2.65, abs=TOL)
    # a circle whose centre is on the line of the right edge, 1.75 above the
    # corner: gap 1.75 - 0.3 = 1.45 (pymunk alone reports a contact here)
    post = obstacle("post", model.Circle((0.25, 2.0), 0.3))
    m = pb.play([t], [post]).movers[0]
    assert not m.collided
    assert m.clearance.min == pytest.approx(1.45, abs=TOL)


def test_one_query_per_sample_when_nothing_is_near():
    # 2001 samples of the square along y = 0, 4.25 from the only obstacle
    # (5 - 0.5 - 0.25, flat for |x| <= 0.25): the first grid costs one query per
    # sample (a single piece); certifying the clearance to TOL adds, whatever the
    # sample count, about 0.5 / (2·TOL) = 250 on the flat part and as many again
    # where the gap rises slowly off it (≈ U + (|x| − 0.25)²/9.5).
    t = square("sq", (-5, 0, 0), (5, 0, 0), samples=2001)
    m = pb.play([t], [obstacle("far", model.Circle((0, 5), 0.5))]).movers[0]
    assert not m.collided
    assert 2001 <= m.queries <= 2001 + 1000
    assert 4.25 - 1e-7 <= m.clearance.min <= 4.25 + TOL


def test_nothing_else_in_the_scene():
    m = pb.play([square("sq", (0, 0, 0), (1, 0, 0))]).movers[0]
    assert not m.collided and m.first_contact_s is None and m.contact_fraction == 0.0
    assert m.clearance == pb.Clearance(None, None, None)
    assert m.queries == 0


def test_concave_obstacle_is_split_not_hulled():
    # A U-shaped obstacle: the square parks in its mouth without touching it.
    # U = outer [0,3]×[0,3] minus the slot [1,2]×[1,3]; the square sits at
    # (1.5, 2) with 0.25 of room on each side and 0.75 above the slot floor.
    u = model.PolygonShape(((0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)))
    t = square("sq", (1.5, 2.5, 0), (1.5, 2.0, 0), samples=5)
    m = pb.play([t], [obstacle("U", u)]).movers[0]
    assert not m.collided
    # nearest: the slot walls, 0.5 - 0.25 = 0.25 away
    assert m.clearance.min == pytest.approx(0.25, abs=TOL)


def test_determinism():
    t = square("sq", (-3, 0, 0.0), (3, 0.3, 1.0), samples=7)
    u = square("u", (0, -2, 0), (0.2, 2, -2.0), samples=5)
    obstacles = [obstacle("post", model.Circle((0, 0.6), 0.3)),
                 obstacle("wall", model.Box((0.1, 1.0), center=(2.0, 0.0), angle=0.3))]
    props = [model.Prop("crate", model.Box((0.4, 0.4), center=(-1.0, 0.2)))]
    r1 = pb.play([t, u], obstacles, props)
    r2 = pb.play([t, u], obstacles, props)
    assert r1 == r2
    assert r1.movers[0].collided


def test_too_many_obstacles_refused_before_building():
    # 100,000 obstacles, limit 20,000: refused by counting, before pymunk sees them.
    obs = [model.Obstacle(f"o{k}", model.Circle((float(k), 0.0), 0.1)) for k in range(100_000)]
    with pytest.raises(ValueError, match=r"100000 obstacles; the limit is 20000"):
        pb.play([square("sq", (0, 0, 0), (1, 0, 0))], obs)


def test_limits_on_pieces_and_samples(set_limit):
    set_limit("convex_pieces", 3)
    obs = [obstacle(f"o{k}", model.Box((0.1, 0.1), center=(k, 5.0))) for k in range(4)]
    with pytest.raises(ValueError, match=r"static convex pieces; the limit is 3"):
        pb.play([square("sq", (0, 0, 0), (1, 0, 0))], obs)
    with pytest.raises(ValueError, match=r"needs at least 2"):
        pb.play([square("sq", (0, 0, 0), (1, 0, 0), samples=1)])


def test_bad_poses_are_reported():
    t = pb.Track("bad", (SQUARE,), R_SQ, lambda s: np.full((len(s), 3), np.nan), 5, TOL)
    with pytest.raises(ValueError, match=r"mover 'bad': poses_at gave a non-finite pose"):
        pb.play([t], [obstacle("post", model.Circle((0, 1), 0.3))])


def test_path_bound_covers_an_arc():
    # A point 1 from the frame origin while the frame turns by 2π in place travels
    # exactly 2π; the bound is r_max·|Δθ| whatever the step.
    t = pb.Track("spin", (SQUARE,), 1.0, straight((0, 0, 0), (0, 0, 2 * math.pi)), 2, TOL)
    assert pb.path_bound(t, [0.0], [1.0])[0] == pytest.approx(2 * math.pi)

    # The frame's origin on a circle of radius 2 (one turn): arc length 4π; chords
    # of a coarse step would give 0, the bound must not be below 4π (and its
    # safety margin, 3× the Richardson error estimate, stays within a few %).
    def circle(s):
        s = np.asarray(s, dtype=np.float64)
        return np.column_stack([2 * np.cos(2 * np.pi * s), 2 * np.sin(2 * np.pi * s), 0 * s])

    c = pb.Track("circle", (SQUARE,), R_SQ, circle, 2, TOL)
    b = pb.path_bound(c, [0.0], [1.0])[0]
    assert 4 * math.pi <= b <= 4 * math.pi * 1.03


# --------------------------------------------------------------------------- hypothesis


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
@given(x0=coord, y0=coord, x1=coord, y1=coord, r=st.floats(0.05, 1.0),
       samples=st.integers(2, 12))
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


# --------------------------------------------------------------------------- props


def _overlap_watcher(worst):
    """Observer that records the deepest overlap between any prop and any mover."""

    def watch(_k, _s, scene):
        movers = {s for b in scene.movers for s in b.shapes}
        for body in scene.props:
            for sh in body.shapes:
                for hit in scene.space.shape_query(sh):
                    if hit.shape in movers:
                        n = hit.contact_point_set.normal
                        d = min((p.point_b - p.point_a).dot(n)
                                for p in hit.contact_point_set.points)
                        worst[0] = max(worst[0], -d)

    return watch


@pytest.mark.parametrize("steps", [None, 20])
def test_mover_pushes_crate(steps):
    # The square runs from x = -2 to 2 (steps=20 at 20 units: 1 unit a step, 2.5
    # crates) into a 0.4 crate at the origin. It meets the crate at x = -0.45 and
    # pushes it to the end: crate centre at 2 + 0.25 + 0.2 = 2.45, moved 2.45
    # (faster mover: from -10 to 10, crate ends at 10.45).
    far = 10.0 if steps else 2.0
    t = square("pusher", (-far, 0, 0), (far, 0, 0), samples=101)
    crate = model.Prop("crate", model.Box((0.4, 0.4)), mass=1.0)
    worst = [0.0]
    (res,), n = pb.simulate_props([t], [], [crate], model.Playback(steps=steps),
                                  observer=_overlap_watcher(worst))
    assert n == (steps or 200)
    assert res.touched
    assert res.displacement == pytest.approx(far + 0.45, abs=0.03)
    assert abs(res.rotation_deg) < 0.1
    # never more than 5 % of the crate's width inside the mover
    assert worst[0] <= 0.02


def test_crate_does_not_fall_through_fast_lift():
    # A 4 × 0.2 platform rises 10 units in 2 s (20 steps: 0.5 a step, 2.5 times its
    # thickness) under gravity with a crate on it; the crate stays on top:
    # centre at 9 + 0.1 + 0.2 = 9.3.
    plat = box_vertices(4.0, 0.2)
    lift = pb.Track("lift", (plat,), math.hypot(2.0, 0.1), straight((0, -1, 0), (0, 9, 0)),
                    21, TOL)
    crate = model.Prop("crate", model.Box((0.4, 0.4), center=(0.0, -0.6)))
    (res,), _ = pb.simulate_props([lift], [], [crate],
                                  model.Playback(duration=2.0, steps=20, gravity=(0, -9.81)))
    assert res.touched
    assert res.final_pose[1] == pytest.approx(9.3, abs=0.02)


def test_untouched_prop_stays():
    t = square("sq", (-2, 0, 0), (2, 0, 0))
    ball = model.Prop("ball", model.Circle((0.0, 3.0), 0.2))
    r = pb.play([t], [], [ball])
    (p,) = r.props
    assert not p.touched
    assert p.displacement == 0.0 and p.rotation_deg == 0.0
    assert p.final_pose == (0.0, 3.0, 0.0)
    assert r.steps == 200  # max(11 - 1, 200)


def test_culling_far_obstacles_changes_no_result():
    # play() drops obstacles that provably cannot touch the mover or hold its clearance
    # minimum; detect_contacts() builds every one. Both must agree exactly, for a path that
    # hits some obstacles and passes near others, with a scattered crowd far away.
    rng = np.random.default_rng(7)
    from shapemotion import model as m
    from shapemotion.geometry import box_vertices

    sq = box_vertices(0.5, 0.5)
    track = pb.Track("box", (sq,), float(np.hypot(0.25, 0.25)),
                     lambda s: np.stack([-10 + 20 * s, np.sin(3 * s), 2 * s], axis=1), 200,
                     1e-3)
    obs = [m.Obstacle("hit", m.Circle((0.0, float(np.sin(1.5))), 0.2)),
           m.Obstacle("near", m.Box((0.4, 0.2), center=(5.0, 1.6), angle=0.3)),
           m.Obstacle("seg", m.Segment((-6.0, 2.5), (-4.0, 2.0), 0.05))]
    for k in range(120):
        x, y = rng.uniform(-12, 12), rng.choice([-1, 1]) * rng.uniform(4, 9)
        obs.append(m.Obstacle(f"far{k}", m.Circle((x, y), 0.2) if k % 2 else
                              m.PolygonShape(((x, y), (x + 0.3, y), (x, y + 0.3)))))
    kept = pb._near_obstacles([track], [pb._check_track(track)], obs)
    assert "hit" in {o.name for o in kept} and len(kept) < len(obs) // 3
    culled = pb.play([track], obs).movers
    full = pb.detect_contacts([track], obs)
    assert culled == full
    assert culled[0].collided and culled[0].contacts[0].with_ == "hit"

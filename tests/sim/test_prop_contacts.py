"""A mover touching a prop is a contact of kind 'prop'; props count in the clearance."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.geometry import box_vertices
from shapemotion.sim.contact import placed
from sim.helpers import R_SQ, SQUARE, TOL, straight

BAR = box_vertices(0.2, 2.0)  # 0.2 wide along x, 2 tall: front face at x + 0.1
R_BAR = math.hypot(0.1, 1.0)


def _bar(y: float, samples: int = 11) -> pb.Track:
    # x from -2 to 2 at a constant 4 per unit s: a proven speed bound of 4 (no turn)
    return pb.Track(
        "bar",
        (BAR,),
        R_BAR,
        straight((-2.0, y, 0.0), (2.0, y, 0.0)),
        samples,
        TOL,
        speed_bound=lambda a, b, r: np.full(len(a), 4.0),
        velocity_at=lambda s: np.tile([4.0, 0.0, 0.0], (len(s), 1)),
    )


CRATE = model.Prop("crate", model.Box((0.4, 0.4)), mass=1.0)


def test_bar_driven_through_a_free_crate_touches_it_where_the_faces_meet():
    # The bar's front face (x = -2 + 4 s + 0.1) meets the crate's left face (x = -0.2)
    # at s = (2 - 0.3) / 4 = 0.425; the crate is at rest until then, so the entry is
    # where the faces meet, and the bar pushes along +x: the normal is (1, 0).
    r = pb.play([_bar(0.0)], [], [CRATE])
    m = r.movers[0]
    assert m.collided and r.props[0].touched_by_mover
    first = m.contacts[0]
    assert first.kind == "prop" and first.with_ == "crate"
    assert first.s_start == pytest.approx(0.425, abs=1e-6)
    assert m.first_contact_s == first.s_start
    assert first.s_end > first.s_start
    assert first.normal == pytest.approx((1.0, 0.0), abs=1e-6)
    # the depth is measured from the bar's front face at s_max_depth, along the normal
    assert first.mover_point[0] == pytest.approx(-2.0 + 4.0 * first.s_max_depth + 0.1, abs=1e-9)
    gap = np.subtract(first.mover_point, first.point)
    np.testing.assert_allclose(gap, first.max_depth * np.asarray(first.normal), atol=1e-12)
    # a physics sub-step moves the bar at most a tenth of its 0.2 width: that is the
    # most it can be inside the crate before the solver answers
    assert 0.0 < first.max_depth <= 0.02 + TOL
    assert m.max_depth == max(c.max_depth for c in m.contacts)
    assert m.clearance.min == -m.max_depth and m.clearance.with_ == "crate"


def test_bar_passing_under_a_crate_has_the_gap_as_clearance():
    # The bar's top edge runs at y = -1.5 + 1 = -0.5, the crate's bottom is at -0.2: a
    # gap of 0.3 wherever they overlap in x, |x| <= 0.1 + 0.2, i.e. s in [0.425, 0.575].
    r = pb.play([_bar(-1.5)], [], [CRATE])
    m = r.movers[0]
    assert not m.collided and m.contacts == () and not r.props[0].moved
    assert m.clearance.min == pytest.approx(0.3, abs=TOL)
    assert m.clearance.with_ == "crate"
    assert 0.425 - 1e-6 <= m.clearance.s <= 0.575 + 1e-6


def test_an_obstacle_nearer_than_the_prop_keeps_the_clearance():
    post = model.Obstacle("post", model.Circle((0.0, -2.6), 0.1))  # 0.1 below the bar
    r = pb.play([_bar(-1.5)], [post], [CRATE])
    m = r.movers[0]
    assert m.clearance.with_ == "post"
    assert m.clearance.min == pytest.approx(0.0, abs=TOL)


def test_prop_contacts_agree_with_a_shapely_check_at_every_physics_step():
    # An independent second method: at each physics step the observer sees the props
    # where physics put them; shapely then says overlap or gap, which the contact
    # intervals must reflect (beyond the tolerance either way).
    seen = []

    def watch(_k, s_k, scene):
        polys = [
            shapely.Polygon([tuple(b.local_to_world(v)) for v in sh.get_vertices()])
            for b in scene.props
            for sh in b.shapes
        ]
        seen.append((s_k, polys))

    crates = (CRATE, model.Prop("second", model.Box((0.4, 0.4), center=(0.0, 0.9)), mass=1.0))
    track = _bar(0.2)
    r = pb.play([track], [], crates, observer=watch)
    m = r.movers[0]
    assert {c.with_ for c in m.contacts} == {"crate", "second"}
    checked = 0
    for s_k, polys in seen:
        pose = track.poses_at(np.array([s_k]))[0]
        mover = shapely.Polygon(placed(BAR, pose))
        for name, poly in zip(("crate", "second"), polys, strict=True):
            inside = any(
                c.with_ == name and c.s_start - 1e-9 <= s_k <= c.s_end + 1e-9 for c in m.contacts
            )
            if mover.buffer(-TOL).intersects(poly):
                assert inside, (name, s_k)
                checked += 1
            elif mover.distance(poly) > TOL:
                assert not inside, (name, s_k)
    assert checked > 5


def test_no_props_leaves_detection_alone():
    post = model.Obstacle("post", model.Circle((0.0, 0.0), 0.1))
    with_props = pb.play([_bar(0.0)], [post], [])
    alone = pb.detect_contacts([_bar(0.0)], [post])
    assert with_props.movers == alone


def test_the_props_with_contacts_are_those_pymunk_saw_touched():
    # Two methods: pymunk's collision callbacks during the physics pass, and the signed
    # distances on the props' path. A turning bar through a seeded field of crates and
    # discs; the track has no speed bound (the chord estimate then bounds its travel).
    rng = np.random.default_rng(0)
    go = straight((-12.0, 0.0, 0.0), (12.0, 2.0, 1.0))
    bar = pb.Track("bar", (BAR,), R_BAR, go, 11, TOL)
    props = [
        model.Prop(f"p{k}", model.Box((0.3, 0.3), center=(x, y)))
        if k % 2
        else model.Prop(f"p{k}", model.Circle((x, y), 0.2))
        for k, (x, y) in enumerate(rng.uniform((-10.0, -3.0), (10.0, 4.0), (24, 2)).tolist())
    ]
    r = pb.play([bar], [], props, model.Playback(duration=2.0))
    touched = {p.name for p in r.props if p.touched_by_mover}
    assert touched  # the field is dense enough
    assert {c.with_ for c in r.movers[0].contacts} == touched
    assert all(c.kind == "prop" and c.max_depth > 0 for c in r.movers[0].contacts)


def test_a_prop_that_crosses_between_two_sub_steps_is_caught():
    # prop_touches on a hand-made prop path: a 0.4 crate flies from y = 3 to y = -3
    # between the sub-steps s = 0 and 0.5, straight through a 0.5 square that stands at
    # the origin. Linear between the sub-steps: y = 3 - 12 s, so they overlap while
    # |y| < 0.25 + 0.2, for s in [2.55 / 12, 3.45 / 12], deepest (0.45, concentric) at
    # s = 0.25. Neither sub-step sees it; the bound on the crate's travel does.
    from shapemotion.sim.prop_contacts import prop_touches

    still = pb.Track(
        "sq",
        (SQUARE,),
        R_SQ,
        lambda s: np.zeros((len(s), 3)),
        3,
        TOL,
        speed_bound=lambda a, b, r: np.zeros(len(a)),
    )
    grid = np.array([0.0, 0.5, 1.0])
    path = np.array([[[0.0, 3.0, 0.0]], [[0.0, -3.0, 0.0]], [[0.0, -3.0, 0.0]]])
    (touch,) = prop_touches([still], [((SQUARE,), R_SQ)], [CRATE], grid, np.zeros((1, 3, 3)), path)
    (c,) = touch.contacts
    assert (c.with_, c.kind) == ("crate", "prop")
    assert c.s_start == pytest.approx(2.55 / 12, abs=3e-7)
    assert c.s_end == pytest.approx(3.45 / 12, abs=3e-7)
    assert c.max_depth == pytest.approx(0.45, abs=TOL)
    assert c.s_max_depth == pytest.approx(0.25, abs=TOL / 12)
    assert touch.best[0] == -c.max_depth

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
from sim.helpers import TOL, straight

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

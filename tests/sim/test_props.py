"""The physics pass (sim.props): movers push props, nothing falls through."""

from __future__ import annotations

import math

import pytest

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.geometry import box_vertices
from sim.helpers import TOL, square, straight


def _overlap_watcher(worst):
    """Observer that records the deepest overlap between any prop and any mover."""

    def watch(_k, _s, scene):
        movers = {s for b in scene.movers for s in b.shapes}
        for body in scene.props:
            for sh in body.shapes:
                for hit in scene.space.shape_query(sh):
                    if hit.shape in movers:
                        n = hit.contact_point_set.normal
                        d = min(
                            (p.point_b - p.point_a).dot(n) for p in hit.contact_point_set.points
                        )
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
    (res,), n = pb.simulate_props(
        [t], [], [crate], model.Playback(steps=steps), observer=_overlap_watcher(worst)
    )
    assert n == (steps or 200)
    assert res.touched_by_mover and res.moved
    assert res.displacement == pytest.approx(far + 0.45, abs=0.03)
    assert abs(res.rotation_deg) < 0.1
    # never more than 5 % of the crate's width inside the mover
    assert worst[0] <= 0.02


def test_crate_does_not_fall_through_fast_lift():
    # A 4 × 0.2 platform rises 10 units in 2 s (20 steps: 0.5 a step, 2.5 times its
    # thickness) under gravity with a crate on it; the crate stays on top:
    # centre at 9 + 0.1 + 0.2 = 9.3.
    plat = box_vertices(4.0, 0.2)
    lift = pb.Track("lift", (plat,), math.hypot(2.0, 0.1), straight((0, -1, 0), (0, 9, 0)), 21, TOL)
    crate = model.Prop("crate", model.Box((0.4, 0.4), center=(0.0, -0.6)))
    (res,), _ = pb.simulate_props(
        [lift], [], [crate], model.Playback(duration=2.0, steps=20, gravity=(0, -9.81))
    )
    assert res.touched_by_mover and res.moved
    assert res.final_pose[1] == pytest.approx(9.3, abs=0.02)


def test_untouched_prop_stays():
    t = square("sq", (-2, 0, 0), (2, 0, 0))
    ball = model.Prop("ball", model.Circle((0.0, 3.0), 0.2))
    r = pb.play([t], [], [ball])
    (p,) = r.props
    assert not p.touched_by_mover and not p.moved
    assert p.displacement == 0.0 and p.rotation_deg == 0.0
    assert p.final_pose == (0.0, 3.0, 0.0)
    assert r.steps == 200  # max(11 - 1, 200)


def test_a_prop_knocked_by_another_prop_moved_but_was_not_touched_by_a_mover():
    # The 0.5 square moves from x = -2 to x = 0.3 (its front edge ends at 0.55) and pushes
    # crate a (0.5 wide, at x = 0) to about x = 0.8 (front edge 1.05), into crate b, whose
    # near edge at x = 0.85 the mover's front never reaches.
    t = square("sq", (-2, 0, 0), (0.3, 0, 0))
    a = model.Prop("a", model.Box((0.5, 0.5), center=(0.0, 0.0)))
    b = model.Prop("b", model.Box((0.5, 0.5), center=(1.1, 0.0)))
    r = pb.play([t], [], [a, b], model.Playback(duration=2.0, steps=400))
    pa, pbr = r.props
    assert pa.touched_by_mover and pa.moved
    assert not pbr.touched_by_mover and pbr.moved and pbr.displacement > 0.05


# --- exact velocities (issue 14): Track.velocity_at --------------------------------


def _accelerating(velocity: bool):
    """x = 4 s², θ = π s³: poses and their exact d/ds (8 s, 0, 3π s²)."""
    import numpy as np

    def poses(s):
        s = np.asarray(s, dtype=np.float64)
        return np.column_stack([4.0 * s**2, np.zeros_like(s), math.pi * s**3])

    def rates(s):
        s = np.asarray(s, dtype=np.float64)
        return np.column_stack([8.0 * s, np.zeros_like(s), 3 * math.pi * s**2])

    return pb.Track(
        "m",
        (box_vertices(0.5, 0.5),),
        0.36,
        poses,
        101,
        TOL,
        velocity_at=rates if velocity else None,
    )


@pytest.mark.parametrize("velocity", [True, False])
def test_kinematic_body_gets_exact_or_chord_velocity(velocity):
    # A far-away prop keeps the pass running; the observer reads the mover's velocity
    # after step k, i.e. what was set for the last sub-step, which ends at s_k = k/20.
    # Duration 2 s: ds/dt = 1/2, so exactly v = (4 s_k, 0), ω = 1.5π s_k² with
    # velocity_at. Without it, the chord of one sub-step [s_k − h, s_k]: for x = 4 s²
    # that is 4 (2 s_k − h)/2 = v − 2h, smaller by 2h, h the sub-step's width in s.
    far = model.Prop("far", model.Box((0.4, 0.4), center=(50.0, 50.0)))
    seen = []

    def watch(k, s_k, scene):
        body = scene.movers[0]
        assert tuple(body.center_of_gravity) == (0.0, 0.0)  # body frame = principal frame
        seen.append(
            (
                s_k,
                body.velocity.x,
                body.velocity.y,
                body.angular_velocity,
                body.position.x,
                body.angle,
            )
        )

    pb.simulate_props(
        [_accelerating(velocity)], [], [far], model.Playback(duration=2.0, steps=20), observer=watch
    )
    for s_k, vx, vy, w, x, a in seen[1:]:
        assert x == pytest.approx(4 * s_k**2, abs=1e-12)  # the pose is the exact one
        assert a == pytest.approx(math.pi * s_k**3, abs=1e-12)
        if velocity:
            assert vx == pytest.approx(4 * s_k, rel=1e-12)
            assert vy == 0.0
            assert w == pytest.approx(1.5 * math.pi * s_k**2, rel=1e-12)
        else:
            assert vx < 4 * s_k - 1e-6  # the chord lags the exact velocity


def test_chipmunk_moves_kinematic_bodies_before_it_finds_contacts():
    # What sim.props relies on to place a mover "v·dt before" its exact pose: a
    # kinematic box at x = -1.5 moving at 10 units/s for dt = 0.1 reaches x = -0.5, where
    # it overlaps a crate at the origin (half-widths 0.25 + 0.4 > 0.5) although it did
    # not at -1.5. If contacts came first, the crate would not move in that step.
    import pymunk

    space = pymunk.Space()
    mover = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    mover.position = (-1.5, 0.0)
    space.add(mover, pymunk.Poly.create_box(mover, (0.5, 0.5)))
    crate = pymunk.Body(1.0, pymunk.moment_for_box(1.0, (0.8, 0.8)))
    space.add(crate, pymunk.Poly.create_box(crate, (0.8, 0.8)))
    mover.velocity = (10.0, 0.0)
    space.step(0.1)
    assert mover.position.x == pytest.approx(-0.5, abs=1e-12)
    assert crate.velocity.x > 0


def test_velocity_at_of_the_wrong_shape_names_the_mover():
    import numpy as np

    t = _accelerating(True)
    bad = pb.Track(
        t.name,
        t.pieces,
        t.r_max,
        t.poses_at,
        t.samples,
        t.tolerance,
        velocity_at=lambda s: np.zeros((len(s), 2)),
    )
    far = model.Prop("far", model.Box((0.4, 0.4), center=(50.0, 50.0)))
    with pytest.raises(
        ValueError,
        match=r"mover 'm': velocity_at must return finite rates .*"
        r"got shape \(\d+, 2\)",
    ):
        pb.simulate_props([bad], [], [far], model.Playback(steps=5))

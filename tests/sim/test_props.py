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
    lift = pb.Track("lift", (plat,), math.hypot(2.0, 0.1), straight((0, -1, 0), (0, 9, 0)),
                    21, TOL)
    crate = model.Prop("crate", model.Box((0.4, 0.4), center=(0.0, -0.6)))
    (res,), _ = pb.simulate_props([lift], [], [crate],
                                  model.Playback(duration=2.0, steps=20, gravity=(0, -9.81)))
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

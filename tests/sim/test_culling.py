"""Culling (sim.culling): dropping far obstacles changes no result."""

from __future__ import annotations

import numpy as np

from shapemotion import sim as pb
from shapemotion.geometry import box_vertices
from shapemotion.sim.checks import check_track
from shapemotion.sim.culling import near_obstacles


def test_culling_far_obstacles_changes_no_result():
    # play() drops obstacles that provably cannot touch the mover or hold its clearance
    # minimum; detect_contacts() builds every one. Both must agree exactly, for a path that
    # hits some obstacles and passes near others, with a scattered crowd far away.
    rng = np.random.default_rng(7)
    from shapemotion import model as m

    sq = box_vertices(0.5, 0.5)
    track = pb.Track(
        "box",
        (sq,),
        float(np.hypot(0.25, 0.25)),
        lambda s: np.stack([-10 + 20 * s, np.sin(3 * s), 2 * s], axis=1),
        200,
        1e-3,
    )
    obs = [
        m.Obstacle("hit", m.Circle((0.0, float(np.sin(1.5))), 0.2)),
        m.Obstacle("near", m.Box((0.4, 0.2), center=(5.0, 1.6), angle=0.3)),
        m.Obstacle("seg", m.Segment((-6.0, 2.5), (-4.0, 2.0), 0.05)),
    ]
    for k in range(120):
        x, y = rng.uniform(-12, 12), rng.choice([-1, 1]) * rng.uniform(4, 9)
        obs.append(
            m.Obstacle(
                f"far{k}",
                m.Circle((x, y), 0.2)
                if k % 2
                else m.PolygonShape(((x, y), (x + 0.3, y), (x, y + 0.3))),
            )
        )
    kept = near_obstacles([track], [check_track(track)], obs)
    assert "hit" in {o.name for o in kept} and len(kept) < len(obs) // 3
    culled = pb.play([track], obs).movers
    full = pb.detect_contacts([track], obs)
    assert culled == full
    assert culled[0].collided and culled[0].contacts[0].with_ == "hit"

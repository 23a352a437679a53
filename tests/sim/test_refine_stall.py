"""The scene that stalled refinement (exit 3 after 60-90 s on 0.2): it now finishes fast,
with the contacts that a dense shapely check finds."""

from __future__ import annotations

import time
from pathlib import Path

import shapemotion as sm
from shapemotion.pipeline import prepare_mover
from sim.dense_oracle import check_detection, deep_hits

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "refine-stall.toml"


def test_refine_stall_finishes_fast_with_the_contacts_a_dense_check_finds():
    sc = sm.load_scenario(SCENE)
    t0 = time.perf_counter()
    result = sm.run_scenario(sc)
    took = time.perf_counter() - t0
    assert took < 5.0, f"took {took:.1f} s"
    (m,) = result.movers
    p = prepare_mover(sc.movers[0])
    tol = sc.playback.tolerance * p.body.size
    hits = deep_hits(p.body.outline, p.motion.poses_at, sc.obstacles, tol, 20001)
    assert "ob3" in hits  # it crosses the bare segment
    missed, false = check_detection(
        p.body.outline, p.motion.poses_at, sc.obstacles, m.collision, tol
    )
    assert not missed and not false
    assert {c.with_ for c in m.collision.contacts} == set(hits)

"""Randomised adversarial scenes against a dense shapely check (tests/sim/adversarial.py).

Asserted for every scene that loading accepts: detection ends without an internal error
(a DenominatorError, exit 2, is an allowed answer), within a bounded time, with no
contact deeper than the tolerance missed and no contact that is not there. A few dozen
scenes run in the normal suite; ``SHAPEMOTION_ADVERSARIAL=N`` runs N more (slow).
"""

from __future__ import annotations

import os
import time

import pytest

import shapemotion as sm
from shapemotion.errors import InputError
from shapemotion.pipeline import prepare_mover
from sim.adversarial import scene
from sim.dense_oracle import check_detection

FAST = 24
SLOW = int(os.environ.get("SHAPEMOTION_ADVERSARIAL", "0"))


def run_one(seed: int, limit: float):
    """Outcome of scene ``seed``: None (refused), "denominator", or the contact count."""
    data = scene(seed)
    if data is None:
        return None
    sc = sm.scenario_from_dict(data)
    t0 = time.perf_counter()
    try:
        result = sm.run_scenario(sc, measures=False)
    except InputError as exc:  # exit 2: a denominator the bound cannot exclude, named
        assert "denominator" in str(exc), (seed, str(exc))
        return "denominator", time.perf_counter() - t0
    took = time.perf_counter() - t0
    assert took < limit, f"scene {seed}: {took:.1f} s"
    (m,) = result.movers
    p = prepare_mover(sc.movers[0])
    tol = sc.playback.tolerance * p.body.size
    missed, false = check_detection(
        p.body.outline, p.motion.poses_at, sc.obstacles, m.collision, tol, 20001
    )
    assert not missed, f"scene {seed}: missed { ({k: v[:3] for k, v in missed.items()}) }"
    assert not false, f"scene {seed}: false contacts {false}"
    return len(m.collision.contacts), took


@pytest.mark.parametrize("seed", range(FAST))
def test_adversarial_scene(seed):
    run_one(seed, limit=20.0)  # generous: the suite shares 2 cores with other jobs


@pytest.mark.slow
@pytest.mark.skipif(not SLOW, reason="set SHAPEMOTION_ADVERSARIAL=N to run N more scenes")
def test_many_adversarial_scenes():
    counts = {"scenes": 0, "refused": 0, "denominator": 0, "contacts": 0}
    worst = 0.0
    for seed in range(FAST, FAST + SLOW):
        out = run_one(seed, limit=30.0)
        if out is None:
            counts["refused"] += 1
            continue
        counts["scenes"] += 1
        what, took = out
        worst = max(worst, took)
        if what == "denominator":
            counts["denominator"] += 1
        else:
            counts["contacts"] += what
    print(f"adversarial: {counts}, slowest {worst:.2f} s")

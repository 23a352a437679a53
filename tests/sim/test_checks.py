"""Checks at the boundary (sim.checks): limits and bad poses."""

from __future__ import annotations

import numpy as np
import pytest

from shapemotion import model
from shapemotion import sim as pb
from sim.helpers import R_SQ, SQUARE, TOL, obstacle, square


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

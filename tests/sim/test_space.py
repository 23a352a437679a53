"""The pymunk space (sim.space): concave obstacles are split, never hulled."""

from __future__ import annotations

import pytest

from shapemotion import model
from shapemotion import sim as pb
from sim.helpers import TOL, obstacle, square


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

"""The clearance (sim.clearance): smallest signed distance over the continuous motion."""

from __future__ import annotations

import math

import pytest

from shapemotion import model
from shapemotion import sim as pb
from sim.helpers import TOL, obstacle, square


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

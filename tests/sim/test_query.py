"""Queries with pymunk's workarounds (sim.query) and their cost."""

from __future__ import annotations

import pytest

from shapemotion import model
from shapemotion import sim as pb
from sim.helpers import TOL, obstacle, square


def test_segment_obstacle_and_collinear_edges():
    # pymunk 7.3's GJK misjudges a segment collinear with a box edge; the query
    # copies are turned by 1e-8 rad to avoid it. The square (still, at x = 0)
    # has its right edge on x = 0.25, like the segment x = 0.25, y in [-5, -3]
    # of radius 0.1: the true gap is 3 - 0.25 - 0.1 = 2.65.
    t = square("sq", (0, 0, 0), (0, 0, 0), samples=2)
    seg = obstacle("seg", model.Segment((0.25, -3.0), (0.25, -5.0), 0.1))
    m = pb.play([t], [seg]).movers[0]
    assert not m.collided
    assert m.clearance.min == pytest.approx(2.65, abs=TOL)
    # a circle whose centre is on the line of the right edge, 1.75 above the
    # corner: gap 1.75 - 0.3 = 1.45 (pymunk alone reports a contact here)
    post = obstacle("post", model.Circle((0.25, 2.0), 0.3))
    m = pb.play([t], [post]).movers[0]
    assert not m.collided
    assert m.clearance.min == pytest.approx(1.45, abs=TOL)


def test_one_query_per_sample_when_nothing_is_near():
    # 2001 samples of the square along y = 0, 4.25 from the only obstacle
    # (5 - 0.5 - 0.25, flat for |x| <= 0.25): the first grid costs one query per
    # sample (a single piece); certifying the clearance to TOL adds, whatever the
    # sample count, about 0.5 / (2·TOL) = 250 on the flat part and as many again
    # where the gap rises slowly off it (≈ U + (|x| − 0.25)²/9.5).
    t = square("sq", (-5, 0, 0), (5, 0, 0), samples=2001)
    m = pb.play([t], [obstacle("far", model.Circle((0, 5), 0.5))]).movers[0]
    assert not m.collided
    assert 2001 <= m.queries <= 2001 + 1000
    assert 4.25 - 1e-7 <= m.clearance.min <= 4.25 + TOL


def test_symmetric_overlap_gets_a_normal():
    # The square centred on a box of the same size: chipmunk's EPA gives a zero normal
    # for this symmetric pair, so the query is repeated at a nudged pose. Any way out
    # is a full side: depth 0.5, along an axis.
    t = square("sq", (1.0, 2.0, 0), (1.0, 2.0, 0), samples=2)
    m = pb.play([t], [obstacle("box", model.Box((0.5, 0.5), center=(1.0, 2.0)))]).movers[0]
    (c,) = m.contacts
    assert c.max_depth == pytest.approx(0.5, abs=1e-12)
    assert sorted(abs(v) for v in c.normal) == [0.0, 1.0]
    assert m.clearance.min == -c.max_depth

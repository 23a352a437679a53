"""What the shipped scenarios claim about their motions (clearances, hits), checked."""

from __future__ import annotations

import numpy as np
import shapely

from scenario.common import (
    ROOT,
)
from shapemotion import geometry
from shapemotion.model import (
    Segment,
)
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.poses import compose, inverse, transform_points
from shapemotion.scenario import (
    load_scenario,
)

# --------------------------------------------------------------------------- physical claims


def _poses(mover, n=2001, **kw):
    verts = geometry.outline(mover.body)
    ell = geometry.inertia_ellipse(verts)
    principal = compose(mover.poses_array, ell.offset)
    e = kw.get("e", mover.e if mover.e is not None else ell.e)
    out = casteljau(
        principal,
        np.linspace(0, 1, n),
        e=e,
        weights=kw.get("weights", mover.weights),
        frame=mover.frame,
    )
    return transform_points(compose(out, inverse(ell.offset)), verts)


def _obstacle(o):
    if isinstance(o.shape, Segment) and o.shape.radius == 0:
        return shapely.LineString([o.shape.a, o.shape.b])
    return shapely.Polygon(geometry.outline(o.shape, 256))


def _clearance(placed, geom) -> float:
    polys = shapely.polygons(placed)
    return float(shapely.distance(polys, geom).min())


def _scenario(stem):
    return load_scenario(ROOT / "scenarios" / f"{stem}.toml")


def test_three_pose_post_e_one_tenth_clears_and_e_one_hits():
    sc = _scenario("three-pose-post")
    post = _obstacle(sc.obstacles[0])
    m = sc.movers[0]
    assert _clearance(_poses(m, e=0.1), post) >= 0.2
    assert _clearance(_poses(m, e=1.0), post) == 0.0


def test_narrow_gap_and_corridor_are_clear():
    for stem, margin in (("narrow-gap", 0.2), ("corridor-bend", 0.3)):
        sc = _scenario(stem)
        placed = _poses(sc.movers[0])
        for o in sc.obstacles:
            assert _clearance(placed, _obstacle(o)) >= margin, (stem, o.name)


def test_l_notch_the_l_clears_the_post_but_its_hull_does_not():
    sc = _scenario("l-notch")
    post = _obstacle(sc.obstacles[0])
    placed = _poses(sc.movers[0])
    assert _clearance(placed, post) >= 0.3
    hulls = shapely.convex_hull(shapely.polygons(placed))
    assert float(shapely.distance(hulls, post).min()) == 0.0


def test_thin_wall_is_stepped_over_by_the_samples_but_crossed():
    sc = _scenario("thin-wall")
    m = sc.movers[0]
    wall = _obstacle(sc.obstacles[0])
    assert m.samples == 5
    assert _clearance(_poses(m, n=m.samples), wall) >= 0.5
    assert _clearance(_poses(m), wall) == 0.0


def test_crates_are_in_the_pushers_way():
    sc = _scenario("crates")
    placed = _poses(sc.movers[0])
    start = shapely.Polygon(placed[0])
    for p in sc.props:
        crate = shapely.Polygon(geometry.outline(p.shape))
        assert start.distance(crate) > 0.5  # not touching at the start
        assert _clearance(placed, crate) == 0.0  # but pushed later

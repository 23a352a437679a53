import numpy as np
import pytest

from shapemotion.model import Box, Mover, Overrides, PolygonShape, Scenario
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.poses import compose
from shapemotion.pipeline import _deviation_from_bezier, apply_overrides, body_info, prepare_mover

DEG = np.pi / 180
L_SHAPE = PolygonShape(vertices=((0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)))


def _mover(**kw):
    base = dict(
        name="m",
        body=Box(size=(4.0, 0.4)),
        poses=((2.0, 4.0, 0.0), (8.0, 15.0, -30 * DEG), (20.0, 10.0, -60 * DEG)),
        weights=(1.0, 1.0, 1.0),
    )
    return Mover(**(base | kw))


def test_box_body_is_its_own_principal_frame():
    # 4 x 0.4 box: mean u² = 16/12, mean v² = 0.16/12, so a = 2·sqrt(4/3), b = a/10.
    b = body_info(Box(size=(4.0, 0.4)))
    assert b.a == pytest.approx(2 * np.sqrt(4 / 3), rel=1e-12)
    assert b.e == pytest.approx(0.1, rel=1e-12)
    assert b.offset == pytest.approx((0, 0, 0), abs=1e-12)
    assert b.size == pytest.approx(2 * np.hypot(2, 0.2), rel=1e-12)


def test_l_shape_offset_is_centroid_and_diagonal_axis():
    # L = 3x1 bar + 1x2 bar: area 5, centroid ((1.5·3 + 0.5·2)/5, same) = (1.1, 1.1) by symmetry
    # about y = x; the major axis lies along the symmetry line's normal or itself.
    b = body_info(L_SHAPE)
    assert b.area == pytest.approx(5.0)
    assert b.offset[:2] == pytest.approx((1.1, 1.1), abs=1e-12)
    assert abs(abs(b.offset[2]) - 45 * DEG) < 1e-9
    # In the principal frame the outline's first moments vanish and the axes are principal.
    from shapemotion.geometry import polygon_moments

    area, centroid, cov = polygon_moments(b.outline)
    assert area == pytest.approx(5.0)
    assert centroid == pytest.approx((0, 0), abs=1e-12)
    assert abs(cov[0, 1]) < 1e-12 and cov[0, 0] >= cov[1, 1]
    assert b.convex_pieces == 2


def test_body_poses_round_trip_through_the_principal_frame():
    m = _mover(body=L_SHAPE)
    p = prepare_mover(m)
    np.testing.assert_allclose(p.motion.control, compose(m.poses_array, np.array(p.body.offset)))
    ends = p.motion.body_poses_at(np.array([0.0, 1.0]))
    np.testing.assert_allclose(ends, m.poses_array[[0, -1]], atol=1e-12)


def test_e_source_and_overrides():
    sc = Scenario(name="t", movers=(_mover(), _mover(name="n", e=0.5)))
    p = [prepare_mover(m) for m in sc.movers]
    assert (p[0].motion.e_source, p[1].motion.e_source) == ("body", "file")
    assert p[0].motion.e == pytest.approx(0.1)
    new = apply_overrides(sc, Overrides(e=0.3, mover="n", weights=(1, 5, 1)))
    assert new.movers[0] == sc.movers[0]
    assert (new.movers[1].e, new.movers[1].weights) == (0.3, (1.0, 5.0, 1.0))


def test_e_source_says_where_e_came_from_in_a_run():
    # m: e from its box shape; n: e = 0.5 written in the scenario; an override of n's e
    # (and only n's) makes it "override" while m keeps "body".
    from shapemotion.pipeline import run_scenario

    sc = Scenario(name="t", movers=(_mover(), _mover(name="n", e=0.5)))
    sources = [m.motion.e_source for m in run_scenario(sc, measures=False).movers]
    assert sources == ["body", "file"]
    run = run_scenario(sc, Overrides(e=0.3, mover="n"), measures=False)
    assert [(m.motion.e_source, m.motion.e) for m in run.movers] == [
        ("body", pytest.approx(0.1)),
        ("override", 0.3),
    ]
    run = run_scenario(sc, Overrides(e=0.7), measures=False)
    assert [m.motion.e_source for m in run.movers] == ["override", "override"]


@pytest.mark.parametrize(
    "ov, match",
    [
        (Overrides(mover="zz"), "overrides.mover: no mover named 'zz'"),
        (Overrides(weights=(1, 1)), "overrides.weights: mover 'm' has 3 control poses, got 2"),
        (Overrides(weights=(1, -1, 1)), r"overrides.weights\[1\]: must be > 0"),
        (Overrides(e=2.0), "axes are swapped"),
        (Overrides(samples=1), "overrides.samples: must be in"),
        (Overrides(tolerance=0.0), "overrides.tolerance"),
        (Overrides(tolerance=1e-12), r"overrides.tolerance: must be in \[1e-09, 1\)"),
    ],
)
def test_bad_overrides(ov, match):
    with pytest.raises(ValueError, match=match):
        apply_overrides(Scenario(name="t", movers=(_mover(),)), ov)


def test_deviation_from_bezier_is_zero_at_e_one_and_matches_brute_force():
    assert _deviation_from_bezier(prepare_mover(_mover(e=1.0)).motion)[0] < 1e-12
    motion = prepare_mover(_mover(e=0.1)).motion
    dev, s_dev = _deviation_from_bezier(motion)
    s = np.linspace(0, 1, 200001)
    brute = np.hypot(*(casteljau(motion.control, s, e=0.1)[:, :2] - motion.bezier_at(s)[:, :2]).T)
    assert dev == pytest.approx(brute.max(), rel=1e-9)
    assert dev >= brute.max() - 1e-12
    assert s_dev == pytest.approx(s[np.argmax(brute)], abs=1e-4)


def test_prop_paths_carry_each_crate_to_its_final_pose():
    from conftest import SCENARIOS
    from shapemotion.geometry import outline, polygon_moments
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    sc = load_scenario(SCENARIOS / "crates.toml")
    result = run_scenario(sc, measures=False)
    assert len(result.prop_paths) == len(sc.props) > 0
    for prop, pr, (s, transforms) in zip(sc.props, result.props, result.prop_paths, strict=True):
        assert s[0] == 0.0 and s[-1] == pytest.approx(1.0)
        np.testing.assert_array_equal(transforms[0], [0, 0, 0])
        # playback puts a prop's body at its area centroid with angle 0
        _, centroid, _ = polygon_moments(outline(prop.shape))
        start = np.array([centroid[0], centroid[1], 0.0])
        end = compose(transforms[-1], start)
        np.testing.assert_allclose(end, pr.final_pose, atol=1e-9)
        assert pr.touched_by_mover and pr.moved and pr.displacement > 1.0
        moved = np.hypot(end[0] - start[0], end[1] - start[1])
        assert moved == pytest.approx(pr.displacement, rel=1e-9)


def test_overlap_ignores_only_obstacles_that_cannot_overlap():
    # A plank crossing a row of posts, with a crowd of posts far away: the filtered overlap
    # must equal the overlap with every obstacle.
    from shapemotion import measure as swept
    from shapemotion.geometry import shape_bounds
    from shapemotion.model import Circle, Obstacle
    from shapemotion.pipeline import _overlap

    p = prepare_mover(_mover(e=0.1))
    region = swept.swept_region(p.body.outline, p.motion.poses_at)
    obs = [Obstacle(f"n{k}", Circle((4.0 + 3 * k, 8.0), 0.6)) for k in range(5)]
    obs += [Obstacle(f"f{k}", Circle((100.0 + k, -50.0), 0.3)) for k in range(50)]
    bounds = np.array([shape_bounds(o.shape)[:4] for o in obs])
    fast = _overlap(swept, region, obs, bounds)
    full = swept.swept_overlap_area(region, [swept.obstacle_geometry(o.shape) for o in obs])
    assert fast == pytest.approx(full, rel=1e-12) and fast > 0

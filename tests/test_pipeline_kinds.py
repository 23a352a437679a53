"""pipeline with every motion kind (issue 14): MotionSpec, the e = 1 reference, peaks.

Kept apart from tests/test_pipeline.py (same module) so the B-spline / keyframe cases
and their independent references read together.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BSpline, CubicHermiteSpline

from shapemotion.errors import InputError
from shapemotion.model import Box, Mover, Overrides, Playback, Scenario
from shapemotion.pipeline import apply_overrides, peak_speeds, prepare_mover, run_scenario

DEG = np.pi / 180
POSES = (
    (0.0, 0.0, 0.0),
    (5.0, 3.0, 30 * DEG),
    (10.0, -1.0, 50 * DEG),
    (15.0, 2.0, 20 * DEG),
    (20.0, 0.0, 80 * DEG),
    (25.0, 3.0, 60 * DEG),
)
W6 = (1.0, 2.0, 0.5, 1.5, 1.0, 0.8)


def _mover(**kw):
    base = dict(name="m", body=Box(size=(4.0, 0.4)), poses=POSES, weights=(1.0,) * 6, samples=21)
    return Mover(**(base | kw))


def test_bspline_with_bezier_knots_runs_as_the_bezier_mover():
    # Degree n = 5 with 6 zeros and 6 ones: the B-spline motion is the Bézier one
    # (docs/math.md); the run's numbers must agree, through every frame.
    for frame in ("start", "world", "pair"):
        bez = prepare_mover(_mover(weights=W6, frame=frame)).motion
        bsp = prepare_mover(
            _mover(
                weights=W6, frame=frame, motion="bspline", degree=5, knots=(0.0,) * 6 + (1.0,) * 6
            )
        ).motion
        s = np.linspace(0, 1, 57)
        np.testing.assert_allclose(bsp.poses_at(s), bez.poses_at(s), atol=1e-12)
        np.testing.assert_allclose(bsp.bezier_at(s), bez.bezier_at(s), atol=1e-12)
        assert bsp.degree == bez.degree == 5


def test_bspline_reference_is_scipys_rational_bspline():
    # At e = 1 the motion is the rational B-spline of (x, y, θ): scipy's BSpline on the
    # homogeneous coordinates (w·P, w), an independent evaluation.
    knots = (0, 0, 0, 0.2, 0.45, 0.7, 1, 1, 1)
    spec = prepare_mover(_mover(weights=W6, motion="bspline", degree=2, knots=knots)).motion
    s = np.linspace(0, 1, 101)
    w = np.asarray(W6)
    hom = BSpline(np.asarray(knots, float), np.column_stack([w[:, None] * spec.control, w]), 2)
    h = hom(s)
    np.testing.assert_allclose(spec.bezier_at(s), h[:, :3] / h[:, 3:], atol=1e-11)
    assert spec.degree == 2 and spec.knot_vector == tuple(float(k) for k in knots)
    # clamped uniform knots by default: 6 poses, degree 3 -> interior 1/3, 2/3
    dflt = prepare_mover(_mover(motion="bspline")).motion
    assert dflt.knot_vector == pytest.approx((0, 0, 0, 0, 1 / 3, 2 / 3, 1, 1, 1, 1))


def test_through_reference_is_the_catmull_rom_spline():
    # At e = 1: the cubic Hermite spline of (x, y, θ) through the keyframes at s = i/5
    # with Catmull-Rom tangents (P_{i+1} − P_{i−1})/2 per step, one-sided at the ends;
    # per unit of s they are 5 times that. scipy's CubicHermiteSpline is the reference.
    spec = prepare_mover(_mover(motion="through")).motion
    k = spec.control
    tan = np.empty_like(k)
    tan[0], tan[-1] = k[1] - k[0], k[-1] - k[-2]
    tan[1:-1] = (k[2:] - k[:-2]) / 2
    ref = CubicHermiteSpline(np.arange(6) / 5, k, 5 * tan)
    s = np.linspace(0, 1, 101)
    np.testing.assert_allclose(spec.bezier_at(s), ref(s), atol=1e-11)
    assert spec.degree == 3


@pytest.mark.parametrize("kind", ["bezier", "bspline", "through"])
def test_derivatives_match_central_differences(kind):
    weights = (1.0,) * 6 if kind == "through" else W6
    spec = prepare_mover(_mover(weights=weights, motion=kind, e=0.3, frame="pair")).motion
    s = np.array([0.13, 0.41, 0.77])  # inside spans / segments: the motion is smooth there
    h = 1e-5
    d = spec.derivatives_at(s, 2)
    fd1 = (spec.poses_at(s + h) - spec.poses_at(s - h)) / (2 * h)
    fd2 = (spec.poses_at(s + h) - 2 * spec.poses_at(s) + spec.poses_at(s - h)) / h**2
    np.testing.assert_allclose(d[0], spec.poses_at(s), atol=1e-12)
    np.testing.assert_allclose(d[1], fd1, rtol=1e-7, atol=1e-6)
    np.testing.assert_allclose(d[2], fd2, rtol=1e-3, atol=1e-2)
    np.testing.assert_array_equal(spec.velocity_at(s), d[1])


def test_peak_speed_of_a_plank_turning_in_place():
    # Two poses at the same centre, θ from 0 to 90°, equal weights: θ = 90° s exactly
    # and the centre stays (f_x, f_y multiply a zero translation). In 2 s the plank
    # turns at 45 °/s; its corners, √(2² + 0.2²) from the centre, move at (π/4)·√4.04.
    m = _mover(poses=((3.0, 1.0, 0.0), (3.0, 1.0, 90 * DEG)), weights=(1.0, 1.0))
    p = prepare_mover(m)
    pk = peak_speeds(p.motion, p.body.outline, 2.0)
    assert pk.angular_speed_deg == pytest.approx(45.0, rel=1e-12)
    assert pk.angular_speed_s == 0.0  # constant: the first s wins
    assert pk.speed == pytest.approx(np.pi / 4 * np.sqrt(4.04), rel=1e-12)


@pytest.mark.parametrize("kind", ["bezier", "bspline", "through"])
def test_peak_speed_bounds_every_vertex_chord_speed(kind):
    # Independent: the speeds of every outline vertex from second-order differences
    # of its world positions on a fine grid (no derivatives of the motion; one-sided
    # at the ends, where these peaks lie) reach the peak to O(h²) and never beat it.
    weights = (1.0,) * 6 if kind == "through" else W6
    p = prepare_mover(_mover(weights=weights, motion=kind, e=0.2))
    duration = 3.0
    pk = peak_speeds(p.motion, p.body.outline, duration)
    s = np.linspace(0, 1, 40001)
    q = p.motion.poses_at(s)
    c, sn = np.cos(q[:, 2:3]), np.sin(q[:, 2:3])
    vx = q[:, 0:1] + c * p.body.outline[:, 0] - sn * p.body.outline[:, 1]
    vy = q[:, 1:2] + sn * p.body.outline[:, 0] + c * p.body.outline[:, 1]
    fd = (
        np.hypot(np.gradient(vx, s, axis=0, edge_order=2), np.gradient(vy, s, axis=0, edge_order=2))
        / duration
    )
    assert fd.max() <= pk.speed * (1 + 1e-6)
    assert fd.max() == pytest.approx(pk.speed, rel=1e-6)
    turn = np.abs(np.gradient(q[:, 2], s, edge_order=2)) / duration
    assert np.rad2deg(turn.max()) == pytest.approx(pk.angular_speed_deg, rel=1e-6)


def test_run_reports_peaks_and_kind():
    sc = Scenario(
        name="k", movers=(_mover(motion="bspline", degree=2),), playback=Playback(duration=2.0)
    )
    res = run_scenario(sc, measures=False)
    mr = res.movers[0]
    assert mr.motion.kind == "bspline" and mr.peaks is not None
    pk = peak_speeds(mr.motion, mr.body.outline, 2.0)
    assert mr.peaks == pk


def test_weights_override_refused_for_through():
    sc = Scenario(name="k", movers=(_mover(motion="through"),))
    with pytest.raises(InputError, match=r'overrides.weights: mover \'m\' has motion "through"'):
        apply_overrides(sc, Overrides(weights=(1,) * 6))

"""fit_motion: recovery, the e = 1 identity with linear least squares, the object norm."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import make_lsq_spline

from conftest import SCENARIOS
from shapemotion.fit import averaged_knots, fit_motion, parameters
from shapemotion.motion import bspline, casteljau, shape_distance


def _control(rng, count, turn=0.6):
    return np.column_stack(
        [
            np.cumsum(rng.uniform(0.5, 2.0, count)),
            rng.uniform(-1.5, 1.5, count),
            np.cumsum(rng.uniform(-turn, turn, count)),
        ]
    )


def _knots(rng, count, degree):
    inner = np.sort(rng.uniform(0.08, 0.92, count - degree - 1))
    return np.r_[np.zeros(degree + 1), inner, np.ones(degree + 1)]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("frame", ["start", "pair"])
def test_recovers_a_known_bspline_with_its_weights_at_the_true_parameters(seed, frame):
    """Poses sampled from a shape-dependent B-spline (random control poses, e, weights):
    kind, degree, knots, count and parameters match, so an exact fit exists; the weights
    start at 1 and are fitted too."""
    rng = np.random.default_rng(seed)
    count, degree, e = 7, 3, float(rng.uniform(0.1, 0.9))
    ctrl, knots = _control(rng, count), _knots(rng, count, degree)
    w = rng.uniform(0.6, 1.6, count)
    s = np.r_[0.0, np.sort(rng.uniform(0, 1, 38)), 1.0]
    poses = bspline(ctrl, s, e=e, weights=w, degree=degree, knots=knots, frame=frame)
    res = fit_motion(
        poses,
        a=2.0,
        b=2.0 * e,
        controls=count,
        degree=degree,
        knots=knots,
        frame=frame,
        parametrize="given",
        params=s,
        fit_weights=True,
        compare=False,
    )
    assert res.rms_norm < 1e-8
    # the motion is recovered; so are its control data, weights up to a common factor
    np.testing.assert_allclose(res.control, ctrl, atol=1e-7)
    np.testing.assert_allclose(res.weights / res.weights[0], w / w[0], rtol=1e-7)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_recovers_with_objectnorm_parameters_refined_to_the_foot_points(seed):
    """The same without the parameters: they start as cumulative object-norm distance
    and must be found by the foot-point refinement (the sampling is uniform in s, which
    the object-norm parametrisation does not reproduce)."""
    rng = np.random.default_rng(5 + seed)
    count, degree, e = 7, 3, float(rng.uniform(0.1, 1.0))
    ctrl = _control(rng, count, turn=0.5)
    w = rng.uniform(0.7, 1.4, count)
    knots = np.r_[np.zeros(4), np.linspace(0, 1, count - 2)[1:-1], np.ones(4)]
    s = np.linspace(0, 1, 30)
    poses = bspline(ctrl, s, e=e, weights=w, degree=degree, knots=knots)
    res = fit_motion(poses, a=2.0, b=2.0 * e, controls=count, knots=knots, weights=w, compare=False)
    assert res.rms_norm < 1e-8
    np.testing.assert_allclose(res.params, s, atol=1e-7)


def test_recovers_a_bezier_motion():
    rng = np.random.default_rng(11)
    ctrl = _control(rng, 5)
    s = np.linspace(0, 1, 25)
    poses = casteljau(ctrl, s, e=0.2)
    res = fit_motion(
        poses, a=3.0, b=0.6, kind="bezier", controls=5, parametrize="given", params=s, compare=False
    )
    assert res.degree == 4 and res.rms_norm < 1e-8
    np.testing.assert_allclose(res.poses_at(s), poses, atol=1e-8)


def _lsq_case(seed=4):
    rng = np.random.default_rng(seed)
    n, count, degree = 40, 8, 3
    s = np.r_[0.0, np.sort(rng.uniform(0, 1, n - 2)), 1.0]
    knots = averaged_knots(s, count, degree)
    truth = make_lsq_spline(s, _control(rng, n), knots, k=degree)(s)  # θ on a spline
    noisy = truth + np.column_stack([rng.normal(0, 0.2, (n, 2)), np.zeros(n)])
    return s, knots, count, degree, noisy


def test_at_e1_the_xytheta_fit_is_scipys_linear_least_squares_spline():
    """At e = 1 with equal weights every blend is linear, so the motion is the
    polynomial B-spline Σ N_j(s) c_j of (x, y, θ), and with the parameters fixed and the
    ends free the "xytheta" metric (unit weights) is exactly the linear least-squares
    problem scipy's make_lsq_spline solves, component by component."""
    s, knots, count, degree, poses = _lsq_case()
    poses[:, 2] += np.random.default_rng(0).normal(0, 0.3, poses.shape[0])
    ref = make_lsq_spline(s, poses, knots, k=degree)
    res = fit_motion(
        poses,
        a=1.0,
        b=1.0,
        e=1.0,
        controls=count,
        degree=degree,
        knots=knots,
        parametrize="given",
        params=s,
        free_ends=True,
        metric="xytheta",
        compare=False,
    )
    np.testing.assert_allclose(res.control, ref.c, rtol=0, atol=1e-9)


def test_at_e1_the_object_norm_fit_is_scipys_when_the_angles_lie_on_a_spline():
    """Which angle weighting makes the object-norm problem the linear one: at e = 1 the
    components decouple, Σ dx² + Σ dy² + (a² + b²) Σ sin²(Δθ/2), so x and y are the
    linear least-squares fit for *any* a, b, and the angle part has the same minimiser
    as Σ Δθ² whenever that minimum is zero (here: θ data on a spline of these knots;
    in general only to first order, sin²(Δθ/2) ≈ Δθ²/4, i.e. the metric "xytheta" with
    angle_scale sqrt(a² + b²)/2). Noise on x and y only, so the fit is not trivial."""
    s, knots, count, degree, poses = _lsq_case(seed=8)
    ref = make_lsq_spline(s, poses, knots, k=degree)
    for a, b in [(1.0, 1.0), (5.0, 5.0)]:
        res = fit_motion(
            poses,
            a=a,
            b=b,
            e=1.0,
            controls=count,
            degree=degree,
            knots=knots,
            parametrize="given",
            params=s,
            free_ends=True,
            compare=False,
        )
        np.testing.assert_allclose(res.control, ref.c, rtol=0, atol=1e-9)


def _plank_keyframes():
    d = np.loadtxt(SCENARIOS / "fit-plank-keyframes.csv", delimiter=",", skiprows=1)
    return np.column_stack([d[:, 0], d[:, 1], np.deg2rad(d[:, 2])])


def test_object_norm_fit_beats_the_unit_weight_xytheta_fit_on_the_shipped_plank():
    """The shipped 4 x 0.4 plank through keyframes with large turns (600° in steps of
    40-70°): its principal frame is its own frame (a box centred on the origin, long
    side along x), a = 4/sqrt(3), b = a/10 (mean u² = a²/4 = 4²/12). With 5 control poses
    the gain is about 10 % (docs/fit.md); the test asks only for a gain at 5, 6 and 7."""
    a = 4.0 / np.sqrt(3.0)
    poses = _plank_keyframes()
    for controls in (5, 6, 7):
        res = fit_motion(poses, a=a, b=a / 10, controls=controls)
        base = res.baseline
        assert base is not None and base.metric == "xytheta"
        assert res.rms_norm < base.rms_norm
        # the baseline's residuals are reported in the object norm too
        np.testing.assert_allclose(
            base.residual_norm, shape_distance(base.fitted, poses, a, a / 10), rtol=1e-12
        )


def test_end_poses_are_matched_exactly_unless_free_ends():
    poses = _plank_keyframes()
    res = fit_motion(poses, a=2.0, b=0.2, controls=5, compare=False)
    assert res.params[0] == 0.0 and res.params[-1] == 1.0
    assert np.array_equal(res.fitted[[0, -1]], poses[[0, -1]])
    free = fit_motion(poses, a=2.0, b=0.2, controls=5, free_ends=True, compare=False)
    assert not np.array_equal(free.fitted[[0, -1]], poses[[0, -1]])
    assert free.objective < res.objective  # fewer constraints, a lower minimum


def test_default_controls_interpolate_every_pose():
    poses = _plank_keyframes()
    res = fit_motion(poses, a=2.0, b=0.2, compare=False)
    assert res.control.shape[0] == poses.shape[0]
    assert res.max_norm < 1e-9


def test_a_pose_weight_pulls_the_fit_to_that_pose():
    poses = _plank_keyframes()
    plain = fit_motion(poses, a=2.0, b=0.2, controls=5, compare=False)
    i = int(np.argmax(plain.residual_norm[1:-1])) + 1
    omega = np.ones(poses.shape[0])
    omega[i] = 50.0
    heavy = fit_motion(poses, a=2.0, b=0.2, controls=5, pose_weights=omega, compare=False)
    assert heavy.residual_norm[i] < 0.5 * plain.residual_norm[i]


def test_exact_and_finite_difference_jacobians_reach_the_same_fit():
    poses = _plank_keyframes()
    kw = {"a": 2.0, "b": 0.2, "controls": 6, "compare": False}
    exact = fit_motion(poses, **kw)
    numeric = fit_motion(poses, jacobian="2-point", **kw)
    np.testing.assert_allclose(exact.objective, numeric.objective, rtol=1e-6)
    np.testing.assert_allclose(exact.fitted, numeric.fitted, atol=1e-4)


def test_object_norm_parameters_by_hand():
    # steps: (3, 4, 0) -> D = 5; a pure half turn -> D² = (a² + b²) sin²(90°) = 5
    p = np.array([[0.0, 0, 0], [3, 4, 0], [3, 4, np.pi]])
    s = parameters(p, "objectnorm", a=2.0, b=1.0)
    np.testing.assert_allclose(s, [0.0, 5 / (5 + np.sqrt(5)), 1.0], rtol=1e-15)
    np.testing.assert_allclose(
        parameters(p, "chord", a=2.0, b=1.0), [0.0, 5 / (5 + np.pi), 1.0], rtol=1e-15
    )


def test_averaged_knots_leave_a_parameter_in_every_span():
    """Schoenberg–Whitney: each knot span holds a parameter, so at e = 1 the least
    squares problem has full rank (checked directly)."""
    from scipy.interpolate import BSpline

    rng = np.random.default_rng(2)
    for m, count, degree in [(50, 12, 3), (9, 9, 3), (30, 6, 2), (200, 12, 5)]:
        s = np.r_[0.0, np.sort(rng.uniform(0, 1, m - 2)), 1.0]
        t = averaged_knots(s, count, degree)
        basis = BSpline.design_matrix(s, t, degree).toarray()
        assert np.linalg.matrix_rank(basis) == count


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"controls": 12}, "controls: 12 control poses need at least 12 given poses|poses: 12"),
        ({"controls": 3}, "degree 3 needs at least 4"),
        ({"e": 1.5}, "e: must be in"),
        ({"kind": "through"}, "kind: must be one of"),
        ({"parametrize": "given"}, "params: parametrize='given' needs"),
        ({"pose_weights": [1.0] * 10 + [-1.0]}, r"pose_weights\[10\]"),
    ],
)
def test_bad_arguments_name_the_argument(kw, message):
    with pytest.raises(ValueError, match=message):
        fit_motion(_plank_keyframes(), a=2.0, b=0.2, compare=False, **kw)


def test_duplicate_consecutive_poses_are_refused_under_objectnorm():
    poses = _plank_keyframes()
    dup = np.insert(poses, 4, poses[3], axis=0)
    with pytest.raises(ValueError, match=r"poses\[4\]: equal to poses\[3\]"):
        fit_motion(dup, a=2.0, b=0.2, controls=5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_rigid_change_of_world_frame_moves_the_fit_with_it(seed):
    """Eq. (5) is invariant under rigid motions, frame "start" is equivariant, the
    object-norm parameters do not change and the linear start fit rotates with the data,
    so fitting the moved poses gives the moved fit (a check no single formula gives)."""
    from shapemotion.motion import compose

    rng = np.random.default_rng(seed)
    g = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-np.pi, np.pi)])
    poses = _plank_keyframes()
    kw = {"a": 2.0, "b": 0.3, "controls": 6, "compare": False}
    res = fit_motion(poses, **kw)
    moved = fit_motion(compose(g, poses), **kw)
    np.testing.assert_allclose(moved.params, res.params, atol=1e-7)
    np.testing.assert_allclose(moved.control, compose(g, res.control), atol=1e-6)
    np.testing.assert_allclose(moved.residual_norm, res.residual_norm, atol=1e-8)

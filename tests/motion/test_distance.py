import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion.motion.distance import (
    converged_length,
    object_norm_length,
    path_length,
    shape_distance,
    shape_distance_components,
)
from shapemotion.motion.poses import vertices_at

pose = st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-7, 7))
axes = st.tuples(st.floats(0.1, 5), st.floats(0.05, 1)).map(lambda t: (t[0], t[0] * t[1]))


@given(pose, pose, axes)
def test_components_add_up_eq6(p0, p1, ab):
    a, b = ab
    du, dv = shape_distance_components(p0, p1, a, b)
    assert du**2 + dv**2 == pytest.approx(shape_distance(p0, p1, a, b) ** 2, rel=1e-10)


@given(pose, pose, axes)
def test_eq5_is_eq3_with_eq4_radii(p0, p1, ab):
    # Eq. (3): D² = d² + 4k² sin²(θ/2) with k² = k_u² + k_v² = (a² + b²)/4 (Eq. 4).
    a, b = ab
    d2 = (p1[0] - p0[0]) ** 2 + (p1[1] - p0[1]) ** 2
    k2 = (a**2 + b**2) / 4
    want = np.sqrt(d2 + 4 * k2 * np.sin((p1[2] - p0[2]) / 2) ** 2)
    assert shape_distance(p0, p1, a, b) == pytest.approx(want, rel=1e-12, abs=1e-12)


def _ellipse_points(a, b, n=801):
    # Midpoint grid over a solid ellipse: its inertia ellipse is itself (semi-axes a, b).
    u = (np.arange(n) + 0.5) / n * 2 * a - a
    v = (np.arange(n) + 0.5) / n * 2 * b - b
    uu, vv = np.meshgrid(u, v)
    inside = (uu / a) ** 2 + (vv / b) ** 2 <= 1
    return np.stack([uu[inside], vv[inside]], axis=1)


@pytest.mark.parametrize("p1", [(0.7, -0.4, 2.1), (3.0, 1.0, -0.6), (0.0, 0.0, np.pi)])
def test_components_match_dense_integration_eq7(p1):
    # Eq. (7) by brute force: mean squared displacement along U1 and V1 over the body's points.
    a, b = 2.0, 0.6
    p0 = np.array([1.0, -2.0, 0.4])
    pts = _ellipse_points(a, b)
    w0 = vertices_at([p0], pts)[0]
    w1 = vertices_at([p1], pts)[0]
    delta = w1 - w0
    u_axis = np.array([np.cos(p0[2]), np.sin(p0[2])])
    v_axis = np.array([-np.sin(p0[2]), np.cos(p0[2])])
    du2 = np.mean((delta @ u_axis) ** 2)
    dv2 = np.mean((delta @ v_axis) ** 2)
    du, dv = shape_distance_components(p0, p1, a, b)
    assert du**2 == pytest.approx(du2, rel=2e-3, abs=1e-4)
    assert dv**2 == pytest.approx(dv2, rel=2e-3, abs=1e-4)


def test_batches_broadcast():
    p0 = np.zeros((4, 3))
    p1 = np.array([[3, 4, 0], [0, 0, np.pi], [1, 0, 0], [0, 0, 0]])
    # Half turn: sin²(π/2) = 1, so D² = a² + b² = 5.
    np.testing.assert_allclose(shape_distance(p0, p1, 2.0, 1.0), [5, np.sqrt(5), 1, 0])


def test_translation_length_is_its_length():
    s = np.linspace(0, 1, 101)
    poses = np.stack([3 * s, 4 * s, 0 * s], axis=1)
    assert object_norm_length(poses, 2.0, 0.2) == pytest.approx(5.0, rel=1e-14)
    assert path_length(poses) == pytest.approx(5.0, rel=1e-14)


def test_rotation_length_converges_to_polar_radius_of_gyration():
    # Each step contributes sqrt(a²+b²)·|sin(Δθ/2)| -> k·|Θ| with k = sqrt(a²+b²)/2.
    a, b, big_theta = 2.0, 0.2, 1.5 * np.pi
    k = np.sqrt(a**2 + b**2) / 2

    def poses_at(s):
        return np.stack([0 * s, 0 * s, big_theta * s], axis=1)

    errs = []
    for n in (11, 21, 41, 81):
        errs.append(k * big_theta - object_norm_length(poses_at(np.linspace(0, 1, n)), a, b))
    assert all(e > 0 for e in errs)  # chords under-estimate the arc
    ratios = [e0 / e1 for e0, e1 in itertools.pairwise(errs)]
    assert all(3.9 < r < 4.1 for r in ratios)  # second-order convergence
    value, change, _ = converged_length(poses_at, lambda p: object_norm_length(p, a, b))
    assert value == pytest.approx(k * big_theta, rel=1e-9)
    assert change <= 1e-10 * value


@pytest.mark.parametrize(
    "a, b, match",
    [
        (1.0, 2.0, "b: must be <= a"),
        (0.0, 0.0, "a: must be a finite number > 0"),
        (1.0, -1.0, "b: must be a finite number > 0"),
        (np.nan, 1.0, "a: must be"),
    ],
)
def test_bad_axes(a, b, match):
    with pytest.raises(ValueError, match=match):
        shape_distance([0, 0, 0], [1, 1, 1], a, b)


def test_bad_poses():
    with pytest.raises(ValueError, match=r"p1: expected shape \(N, 3\)"):
        shape_distance([0, 0, 0], [1, 1], 1.0, 1.0)


def test_converged_lengths_equal_separate_calls():
    # One sampling per level for several lengths: each must stop where its own call stops.
    from shapemotion.motion.casteljau import casteljau
    from shapemotion.motion.distance import converged_lengths

    ctrl = np.array([[2, 4, 0], [8, 15, -0.5], [20, 10, -1.0]])

    def poses_at(s):
        return casteljau(ctrl, s, e=0.1)

    fns = [path_length, lambda p: object_norm_length(p, 2.0, 0.2)]
    joint = converged_lengths(poses_at, fns)
    assert joint == [converged_length(poses_at, f) for f in fns]

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from motion._motion_helpers import FRAMES, random_control
from shapemotion.motion import catmull_rom_tangents, compose, through
from shapemotion.motion.through import segment_controls


def hermite(keys, tangents, s):
    """Classical cubic Hermite of (x, y, θ) on keyframe i at s = i/m, written out."""
    m = len(keys) - 1
    j = np.minimum((s * m).astype(int), m - 1)
    u = (s * m - j)[:, None]
    h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
    h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
    return h00 * keys[j] + h10 * tangents[j] + h01 * keys[j + 1] + h11 * tangents[j + 1]


def test_catmull_rom_tangents_by_hand():
    keys = np.array([[0.0, 0, 0], [2, 2, 1], [6, 0, 1], [8, 4, 3]])
    # ends: P1 − P0 and P3 − P2; inside: (P2 − P0)/2 = (3, 0, 0.5), (P3 − P1)/2 = (3, 1, 1)
    assert catmull_rom_tangents(keys).tolist() == [[2, 2, 1], [3, 0, 0.5], [3, 1, 1], [2, 4, 2]]


@pytest.mark.parametrize("frame", FRAMES)
def test_e_one_is_catmull_rom(frame):
    rng = np.random.default_rng(11)
    for m in (1, 2, 5, 9):
        keys = random_control(rng, m + 1)
        s = np.r_[rng.uniform(0, 1, 300), np.arange(m + 1) / m]
        want = hermite(keys, catmull_rom_tangents(keys), s)
        np.testing.assert_allclose(
            through(keys, s, e=1.0, frame=frame), want, rtol=1e-12, atol=1e-12 * np.abs(keys).max()
        )
        # explicit tangents too
        tan = rng.normal(0, 2, keys.shape)
        np.testing.assert_allclose(
            through(keys, s, e=1.0, frame=frame, tangents=tan),
            hermite(keys, tan, s),
            atol=1e-11 * np.abs(keys).max(),
        )


@given(
    st.integers(1, 8),
    st.floats(0.05, 1.0),
    st.integers(0, 2**32 - 1),
    st.sampled_from(FRAMES),
    st.booleans(),
)
def test_passes_keyframes_and_is_c1_at_joins(m, e, seed, frame, explicit):
    rng = np.random.default_rng(seed)
    keys = random_control(rng, m + 1, turn=1.2)
    tan = rng.normal(0, 1.5, keys.shape) if explicit else None
    sk = np.arange(m + 1) / m
    np.testing.assert_allclose(
        through(keys, sk, e=e, frame=frame, tangents=tan),
        keys,
        rtol=0,
        atol=1e-12 * np.abs(keys).max(),
    )
    # Velocity at each join from the segment on the left (its u = 1 end, reached
    # at the float just below j/m) and on the right (u = 0); both equal m·tangent.
    want = m * (catmull_rom_tangents(keys) if tan is None else tan)
    joins = sk[1:-1]
    left = through(keys, np.nextafter(joins, 0), e=e, frame=frame, tangents=tan, order=2)
    right = through(keys, joins, e=e, frame=frame, tangents=tan, order=1)[1]
    # the left value is one ulp of s early: correct it with its own second derivative
    left_v = left[1] + left[2] * (joins - np.nextafter(joins, 0))[:, None]
    scale = np.abs(want).max() + 1.0
    np.testing.assert_allclose(left_v, right, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(right, want[1:-1], rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("frame", FRAMES)
def test_moving_one_keyframe_changes_only_two_segments_each_side(frame):
    rng = np.random.default_rng(5)
    m = 8
    keys = random_control(rng, m + 1)
    s = np.linspace(0, 1, 1601)
    base = through(keys, s, e=0.2, frame=frame)
    for i in range(m + 1):
        moved = keys.copy()
        moved[i] += [0.5, 0.3, -0.2]
        out = through(moved, s, e=0.2, frame=frame)
        # keyframe i enters the tangents at i − 1 and i + 1, so segments i−2 … i+1
        outside = (s < (i - 2) / m) | (s > (i + 2) / m)
        np.testing.assert_array_equal(out[outside], base[outside])


@given(st.floats(0.05, 1.0), st.integers(0, 2**32 - 1))
def test_start_and_pair_are_rigid_invariant(e, seed):
    rng = np.random.default_rng(seed)
    keys = random_control(rng, 6)
    T = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-np.pi, np.pi)])
    s = rng.uniform(0, 1, 60)
    for frame in ("start", "pair"):
        a = through(compose(T, keys), s, e=e, frame=frame)
        b = compose(T, through(keys, s, e=e, frame=frame))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(a[:, :2]).max())


def test_inner_poses_solve_the_end_conditions_by_hand():
    # One segment, world frame, e = 0.5, start tangent (3, 3, 0): no turn at the start,
    # so c = 0, κ_x = 1, κ_y = 1 and Q1 = P0 + T/3 = (1, 1, 0). End tangent (3, 0, 3π/2):
    # θ2 = θ3 − π/2 = 0; c = 0.75·sin²(π/4) = 0.375, λ_x = (0.25 + 0.75)/(0.625) = 1.6,
    # Q2 = P3 − (3/(3·1.6), 0) = (10 − 0.625, 0, 0).
    keys = np.array([[0.0, 0, 0], [10, 0, np.pi / 2]])
    tan = np.array([[3.0, 3, 0], [3, 0, 1.5 * np.pi]])
    ctrl = segment_controls(keys, tan, 0.5, "world")[0]
    np.testing.assert_allclose(ctrl[1], [1, 1, 0], atol=1e-15)
    np.testing.assert_allclose(ctrl[2], [9.375, 0, 0], atol=1e-15)


def test_uncontrollable_end_tangent_is_refused():
    # c = 1/2 gives λ_y = 0: with e = 0.5 (1 − e² = 0.75) that is sin²(Δθ/2) = 2/3.
    dth = 2 * np.arcsin(np.sqrt(2 / 3))
    keys = [[0, 0, 0], [10, 0, 3 * dth]]
    with pytest.raises(ValueError, match=r"tangents\[1\]: .* f_y'\(1\) vanish"):
        through(keys, 0.5, e=0.5, tangents=[[1, 0, 0], [1, 1, 3 * dth]])


def test_bad_tangents_shape():
    with pytest.raises(ValueError, match=r"tangents: expected 3 rows"):
        through([[0, 0, 0], [1, 0, 0], [2, 0, 0]], 0.5, e=0.5, tangents=[[1, 0, 0]] * 2)

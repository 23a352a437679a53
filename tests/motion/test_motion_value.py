"""shapemotion.Motion: the same numbers as the motion functions, frozen, hashable, and
validated once with the functions' messages."""

from __future__ import annotations

import pickle
from dataclasses import FrozenInstanceError

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import shapemotion as sm
from motion._motion_helpers import FRAMES, random_control, random_knots
from shapemotion.errors import InputError
from shapemotion.motion import Motion, clamped_uniform_knots, rational_bezier
from shapemotion.motion.kind_enclosure import motion_enclosure, speed_bound


def _case(seed, kind, frame, count, degree):
    """A random motion: Motion arguments and the function call that must agree."""
    rng = np.random.default_rng(seed)
    ctrl = random_control(rng, count)
    e = float(rng.uniform(0.05, 1.0))
    w = rng.uniform(0.5, 2.0, count)
    if kind == "bezier":
        args = {"weights": w}
        fn = sm.casteljau
    elif kind == "bspline":
        p = min(degree, count - 1)
        args = {"weights": w, "degree": p, "knots": random_knots(rng, count, p)}
        fn = sm.bspline
    else:
        args = {"tangents": None if seed % 2 else 0.5 * random_control(rng, count, turn=0.3)}
        fn = sm.through
    return ctrl, e, args, fn, rng


@given(
    seed=st.integers(0, 2**31),
    kind=st.sampled_from(["bezier", "bspline", "through"]),
    frame=st.sampled_from(FRAMES),
    count=st.integers(2, 7),
    degree=st.integers(1, 5),
    order=st.integers(0, 2),
)
def test_motion_equals_the_motion_functions(seed, kind, frame, count, degree, order):
    ctrl, e, args, fn, rng = _case(seed, kind, frame, count, degree)
    s = np.r_[0.0, rng.uniform(0, 1, 30), 1.0]
    try:
        fn(ctrl, s, e=e, frame=frame, order=order, **args)
    except ValueError as exc:
        # tangents no inner pose can give, or a vanishing denominator: Motion refuses
        # the same arguments (or, for a denominator, the same samples) with that message
        with pytest.raises(ValueError) as got:
            Motion(kind, ctrl, e=e, frame=frame, **args).derivatives(s, order)
        assert str(got.value) == str(exc)
        return
    motion = Motion(kind, ctrl, e=e, frame=frame, **args)
    want = fn(ctrl, s, e=e, frame=frame, order=order, **args)
    got = motion.derivatives(s, order)
    want = want[None] if order == 0 else want
    assert got.shape == (order + 1, s.size, 3)
    scale = np.maximum(np.abs(want).max(axis=1, keepdims=True), 1.0)
    assert np.all(np.abs(got - want) <= 1e-12 * scale)
    np.testing.assert_allclose(motion.poses(s), want[0], rtol=0, atol=1e-12 * scale[0].max())
    # a scalar s gives the functions' scalar shapes
    assert motion.poses(0.5).shape == (3,)
    assert motion.derivatives(0.5, 2).shape == (3, 3)


@pytest.mark.parametrize("kind", ["bezier", "bspline", "through"])
def test_motion_is_frozen_and_its_arrays_are_read_only_copies(kind):
    ctrl = random_control(np.random.default_rng(0), 4)
    motion = Motion(kind, ctrl, e=0.4)
    before = motion.poses([0.3, 0.7])
    with pytest.raises(FrozenInstanceError):
        motion.e = 0.5
    with pytest.raises(FrozenInstanceError):
        del motion.kind
    with pytest.raises(ValueError, match="read-only"):
        motion.control[0, 0] = 9.0
    ctrl[1, 0] += 5.0  # the caller's array changes; the motion does not
    np.testing.assert_array_equal(motion.poses([0.3, 0.7]), before)
    if motion.weights is not None:
        with pytest.raises(ValueError, match="read-only"):
            motion.weights[0] = 2.0


def test_equal_motions_compare_and_hash_equal():
    ctrl = [[0, 0, 0], [1, 2, 0.2], [3, 2, 0.4], [4, 0, 0.6], [6, 1, 0.8]]
    a = Motion("bspline", ctrl, e=0.3)
    b = Motion(
        "bspline",
        np.array(ctrl, dtype=float),
        e=0.3,
        weights=np.ones(5),
        degree=3,
        knots=clamped_uniform_knots(5, 3),
    )
    assert a == b and hash(a) == hash(b)
    assert len({a, b, Motion("bspline", ctrl, e=0.3, degree=2)}) == 2
    assert a != Motion("bspline", ctrl, e=0.31)
    assert a != Motion("bspline", ctrl, e=0.3, frame="pair")
    assert a != Motion("bspline", ctrl, e=0.3, weights=[1, 1, 2, 1, 1])
    assert a != Motion("bezier", ctrl, e=0.3)
    # -0.0 and 0.0 are the same number: equal, and equal hashes
    neg = [[-0.0, 0, 0], *ctrl[1:]]
    assert Motion("bspline", neg, e=0.3) == a
    assert hash(Motion("bspline", neg, e=0.3)) == hash(a)
    assert {a: 1}[b] == 1
    # a Motion pickles to an equal value (for worker processes)
    c = pickle.loads(pickle.dumps(a))
    assert c == a and hash(c) == hash(a)
    np.testing.assert_array_equal(c.poses([0.2, 0.9]), a.poses([0.2, 0.9]))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"kind": "nurbs"}, r"^kind: must be one of 'bezier', 'bspline', 'through'"),
        ({"e": 1.5}, r"^e: must be in \(0, 1\], got 1.5; e = b/a > 1"),
        ({"e": "x"}, r"^e: must be a number"),
        ({"frame": "body"}, r"^frame: must be one of 'start', 'world', 'pair', got 'body'"),
        ({"weights": [1, -1, 1, 1]}, r"^weights\[1\]: must be > 0, got -1"),
        ({"weights": [1, 1]}, r"^weights: expected 4 weights"),
        ({"control": [[0, 0, 0]]}, r"^control: "),
        ({"control": [[0, 0, 0], [1, np.nan, 0]]}, r"^control\[1\]\[1\]: must be finite"),
        ({"knots": [0, 0, 1, 1]}, r"^knots: not used by motion kind 'bezier'"),
        ({"tangents": np.zeros((4, 3))}, r"^tangents: not used by motion kind 'bezier'"),
        ({"degree": 2}, r"^degree: motion kind 'bezier' of these control poses has degree 3"),
        ({"kind": "bspline", "degree": 0}, r"^degree: must be an integer >= 1, got 0"),
        ({"kind": "bspline", "degree": 4}, r"^control: degree 4 needs at least 5 control"),
        ({"kind": "bspline", "knots": [0, 0, 0, 0, 1, 1, 1]}, r"^knots: expected 8 knots"),
        ({"kind": "through", "weights": [1, 1, 1, 1]}, r"^weights: not used by motion kind"),
        ({"kind": "through", "control": [[0, 0, 0]]}, r"^keyframes: "),
        ({"kind": "through", "tangents": np.zeros((3, 3))}, r"^tangents: expected 4 rows"),
        ({"kind": "through", "degree": 2}, r"^degree: motion kind 'through' .* has degree 3"),
    ],
)
def test_validation_errors_name_the_argument(kwargs, message):
    args = {
        "kind": "bezier",
        "control": [[0, 0, 0], [1, 1, 0.2], [2, 0, 0.4], [3, 1, 0.6]],
        "e": 0.5,
        **kwargs,
    }
    with pytest.raises(InputError, match=message):
        Motion(args.pop("kind"), args.pop("control"), **args)


def test_through_tangents_no_inner_pose_gives_are_refused_when_made():
    """Only an evaluation finds this one (the inner control poses): the constructor
    refuses it with through's own message."""
    keys = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    tan = [[1e300, 0, 0], [1, 0, 0], [1, 0, 0]]
    with pytest.raises(InputError) as fn_err:
        sm.through(keys, 0.5, e=0.5, tangents=tan)
    with pytest.raises(InputError) as value_err:
        Motion("through", keys, e=0.5, tangents=tan)
    assert str(value_err.value) == str(fn_err.value)


def test_degree_and_breaks_per_kind():
    ctrl = random_control(np.random.default_rng(2), 6)
    assert Motion("bezier", ctrl, e=0.5).degree == 5
    assert Motion("bezier", ctrl, e=0.5).breaks == ()
    knots = [0, 0, 0, 0.25, 0.25, 0.6, 1, 1, 1]
    spline = Motion("bspline", ctrl, e=0.5, degree=2, knots=knots)
    assert spline.degree == 2
    assert spline.breaks == (0.25, 0.6)
    assert Motion("bspline", ctrl, e=0.5).breaks == (1 / 3, 2 / 3)
    keys = Motion("through", ctrl, e=0.5)
    assert keys.degree == 3
    assert keys.breaks == (0.2, 0.4, 0.6, 0.8)
    # the enclosure's breaks are the same numbers
    for m in (spline, keys):
        np.testing.assert_array_equal(np.asarray(m.enclosure.breaks), np.asarray(m.breaks))


@pytest.mark.parametrize("frame", FRAMES)
def test_classical_is_the_e1_motion_and_matches_the_bernstein_form(frame):
    rng = np.random.default_rng(FRAMES.index(frame))
    ctrl = random_control(rng, 5)
    w = rng.uniform(0.5, 2.0, 5)
    motion = Motion("bezier", ctrl, e=0.2, weights=w, frame=frame)
    classical = motion.classical()
    assert classical.e == 1.0 and classical.kind == "bezier" and classical.frame == frame
    assert classical == motion.replace(e=1.0) != motion
    s = rng.uniform(0, 1, 50)
    # at e = 1 the recursion is the rational Bézier in every frame (docs/math.md)
    np.testing.assert_allclose(classical.poses(s), rational_bezier(ctrl, s, w), atol=1e-12)
    np.testing.assert_array_equal(motion.classical_poses(s), rational_bezier(ctrl, s, w))
    keys = Motion("through", ctrl, e=0.2, frame=frame)
    np.testing.assert_array_equal(keys.classical_poses(s), sm.through(ctrl, s, e=1.0, frame=frame))


@pytest.mark.parametrize("kind", ["bezier", "bspline", "through"])
@pytest.mark.parametrize("frame", FRAMES)
def test_speed_bound_is_the_enclosure_apis_and_bounds_the_speed(kind, frame):
    rng = np.random.default_rng(7)
    ctrl = random_control(rng, 5)
    weights = None if kind == "through" else rng.uniform(0.5, 2.0, 5)
    motion = Motion(kind, ctrl, e=0.3, weights=weights, frame=frame)
    grid = np.linspace(0, 1, 33)
    r_max = 0.8
    got = motion.speed_bound(grid[:-1], grid[1:], r_max)
    enc = motion_enclosure(kind, ctrl, e=0.3, weights=weights, frame=frame)
    np.testing.assert_array_equal(got, speed_bound(enc, grid[:-1], grid[1:], r_max))
    s = np.linspace(0, 1, 2001)[:-1]
    d = motion.derivatives(s, 1)[1]
    speed = np.hypot(d[:, 0], d[:, 1]) + r_max * np.abs(d[:, 2])
    step = np.minimum((s * 32).astype(int), 31)
    assert np.all(speed <= got[step] * (1 + 1e-12))
    assert motion.enclosure is motion.enclosure  # made once
    # the pieces' bounds are enclosures of sub-steps: never looser than the whole step's
    bd = motion.bounds(grid[:-1], grid[1:])
    assert np.all(got <= bd.speed(r_max) * (1 + 1e-12))


def test_repr_and_arguments_rebuild_the_motion():
    m = Motion("bspline", [[0, 0, 0], [1, 1, 0], [2, 0, 0]], e=0.5, degree=2)
    assert Motion(**m.arguments()) == m
    assert repr(m).startswith("Motion('bspline', [[0.0, 0.0, 0.0]")
    assert "degree=2" in repr(m)

"""The blend triangle is written once (motion._engine.triangle) and run on several
number types: the float jets of the motion functions, the fit's dual numbers and, through
the public enclosure API, the interval jets. They must agree on every kind and frame."""

from __future__ import annotations

import numpy as np
import pytest

from motion._motion_helpers import FRAMES, random_control, random_knots
from shapemotion.fit._jacobian import DualNumbers, _Dual, pose_jacobian
from shapemotion.motion import Motion, casteljau
from shapemotion.motion._engine import triangle
from shapemotion.motion.enclosure import Iv, Jet
from shapemotion.motion.through import catmull_rom_tangents, segment_controls

KINDS = ("bezier", "bspline", "through")


def _motion(rng, kind, frame):
    count = int(rng.integers(4, 8))
    ctrl = random_control(rng, count)
    e = float(rng.uniform(0.05, 1.0))
    if kind == "through":
        return Motion(kind, ctrl, e=e, frame=frame)
    w = rng.uniform(0.5, 2.0, count)
    if kind == "bezier":
        return Motion(kind, ctrl, e=e, weights=w, frame=frame)
    p = int(rng.integers(1, count))
    return Motion(
        kind, ctrl, e=e, weights=w, frame=frame, degree=p, knots=random_knots(rng, count, p)
    )


def _dual_poses(motion, s):
    """The motion's poses from the fit's dual path (pose_jacobian): a B-spline directly,
    a Bézier as the B-spline of its Bézier knots, a motion through keyframes one cubic
    Bézier segment at a time in u = m·s − j (docs/math.md, "Motion through keyframes")."""
    if motion.kind != "through":
        p = motion.degree
        knots = motion.knots if motion.kind == "bspline" else np.r_[np.zeros(p + 1), np.ones(p + 1)]
        poses, _ = pose_jacobian(
            motion.control,
            s,
            e=motion.e,
            weights=motion.weights,
            degree=p,
            knots=knots,
            frame=motion.frame,
        )
        return poses
    keys = motion.control
    m = keys.shape[0] - 1
    ctrl = segment_controls(keys, catmull_rom_tangents(keys), motion.e, motion.frame)
    seg = np.minimum((s * m).astype(np.intp), m - 1)
    out = np.empty((s.size, 3))
    bezier3 = np.r_[np.zeros(4), np.ones(4)]
    for j in np.unique(seg).tolist():
        here = seg == j
        out[here], _ = pose_jacobian(
            ctrl[j],
            s[here] * m - j,
            e=motion.e,
            weights=np.ones(4),
            degree=3,
            knots=bezier3,
            frame=motion.frame,
        )
    return out


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("frame", FRAMES)
def test_float_jets_and_dual_numbers_give_the_same_poses(kind, frame):
    """Same triangle, same operations on the values: equal to 1e-15 of the motion's size
    (in fact bit for bit, which this does not demand)."""
    rng = np.random.default_rng(100 * KINDS.index(kind) + FRAMES.index(frame))
    for _ in range(5):
        motion = _motion(rng, kind, frame)
        s = rng.uniform(0, 1, 200)
        want = motion.poses(s)
        got = _dual_poses(motion, s)
        scale = np.abs(motion.control).max()
        assert np.abs(got - want).max() <= 1e-15 * scale


def _dual_in_s(ctrl, w, e, s, frame):
    """The triangle on dual numbers whose one seed is s (α = s, control constant)."""
    count = ctrl.shape[0]

    def const(col):
        v = np.broadcast_to(col[:, None], (count, s.size)).copy()
        return _Dual(v, np.zeros((count, s.size, 1)))

    alpha = _Dual(np.broadcast_to(s, (count, s.size)), np.ones((count, s.size, 1)))
    x, y, th = triangle(
        DualNumbers,
        const(ctrl[:, 0]),
        const(ctrl[:, 1]),
        const(ctrl[:, 2]),
        const(w),
        lambda level: alpha[: count - level],
        e * e,
        pair_frame=frame == "pair",
    )
    values = np.stack([x.v[0], y.v[0], th.v[0]], axis=1)
    return values, np.stack([x.g[0, :, 0], y.g[0, :, 0], th.g[0, :, 0]], axis=1)


@pytest.mark.parametrize("frame", ["world", "pair"])
def test_dual_numbers_seeded_on_s_give_the_float_jets_velocity(frame):
    """The dual type run with α = s as its one seed carries d/ds by the chain rule; the
    float jets carry it by the product rule. Two routes, one velocity."""
    rng = np.random.default_rng(5)
    for count in (2, 3, 5):
        ctrl = random_control(rng, count)
        w = rng.uniform(0.5, 2.0, count)
        e = float(rng.uniform(0.05, 1.0))
        s = rng.uniform(0, 1, 100)
        values, got = _dual_in_s(ctrl, w, e, s, frame)
        want = casteljau(ctrl, s, e=e, weights=w, frame=frame, order=1)
        np.testing.assert_array_equal(values, want[0])
        scale = np.abs(want[1]).max(axis=0)
        np.testing.assert_array_less(np.abs(got - want[1]).max(axis=0), 1e-13 * scale + 1e-300)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("frame", FRAMES)
def test_interval_enclosure_at_degenerate_steps_holds_the_float_jets(kind, frame):
    """At steps [s, s] the interval jets of the enclosure (the public bounds) must hold
    |d'|, |θ'|, |d''|, |θ''| of the float jets and be tight: their only width is outward
    rounding (measured up to ~1e-10 of the size on these cases, so 1e-8 here)."""
    rng = np.random.default_rng(200 + 10 * KINDS.index(kind) + FRAMES.index(frame))
    for _ in range(5):
        motion = _motion(rng, kind, frame)
        s = rng.uniform(0, 1, 60)
        d = motion.derivatives(s, 2)
        bd = motion.bounds(s, s)
        speeds = np.hypot(d[1, :, 0], d[1, :, 1])
        turns = np.abs(d[1, :, 2])
        pairs = [
            (bd.d1, speeds, speeds.max()),
            (bd.t1, turns, turns.max()),
            # second derivatives measured on the first's scale: a through motion's θ''
            # can vanish identically, where only the rounding width remains
            (bd.d2, np.hypot(d[2, :, 0], d[2, :, 1]), speeds.max()),
            (bd.t2, np.abs(d[2, :, 2]), turns.max() + np.abs(d[2, :, 2]).max()),
        ]
        for bound, value, scale in pairs:
            assert np.all(bound >= value * (1 - 4e-16))  # containment (float rounding aside)
            assert np.all(bound - value <= 1e-8 * scale)


class _IntervalJets:
    """The enclosure module's interval jets (``Jet`` of ``Iv``) under the engine's
    protocol, as they are: a sketch of the plug-in the module docstring describes."""

    @staticmethod
    def const(k):
        return Jet.const(k)

    add = staticmethod(lambda a, b: a + b)
    sub = staticmethod(lambda a, b: a - b)
    mul = staticmethod(lambda a, b: a * b)
    div = staticmethod(lambda a, b: a * b.recip())
    sqrt = staticmethod(lambda a: a.sqrt())
    cos = staticmethod(lambda a: a.cos())
    cos_sin = staticmethod(lambda a: (a.cos(), a.sin()))
    affine = staticmethod(lambda a, k, c: a * Jet.const(k) + Jet.const(c))
    plus = staticmethod(lambda a, k: Jet.const(k) + a)
    minus_from = staticmethod(lambda k, a: Jet.const(k) - a)
    blend_theta = staticmethod(lambda a, b, al: a * (Jet.const(1.0) - al) + b * al)
    rows = staticmethod(lambda a, lo, hi: a[lo:hi])
    levels = staticmethod(lambda a: a.v.lo.shape[0])
    value = staticmethod(lambda a: a.v.lo)


@pytest.mark.parametrize("frame", ["world", "pair"])
def test_interval_jets_run_the_same_triangle_and_hold_the_float_jets(frame):
    """The protocol takes interval jets unchanged: at degenerate steps [s, s] their
    intervals hold the float jets' value, d/ds and d²/ds², their midpoints agree to 1e-13
    and their widths are rounding only."""
    rng = np.random.default_rng(9)
    widest = [0.0]
    for count in (2, 3, 5):
        ctrl = random_control(rng, count)
        w = rng.uniform(0.5, 2.0, count)
        e = float(rng.uniform(0.05, 1.0))
        s = rng.uniform(0, 1, 80)

        def level0(col, k=s.size, n=count):
            return Jet(Iv(np.broadcast_to(col[:, None], (n, k)).copy()))

        alpha = Jet(Iv(np.broadcast_to(s, (count, s.size))), Iv(np.ones((count, s.size))))
        jets = triangle(
            _IntervalJets,
            *(level0(c) for c in (ctrl[:, 0], ctrl[:, 1], ctrl[:, 2], w)),
            lambda level, a=alpha, n=count: a[: n - level],
            e * e,
            pair_frame=frame == "pair",
        )
        want = casteljau(ctrl, s, e=e, weights=w, frame=frame, order=2)
        for c, jet in enumerate(jets):
            for k in range(3):
                iv = jet.v if k == 0 else jet.deriv(k, (1, s.size))
                lo, hi, f = iv.lo[0], iv.hi[0], want[k, :, c]
                scale = max(np.abs(want[k, :, c]).max(), np.abs(want[0]).max())
                slack = 4e-16 * scale  # the float jets' own rounding
                assert np.all((lo <= f + slack) & (f - slack <= hi))
                assert np.all(np.abs(0.5 * (lo + hi) - f) <= 1e-13 * scale)
                widest[0] = max(widest[0], float((hi - lo).max() / scale))
    assert widest[0] <= 1e-9  # rounding only: measured up to 3.3e-11 of the scale

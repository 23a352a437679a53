"""Tests of shapemotion.motion.enclosure: every enclosure holds the true derivatives.

The true derivatives come from another route: ``casteljau``'s exact forward-mode jets
(``order=2``), written apart from the interval recursion and checked against finite
differences in test_derivatives.py, at points spread over each step. The check
(``violations``) is the same for the random motions and for
a bound narrowed on purpose by 1 %, which it must catch.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion.errors import DenominatorError
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.enclosure import (
    CasteljauEnclosure,
    Iv,
    Jet,
    bounded_steps,
    iv_cos,
    iv_sin,
    parameter,
    step_travel,
)

#: SHAPEMOTION_MANY_EXAMPLES=N runs the containment properties with N examples (slow)
MANY = int(os.environ.get("SHAPEMOTION_MANY_EXAMPLES", "0"))

DEG = math.pi / 180


def derivatives(ctrl, s, e, w, frame):
    """``(|d'|, |θ'|, |d''|, |θ''|)`` at s, exact: casteljau's forward-mode jets, an
    implementation of the recursion apart from the interval one. (Central differences,
    used before, erred by 1e-5 relative at |θ''| ~ 7e3 and raised a false alarm.)"""
    j = casteljau(ctrl, s, e=e, weights=w, frame=frame, order=2)
    d1, d2 = j[1], j[2]
    return (
        np.hypot(d1[:, 0], d1[:, 1]),
        np.abs(d1[:, 2]),
        np.hypot(d2[:, 0], d2[:, 1]),
        np.abs(d2[:, 2]),
        s,
    )


def violations(bounds, ctrl, e, w, frame, points=41):
    """Points where an exact derivative exceeds its bound, beyond float rounding."""
    bad = []
    for k in range(len(bounds.a)):
        a, b = bounds.a[k], bounds.b[k]
        if not np.isfinite(bounds.d1[k]):
            continue
        s = np.linspace(a, b, points)
        try:
            d1, t1, d2, t2, s_used = derivatives(ctrl, s, e, w, frame)
        except DenominatorError:  # a point past the motion's end of life
            continue
        inside = (s_used >= a) & (s_used <= b)
        scale = float(np.abs(np.asarray(ctrl)[:, :2]).max()) + 1.0
        for name, got, bound, tol in (
            ("d1", d1, bounds.d1[k], 1e-9 * scale),
            ("t1", t1, bounds.t1[k], 1e-9),
            ("d2", d2, bounds.d2[k], 1e-9 * scale),
            ("t2", t2, bounds.t2[k], 1e-9),
        ):
            over = inside & (got > bound * (1 + 1e-6) + tol)
            if over.any():
                bad.append((name, k, float(got[over].max()), float(bound)))
    return bad


poses = st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-4, 4))


@st.composite
def motions(draw):
    n = draw(st.integers(1, 6))
    ctrl = np.array(draw(st.lists(poses, min_size=n + 1, max_size=n + 1)))
    e = draw(st.floats(0.05, 1.0))
    # log-weights within ±ln(1e4)/2: ratios up to the supported 1e4
    w = np.exp(draw(st.lists(st.floats(-4.6, 4.6), min_size=n + 1, max_size=n + 1)))
    frame = draw(st.sampled_from(["start", "world"]))
    a = draw(st.floats(0.0, 0.9))
    width = draw(st.sampled_from([1e-3, 1e-2, 0.05]))
    return ctrl, e, w, frame, a, min(a + width, 1.0)


@settings(max_examples=MANY or 40)
@given(motions())
def test_enclosures_hold_the_true_derivatives(m):
    ctrl, e, w, frame, a, b = m
    try:
        casteljau(ctrl, np.linspace(a, b, 11), e=e, weights=w, frame=frame)
    except DenominatorError:
        return  # no motion to bound
    enc = CasteljauEnclosure(ctrl, e=e, weights=w, frame=frame)
    steps = np.linspace(a, b, 5)
    bd = enc.bounds(steps[:-1], steps[1:])
    assert violations(bd, ctrl, e, w, frame) == []


PAPER_THREE = np.array([[2.0, 4.0, 0.0], [8.0, 15.0, -30 * DEG], [20.0, 10.0, -60 * DEG]])


@pytest.mark.parametrize(
    ("weights", "frame"), [((1, 1, 1), "start"), ((1, 5, 1), "world"), ((1, 0.25, 1), "start")]
)
def test_a_bound_narrowed_by_one_percent_is_caught(weights, frame):
    # Fine steps, where the enclosure is within a fraction of a percent of the
    # true supremum: the same check must then find the narrowed bound wrong.
    enc = CasteljauEnclosure(PAPER_THREE, e=0.1, weights=weights, frame=frame)
    s = np.linspace(0.3, 0.302, 3)
    bd = enc.bounds(s[:-1], s[1:])
    assert violations(bd, PAPER_THREE, 0.1, weights, frame) == []
    for field in ("d1", "t1"):
        narrowed = type(bd)(**{**bd.__dict__, field: 0.99 * getattr(bd, field)})
        found = violations(narrowed, PAPER_THREE, 0.1, weights, frame)
        assert any(v[0] == field for v in found), field


def test_straight_line_and_pure_turn_by_hand():
    # (0,0,0) -> (10, 0, 0) at e = 1: d(s) = (10 s, 0), so |d'| = 10, θ' = 0, d'' = 0.
    enc = CasteljauEnclosure([[0, 0, 0], [10, 0, 0]], e=1.0)
    bd = enc.bounds([0.0, 0.5], [0.5, 1.0])
    assert np.all(bd.d1 >= 10.0) and np.all(bd.d1 <= 10.0 * (1 + 1e-12))
    assert np.all(bd.t1 <= 1e-300) and np.all(bd.d2 <= 1e-12)  # 0 up to the 2^-1021 pad
    # A pure turn by 2 rad about the centroid: θ = 2 s, so θ' = 2, d' = 0.
    turn = CasteljauEnclosure([[1, 1, 0], [1, 1, 2.0]], e=0.3)
    bt = turn.bounds([0.0], [1.0])
    assert 2.0 <= bt.t1[0] <= 2.0 * (1 + 1e-12) and bt.d1[0] <= 1e-12
    # speed and travel with r_max = 3: 2·3 = 6 per unit s, over the step of 1.
    assert 6.0 <= bt.speed(3.0)[0] <= 6.0 + 1e-9
    assert 6.0 <= bt.travel(3.0)[0] <= 6.0 + 1e-9


def test_deviation_from_the_chord_is_bounded():
    # Vertices of a 4 x 0.4 plank on the paper's three-pose motion: their
    # distance from the chord between the step's end positions, densely.
    plank = np.array([[-2.0, -0.2], [2.0, -0.2], [2.0, 0.2], [-2.0, 0.2]])
    r_max = float(np.hypot(2.0, 0.2))
    enc = CasteljauEnclosure(PAPER_THREE, e=0.1, weights=(1, 5, 1))
    s = np.linspace(0.0, 1.0, 41)
    dev = enc.deviation_bound(s[:-1], s[1:], r_max)
    worst = 0.0
    for k in range(40):
        t = np.linspace(0.0, 1.0, 201)
        p = casteljau(PAPER_THREE, s[k] + (s[k + 1] - s[k]) * t, e=0.1, weights=(1, 5, 1))
        c, sn = np.cos(p[:, 2]), np.sin(p[:, 2])
        v = p[:, None, :2] + np.stack(
            [
                c[:, None] * plank[:, 0] - sn[:, None] * plank[:, 1],
                sn[:, None] * plank[:, 0] + c[:, None] * plank[:, 1],
            ],
            -1,
        )
        chord = (1 - t)[:, None, None] * v[0] + t[:, None, None] * v[-1]
        gap = np.hypot(*(v - chord).transpose(2, 0, 1)).max()
        assert gap <= dev[k]
        worst = max(worst, gap / dev[k])
    assert worst > 0.2  # and not absurdly loose


def test_denominator_is_split_then_reported():
    # θ12 = 150°, e = 0.1: f_y peaks near 1.88 (MATH notes), and with weights
    # (1, 0.4) the y weight 1·(1 − f_y) + 0.4·f_y = 1 − 0.6·f_y is negative
    # where f_y > 1/0.6 = 1.67.
    ctrl = [[0, 0, 0], [10, 5, 150 * DEG]]
    with pytest.raises(DenominatorError):
        casteljau(ctrl, np.linspace(0, 1, 1001), e=0.1, weights=[1.0, 0.4])
    enc = CasteljauEnclosure(ctrl, e=0.1, weights=[1.0, 0.4])
    bd = enc.bounds([0.0], [1.0])
    assert bd.d1[0] == math.inf and bd.weight_low[0] <= 0
    with pytest.raises(DenominatorError) as info:
        bounded_steps(enc, [0.0], [1.0], min_step=1e-6)
    lo, hi = info.value.s_interval
    assert lo <= info.value.s <= hi and info.value.weight <= 0
    # the s reported is where W_y = 1 − 0.6·f_y(s) is (at most just above) zero
    c = (1 - 0.01) * math.sin(75 * DEG) ** 2
    s = info.value.s
    fy = s * math.sqrt((1 - s * s * c) / (1 - c))
    assert 1 - 0.6 * fy < 1e-3


def test_splitting_bounds_a_step_near_a_strong_weight():
    # Unequal weights near the limit: the first enclosure over [0, 1] is too wide
    # to exclude zero, the pieces are bounded, and they cover the step exactly.
    ctrl = [[0, 0, 0], [10, 5, 150 * DEG]]
    enc = CasteljauEnclosure(ctrl, e=0.1, weights=[1.0, 0.5])  # W_y >= 1 − 0.5·1.88 > 0
    pieces = bounded_steps(enc, [0.0], [1.0])
    assert pieces.a[0] == 0.0 and pieces.b[-1] == 1.0
    assert np.array_equal(pieces.a[1:], pieces.b[:-1])
    assert np.all(np.isfinite(pieces.d1))
    assert violations(pieces, np.asarray(ctrl, float), 0.1, [1.0, 0.5], "start", points=9) == []


@settings(max_examples=60)
@given(st.floats(-30, 30), st.floats(0, 7), st.floats(0, 1), st.floats(-0.49, 0.49))
def test_interval_operations_contain_their_points(lo, width, t, other):
    x = Iv(np.array([lo]), np.array([lo + width]))
    p = lo + t * width
    y = Iv(np.array([other - 0.5]), np.array([other + 0.5]))
    q = other
    for got, exact in (
        (iv_cos(x), math.cos(p)),
        (iv_sin(x), math.sin(p)),
        (x * y, p * q),
        (x + y, p + q),
        (x - y, p - q),
        (x.sqr(), p * p),
    ):
        assert got.lo[0] <= exact <= got.hi[0]
    pos = Iv(np.array([abs(lo) + 0.1]), np.array([abs(lo) + 0.1 + width]))
    pp = abs(lo) + 0.1 + t * width
    assert pos.recip().lo[0] <= 1 / pp <= pos.recip().hi[0]
    assert pos.sqrt().lo[0] <= math.sqrt(pp) <= pos.sqrt().hi[0]
    assert np.isnan(y.recip().lo[0])  # holds 0: not a denominator


def test_jet_rules_by_hand():
    # f(s) = 1/sqrt(1 + s²) on s = 0.5: f = 0.894427, f' = −s(1+s²)^(-3/2) = −0.357771,
    # f'' = (2s² − 1)(1+s²)^(-5/2) = −0.286217.
    s = parameter([0.5], [0.5])
    f = (Jet.const(1.0) + s * s).sqrt().recip()
    for d, exact in ((f.v, 0.894427191), (f.d1, -0.357770876), (f.d2, -0.286216701)):
        assert d.lo[0] - 1e-9 <= exact <= d.hi[0] + 1e-9
        assert d.hi[0] - d.lo[0] < 1e-13  # a few dozen roundings, each widened
    # cos(3s) at s = 0.2: −3 sin(0.6) = −1.693927, −9 cos(0.6) = −7.427949
    g = (Jet.const(3.0) * parameter([0.2], [0.2])).cos()
    assert g.d1.lo[0] <= -3 * math.sin(0.6) <= g.d1.hi[0]
    assert g.d2.lo[0] <= -9 * math.cos(0.6) <= g.d2.hi[0]


def test_bad_steps_name_the_argument():
    enc = CasteljauEnclosure([[0, 0, 0], [1, 0, 0]], e=0.5)
    with pytest.raises(ValueError, match=r"a\[0\], b\[0\]"):
        enc.bounds([0.5], [0.4])
    with pytest.raises(ValueError, match="a, b"):
        enc.bounds([0.0, 0.1], [0.5])
    with pytest.raises(ValueError, match="e"):
        CasteljauEnclosure([[0, 0, 0], [1, 0, 0]], e=2.0)


def test_the_richardson_estimate_misses_a_spike_the_proven_bound_does_not():
    # θ12 = 150°, e = 0.1: c = 0.99·sin²75°, f_y peaks at s* = sqrt(1/(2c)) with
    # f_y = 1/sqrt(4c(1 − c)) ≈ 1.883. With weights (1, w1) the y weight is
    # 1 − (1 − w1)·f_y; w1 = 1 − (1 − ε)/f_y,max puts its minimum at ε = 1e-7,
    # so y = hy/W_y spikes to ~4e7 and back within |s − s*| ~ 1e-4, between the
    # five points at which path_bound looks at a step of 0.01 (sub-steps 0.0025).
    from shapemotion.sim import Track, path_bound

    e = 0.1
    ctrl = np.array([[0.0, 0.0, 0.0], [10.0, 5.0, 150 * DEG]])
    c = (1 - e * e) * math.sin(75 * DEG) ** 2
    peak_s, fy_max = math.sqrt(1 / (2 * c)), 1 / math.sqrt(4 * c * (1 - c))
    w = [1.0, 1 - (1 - 1e-7) / fy_max]

    def poses(s):
        return casteljau(ctrl, s, e=e, weights=w)

    box = np.array([[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]], dtype=float)
    track = Track(
        name="spike",
        pieces=(box,),
        r_max=math.hypot(1, 0.5),
        poses_at=poses,
        samples=101,
        tolerance=1e-3,
    )
    a = peak_s - 0.37 * 0.01
    b = a + 0.01
    estimate = path_bound(track, [a], [b])[0]
    # A chord sum on a dense grid is a lower bound on the true path length.
    s = np.unique(np.r_[np.linspace(a, b, 100_001), peak_s + np.linspace(-1e-3, 1e-3, 200_001)])
    d = np.diff(poses(s), axis=0)
    dense = float(np.sum(np.hypot(d[:, 0], d[:, 1]) + track.r_max * np.abs(d[:, 2])))
    assert estimate < 0.95 * dense  # today's estimate is wrong on this step
    proven = bounded_steps(CasteljauEnclosure(ctrl, e=e, weights=w), [a], [b])
    assert proven.travel(track.r_max).sum() >= dense


def test_step_travel_bounds_the_dense_travel_and_tightens_with_pieces():
    # The paper's three-pose plank (r_max = hypot(2, 0.2)) on 101 uniform samples:
    # a chord sum on 1,000 sub-steps per step is a lower bound on each step's travel.
    r_max = math.hypot(2.0, 0.2)
    enc = CasteljauEnclosure(PAPER_THREE, e=0.1, weights=(1, 5, 1))
    s = np.linspace(0.0, 1.0, 101)
    one, four = step_travel(enc, s, r_max), step_travel(enc, s, r_max, pieces=4)
    f = np.linspace(0.0, 1.0, 1001)
    for k in range(100):
        d = np.diff(enc.poses_at(s[k] + (s[k + 1] - s[k]) * f), axis=0)
        dense = np.sum(np.hypot(d[:, 0], d[:, 1]) + r_max * np.abs(d[:, 2]))
        assert dense <= four[k] <= one[k] * (1 + 1e-12)
        assert four[k] <= 1.5 * dense  # the tightness target, with room


def _decimal_cos_sin(x: float):
    """cos x and sin x to ~40 digits: Machin's π, reduction by π/2, Taylor series."""
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 60

        def atan_inv(n):  # atan(1/n) = Σ (−1)^k / ((2k+1) n^(2k+1))
            total, term, k, n2 = Decimal(0), Decimal(1) / n, 0, n * n
            while term > Decimal(10) ** -58:
                total += term / (2 * k + 1) if k % 2 == 0 else -term / (2 * k + 1)
                term /= n2
                k += 1
            return total

        pi = 16 * atan_inv(5) - 4 * atan_inv(239)
        d = Decimal(x)  # exact
        q = int((d / (pi / 2)).to_integral_value())
        r = d - q * (pi / 2)
        c, s, term, k = Decimal(0), Decimal(0), Decimal(1), 0
        while abs(term) > Decimal(10) ** -58:  # term = r^k / k!
            if k % 4 == 0:
                c += term
            elif k % 4 == 1:
                s += term
            elif k % 4 == 2:
                c -= term
            else:
                s -= term
            k += 1
            term = term * r / k
        return [(c, s), (-s, c), (-c, -s), (s, -c)][q % 4]


def test_numpy_trig_meets_the_assumed_accuracy():
    # Assumption 2 of docs/math.md ("Outward rounding"), checked on this platform against a
    # 60-digit decimal evaluation: random arguments up to 2^20, and arguments
    # next to multiples of π/2 where the reduction is hardest.
    from decimal import Decimal

    from shapemotion.motion.enclosure import TRIG_ERROR

    rng = np.random.default_rng(7)
    xs = np.r_[
        rng.uniform(-8, 8, 150),
        rng.uniform(-(2.0**20), 2.0**20, 150),
        np.arange(1, 60) * (np.pi / 2),
    ]
    worst = 0.0
    for x in xs:
        c, s = _decimal_cos_sin(float(x))
        for got, exact in ((np.cos(x), c), (np.sin(x), s)):
            worst = max(worst, float(abs(Decimal(float(got)) - exact)))
    assert worst <= TRIG_ERROR / 2

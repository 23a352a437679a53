"""Proven bounds on how fast a de Casteljau motion moves over a step of s.

For a step ``[a, b]`` of the motion of :func:`shapemotion.motion.casteljau.casteljau`
(any degree, e, weights and frame) this module computes numbers ``D1, T1, D2, T2``
with, for every s in [a, b],

    |d'(s)| <= D1,   |θ'(s)| <= T1,   |d''(s)| <= D2,   |θ''(s)| <= T2,

where d is the centroid position, θ the angle and ' is d/ds. They are theorems,
not estimates (docs/math.md, "Guarantees between samples"): the recursion of
Eqs. (25), (27)–(31) is run
on *jets* (value, first and second derivative in s) whose entries are
*intervals* rounded outward after every operation, so that each computed
interval contains the exact quantity for every s of the step. Two uses:

- ``speed_bound = D1 + r_max·T1`` bounds the speed of every body point within
  ``r_max`` of the centroid, so ``(b − a)·speed_bound`` bounds its path over
  the step, and a body clear by half that at both ends is clear in between.
- ``deviation_bound = (b − a)²/8 · (D2 + r_max·(T2 + T1²))`` bounds how far any
  such point strays from its chord over the step (the swept-area bracket).

Why our own interval code: python-flint's arb balls are rigorous but scalar,
mpmath's ``iv`` is scalar too; both would cost seconds for thousands of steps.
This is a few vectorised numpy operations per interval operation.

Floating-point assumptions (docs/math.md, "Outward rounding"): IEEE 754 binary64 with
round-to-nearest, so +, −, ×, ÷ and sqrt are correctly rounded and a small
outward move of each result (``motion._intervals``) contains the exact result;
``np.cos`` and ``np.sin`` are within :data:`TRIG_ERROR` of the true value for
``|x| <= 2**20`` (wider arguments get [−1, 1]).

Steps whose enclosure of a denominator (a running weight) does not exclude
zero get ``inf``: split them (:func:`bounded_steps` does, down to a minimum
step, then raises :class:`~shapemotion.errors.DenominatorError`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shapemotion.errors import DenominatorError, InputError

# The same argument checks as casteljau's, so that both speak with one voice.
from shapemotion.motion._checks import check_control, check_frame, check_weights
from shapemotion.motion._engine import W_MIN_REL
from shapemotion.motion._intervals import TRIG_ERROR, Iv, _down, _up, iv_cos, iv_sin
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.interpolants import check_e
from shapemotion.motion.poses import relative

__all__ = [
    "TRIG_ERROR",
    "CasteljauEnclosure",
    "DerivativeBounds",
    "Iv",
    "Jet",
    "blend",
    "bounded_steps",
    "interpolants",
    "iv_cos",
    "iv_sin",
    "magnitudes",
    "step_travel",
]


# --------------------------------------------------------------------------- jets


def _add(p, q):
    return q if p is None else p if q is None else p + q


def _sub(p, q):
    return (None if q is None else -q) if p is None else p if q is None else p - q


def _mul(p, q):
    return None if p is None or q is None else p * q


def _sqr(p):
    return None if p is None else p.sqr()


class Jet:
    """Second-order jets ``(f, f', f'')`` in s, each an :class:`Iv`.

    An operation on jets applies the rules of differentiation with interval
    arithmetic, so if the operands' intervals hold their functions' values and
    derivatives for every s of a step, so do the results'. A derivative of
    None is exactly zero (a constant), which saves the work on it.
    """

    __slots__ = ("d1", "d2", "v")

    def __init__(self, v: Iv, d1: Iv | None = None, d2: Iv | None = None):
        self.v, self.d1, self.d2 = v, d1, d2

    @classmethod
    def const(cls, lo, hi=None) -> Jet:
        return cls(Iv(lo, hi))

    def __add__(self, o):
        return Jet(self.v + o.v, _add(self.d1, o.d1), _add(self.d2, o.d2))

    def __sub__(self, o):
        return Jet(self.v - o.v, _sub(self.d1, o.d1), _sub(self.d2, o.d2))

    def __neg__(self):
        return Jet(-self.v, _sub(None, self.d1), _sub(None, self.d2))

    def __mul__(self, o):
        cross = _mul(self.d1, o.d1)
        d2 = _add(_add(_mul(self.d2, o.v), _add(cross, cross)), _mul(self.v, o.d2))
        return Jet(self.v * o.v, _add(_mul(self.d1, o.v), _mul(self.v, o.d1)), d2)

    def __getitem__(self, k):
        return Jet(self.v[k], *(None if d is None else d[k] for d in (self.d1, self.d2)))

    def recip(self) -> Jet:
        # (1/f)' = −f'/f², (1/f)'' = (2f'²/f − f'')/f²
        r = self.v.recip()
        if self.d1 is None and self.d2 is None:
            return Jet(r)
        r2 = r.sqr()
        g = _mul(_sqr(self.d1), r)
        return Jet(r, _sub(None, _mul(self.d1, r2)), _mul(_sub(_add(g, g), self.d2), r2))

    def sqrt(self) -> Jet:
        # g = √f: g' = f'/(2g), g'' = (f'' − 2g'²)/(2g)
        g = self.v.sqrt()
        if self.d1 is None and self.d2 is None:
            return Jet(g)
        h = (g + g).recip()
        g1 = _mul(self.d1, h)
        q = _sqr(g1)
        return Jet(g, g1, _mul(_sub(self.d2, _add(q, q)), h))

    def cos(self) -> Jet:
        # cos(u)' = −sin(u)·u', cos(u)'' = −cos(u)·u'² − sin(u)·u''
        c = iv_cos(self.v)
        if self.d1 is None and self.d2 is None:
            return Jet(c)
        s = iv_sin(self.v)
        d2 = _sub(None, _add(_mul(c, _sqr(self.d1)), _mul(s, self.d2)))
        return Jet(c, _sub(None, _mul(s, self.d1)), d2)

    def sin(self) -> Jet:
        # sin(u)' = cos(u)·u', sin(u)'' = −sin(u)·u'² + cos(u)·u''
        si = iv_sin(self.v)
        if self.d1 is None and self.d2 is None:
            return Jet(si)
        c = iv_cos(self.v)
        return Jet(si, _mul(c, self.d1), _sub(_mul(c, self.d2), _mul(si, _sqr(self.d1))))

    def meet(self, lo, hi) -> Jet:
        """Restrict the value to a range known to hold it (derivatives unchanged)."""
        return Jet(self.v.meet(lo, hi), self.d1, self.d2)

    def deriv(self, order: int, shape) -> Iv:
        """The first or second derivative as an interval array (zeros for None)."""
        d = self.d1 if order == 1 else self.d2
        return Iv(np.zeros(shape)) if d is None else d


def parameter(a, b) -> Jet:
    """The jet of s itself over the steps ``[a, b]``: value [a, b], s' = 1, s'' = 0."""
    v = Iv(a, b)
    return Jet(v, Iv(np.ones_like(v.lo)), None)


# --------------------------------------------------------------------------- the blend


@dataclass(frozen=True)
class HomPoses:
    """Homogeneous poses of one recursion level as jets: ``X = W·x`` per component.

    Each field is a :class:`Jet` over arrays of shape (poses, steps).
    """

    hx: Jet
    wx: Jet
    hy: Jet
    wy: Jet
    ht: Jet
    wt: Jet

    def theta(self) -> Jet:
        return self.ht * self.wt.recip()


def blend(p: HomPoses, s: Jet, e2: Iv, q: Iv) -> HomPoses:
    """One level of the recursion (Eqs. 25, 30) on neighbouring poses, in intervals.

    Pose ``i`` of the result blends poses ``i`` and ``i + 1`` of ``p`` with the
    local parameter ``s`` (a jet: here the motion parameter itself; a B-spline
    or keyframe kind passes its own affine image of s). ``e2`` encloses e² and
    ``q`` encloses 1 − e².
    """
    theta = p.theta()
    fx, fy = interpolants(s, theta[1:] - theta[:-1], e2, q)

    def mix(h: Jet, f: Jet) -> Jet:
        return h[:-1] + (h[1:] - h[:-1]) * f

    return HomPoses(
        mix(p.hx, fx), mix(p.wx, fx), mix(p.hy, fy), mix(p.wy, fy), mix(p.ht, s), mix(p.wt, s)
    )


def interpolants(s: Jet, theta12: Jet, e2: Iv, q: Iv) -> tuple[Jet, Jet]:
    """Jets of ``f_x(s)``, ``f_y(s)`` of Eq. (25) for the turns ``theta12``, in intervals."""
    c_half = Jet.const(0.5 * q.lo, 0.5 * q.hi)  # halving is exact
    one = Jet.const(1.0)
    # c = (1 − e²)·(1 − cos θ12)/2 lies in [0, 1 − e²]
    c = (c_half * (one - theta12.cos())).meet(0.0, q.hi)
    e2j = Jet.const(e2.lo, e2.hi)
    sc = s * s * c
    # f_x = s·sqrt((e² + s²c)/(e² + c)); the ratio is in (0, 1], so f_x in [0, 1]
    rx = ((e2j + sc) * (e2j + c).recip()).meet(0.0, 1.0)
    fx = (s * rx.sqrt()).meet(0.0, 1.0)
    # f_y = s·sqrt((1 − s²c)/(1 − c)); the ratio is >= 1, so f_y >= s >= 0
    ry = ((one - sc) * (one - c).recip()).meet(1.0, np.inf)
    fy = (s * ry.sqrt()).meet(0.0, np.inf)
    return fx, fy


# --------------------------------------------------------------------------- the motion


@dataclass(frozen=True)
class DerivativeBounds:
    """Upper bounds over each step (arrays of shape (M,); ``inf`` where not proven).

    ``d1 >= |d'|``, ``t1 >= |θ'|``, ``d2 >= |d''|``, ``t2 >= |θ''|`` for every s
    of the step; ``weight_low`` is the smallest lower end of the enclosures of
    the y running weights over the levels (<= 0: a denominator not excluded).
    """

    a: np.ndarray
    b: np.ndarray
    d1: np.ndarray
    t1: np.ndarray
    d2: np.ndarray
    t2: np.ndarray
    weight_low: np.ndarray
    level: np.ndarray
    pair: np.ndarray

    def speed(self, r_max: float) -> np.ndarray:
        """``sup |d'| + r_max·|θ'|``: the speed bound of a point within r_max of the centroid."""
        return _up(self.d1 + _up(r_max * self.t1))

    def travel(self, r_max: float) -> np.ndarray:
        """``(b − a)·speed``: the longest path such a point can travel over the step."""
        return _up(_up(self.b - self.a) * self.speed(r_max))

    def deviation(self, r_max: float) -> np.ndarray:
        """``(b − a)²/8 · (D2 + r_max·(T2 + T1²))``: how far such a point strays from its chord.

        For p(s) = d(s) + R(θ(s))·u with |u| <= r_max, |p''| <= |d''| + r_max·(|θ''| + θ'²),
        and a C² curve stays within (b − a)²/8 · sup|p''| of its chord (docs/math.md,
        "From the derivative bounds to motion bounds").
        """
        h = _up(self.b - self.a)
        return _up(_up(_up(h * h) * 0.125) * self.curvature(r_max))

    def curvature(self, r_max: float) -> np.ndarray:
        """``D2 + r_max·(T2 + T1²)``: bounds |p''| of a point within r_max of the centroid."""
        return _up(self.d2 + _up(r_max * _up(self.t2 + _up(self.t1 * self.t1))))


def _norm_up(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    # sqrt(x² + y²) rounded up: each correctly rounded step nudged up once.
    return _up(np.sqrt(_up(_up(x * x) + _up(y * y))))


class CasteljauEnclosure:
    """Interval version of one de Casteljau motion (same arguments as ``casteljau``).

    The motion bounded is the exact recursion on the control poses as
    :func:`~shapemotion.motion.casteljau.casteljau` expresses them: for
    ``frame="start"`` its computed ``relative(control[0], control)``, mapped back
    by the exact rigid motion of ``control[0]`` (speeds are invariant under it);
    e and the weights are exactly the given floats.

    Examples
    --------
    >>> enc = CasteljauEnclosure([[0, 0, 0], [10, 0, 0]], e=1.0)
    >>> b = enc.bounds([0.0], [1.0])  # a straight line at speed 10
    >>> bool(10.0 <= b.d1[0] < 10.0 + 1e-12), bool(b.t1[0] < 1e-300)  # θ' = 0
    (True, True)
    """

    def __init__(self, control, *, e, weights=None, frame: str = "start"):
        ctrl = check_control(control)
        self.weights = check_weights(weights, ctrl.shape[0])
        self.e = check_e(e)
        self.frame = check_frame(frame)
        if self.frame == "pair":  # the interval blend of that frame is not written yet
            raise InputError("frame: the proven enclosure supports 'start' and 'world', got 'pair'")
        self.control = ctrl
        local = relative(ctrl[0], ctrl) if frame == "start" else ctrl
        # Translation by the first pose is exact for the recursion (every level is
        # an affine combination); done in intervals so the shifted poses are exact.
        x0, y0 = local[0, 0], local[0, 1]
        self._x = Iv(_down(local[:, 0] - x0), _up(local[:, 0] - x0))
        self._y = Iv(_down(local[:, 1] - y0), _up(local[:, 1] - y0))
        self._t = Iv(local[:, 2])
        ee = self.e * self.e
        self._e2 = Iv(_down(ee), _up(ee))
        self._q = Iv(_down(1.0 - self._e2.hi), _up(1.0 - self._e2.lo))

    @property
    def degree(self) -> int:
        return self.control.shape[0] - 1

    def _run(self, s: Jet):
        """Jets of x, y, θ over the steps, and the y weights' lowest enclosure per level."""
        m = s.v.lo.shape[0]
        w = self.weights[:, None]

        def hom(v: Iv) -> Jet:  # level 0: X = w·x, constant in s
            h = Iv(v.lo[:, None], v.hi[:, None]) * Iv(w)
            return Jet.const(h.lo, h.hi)

        wj = Jet.const(w)
        p = HomPoses(hom(self._x), wj, hom(self._y), wj, hom(self._t), wj)
        low = np.full(m, np.inf)
        level = np.zeros(m, dtype=int)
        pair = np.zeros(m, dtype=int)
        for r in range(1, self.degree + 1):
            p = blend(p, s, self._e2, self._q)
            wl = np.where(np.isnan(p.wy.v.lo), -np.inf, p.wy.v.lo)
            i = np.argmin(wl, axis=0)
            lvl_low = wl[i, np.arange(m)]
            worse = lvl_low < low
            low, level, pair = (
                np.where(worse, lvl_low, low),
                np.where(worse, r, level),
                np.where(worse, i, pair),
            )
        return (
            *((h * w.recip())[0] for h, w in ((p.hx, p.wx), (p.hy, p.wy), (p.ht, p.wt))),
            low,
            level,
            pair,
        )

    def poses_at(self, s) -> np.ndarray:
        """Poses of the motion bounded (:func:`casteljau` with the same arguments)."""
        return casteljau(
            self.control, np.atleast_1d(s), e=self.e, weights=self.weights, frame=self.frame
        )

    def bounds(self, a, b, *, mean_value: bool = True) -> DerivativeBounds:
        """Proven bounds on the derivatives over the steps ``[a[k], b[k]]``.

        Parameters
        ----------
        a, b : array_like, shape (M,)
            Step ends, ``0 <= a <= b <= 1``.

        Returns
        -------
        DerivativeBounds
            ``inf`` for a step where a denominator is not excluded (split it).

        With ``mean_value`` (the default) the first derivatives use the tighter
        of the direct enclosure and the mean-value form
        ``f'(m) + f''([a, b])·([a, b] − m)`` at the midpoint m, at twice the cost.
        """
        a, b = _steps(a, b)
        mid = np.clip(0.5 * (a + b), a, b)
        x, y, t, low, level, pair = self._run(parameter(a, b))
        xm, ym, tm, *_ = self._run(parameter(mid, mid)) if mean_value else (x, y, t)
        off = Iv(_down(a - mid), _up(b - mid))

        out = magnitudes((x, y, t), (xm, ym, tm) if mean_value else None, off, low)
        return DerivativeBounds(a, b, *out, weight_low=low, level=level, pair=pair)

    def speed_bound(self, a, b, r_max: float) -> np.ndarray:
        """``sup |d'| + r_max·|θ'|`` over each step, shape (M,) (``inf``: split the step)."""
        return self.bounds(a, b).speed(r_max)

    def travel_bound(self, a, b, r_max: float) -> np.ndarray:
        """The longest path a point within ``r_max`` of the centroid travels over each step."""
        return self.bounds(a, b).travel(r_max)

    def deviation_bound(self, a, b, r_max: float) -> np.ndarray:
        """How far such a point strays from its chord over each step (see DerivativeBounds)."""
        return self.bounds(a, b).deviation(r_max)


def magnitudes(jets, mid_jets, off: Iv, low: np.ndarray) -> list[np.ndarray]:
    """``[D1, T1, D2, T2]`` from the jets of x, y, θ over steps (``inf`` where not proven).

    With ``mid_jets`` (the jets at each step's midpoint m) the first derivatives use
    the tighter of the direct enclosure and the mean-value form
    ``f'(m) + f''([a, b])·([a, b] − m)``, ``off`` enclosing ``[a, b] − m``.
    """
    shape = low.shape

    def first(k: int) -> np.ndarray:
        f = jets[k]
        direct = f.deriv(1, shape).mag()
        if mid_jets is None:
            return direct
        mv = mid_jets[k].deriv(1, shape) + f.deriv(2, shape) * off
        return np.minimum(direct, mv.mag())

    x, y, t = jets
    d1 = _norm_up(first(0), first(1))
    d2 = _norm_up(x.deriv(2, shape).mag(), y.deriv(2, shape).mag())
    bad = ~(low > 0)
    return [
        np.where(bad | ~np.isfinite(v), np.inf, v)
        for v in (d1, first(2), d2, t.deriv(2, shape).mag())
    ]


def _steps(a, b):
    a = np.atleast_1d(np.asarray(a, dtype=np.float64))
    b = np.atleast_1d(np.asarray(b, dtype=np.float64))
    if a.shape != b.shape or a.ndim != 1:
        raise InputError(f"a, b: expected two 1-D arrays of one shape, got {a.shape} and {b.shape}")
    bad = ~(np.isfinite(a) & np.isfinite(b) & (a >= 0) & (a <= b) & (b <= 1))
    if bad.any():
        k = int(np.argmax(bad))
        raise InputError(f"a[{k}], b[{k}]: need 0 <= a <= b <= 1, got {a[k]!r}, {b[k]!r}")
    return a, b


def bounded_steps(
    enc: CasteljauEnclosure,
    a,
    b,
    *,
    min_step: float = 2.0**-30,
    max_rounds: int = 64,
    mean_value: bool = True,
) -> DerivativeBounds:
    """Bounds over the steps, splitting those whose denominators are not excluded.

    A step whose bound is ``inf`` is halved, again and again, until every
    piece is bounded. The result describes the pieces (sorted, covering the
    steps exactly), so sums over pieces bound sums over the steps.

    Raises
    ------
    DenominatorError
        When a piece's midpoint has a y weight at or below casteljau's
        vanishing threshold, or a piece no wider than ``min_step`` still
        cannot exclude a zero running weight: the motion (numerically) goes to
        infinity there. Its ``s`` is the piece's midpoint and ``s_interval``
        the piece.
    """
    a, b = _steps(a, b)
    done: list[DerivativeBounds] = []
    for _ in range(max_rounds):
        bd = enc.bounds(a, b, mean_value=mean_value)
        bad = ~np.isfinite(bd.d1 + bd.t1 + bd.d2 + bd.t2)
        done.append(_select(bd, ~bad))
        if not bad.any():
            break
        # A piece whose midpoint already has a vanished y weight (as casteljau
        # judges it) is reported at once, instead of being halved to min_step.
        mid_all = 0.5 * (a + b)
        at_mid = np.full(len(a), np.inf)
        at_mid[bad] = enc.bounds(mid_all[bad], mid_all[bad], mean_value=False).weight_low
        stop = bad & ((b - a <= min_step) | (at_mid <= W_MIN_REL * float(enc.weights.max())))
        if stop.any():
            k = int(np.argmax(stop))
            i = int(bd.pair[k])
            exc = DenominatorError(
                "y",
                int(bd.level[k]) or 1,
                (i, i + 1),
                float(mid_all[k]),
                float(min(at_mid[k], bd.weight_low[k])),
                s_interval=(float(a[k]), float(b[k])),
            )
            raise exc
        mid = 0.5 * (a[bad] + b[bad])
        a, b = np.concatenate([a[bad], mid]), np.concatenate([mid, b[bad]])
    else:  # pragma: no cover - min_step stops the halving long before
        raise RuntimeError("bounded_steps: too many rounds")
    fields = ("a", "b", "d1", "t1", "d2", "t2", "weight_low", "level", "pair")
    cat = {f: np.concatenate([getattr(d, f) for d in done]) for f in fields}
    order = np.argsort(cat["a"], kind="stable")
    return DerivativeBounds(**{f: v[order] for f, v in cat.items()})


def _select(bd: DerivativeBounds, keep: np.ndarray) -> DerivativeBounds:
    return DerivativeBounds(**{f: getattr(bd, f)[keep] for f in bd.__dataclass_fields__})


def step_travel(enc: CasteljauEnclosure, s, r_max: float, *, pieces: int = 1) -> np.ndarray:
    """Proven longest path of a point within ``r_max`` over each step of the grid ``s``.

    Each step is cut into ``pieces`` equal parts (tighter: the bound uses the
    largest speed on each part), split further where a denominator is not
    excluded (:func:`bounded_steps`, which may raise DenominatorError).

    Parameters
    ----------
    s : array_like, shape (N,)
        Sorted parameters in [0, 1].

    Returns
    -------
    ndarray, shape (N-1,)

    Examples
    --------
    >>> enc = CasteljauEnclosure([[0, 0, 0], [3, 4, 0]], e=1.0)  # |d'| = 5
    >>> bool(np.allclose(step_travel(enc, [0.0, 0.5, 1.0], 1.0), 2.5))
    True
    """
    s = np.asarray(s, dtype=np.float64)
    n = len(s) - 1
    f = np.linspace(0.0, 1.0, pieces + 1)
    cuts = s[:-1, None] + np.diff(s)[:, None] * f[None, :]
    cuts[:, -1] = s[1:]  # the pieces cover each step exactly
    bd = bounded_steps(enc, cuts[:, :-1].ravel(), cuts[:, 1:].ravel())
    step = np.clip(np.searchsorted(s, bd.a, side="right") - 1, 0, n - 1)
    return np.bincount(step, weights=bd.travel(r_max), minlength=n)

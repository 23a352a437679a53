"""Outward-rounded interval arithmetic, elementwise over numpy arrays.

The floating-point footing of :mod:`shapemotion.motion.enclosure` (docs/math.md,
"Outward rounding"): every operation of :class:`Iv` returns an interval that holds
the exact result of the operation on any points of its operands, assuming IEEE 754
binary64 with round-to-nearest and ``np.cos``/``np.sin`` within :data:`TRIG_ERROR`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TRIG_ERROR", "Iv", "iv_cos", "iv_sin"]

#: Assumed bound on ``|np.cos(x) − cos(x)|`` and ``|np.sin(x) − sin(x)|`` for
#: ``|x| <= 2**20``: 8 units in the last place of 1. Correctly rounded libms
#: are within 0.5 ulp of the result, glibc's within 1 ulp, numpy's own SIMD
#: kernels within 4 ulp; all of these are below 4·2^-52 in absolute terms
#: for results in [−1, 1], so this has a margin of 2.
TRIG_ERROR = 2.0**-49
_TRIG_RANGE = 2.0**20


# Outward rounding. For a correctly rounded result r of an exact x (IEEE 754,
# round to nearest), |x − r| <= 2^-53·|r| + 2^-1075 (the second term for
# results in the subnormal range). Moving r away by t = |r|·2^-51 + 2^-1021,
# itself computed in floating point, overshoots that with room for the
# rounding of t and of r ∓ t (docs/math.md, "Outward rounding"); it costs
# half of np.nextafter, the obvious way, which is slow in numpy.
_REL = 2.0**-51
_ABS = 2.0**-1021


def _pad(x):
    t = np.abs(x)
    t *= _REL
    t += _ABS
    return t


def _down(x):
    return x - _pad(x)


def _up(x):
    return x + _pad(x)


# --------------------------------------------------------------------------- intervals


class Iv:
    """Intervals ``[lo, hi]``, elementwise over arrays, rounded outward.

    Every operation moves the ends of its rounded result outward by
    ``|r|·2^-51 + 2^-1021`` (more than the rounding error of a correctly rounded
    IEEE 754 operation), so the exact result of the operation on any points of
    the operands lies inside. NaN marks an interval that is
    not known (an operation outside its domain); it propagates.
    """

    __slots__ = ("hi", "lo")

    def __init__(self, lo, hi=None):
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = self.lo if hi is None else np.asarray(hi, dtype=np.float64)

    def __add__(self, o):
        return Iv(_down(self.lo + o.lo), _up(self.hi + o.hi))

    def __sub__(self, o):
        return Iv(_down(self.lo - o.hi), _up(self.hi - o.lo))

    def __neg__(self):
        return Iv(-self.hi, -self.lo)  # exact

    def __mul__(self, o):
        p = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
        hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
        return Iv(_down(lo), _up(hi))

    def __getitem__(self, k):
        return Iv(self.lo[k], self.hi[k])

    def sqr(self) -> Iv:
        """``{x² : x in self}``: tighter than ``self * self`` when it holds 0."""
        a, b = self.lo * self.lo, self.hi * self.hi
        lo = np.where((self.lo <= 0) & (self.hi >= 0), 0.0, _down(np.minimum(a, b)))
        return Iv(lo, _up(np.maximum(a, b)))

    def recip(self) -> Iv:
        """``1/x``; NaN where the interval holds 0 (a denominator not excluded)."""
        bad = (self.lo <= 0) & (self.hi >= 0)
        with np.errstate(divide="ignore"):
            lo, hi = _down(1.0 / self.hi), _up(1.0 / self.lo)
        return Iv(np.where(bad, np.nan, lo), np.where(bad, np.nan, hi))

    def sqrt(self) -> Iv:
        """``sqrt(x)``; NaN where the interval reaches below 0."""
        with np.errstate(invalid="ignore"):
            lo, hi = np.maximum(_down(np.sqrt(self.lo)), 0.0), _up(np.sqrt(self.hi))
        return Iv(lo, hi)

    def meet(self, lo, hi) -> Iv:
        """Intersection with a range ``[lo, hi]`` known to hold the exact value."""
        return Iv(np.maximum(self.lo, lo), np.minimum(self.hi, hi))

    def mag(self) -> np.ndarray:
        """``max |x|`` over the interval (NaN stays NaN)."""
        return np.maximum(np.abs(self.lo), np.abs(self.hi))


def _trig(x: Iv, shift: float) -> Iv:
    """``cos(x − shift·π)`` over the interval: extremes where ``x/π − shift`` is an integer."""
    lo, hi = x.lo, x.hi
    f = np.cos if shift == 0 else np.sin
    f_lo, f_hi = f(lo), f(hi)
    out_lo = _down(np.minimum(f_lo, f_hi) - TRIG_ERROR)
    out_hi = _up(np.maximum(f_lo, f_hi) + TRIG_ERROR)
    # Integers k in [lo/π − shift, hi/π − shift]: even k is a maximum (+1), odd a
    # minimum (−1). The margin 1e-9 absorbs the rounding of the division (and
    # of np.pi) for |x| <= 2^20; including an extremum that is not there only
    # widens the result.
    a = lo / np.pi - shift - 1e-9
    b = hi / np.pi - shift + 1e-9
    k0 = np.ceil(a)
    has = k0 <= b
    both = k0 + 1 <= b
    even = np.mod(k0, 2) == 0
    wide = ~((np.abs(lo) <= _TRIG_RANGE) & (np.abs(hi) <= _TRIG_RANGE))
    out_hi = np.where(wide | both | (has & even), 1.0, out_hi)
    out_lo = np.where(wide | both | (has & ~even), -1.0, out_lo)
    bad = np.isnan(lo) | np.isnan(hi)
    out_lo, out_hi = np.maximum(out_lo, -1.0), np.minimum(out_hi, 1.0)
    return Iv(np.where(bad, np.nan, out_lo), np.where(bad, np.nan, out_hi))


def iv_cos(x: Iv) -> Iv:
    """Enclosure of ``cos`` over ``x`` (assumes :data:`TRIG_ERROR`)."""
    return _trig(x, 0.0)


def iv_sin(x: Iv) -> Iv:
    """Enclosure of ``sin`` over ``x``: ``sin x = cos(x − π/2)``, extremes at π/2 + kπ."""
    return _trig(x, 0.5)

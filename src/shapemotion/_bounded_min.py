"""The minimum of a smooth scalar function on a closed interval, by Brent's method.

Brent's ``localmin`` (R. P. Brent, *Algorithms for Minimization without Derivatives*,
1973, ch. 5): golden-section steps, replaced by a parabola through the three best
points whenever that parabola's step is inside the bracket and shorter than half the
step before last. Written here so that a run does not import ``scipy.optimize``,
which costs about half a second of start-up for a few one-dimensional searches. The
tolerance convention is the one of scipy's ``minimize_scalar(..., method="bounded")``,
``tol = sqrt(2.2e-16)·|x| + xatol/3``, and so is the order of every floating-point
operation, so that both return the same point to the last bit and the reports do not
change with the implementation (a test checks this against scipy).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

__all__ = ["ScalarMinimum", "bounded_minimum"]

#: The golden section's smaller part, (3 − √5)/2.
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))
#: The relative part of the tolerance (scipy's constant, kept for equal results).
_SQRT_EPS = math.sqrt(2.2e-16)


class ScalarMinimum(NamedTuple):
    """Where the search stopped: the best point ``x`` and its value ``fun``."""

    x: float
    fun: float
    nfev: int


def _unit_sign(v: float) -> float:
    """+1 or −1 as the sign of ``v``, and +1 for zero (a step never has length 0)."""
    return -1.0 if v < 0.0 else 1.0


def _parabola_step(x, fx, w, fw, v, fv, a, b, before_last) -> float | None:
    """The step from x to the vertex of the parabola through (v, fv), (w, fw), (x, fx), or
    None when that vertex is outside (a, b) or the step is not shorter than half of
    ``before_last`` (the parabola is then not trusted, and a golden step is taken)."""
    r = (x - w) * (fx - fv)
    q = (x - v) * (fx - fw)
    p = (x - v) * q - (x - w) * r
    q = 2.0 * (q - r)
    if q > 0.0:
        p = -p
    q = abs(q)
    if abs(p) < abs(0.5 * q * before_last) and q * (a - x) < p < q * (b - x):
        return (p + 0.0) / q
    return None


def bounded_minimum(
    f: Callable[[float], float], lo: float, hi: float, *, xatol: float, max_evals: int = 500
) -> ScalarMinimum:
    """A local minimum of ``f`` on ``[lo, hi]``, located to about ``xatol`` in x.

    Parameters
    ----------
    f : callable
        ``f(x) -> float`` for a float ``x`` in ``[lo, hi]``.
    lo, hi : float
        The bracket, ``lo < hi``.
    xatol : float
        Absolute tolerance in x (the relative part ``sqrt(2.2e-16)·|x|`` is added).
    max_evals : int
        At most this many evaluations of ``f`` (then the best point so far).

    Returns
    -------
    ScalarMinimum
        ``x``, ``fun = f(x)`` (the least value found) and the number of evaluations.

    Examples
    --------
    >>> m = bounded_minimum(lambda x: (x - 0.3) ** 2 + 1.0, 0.0, 1.0, xatol=1e-10)
    >>> round(m.x, 6), round(m.fun, 12)
    (0.3, 1.0)
    """
    a, b = lo, hi
    # x: least value so far; w: second least; v: the previous w (Brent's names)
    x = w = v = a + _GOLDEN * (b - a)
    fx = fw = fv = f(x)
    evals = 1
    step = last = 0.0  # the step just taken, and the one before it
    mid = 0.5 * (a + b)
    tol = _SQRT_EPS * abs(x) + xatol / 3.0
    while abs(x - mid) > 2.0 * tol - 0.5 * (b - a):
        vertex = None
        if abs(last) > tol:
            before_last, last = last, step
            vertex = _parabola_step(x, fx, w, fw, v, fv, a, b, before_last)
        if vertex is not None:
            step = vertex
            if (x + step) - a < 2.0 * tol or b - (x + step) < 2.0 * tol:
                step = tol * _unit_sign(mid - x)  # never evaluate within tol of an end
        else:
            last = (a - x) if x >= mid else (b - x)
            step = _GOLDEN * last
        u = x + _unit_sign(step) * max(abs(step), tol)
        fu = f(u)
        evals += 1
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v in (x, w):
                v, fv = u, fu
        mid = 0.5 * (a + b)
        tol = _SQRT_EPS * abs(x) + xatol / 3.0
        if evals >= max_evals:
            break
    return ScalarMinimum(x, fx, evals)

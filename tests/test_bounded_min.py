"""The run's own bounded Brent search: closed-form minima, and the same points as scipy's
``minimize_scalar(method="bounded")``, an independent implementation of the same method."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion._bounded_min import bounded_minimum


@given(
    c=st.floats(-5.0, 5.0),
    width=st.floats(0.1, 10.0),
    xatol=st.sampled_from([1e-12, 1e-9, 1e-6, 1e-3]),
)
def test_parabola_minimum_found_within_tolerance(c, width, xatol):
    # (x − c)² + 2 on [c − width/3, c + 2·width/3]: the minimum is at c, the value 2
    lo, hi = c - width / 3.0, c + 2.0 * width / 3.0
    m = bounded_minimum(lambda x: (x - c) ** 2 + 2.0, lo, hi, xatol=xatol)
    # plus the flatness floor: within |x − c| < √(ulp(2)) ≈ 2.1e-8 every value rounds to 2
    tol = 3 * (math.sqrt(2.2e-16) * abs(c) + xatol) + 3e-8
    assert abs(m.x - c) <= tol
    assert lo <= m.x <= hi
    assert abs(m.fun - 2.0) <= tol**2 + 1e-15


@given(lo=st.floats(-3.0, 3.0), width=st.floats(0.01, 5.0))
def test_monotone_function_stops_at_its_lower_end(lo, width):
    # exp(x) on [lo, hi] is least at lo; the search never evaluates beyond the bracket
    seen = []

    def f(x):
        seen.append(x)
        return math.exp(x)

    m = bounded_minimum(f, lo, lo + width, xatol=1e-10)
    assert lo <= min(seen) and max(seen) <= lo + width
    assert m.x - lo <= 3 * (math.sqrt(2.2e-16) * abs(lo) + 1e-10)
    assert m.nfev == len(seen)


def test_evaluation_cap_is_honoured():
    m = bounded_minimum(lambda x: math.cos(40 * x), 0.0, 1.0, xatol=1e-300, max_evals=7)
    assert m.nfev == 7


@settings(max_examples=200)
@given(
    coeffs=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=6),
    freq=st.floats(0.5, 12.0),
    lo=st.floats(-2.0, 2.0),
    width=st.floats(1e-6, 4.0),
    xatol=st.sampled_from([1e-12, 1e-9, 5e-8, 1e-5]),
)
def test_same_points_as_scipy_bounded_method(coeffs, freq, lo, width, xatol):
    from scipy.optimize import minimize_scalar

    def f(x):
        return float(np.polyval(coeffs, x) + math.sin(freq * x))

    hi = lo + width
    ours = bounded_minimum(f, lo, hi, xatol=xatol)
    theirs = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": xatol})
    # the same method with the same arithmetic: the same number of steps and the same point
    # (to a few units in the last place, in case a library rounds one product differently)
    assert ours.nfev == theirs.nfev
    assert math.isclose(ours.x, float(theirs.x), rel_tol=1e-14, abs_tol=1e-300)
    assert math.isclose(ours.fun, float(theirs.fun), rel_tol=1e-12, abs_tol=1e-12)

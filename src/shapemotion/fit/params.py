"""Parameters of the given poses and knots placed from them.

The shape-aware analogue of chord-length parametrisation: consecutive poses are spaced
in s by their object-norm distance, Eq. (5), the root mean square displacement of the
body's points between them. "chord" spaces them by ``sqrt(dx² + dy² + dθ²)`` (x, y, θ
with unit weights), "uniform" evenly.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion import shape_distance

__all__ = ["PARAMETRIZATIONS", "averaged_knots", "parameters"]

PARAMETRIZATIONS = ("objectnorm", "chord", "uniform", "given")


def parameters(poses: np.ndarray, method: str, *, a: float, b: float, given=None) -> np.ndarray:
    """Parameters ``s_i`` in [0, 1] for the poses, non-decreasing, 0 first and 1 last.

    Parameters
    ----------
    poses : ndarray, shape (N, 3)
        Principal-frame poses, radians.
    method : {"objectnorm", "chord", "uniform", "given"}
    a, b : float
        Semi-axes of the inertia ellipse (for "objectnorm").
    given : array_like, shape (N,), optional
        The parameters, for "given": strictly increasing values in [0, 1].

    Raises
    ------
    ValueError
        A zero step between consecutive poses (``poses[i]: ...``) for the distance-based
        methods, which would give two poses one parameter; bad ``given`` values.

    Examples
    --------
    >>> p = np.array([[0.0, 0, 0], [3, 4, 0], [3, 4, np.pi]])
    >>> parameters(p, "objectnorm", a=2.0, b=1.0).round(6).tolist()  # steps 5 and sqrt(5)
    [0.0, 0.690983, 1.0]
    """
    n = poses.shape[0]
    if method == "given":
        return _given(given, n)
    if given is not None:
        raise InputError(f"params: only used with parametrize='given', not {method!r}")
    if method == "uniform":
        return np.arange(n) / (n - 1)
    if method == "objectnorm":
        step = shape_distance(poses[:-1], poses[1:], a, b)
    elif method == "chord":
        step = np.sqrt(np.sum(np.diff(poses, axis=0) ** 2, axis=1))
    else:
        raise InputError(
            f"parametrize: must be one of {', '.join(PARAMETRIZATIONS)}, got {method!r}"
        )
    scale = float(np.max(step)) if step.size else 0.0
    zero = step <= 1e-12 * max(scale, 1e-300)
    if zero.any():
        i = int(np.argmax(zero)) + 1
        what = "object-norm distance" if method == "objectnorm" else "chord length"
        raise InputError(
            f"poses[{i}]: equal to poses[{i - 1}] ({what} 0), so the two would "
            f"get one parameter; remove the duplicate or give parameters"
        )
    cum = np.concatenate([[0.0], np.cumsum(step)])
    out = cum / cum[-1]
    out[-1] = 1.0
    return out


def _given(given, n: int) -> np.ndarray:
    if given is None:
        raise InputError("params: parametrize='given' needs the parameters")
    s = np.asarray(given, dtype=np.float64)
    if s.shape != (n,):
        raise InputError(f"params: expected {n} parameters (one per pose), got shape {s.shape}")
    for i, v in enumerate(s):
        if not (np.isfinite(v) and 0.0 <= v <= 1.0):
            raise InputError(f"params[{i}]: must be in [0, 1], got {v}")
        if i and v <= s[i - 1]:
            raise InputError(f"params[{i}]: must increase, got {v:g} after {s[i - 1]:g}")
    return s


def averaged_knots(s: np.ndarray, count: int, degree: int) -> np.ndarray:
    """Clamped knots for ``count`` control poses placed from the parameters ``s``.

    For interpolation (``count == len(s)``) each interior knot is the mean of ``degree``
    consecutive parameters; for approximation (fewer control poses) each is a blend of
    neighbouring parameters at evenly spaced fractional indices. Both place at least one
    parameter in every knot span, so the least-squares problem at e = 1 is well posed
    (the Schoenberg–Whitney condition). The rule is the textbook one (Piegl and Tiller,
    The NURBS Book, Eqs. 9.8 and 9.69), written here because scipy exposes no such
    function for approximation.

    Examples
    --------
    >>> averaged_knots(np.array([0.0, 0.2, 0.5, 0.9, 1.0]), 5, 2).round(6).tolist()
    [0.0, 0.0, 0.0, 0.35, 0.7, 1.0, 1.0, 1.0]
    """
    p, m = int(degree), s.shape[0]
    inner_count = count - p - 1
    if inner_count <= 0:
        return np.concatenate([np.zeros(p + 1), np.ones(p + 1)])
    if count == m:
        inner = np.array([s[j : j + p].mean() for j in range(1, count - p)])
    else:
        d = m / (count - p)
        pos = d * np.arange(1, count - p)
        j = pos.astype(int)
        frac = pos - j
        inner = (1.0 - frac) * s[j - 1] + frac * s[j]
    inner = np.clip(inner, np.nextafter(0.0, 1.0), np.nextafter(1.0, 0.0))
    return np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])

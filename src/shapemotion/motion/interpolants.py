"""Shape-dependent two-pose interpolants, Eq. (25) of the paper.

Between two poses whose angles differ by ``theta12``, the body's angle is blended
linearly in ``s`` and the translation component along the start frame's U (x)
and V (y) axes by ``f_x(s)`` and ``f_y(s)``. The shape enters only through
``e = b/a``, the axis ratio of the inertia ellipse.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError

__all__ = ["check_e", "check_s", "interpolants", "sin2_half"]


def check_e(e, name: str = "e") -> float:
    """Validate a shape ratio ``e = b/a`` in (0, 1] and return it as float."""
    try:
        val = float(e)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: must be a number in (0, 1], got {e!r}") from exc
    if not np.isfinite(val):
        raise InputError(f"{name}: must be finite, got {val}")
    if val > 1.0:
        raise InputError(
            f"{name}: must be in (0, 1], got {val}; e = b/a > 1 means the axes are swapped "
            f"(use e = {1.0 / val:.6g} with the major axis as U)"
        )
    if val <= 0.0:
        raise InputError(f"{name}: must be in (0, 1], got {val}")
    if val * val < np.finfo(np.float64).tiny:
        # Eq. (25) divides by e² + c, which is 0/0 at θ12 = 0 once e² underflows.
        raise InputError(f"{name}: must be at least 1.5e-154 (e² underflows), got {val:g}")
    return val


def check_s(s, name: str = "s") -> np.ndarray:
    """Validate motion parameters: finite values in [0, 1], returned as 1-D float64."""
    try:
        arr = np.atleast_1d(np.asarray(s, dtype=np.float64))
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: must be numbers in [0, 1], got {s!r}") from exc
    if arr.ndim != 1:
        raise InputError(f"{name}: must be a scalar or 1-D array, got shape {arr.shape}")
    bad = ~np.isfinite(arr) | (arr < 0.0) | (arr > 1.0)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"{name}[{i}]: must be in [0, 1], got {arr[i]}")
    return arr


def sin2_half(theta) -> np.ndarray:
    """``sin²(θ/2)``, computed as ``(1 − cos θ)/2`` without cancellation issues."""
    return np.sin(0.5 * np.asarray(theta, dtype=np.float64)) ** 2


def _fxy(s, c, e2):
    # Eq. (25) with c = (1 − e²) sin²(θ12/2). Both denominators are >= e² > 0, so
    # there is no 0/0 at θ12 = 0 and no special case is needed.
    s2 = s * s
    fx = s * np.sqrt((e2 + s2 * c) / (e2 + c))
    fy = s * np.sqrt((1.0 - s2 * c) / (1.0 - c))
    return fx, fy


def interpolants(s, theta12, e) -> tuple[np.ndarray, np.ndarray]:
    """Translational interpolants ``(f_x(s), f_y(s))`` of Eq. (25).

    Parameters
    ----------
    s : float or array_like, shape (K,)
        Motion parameter in [0, 1].
    theta12 : float or array_like, broadcastable to s
        Angle from the first pose to the second, radians (not wrapped).
    e : float
        Shape ratio ``b/a`` of the inertia ellipse, in (0, 1].

    Returns
    -------
    f_x, f_y : ndarray, shape (K,)
        ``f_x`` blends the component along the first pose's major axis U,
        ``f_y`` the one along V. ``f(0) = 0`` and ``f(1) = 1``; at ``e = 1`` both
        equal ``s``. ``f_y`` may exceed 1 (peak ``1/sqrt(4c(1−c))`` for
        ``c = (1−e²)sin²(θ12/2) > 1/2``).

    Examples
    --------
    >>> fx, fy = interpolants([0.0, 0.5, 1.0], np.pi / 3, 0.1)
    >>> fx.round(4).tolist(), fy.round(4).tolist()
    ([0.0, 0.2642, 1.0], [0.0, 0.5583, 1.0])
    """
    e = check_e(e)
    s_arr = check_s(s)
    try:
        th = np.asarray(theta12, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"theta12: must be numbers, got {theta12!r}") from exc
    if not np.all(np.isfinite(th)):
        raise InputError(f"theta12: must be finite, got {theta12!r}")
    try:
        s_b, th_b = np.broadcast_arrays(s_arr, th)
    except ValueError as exc:
        raise InputError(
            f"theta12: shape {th.shape} does not broadcast with s of shape {s_arr.shape}"
        ) from exc
    c = (1.0 - e * e) * sin2_half(th_b)
    return _fxy(s_b, c, e * e)

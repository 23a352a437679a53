"""The weighted, shape-dependent de Casteljau algorithm (Eqs. 26–31).

Each level blends neighbouring poses with the two-pose interpolants of Eq. (25):
the angle rational-linearly in ``s``, the x and y components rational-linearly in
``f_x(s)`` and ``f_y(s)``, each component with its own running weight (Eq. 30).
``θ12`` is taken at the current level, so at levels ≥ 2 it depends on ``s``.
"""

from __future__ import annotations

from math import comb

import numpy as np

from shapemotion.errors import DenominatorError
from shapemotion.model import FRAMES, LIMITS
from shapemotion.motion.interpolants import check_e, check_s
from shapemotion.motion.poses import as_poses, compose, relative

__all__ = ["DenominatorError", "casteljau", "check_weights", "rational_bezier"]

#: A running weight at or below this fraction of the largest weight is taken as
#: vanished: the pose would be at (or numerically near) infinity.
W_MIN_REL = 1e-9

#: Largest supported ratio of the largest to the smallest weight. Beyond it the motion
#: crowds into one control pose faster than adaptive sampling resolves (swept areas
#: then miss their 1e-4 accuracy), and the vanishing test above loses its meaning.
MAX_WEIGHT_RATIO = LIMITS["weight_ratio"]

_CHUNK = 1 << 14  # s values per block: keeps the per-level arrays in cache


def check_weights(weights, count: int, name: str = "weights") -> np.ndarray:
    """Validate ``count`` positive finite weights; None means all ones."""
    if weights is None:
        return np.ones(count)
    try:
        w = np.asarray(weights, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: must be {count} positive numbers, got {weights!r}") from exc
    if w.ndim != 1 or w.shape[0] != count:
        raise ValueError(
            f"{name}: expected {count} weights (one per control pose), got shape {w.shape}"
        )
    for i, wi in enumerate(w):
        if not np.isfinite(wi):
            raise ValueError(f"{name}[{i}]: must be finite, got {wi}")
        if wi <= 0:
            raise ValueError(f"{name}[{i}]: must be > 0, got {wi:g}")
    ratio = float(w.max() / w.min())
    if ratio > MAX_WEIGHT_RATIO * (1 + 1e-9):
        raise ValueError(
            f"{name}: the largest weight is {ratio:.3g} times the smallest; at most "
            f"{MAX_WEIGHT_RATIO:g} is supported (only ratios matter: rescale or bring them "
            f"closer)"
        )
    return w


def _check_control(control) -> np.ndarray:
    ctrl = as_poses(control, "control", allow_single=False)
    if ctrl.shape[0] < 2:
        raise ValueError(f"control: need at least 2 control poses, got shape {ctrl.shape}")
    return ctrl


def _check_frame(frame) -> str:
    if frame not in FRAMES:
        allowed = ", ".join(repr(f) for f in FRAMES)
        raise ValueError(f"frame: must be one of {allowed}, got {frame!r}")
    return frame


def _recursion(ctrl: np.ndarray, w: np.ndarray, s: np.ndarray, e2: float) -> np.ndarray:
    """Run the recursion on one block of s in homogeneous form (X = W·x).

    Only the y weight can vanish: f_x and s stay in [0, 1], so the x and theta
    weights remain convex combinations of positive weights, while f_y may
    exceed 1 (MATH.md) and push W_y through zero.
    """
    k = s.shape[0]
    one_s = 1.0 - s
    s2 = s * s
    w_min = W_MIN_REL * float(w.max())
    wx = np.repeat(w[:, None], k, axis=1)
    wy = wx.copy()
    wt = wx.copy()
    hx = wx * ctrl[:, 0:1]
    hy = wy * ctrl[:, 1:2]
    ht = wt * ctrl[:, 2:3]
    theta = np.repeat(ctrl[:, 2:3], k, axis=1)
    n = ctrl.shape[0] - 1
    q = 1.0 - e2
    for level in range(1, n + 1):
        # c = (1 − e²) sin²(θ12/2) = (1 − e²)(1 − cos θ12)/2
        c = np.cos(theta[1:] - theta[:-1])
        c *= -0.5 * q
        c += 0.5 * q
        sc = s2 * c
        fx = np.sqrt((e2 + sc) / (e2 + c)) * s
        fy = np.sqrt((1.0 - sc) / (1.0 - c)) * s
        hx = hx[:-1] + (hx[1:] - hx[:-1]) * fx
        wx = wx[:-1] + (wx[1:] - wx[:-1]) * fx
        hy = hy[:-1] + (hy[1:] - hy[:-1]) * fy
        wy = wy[:-1] + (wy[1:] - wy[:-1]) * fy
        ht = ht[:-1] * one_s + ht[1:] * s
        wt = wt[:-1] * one_s + wt[1:] * s
        low = wy <= w_min
        if low.any():
            i, j = np.unravel_index(int(np.argmax(low)), wy.shape)
            raise DenominatorError("y", level, (int(i), int(i) + 1), float(s[j]), wy[i, j])
        theta = ht / wt
    return np.stack([hx[0] / wx[0], hy[0] / wy[0], theta[0]], axis=-1)


def casteljau(control, s, *, e, weights=None, frame: str = "start") -> np.ndarray:
    """Poses of the shape-dependent Bézier-like motion (Eqs. 25, 27–31, any degree).

    Parameters
    ----------
    control : array_like, shape (n+1, 3)
        Control poses ``(x, y, theta)`` of the body's **principal frame**
        (centroid, major axis), theta in radians, n+1 ≥ 2. Angles are not wrapped.
    s : float or array_like, shape (K,)
        Motion parameter(s) in [0, 1].
    e : float
        Shape ratio ``b/a`` of the inertia ellipse, in (0, 1].
    weights : array_like, shape (n+1,), optional
        Positive weights, default all 1. Level 0 uses them for x, y and theta
        alike; each component then keeps its own running weight (Eq. 30).
    frame : {"start", "world"}
        ``"start"`` applies Eq. (25) in the fixed frame aligned with the first
        control pose, which makes the motion invariant under rigid changes of
        the world frame; ``"world"`` applies it to world x, y literally. The two
        agree when ``control[0, 2] == 0``.

    Returns
    -------
    ndarray, shape (K, 3), or (3,) for a scalar ``s``
        Poses of the principal frame. ``s = 0`` and ``s = 1`` give the end
        control poses.

    Raises
    ------
    ValueError
        For bad arguments; :class:`DenominatorError` (a ValueError) when a
        running weight vanishes at some sampled ``s``.

    Examples
    --------
    >>> ctrl = np.array([[2, 4, 0], [8, 15, -np.pi / 6], [20, 10, -np.pi / 3]])
    >>> casteljau(ctrl, [0.0, 1.0], e=0.1).round(6).tolist()
    [[2.0, 4.0, 0.0], [20.0, 10.0, -1.047198]]
    """
    ctrl = _check_control(control)
    w = check_weights(weights, ctrl.shape[0])
    e = check_e(e)
    frame = _check_frame(frame)
    scalar = np.ndim(s) == 0
    s_arr = check_s(s)
    if frame == "start":
        base = ctrl[0]
        local = relative(base, ctrl)
    else:
        local = ctrl
    out = np.empty((s_arr.shape[0], 3))
    for lo in range(0, s_arr.shape[0], _CHUNK):
        block = s_arr[lo : lo + _CHUNK]
        out[lo : lo + block.shape[0]] = _recursion(local, w, block, e * e)
    if frame == "start":
        out = compose(base, out)
    # Exact end conditions: s = 0 and s = 1 return the end poses bit for bit.
    out[s_arr == 0.0] = ctrl[0]
    out[s_arr == 1.0] = ctrl[-1]
    return out[0] if scalar else out


def rational_bezier(control, s, weights=None) -> np.ndarray:
    """Classical rational Bézier on ``(x, y, theta)`` in Bernstein form: the e = 1 reference.

    Parameters
    ----------
    control : array_like, shape (n+1, 3)
    s : float or array_like, shape (K,)
        Parameter in [0, 1].
    weights : array_like, shape (n+1,), optional
        Positive weights, default all 1.

    Returns
    -------
    ndarray, shape (K, 3), or (3,) for a scalar ``s``
        ``Σ w_i B_i^n(s) P_i / Σ w_i B_i^n(s)``.

    Examples
    --------
    >>> rational_bezier([[0, 0, 0], [1, 2, 0], [2, 0, 0]], 0.5).tolist()
    [1.0, 1.0, 0.0]
    """
    ctrl = _check_control(control)
    w = check_weights(weights, ctrl.shape[0])
    scalar = np.ndim(s) == 0
    s_arr = check_s(s)
    n = ctrl.shape[0] - 1
    i = np.arange(n + 1)
    binom = np.array([comb(n, k) for k in range(n + 1)], dtype=np.float64)
    basis = binom * s_arr[:, None] ** i * (1.0 - s_arr[:, None]) ** (n - i)
    wb = basis * w
    out = (wb @ ctrl) / wb.sum(axis=1, keepdims=True)
    return out[0] if scalar else out

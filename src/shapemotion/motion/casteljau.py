"""The weighted, shape-dependent de Casteljau algorithm (Eqs. 26–31).

Each level blends neighbouring poses with the two-pose interpolants of Eq. (25):
the angle rational-linearly in ``s``, the x and y components rational-linearly in
``f_x(s)`` and ``f_y(s)``, each component with its own running weight (Eq. 30).
``θ12`` is taken at the current level, so at levels ≥ 2 it depends on ``s``.
Frames and the derivative forward mode: docs/math.md.
"""

from __future__ import annotations

from math import comb

import numpy as np

from shapemotion.errors import DenominatorError
from shapemotion.motion import _engine
from shapemotion.motion._checks import (
    check_control,
    check_frame,
    check_order,
    check_weights,
)
from shapemotion.motion._engine import W_MIN_REL
from shapemotion.motion.interpolants import check_e, check_s
from shapemotion.motion.poses import relative

__all__ = [
    "W_MIN_REL",
    "DenominatorError",
    "bezier_arguments",
    "bezier_jets",
    "casteljau",
    "check_weights",
    "rational_bezier",
]


def blend_frame(ctrl: np.ndarray, frame: str):
    """Control poses in the blending frame, and that frame's pose (None for world).

    "start" blends in the frame of the first control pose (invariant under rigid
    changes of the world frame); "world" literally in world x, y; "pair" in world
    coordinates too, because each of its blends rotates into its own pose's frame.
    """
    if frame == "start":
        return relative(ctrl[0], ctrl), ctrl[0]
    return ctrl, None


def casteljau(control, s, *, e, weights=None, frame: str = "start", order: int = 0):
    """Poses of the shape-dependent Bézier-like motion (Eqs. 25, 27–31, any degree).

    Parameters
    ----------
    control : array_like, shape (n+1, 3)
        Control poses ``(x, y, theta)`` of the body's **principal frame**
        (centroid, major axis), theta in radians, n+1 ≥ 2. Angles are not wrapped.
        Coordinates at most ``LIMITS["abs_value"]`` in magnitude, angles at most
        ``LIMITS["abs_angle_deg"]`` degrees.
    s : float or array_like, shape (K,)
        Motion parameter(s) in [0, 1].
    e : float
        Shape ratio ``b/a`` of the inertia ellipse, in (0, 1].
    weights : array_like, shape (n+1,), optional
        Positive weights, default all 1. Level 0 uses them for x, y and theta
        alike; each component then keeps its own running weight (Eq. 30).
    frame : {"start", "world", "pair"}
        ``"start"`` applies Eq. (25) in the fixed frame aligned with the first
        control pose, which makes the motion invariant under rigid changes of
        the world frame; ``"world"`` applies it to world x, y literally (the two
        agree when ``control[0, 2] == 0``); ``"pair"`` does each blend in the
        principal frame of its own first pose, with one running weight per pose
        (docs/math.md, "Frames"). It equals "start" for two control poses.
    order : {0, 1, 2}
        Also return the exact derivatives with respect to s up to this order.

    Returns
    -------
    ndarray, shape (K, 3), or (3,) for a scalar ``s``, when ``order == 0``
        Poses of the principal frame. ``s = 0`` and ``s = 1`` give the end
        control poses.
    ndarray, shape (order+1, K, 3), or (order+1, 3) for a scalar ``s``, otherwise
        ``[pose, d pose/ds, d² pose/ds²]`` up to ``order``.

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
    >>> casteljau(ctrl[[0, 2]], 0.5, e=1.0, order=1)[1].round(6).tolist()
    [18.0, 6.0, -1.047198]
    """
    ctrl = check_control(control)
    e = check_e(e)
    frame = check_frame(frame)
    args = bezier_arguments(ctrl, e=e, frame=frame, weights=weights)
    order = check_order(order)
    scalar = np.ndim(s) == 0
    s_arr = check_s(s)
    out = bezier_jets(ctrl, s_arr, e=e, frame=frame, order=order, **args)
    return _engine.shaped(out, scalar, order)


def bezier_arguments(ctrl: np.ndarray, *, e: float, frame: str, weights=None) -> dict:
    """The validated keyword arguments of :func:`bezier_jets` (weights: default ones)."""
    return {"weights": check_weights(weights, ctrl.shape[0])}


def bezier_jets(ctrl, s, *, e, frame, order, weights) -> np.ndarray:
    """:func:`casteljau` on validated arguments: shape ``(order+1, K, 3)`` for s of (K,)."""
    local, base = blend_frame(ctrl, frame)
    x, y, t = (local[:, k : k + 1] for k in range(3))
    wc = np.asarray(weights, dtype=np.float64)[:, None]

    def where(level, i, j):
        return (i, i + 1), None

    def block(sb, lo):
        alpha = [sb, 1.0, None][: order + 1]
        jets = _engine.run(
            x,
            y,
            t,
            wc,
            lambda level: alpha,
            e * e,
            pair_frame=frame == "pair",
            order=order,
            where=where,
            s=sb,
        )
        return _engine.assemble(jets, base, order)

    out = _engine.chunked(s, order, block)
    return _engine.checked(out, s, (ctrl[0], ctrl[-1]), "casteljau")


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
    ctrl = check_control(control)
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

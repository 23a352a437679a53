"""Argument checks shared by every motion kind (issue 12: finite numbers only).

Limits come from ``model.LIMITS``: coordinates and weights up to ``abs_value`` in
magnitude, angles up to ``abs_angle_deg`` degrees (given in radians here). Inside those
limits every intermediate of the recursion stays far from overflow (homogeneous values
are at most ``abs_value²``), so the only way to infinity is a vanishing denominator,
which the engine reports as a :class:`DenominatorError`.
"""

from __future__ import annotations

import numpy as np

from shapemotion import model
from shapemotion.errors import InputError
from shapemotion.motion.poses import as_poses

__all__ = ["FRAMES", "check_control", "check_finite", "check_frame", "check_order", "check_weights"]

#: Frames the motion functions accept. "pair" is new in the motion package; the
#: scenario model (``model.FRAMES``) gains it when scenarios can use it.
FRAMES = tuple(dict.fromkeys((*model.FRAMES, "pair")))


def check_control(control, name: str = "control", minimum: int = 2) -> np.ndarray:
    """Validate control poses ``(n+1, 3)`` within the model limits."""
    ctrl = as_poses(control, name, allow_single=False)
    if ctrl.shape[0] < minimum:
        raise InputError(f"{name}: need at least {minimum} control poses, got shape {ctrl.shape}")
    check_pose_limits(ctrl, name)
    return ctrl


def check_pose_limits(arr: np.ndarray, name: str) -> None:
    """Refuse coordinates over ``abs_value`` and angles over ``abs_angle_deg`` degrees."""
    lim = model.LIMITS["abs_value"]
    lim_angle = np.deg2rad(model.LIMITS["abs_angle_deg"])
    big = np.abs(arr[:, :2]) > lim
    if big.any():
        i, j = np.argwhere(big)[0]
        raise InputError(f"{name}[{i}][{j}]: magnitude at most {lim:g}, got {arr[i, j]:g}")
    big = np.abs(arr[:, 2]) > lim_angle
    if big.any():
        i = int(np.argmax(big))
        raise InputError(
            f"{name}[{i}][2]: angle magnitude at most {model.LIMITS['abs_angle_deg']:g} "
            f"degrees ({lim_angle:.6g} rad), got {arr[i, 2]:g} rad"
        )


def check_weights(weights, count: int, name: str = "weights") -> np.ndarray:
    """Validate ``count`` positive finite weights; None means all ones.

    Each weight must lie in ``[1/abs_value, abs_value]`` and the ratio of the largest to
    the smallest at most ``LIMITS["weight_ratio"]``: beyond it the motion crowds into one
    control pose faster than adaptive sampling resolves (swept areas then miss their
    1e-4 accuracy), and the vanishing-denominator test loses its meaning.
    """
    if weights is None:
        return np.ones(count)
    try:
        w = np.asarray(weights, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: must be {count} positive numbers, got {weights!r}") from exc
    if w.ndim != 1 or w.shape[0] != count:
        raise InputError(
            f"{name}: expected {count} weights (one per control pose), got shape {w.shape}"
        )
    lim = model.LIMITS["abs_value"]
    for i, wi in enumerate(w):
        if not np.isfinite(wi):
            raise InputError(f"{name}[{i}]: must be finite, got {wi}")
        if wi <= 0:
            raise InputError(f"{name}[{i}]: must be > 0, got {wi:g}")
        if not 1.0 / lim <= wi <= lim:
            raise InputError(f"{name}[{i}]: must be in [{1 / lim:g}, {lim:g}], got {wi:g}")
    ratio = float(w.max() / w.min())
    max_ratio = model.LIMITS["weight_ratio"]
    if ratio > max_ratio * (1 + 1e-9):
        raise InputError(
            f"{name}: the largest weight is {ratio:.3g} times the smallest; at most "
            f"{max_ratio:g} is supported (only ratios matter: rescale or bring them "
            f"closer)"
        )
    return w


def check_frame(frame) -> str:
    if frame not in FRAMES:
        allowed = ", ".join(repr(f) for f in FRAMES)
        raise InputError(f"frame: must be one of {allowed}, got {frame!r}")
    return frame


def check_order(order) -> int:
    if isinstance(order, bool) or order not in (0, 1, 2):
        raise InputError(f"order: must be 0, 1 or 2 (derivatives wanted), got {order!r}")
    return int(order)


def check_finite(out: np.ndarray, what: str) -> np.ndarray:
    """Last line of defence: never hand inf or NaN to a caller."""
    if not np.all(np.isfinite(out)):
        raise InputError(
            f"{what}: the motion is not finite in floating point at some sample "
            f"(a denominator or e² too close to zero); raise e or bring the weights closer"
        )
    return out

"""Pose arrays and planar rigid transforms.

A pose is ``(x, y, theta)``: a frame's origin in world coordinates and the angle
of its first axis from world X, in radians. A batch of poses has shape ``(N, 3)``.
Angles are never wrapped: a turn from 0 to 350 degrees stays a turn of 350 degrees.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError

__all__ = [
    "as_points",
    "as_poses",
    "chord_travel",
    "compose",
    "inverse",
    "relative",
    "transform_points",
    "vertices_at",
]


def as_poses(poses, name: str = "poses", *, allow_single: bool = True) -> np.ndarray:
    """Validate and return poses as a float64 array of shape ``(N, 3)``.

    Parameters
    ----------
    poses : array_like, shape (3,) or (N, 3)
        One pose or a batch of poses ``(x, y, theta)``.
    name : str
        Argument name used in error messages.
    allow_single : bool
        Accept a single pose of shape ``(3,)`` (returned as ``(1, 3)``).

    Raises
    ------
    ValueError
        If the shape is wrong or any value is NaN or infinite.

    Examples
    --------
    >>> as_poses([1, 2, 0.5]).shape
    (1, 3)
    """
    try:
        arr = np.asarray(poses, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected numbers of shape (N, 3), got {poses!r}") from exc
    if arr.ndim == 1 and allow_single and arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"{name}: expected shape (N, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name}[{bad[0]}][{bad[1]}]: must be finite, got {arr[tuple(bad)]}")
    return arr


def as_points(points, name: str = "points") -> np.ndarray:
    """Validate and return 2-D points as a float64 array of shape ``(M, 2)``."""
    try:
        arr = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected numbers of shape (M, 2), got {points!r}") from exc
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"{name}: expected shape (M, 2), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name}[{bad[0]}][{bad[1]}]: must be finite, got {arr[tuple(bad)]}")
    return arr


def compose(a, b) -> np.ndarray:
    """Compose rigid transforms: the pose ``b`` given in frame ``a``, in world terms.

    Parameters
    ----------
    a, b : array_like, shape (3,) or (N, 3)
        Broadcast against each other.

    Returns
    -------
    ndarray, shape (N, 3) or (3,)
        ``a ∘ b = (x_a + R(θ_a) (x_b, y_b), θ_a + θ_b)``.

    Examples
    --------
    >>> compose([1, 0, np.pi / 2], [1, 0, 0]).round(6).tolist()
    [1.0, 1.0, 1.570796]
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = a[..., 0] + c * b[..., 0] - s * b[..., 1]
    y = a[..., 1] + s * b[..., 0] + c * b[..., 1]
    return np.stack([x, y, a[..., 2] + b[..., 2]], axis=-1)


def inverse(p) -> np.ndarray:
    """Inverse rigid transform, so that ``compose(p, inverse(p))`` is the identity."""
    p = np.asarray(p, dtype=np.float64)
    c, s = np.cos(p[..., 2]), np.sin(p[..., 2])
    x = -(c * p[..., 0] + s * p[..., 1])
    y = -(-s * p[..., 0] + c * p[..., 1])
    return np.stack([x, y, -p[..., 2]], axis=-1)


def relative(base, p) -> np.ndarray:
    """Pose ``p`` expressed in the frame of ``base``: ``inverse(base) ∘ p``."""
    return compose(inverse(base), p)


def transform_points(poses, points) -> np.ndarray:
    """Place body-frame points at each pose.

    Parameters
    ----------
    poses : array_like, shape (N, 3)
    points : array_like, shape (M, 2)
        Points in the body's frame.

    Returns
    -------
    ndarray, shape (N, M, 2)
        World coordinates of every point at every pose.

    Examples
    --------
    >>> transform_points([[1, 1, np.pi]], [[1, 0]]).round(12).tolist()
    [[[0.0, 1.0]]]
    """
    poses = as_poses(poses)
    pts = as_points(points)
    c = np.cos(poses[:, 2])[:, None]
    s = np.sin(poses[:, 2])[:, None]
    px, py = pts[:, 0][None, :], pts[:, 1][None, :]
    x = poses[:, 0][:, None] + c * px - s * py
    y = poses[:, 1][:, None] + s * px + c * py
    return np.stack([x, y], axis=-1)


def vertices_at(poses, vertices) -> np.ndarray:
    """World vertices of a body at each pose; an alias of :func:`transform_points`.

    Parameters
    ----------
    poses : array_like, shape (N, 3)
    vertices : array_like, shape (M, 2)
        The body's vertices in the frame that the poses place.

    Returns
    -------
    ndarray, shape (N, M, 2)
    """
    return transform_points(poses, vertices)


def chord_travel(poses: np.ndarray, r_max: float) -> np.ndarray:
    """``|Δd| + r_max·|Δθ|`` between consecutive poses along the second-to-last axis.

    To first order, how far a point within ``r_max`` of the centroid moves from one
    pose to the next; the one place this chord form is written. It is an estimate of
    the travel along the continuous motion, never a bound on it: the proven bound is
    :func:`shapemotion.motion.kind_enclosure.speed_bound` (docs/math.md, "Guarantees
    between samples").

    Parameters
    ----------
    poses : ndarray, shape (..., K, 3)
    r_max : float

    Returns
    -------
    ndarray, shape (..., K − 1)

    Examples
    --------
    >>> chord_travel(np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.5]]), 2.0)  # 5 + 2·0.5
    array([6.])
    """
    d = np.diff(poses, axis=-2)
    return np.hypot(d[..., 0], d[..., 1]) + r_max * np.abs(d[..., 2])

"""The shape-dependent distance between two poses (Eqs. 3, 5 and 8) and motion lengths.

For a body whose inertia ellipse has semi-axes ``a ≥ b``, the root mean square
displacement of all its points between two poses of its principal frame is
``D = sqrt(d² + (a² + b²) sin²(θ/2))``, whatever the body's detailed shape.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shapemotion.errors import InputError
from shapemotion.motion.interpolants import sin2_half
from shapemotion.motion.poses import as_poses, relative

__all__ = [
    "converged_length",
    "converged_lengths",
    "object_norm_length",
    "path_length",
    "shape_distance",
    "shape_distance_components",
]


def _check_axes(a, b) -> tuple[float, float]:
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError) as exc:
        raise InputError(f"a, b: must be numbers, got {a!r}, {b!r}") from exc
    if not (np.isfinite(a) and a > 0):
        raise InputError(f"a: must be a finite number > 0, got {a}")
    if not (np.isfinite(b) and b > 0):
        raise InputError(f"b: must be a finite number > 0, got {b}")
    if b > a:
        raise InputError(f"b: must be <= a (a is the semi-major axis), got a = {a}, b = {b}")
    return a, b


def _pair(p0, p1) -> tuple[np.ndarray, np.ndarray, bool]:
    scalar = np.ndim(p0) == 1 and np.ndim(p1) == 1
    a0 = as_poses(p0, "p0")
    a1 = as_poses(p1, "p1")
    if a0.shape[0] != a1.shape[0] and 1 not in (a0.shape[0], a1.shape[0]):
        raise InputError(f"p0, p1: shapes {a0.shape} and {a1.shape} do not broadcast")
    return a0, a1, scalar


def shape_distance(p0, p1, a, b):
    """Shape-dependent distance ``D`` between poses, Eq. (5).

    Parameters
    ----------
    p0, p1 : array_like, shape (3,) or (N, 3)
        Poses of the principal frame (centroid, major axis), theta in radians.
    a, b : float
        Semi-axes of the inertia ellipse, ``a ≥ b > 0``.

    Returns
    -------
    float or ndarray, shape (N,)
        ``D = sqrt(d² + (a² + b²) sin²(θ/2))`` with ``d`` the centroid
        displacement and ``θ = θ1 − θ0``: the root mean square displacement of
        the body's points (Eq. 1).

    Examples
    --------
    >>> round(shape_distance([0, 0, 0], [3, 4, 0], 2.0, 1.0), 12)
    5.0
    >>> round(shape_distance([0, 0, 0], [0, 0, np.pi], 2.0, 1.0) ** 2, 12)
    5.0
    """
    a, b = _check_axes(a, b)
    a0, a1, scalar = _pair(p0, p1)
    d2 = (a1[:, 0] - a0[:, 0]) ** 2 + (a1[:, 1] - a0[:, 1]) ** 2
    out = np.sqrt(d2 + (a * a + b * b) * sin2_half(a1[:, 2] - a0[:, 2]))
    return float(out[0]) if scalar else out


def shape_distance_components(p0, p1, a, b):
    """Components ``(D_u, D_v)`` of the shape-dependent distance, Eq. (8).

    Parameters
    ----------
    p0, p1 : array_like, shape (3,) or (N, 3)
        Poses of the principal frame.
    a, b : float
        Semi-axes of the inertia ellipse, ``a ≥ b > 0``.

    Returns
    -------
    D_u, D_v : float or ndarray, shape (N,)
        Root mean square displacement along ``U`` and ``V`` of the principal
        frame of ``p0``; ``D_u² + D_v² = D²`` (Eq. 6).

    Examples
    --------
    >>> du, dv = shape_distance_components([0, 0, 0], [3, 4, 0], 2.0, 1.0)
    >>> round(du, 12), round(dv, 12)
    (3.0, 4.0)
    """
    a, b = _check_axes(a, b)
    a0, a1, scalar = _pair(p0, p1)
    rel = relative(a0, a1)
    sh2 = sin2_half(rel[:, 2])
    ch2 = 1.0 - sh2
    du = np.sqrt(rel[:, 0] ** 2 + (b * b * ch2 + a * a * sh2) * sh2)
    dv = np.sqrt(rel[:, 1] ** 2 + (b * b * sh2 + a * a * ch2) * sh2)
    if scalar:
        return float(du[0]), float(dv[0])
    return du, dv


def path_length(poses) -> float:
    """Length of the polyline through the poses' positions.

    Parameters
    ----------
    poses : array_like, shape (N, 3)

    Examples
    --------
    >>> path_length([[0, 0, 0], [3, 4, 1], [3, 5, 2]])
    6.0
    """
    p = as_poses(poses)
    return float(np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1])).sum())


def object_norm_length(poses, a, b) -> float:
    """Sum of the shape-dependent distance Eq. (5) between consecutive poses.

    As the sampling gets finer this converges to the motion's length in the
    object norm; for a pure rotation through ``Θ`` about the centroid the limit
    is ``k·|Θ|`` with ``k = sqrt(a² + b²)/2`` the polar radius of gyration.

    Parameters
    ----------
    poses : array_like, shape (N, 3)
    a, b : float

    Examples
    --------
    >>> th = np.linspace(0, np.pi, 2001)
    >>> poses = np.stack([0 * th, 0 * th, th], axis=1)
    >>> round(object_norm_length(poses, 2.0, 1.0), 6), round(float(np.sqrt(5)) / 2 * np.pi, 6)
    (3.512407, 3.512407)
    """
    p = as_poses(poses)
    if p.shape[0] < 2:
        return 0.0
    return float(shape_distance(p[:-1], p[1:], a, b).sum())


def converged_length(
    poses_at: Callable[[np.ndarray], np.ndarray],
    length: Callable[[np.ndarray], float],
    *,
    start: int = 257,
    rtol: float = 1e-10,
    max_samples: int = 1 << 20,
) -> tuple[float, float, int]:
    """Refine an even sampling of s until a polyline length converges.

    Both lengths used here approach their limit from below at second order, so
    the change on doubling is a safe over-estimate of the remaining error once
    it shrinks by about 4× per doubling.

    Parameters
    ----------
    poses_at : callable, s of shape (K,) -> poses of shape (K, 3)
    length : callable, poses of shape (K, 3) -> float
    start, rtol, max_samples
        Initial sample count, relative stopping change, and the cap.

    Returns
    -------
    value, change, samples : float, float, int
        The finest value, the last change on doubling and the samples used.
    """
    return converged_lengths(poses_at, [length], start=start, rtol=rtol, max_samples=max_samples)[0]


def converged_lengths(
    poses_at, lengths, *, start: int = 257, rtol: float = 1e-10, max_samples: int = 1 << 20
) -> list[tuple[float, float, int]]:
    """:func:`converged_length` for several lengths, sampling the motion once per level.

    Each length stops at its own level, so every result equals a separate
    :func:`converged_length` call with the same settings.
    """
    n = max(int(start), 2)
    p = poses_at(np.linspace(0.0, 1.0, n))
    prev = [length(p) for length in lengths]
    done: list[tuple[float, float, int] | None] = [None] * len(lengths)
    while any(d is None for d in done):
        n = 2 * n - 1
        p = poses_at(np.linspace(0.0, 1.0, n))
        for i, length in enumerate(lengths):
            if done[i] is not None:
                continue
            cur = length(p)
            change = abs(cur - prev[i])
            if change <= rtol * max(abs(cur), 1e-300) or n >= max_samples:
                done[i] = (cur, change, n)
            prev[i] = cur
    return done

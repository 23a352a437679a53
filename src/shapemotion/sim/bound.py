"""The motion bound: how far any point of a moving body can travel over a step in s.

A body point ``p`` with ``|p| <= r_max`` from the frame origin moves at speed at
most ``|x'(s)| + r_max·|θ'(s)|``. Everything in playback that must not miss a
contact (detection, clearance, contact search, culling, physics sub-steps) uses
:func:`path_bound` or, for a bare per-step estimate, :func:`chord_bound`. The
formula ``|Δd| + r_max·|Δθ|`` is written once, in :func:`chord_bound`; a proven
bound (issue 16) replaces it here and nowhere else.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError
from shapemotion.sim.checks import track_poses
from shapemotion.sim.records import Track

__all__ = ["MIN_STEP", "PATH_CONVERGED", "PATH_SUBSTEPS", "chord_bound", "path_bound",
           "subdivide"]

#: Sub-steps per step in :func:`path_bound`; halving them gives the error estimate.
PATH_SUBSTEPS = 4
#: A step whose chord estimate changes by more than this (relative) when its
#: sub-steps are halved is not yet resolved: it is split in two and bounded again.
PATH_CONVERGED = 0.02
#: Steps narrower than this in s are never split (rounding floor of s itself).
MIN_STEP = 1e-12


def chord_bound(poses: np.ndarray, r_max: float) -> np.ndarray:
    """``|Δ(x, y)| + r_max·|Δθ|`` between consecutive poses.

    Parameters
    ----------
    poses : ndarray, shape (..., K, 3)
        Poses ``(x, y, θ)`` along the second-to-last axis.
    r_max : float
        Largest distance of a body point from the frame origin.

    Returns
    -------
    ndarray, shape (..., K − 1)

    Examples
    --------
    >>> chord_bound(np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.5]]), 2.0)  # 5 + 2·0.5
    array([6.])
    """
    d = np.diff(poses, axis=-2)
    return np.hypot(d[..., 0], d[..., 1]) + r_max * np.abs(d[..., 2])


def path_bound(track: Track, a, b, r_max: float | None = None, _depth: int = 0) -> np.ndarray:
    """Upper bound on how far any point of the body travels over ``[a, b]``.

    The path of a body point is at most ``L = ∫ |x'| + r_max |θ'| ds``. Chord
    sums (:func:`chord_bound`) approach ``L`` from below, with an error that
    shrinks four-fold when the sub-steps are halved (for a smooth motion). With
    ``C4`` and ``C2`` the sums over 4 and 2 sub-steps, Richardson puts
    ``L ≈ C4 + (C4 − C2)/3``; the bound returned is ``C4 + (C4 − C2)``, a
    safety factor of 3 on that error. A step where ``C4 − C2`` exceeds 2 % of
    ``C4`` is outside the asymptotic regime: it is split and bounded again.

    Parameters
    ----------
    track : Track
    a, b : array_like, shape (M,)
        Step ends, ``a <= b``.
    r_max : float, optional
        Defaults to ``track.r_max``.

    Returns
    -------
    ndarray, shape (M,)

    Raises
    ------
    ValueError
        If the chords do not converge (a motion that jumps).

    Examples
    --------
    A frame turning a full turn in place: a point at r_max = 1 travels 2π.

    >>> t = Track("spin", (), 1.0, lambda s: np.outer(s, [0, 0, 2 * np.pi]), 2, 1e-3)
    >>> float(path_bound(t, [0.0], [1.0])[0])  # doctest: +ELLIPSIS
    6.28318...
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    r = float(track.r_max if r_max is None else r_max)
    m = len(a)
    if m == 0:
        return np.zeros(0)
    f = np.linspace(0.0, 1.0, PATH_SUBSTEPS + 1)
    s = a[:, None] + (b - a)[:, None] * f[None, :]
    p = track_poses(track, s.ravel()).reshape(m, PATH_SUBSTEPS + 1, 3)
    fine = chord_bound(p, r).sum(axis=1)
    coarse = chord_bound(p[:, ::2], r).sum(axis=1)
    gap = np.maximum(fine - coarse, 0.0)
    bound = fine + gap
    bad = (gap > PATH_CONVERGED * fine) & (b - a > MIN_STEP)
    if bad.any():
        if _depth >= 40:
            k = int(np.flatnonzero(bad)[0])
            raise InputError(f"mover {track.name!r}: the motion is not continuous near "
                             f"s = {a[k]!r} (its path length does not converge)")
        mid = 0.5 * (a[bad] + b[bad])
        bound[bad] = (path_bound(track, a[bad], mid, r, _depth + 1)
                      + path_bound(track, mid, b[bad], r, _depth + 1))
    return bound


def subdivide(s: np.ndarray, counts: np.ndarray):
    """Cut step k of the sorted parameters ``s`` into ``counts[k]`` equal parts.

    Parameters
    ----------
    s : ndarray, shape (N,)
        Sorted parameters.
    counts : ndarray of int, shape (N − 1,)
        Parts per step (>= 1).

    Returns
    -------
    s_new : ndarray, shape (N',)
    inner : ndarray of int
        Indices in ``s_new`` of the new parameters.
    split : ndarray of bool, shape (N' − 1,)
        Which steps of ``s_new`` come from a cut step (their bounds are new).

    Examples
    --------
    >>> s_new, inner, split = subdivide(np.array([0.0, 1.0, 2.0]), np.array([1, 2]))
    >>> s_new.tolist(), inner.tolist(), split.tolist()
    ([0.0, 1.0, 1.5, 2.0], [2], [False, True, True])
    """
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    j = np.arange(int(counts.sum())) - np.repeat(first, counts)
    s_new = np.append(np.repeat(s[:-1], counts) + np.repeat(np.diff(s) / counts, counts) * j,
                      s[-1])
    return s_new, np.flatnonzero(j > 0), np.repeat(counts > 1, counts)

"""The motion bound: how far any point of a moving body can travel over a step in s.

A body point ``p`` with ``|p| <= r_max`` from the frame origin moves at speed at
most ``|x'(s)| + r_max·|θ'(s)|``, so over ``[a, b]`` it travels at most ``(b − a)``
times the supremum of that speed. Everything in playback that must not miss a
contact (detection, clearance, contact search, culling) bounds the travel here:

- a track with a ``speed_bound`` (the pipeline's movers) gets a *proven* bound:
  :class:`TravelBound` asks it once per step of the first detection grid and
  bounds every sub-step by that step's speed times the sub-step's width (a
  supremum over a step bounds it over every part of the step), so refinement
  costs no further enclosures;
- a track without one (a library user's bare ``poses_at``) gets
  :func:`path_bound`, an *estimate* from chord sums (no theorem backs it).

:func:`step_travel` is the per-step bound on any grid, for callers outside
detection (render's sub-steps). The formula ``|Δd| + r_max·|Δθ|`` of a chord is
written once, in :func:`chord_bound`.
"""

from __future__ import annotations

import numpy as np

from shapemotion.errors import DenominatorError, InputError
from shapemotion.motion.poses import chord_travel
from shapemotion.sim.checks import track_poses
from shapemotion.sim.records import Track

__all__ = [
    "MIN_STEP",
    "PATH_CONVERGED",
    "PATH_SUBSTEPS",
    "POSE_RTOL",
    "TravelBound",
    "chord_bound",
    "path_bound",
    "step_travel",
    "subdivide",
]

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
    return chord_travel(poses, r_max)


# Relative allowance for the few roundings in a travel bound computed from proven
# speeds (each product and sum within 2^-53 relative; a handful of them).
_ROUND = 2.0**-48

#: Assumed bound on the rounding of a computed pose, relative to the motion's scale
#: (largest |x|, |y|, r_max·|θ| of its poses plus its travel): the proven speed bounds
#: the exact motion, but detection compares computed poses, and two of them differ by
#: their travel plus their rounding (docs/math.md, "How playback uses the bound"). A
#: recursion of a few levels rounds by a few units of 2^-53; this has a margin of 2^11.
POSE_RTOL = 2.0**-42


def _pose_scale(poses: np.ndarray, r_max: float) -> float:
    """Largest |x|, |y| and r_max·|θ| over the poses (N, 3)."""
    if not len(poses):
        return 0.0
    return float(max(np.abs(poses[:, :2]).max(), r_max * np.abs(poses[:, 2]).max()))


def _named(track: Track, speed_bound, a, b, r_max: float) -> np.ndarray:
    """``track.speed_bound(a, b, r_max)``, a DenominatorError naming the track's mover."""
    try:
        return np.asarray(speed_bound(a, b, r_max), dtype=np.float64)
    except DenominatorError as exc:
        if exc.mover is None:
            exc.mover = track.name
        raise


def step_travel(track: Track, s, r_max: float | None = None) -> np.ndarray:
    """Bound on how far any point of the body travels over each step of the grid ``s``.

    Proven (``sup speed × width``, rounded up) when the track has a
    ``speed_bound``; otherwise :func:`path_bound`'s estimate.

    Parameters
    ----------
    track : Track
    s : array_like, shape (N,)
        Sorted parameters in [0, 1].
    r_max : float, optional
        Defaults to ``track.r_max``.

    Returns
    -------
    ndarray, shape (N − 1,)

    Examples
    --------
    >>> line = lambda s: np.outer(s, [3.0, 4.0, 0.0])  # speed 5, no turn
    >>> t = Track("go", (), 1.0, line, 2, 1e-3, speed_bound=lambda a, b, r: np.full(len(a), 5.0))
    >>> step_travel(t, [0.0, 0.5, 1.0]).tolist()  # doctest: +ELLIPSIS
    [2.50000..., 2.50000...]
    """
    s = np.asarray(s, dtype=np.float64)
    return path_bound(track, s[:-1], s[1:], r_max)


#: At most this many enclosures on a first grid: a finer grid shares one speed bound
#: among consecutive steps. An enclosure costs ~10-25 µs a step (degree 1-3), so
#: 50,000 steps would cost 0.2-1.2 s; 512 groups cost 4-13 ms, and a group of
#: 1/512 of the motion is still narrow enough for a tight bound.
MAX_GROUPS = 512


def _grouped_speed(track: Track, grid: np.ndarray, r_max: float) -> np.ndarray:
    """Proven speed bound per grid step; steps share their group's (a superset's) bound."""
    n = len(grid) - 1
    size = -(-n // MAX_GROUPS)
    if size == 1:
        return _named(track, track.speed_bound, grid[:-1], grid[1:], r_max)
    first = np.arange(0, n, size)
    last = np.minimum(first + size, n)
    speed = _named(track, track.speed_bound, grid[first], grid[last], r_max)
    return np.repeat(speed, last - first)


#: A first-grid step whose proven travel exceeds this many times its chord (a lower
#: bound on the travel, |Δd| + r_max·|Δθ|) is split into TIGHTEN_PIECES pieces, each with
#: its own proven speed, at most TIGHTEN_ROUNDS times: wide steps of a fast-turning
#: motion (frame "pair") would otherwise be bounded far above their travel.
TIGHTEN_RATIO = 1.25
TIGHTEN_PIECES = 4
TIGHTEN_ROUNDS = 2


def _tightened(track: Track, grid: np.ndarray, speed: np.ndarray, r_max: float, poses):
    """``(grid, speed)`` with loose steps split (see :data:`TIGHTEN_RATIO`).

    ``poses`` are the track's poses on ``grid``. Splitting keeps the bound proven:
    every piece is bounded by its own supremum.
    """
    for round_ in range(TIGHTEN_ROUNDS):
        full = np.diff(grid) * speed
        chord = chord_travel(poses if round_ == 0 else track_poses(track, grid), r_max)
        loose = (full > TIGHTEN_RATIO * chord) & (full > 1e-12 * float(full.sum()))
        if not loose.any():
            break
        a, b = grid[:-1][loose], grid[1:][loose]
        cuts = a[:, None] + (b - a)[:, None] * (np.arange(1, TIGHTEN_PIECES) / TIGHTEN_PIECES)
        new = np.unique(np.concatenate([grid, cuts.ravel()]))
        keep = np.searchsorted(grid, new[:-1], side="right") - 1  # step of grid holding each
        fresh = loose[keep]
        pieces = _named(track, track.speed_bound, new[:-1][fresh], new[1:][fresh], r_max)
        speed = speed[keep].copy()
        speed[fresh] = pieces
        grid = new
    return grid, speed


class TravelBound:
    """Travel bounds of one track over any steps, from one pass over a first grid.

    With a proven ``speed_bound`` the speed of each grid step is asked once (of
    each group of steps, beyond :data:`MAX_GROUPS` steps); a step
    ``[a, b]`` then gets ``∫_a^b σ``, σ the piecewise constant speed bound of the
    grid, rounded up (every sub-step of a grid step is bounded by that step's
    supremum). Without one, every call is :func:`path_bound`'s estimate.

    Examples
    --------
    >>> t = Track("go", (), 1.0, lambda s: np.outer(s, [1.0, 0, 0]), 2, 1e-3,
    ...           speed_bound=lambda a, b, r: np.where(a < 0.5, 1.0, 3.0))
    >>> tb = TravelBound(t, np.array([0.0, 0.5, 1.0]), 1.0)
    >>> tb(np.array([0.25, 0.0]), np.array([0.75, 1.0])).round(9).tolist()  # 1/4 + 3/4
    [1.0, 2.0]
    """

    def __init__(self, track: Track, grid: np.ndarray, r_max: float):
        self.track, self.r_max = track, float(r_max)
        self.grid = np.asarray(grid, dtype=np.float64)
        self.proven = track.speed_bound is not None
        if not self.proven:
            self.steps = path_bound(track, self.grid[:-1], self.grid[1:], self.r_max)
            return
        first = self.grid
        first_poses = track_poses(track, first)
        self.grid, self.speed = _tightened(
            track, first, _grouped_speed(track, first, self.r_max), self.r_max, first_poses
        )
        full = np.diff(self.grid) * self.speed
        self._cum = np.concatenate([[0.0], np.cumsum(full)])
        # |computed − exact| of a partial sum of n >= 0 terms is below n·2^-53 of the
        # total (Higham, Thm 4.8 form); a difference of two such sums, twice that.
        self._cum_err = 4.0 * len(full) * 2.0**-53 * float(self._cum[-1])
        # the rounding of the two computed poses at a step's ends (POSE_RTOL); every s
        # is within its grid step's travel of a grid pose
        scale = _pose_scale(first_poses, self.r_max) + float(full.max(initial=0))
        self._pose_err = 2.0 * POSE_RTOL * scale
        if len(self.grid) == len(first):  # what path_bound gives on the grid
            self.steps = full * (1.0 + _ROUND) + self._pose_err
        else:  # each first-grid step: the sum over its pieces
            self.steps = self(first[:-1], first[1:])

    def __call__(self, a, b) -> np.ndarray:
        """Bound on the travel over each step ``[a[k], b[k]]`` inside the grid, shape (M,)."""
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        if not self.proven:
            return path_bound(self.track, a, b, self.r_max)
        g, n = self.grid, len(self.grid) - 1
        ka = np.clip(np.searchsorted(g, a, side="right") - 1, 0, n - 1)
        kb = np.clip(np.searchsorted(g, b, side="left") - 1, 0, n - 1)
        kb = np.maximum(kb, ka)
        one = ka == kb
        head = self.speed[ka] * np.where(one, b - a, g[ka + 1] - a)
        tail = np.where(one, 0.0, self.speed[kb] * (b - g[kb]))
        middle = np.where(
            one, 0.0, self._cum[kb] - self._cum[np.minimum(ka + 1, kb)] + self._cum_err
        )
        return np.maximum(head + tail + middle, 0.0) * (1.0 + _ROUND) + self._pose_err


def path_bound(track: Track, a, b, r_max: float | None = None, _depth: int = 0) -> np.ndarray:
    """How far any point of the body travels over ``[a, b]``: proven, or an estimate.

    With ``track.speed_bound`` it is ``(b − a)·speed_bound(a, b)`` rounded up, a
    proven upper bound. Without one it is the *estimate* below, which nothing
    proves to be an upper bound (it could fall short where the motion changes
    faster than its sub-steps resolve).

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
    if track.speed_bound is not None:
        speed = _named(track, track.speed_bound, a, b, r)
        ends = track_poses(track, np.concatenate([a, b]))
        err = 2.0 * POSE_RTOL * (_pose_scale(ends, r) + float(np.max((b - a) * speed)))
        return (b - a) * speed * (1.0 + _ROUND) + err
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
            raise InputError(
                f"mover {track.name!r}: the motion is not continuous near "
                f"s = {a[k]!r} (its path length does not converge)"
            )
        mid = 0.5 * (a[bad] + b[bad])
        bound[bad] = path_bound(track, a[bad], mid, r, _depth + 1) + path_bound(
            track, mid, b[bad], r, _depth + 1
        )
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
    s_new = np.append(np.repeat(s[:-1], counts) + np.repeat(np.diff(s) / counts, counts) * j, s[-1])
    return s_new, np.flatnonzero(j > 0), np.repeat(counts > 1, counts)

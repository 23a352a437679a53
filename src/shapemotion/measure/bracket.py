"""A proven bracket ``lower <= A <= upper`` on the area A swept by the continuous motion.

The chord region C (:mod:`shapemotion.measure.region`) is what the body sweeps
when every vertex runs along its chord between samples. A proven bound δ_k on
how far any body point strays from its chord over step k (from the motion's
second derivative, :mod:`shapemotion.motion.enclosure`) turns C into a bracket
on the true swept region T (docs/math.md, "The swept-area bracket"):

- *upper*: every point of T is within δ = max δ_k of C, so
  ``A <= area(C ⊕ δ) <= area(C) + δ·perimeter(C) + (π/2)·δ²·vertices(C)``;
- *lower*: T holds the first pose and, for every piece of C that an edge
  sweeps with a positive Jacobian throughout, the piece less the δ_k-wide
  strips along its two vertex chords (a degree argument: the true edge's
  sweep is a homotopy of the chord quad that moves no boundary point by more
  than δ_k). So ``A >= area(C) − Σ strips − Σ other pieces``.

The premise, not proven here but tested against a brute-force union
(tests/measure/test_region.py), is that C is the chord motion's swept region
up to GEOS's rounding; :data:`AREA_ROUNDING` covers that rounding.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import shapely

from shapemotion.measure.pieces import _jacobians, _nonneg
from shapemotion.measure.region import region_geometry
from shapemotion.motion.poses import vertices_at

__all__ = ["AREA_ROUNDING", "area_bracket"]

#: Allowance for rounding in the area of C, relative to ``vertices·extent²``:
#: each term of the shoelace sum carries a few eps of the squared extent.
AREA_ROUNDING = 64 * np.finfo(float).eps

# Steps share their curvature bound in groups of this many consecutive steps:
# the interval recursion then runs on fewer, wider steps (its cost grows with
# the count), while a group still narrows as the grid is refined, so that the
# bound's overestimation on a wide group cannot stall the refinement.
_GROUP = 8


def _curvature(motion, s: np.ndarray, r_max: float) -> np.ndarray:
    """A bound on |p''| over each step of ``s`` for every point within r_max, shape (N-1,)."""
    from shapemotion.motion.enclosure import bounded_steps

    n = len(s) - 1
    acc = _grouped_curvature(motion, s, r_max)
    bad = ~np.isfinite(acc)
    if bad.any():
        # A group too wide to exclude a denominator: bound its steps one by one,
        # split where needed (raises DenominatorError where it cannot).
        k = np.flatnonzero(bad)
        pieces = bounded_steps(motion, s[k], s[k + 1], mean_value=False)
        step = np.searchsorted(s, pieces.a, side="right") - 1
        worst = np.zeros(n)
        np.maximum.at(worst, step, pieces.curvature(r_max))
        acc[k] = worst[k]
    return acc


def _losses(W: np.ndarray, delta: np.ndarray) -> float:
    """What the lower bound takes off area(C), summed over the pieces (docs/math.md)."""
    return float(np.sum(_piece_losses(W, delta))) * (1 + 1e-9)


def _piece_losses(W: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """What the lower bound takes off area(C) for each piece, shape (N-1, M).

    Piece (k, j) is edge j's sweep over step k, the image of the unit square
    under the bilinear map P(t, u) whose Jacobian J is bilinear with the corner
    values of :func:`_jacobians`. On the widest band ``[0, 1] × [ua, ub]`` where
    J >= 0 the true sweep covers the band's image less two strips of width δ_k
    along its sides u = ua and u = ub; the rest of ``{J >= 0}`` has area at most
    ``∫ J⁺``, which is at most the band's width times the largest corner J⁺.
    """
    J = _jacobians(W)  # (4, N-1, M): J at (t, u) = (0, 0), (0, 1), (1, 0), (1, 1)
    J00, J01, J10, J11 = J

    def jplus(t, u):  # J⁺ at (t, u); bilinear, so extremes of J sit at corners
        j = (1 - t) * ((1 - u) * J00 + u * J01) + t * ((1 - u) * J10 + u * J11)
        return np.maximum(j, 0.0)

    lo0, hi0, _ = _nonneg(J00, J01)  # J(0, u) >= 0
    lo1, hi1, _ = _nonneg(J10, J11)  # J(1, u) >= 0
    # The band, pulled in by 1e-9 where it ends inside the square, so that its
    # corner values are >= 0 despite the rounding of the zero crossings.
    ua = np.maximum(lo0, lo1)
    ub = np.minimum(hi0, hi1)
    ua = np.where(ua > 0, ua + 1e-9, 0.0)
    ub = np.where(ub < 1, ub - 1e-9, 1.0)
    corners = [jplus(t, u) for t in (0.0, 1.0) for u in (ua, ub)]
    band = (ub > ua) & np.all([J_ > 0 for J_ in _corner_values(J00, J01, J10, J11, ua, ub)], axis=0)
    da = np.hypot(*(W[1:] - W[:-1]).transpose(2, 0, 1))  # (N-1, M): chord of vertex j
    db = np.roll(da, -1, axis=1)  # and of vertex j + 1
    d = delta[:, None]
    side = (1 - ua) * da + ua * db + (1 - ub) * da + ub * db  # chord lengths at ua and ub
    strips = 2.0 * d * side + 2.0 * np.pi * d * d
    below = ua * np.maximum(
        np.maximum(jplus(0.0, 0.0), jplus(1.0, 0.0)), np.maximum(corners[0], corners[2])
    )
    above = (1 - ub) * np.maximum(
        np.maximum(jplus(0.0, 1.0), jplus(1.0, 1.0)), np.maximum(corners[1], corners[3])
    )
    whole = np.max(np.maximum(J, 0.0), axis=0)  # ∫ J⁺ over the square
    loss = np.where(band, np.minimum(strips + below + above, whole), whole)
    return np.where(J.max(axis=0) > 0, loss, 0.0)


def _corner_values(J00, J01, J10, J11, ua, ub):
    """J at the four corners of the band ``[0, 1] × [ua, ub]``."""
    out = []
    for u in (ua, ub):
        out += [(1 - u) * J00 + u * J01, (1 - u) * J10 + u * J11]
    return out


def area_bracket(body: np.ndarray, s: np.ndarray, poses: np.ndarray, motion, r_max: float):
    """Proven ``(lower, upper, geometry)`` for the swept area on the grid ``s``.

    Parameters
    ----------
    body : ndarray, shape (M, 2)
        Counter-clockwise body polygon without repeated vertices, in the
        frame the poses place.
    s, poses : ndarray, shape (N,), (N, 3)
        Sorted parameters from 0 to 1 and the motion's poses there.
    motion
        An enclosure of the same motion, such as
        :class:`~shapemotion.motion.enclosure.CasteljauEnclosure`.
    r_max : float
        Largest distance of a body vertex from the frame origin.

    Returns
    -------
    lower, upper : float
    geometry : shapely geometry
        The chord region C on this grid.
    """
    lower, upper, geom, _ = _bracket_on(body, poses, _deltas(s, _curvature(motion, s, r_max)))
    return lower, upper, geom


def _deltas(s: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """δ_k = h_k²/8 · K_k, the chord deviation bound of each step, shape (N-1,)."""
    h = np.diff(s)
    # (1 + 1e-12) covers the few roundings of these products and sums, each
    # within 2^-53 relative (the same below).
    return h * h * 0.125 * acc * (1 + 1e-12)


def _bracket_on(body: np.ndarray, poses: np.ndarray, delta: np.ndarray):
    """``(lower, upper, geometry, losses)`` for chord deviations δ_k, losses per step (N-1,)."""
    W = vertices_at(poses, body)
    geom = region_geometry(W)
    area = float(geom.area)
    dmax = float(delta.max(initial=0.0))
    extent = float(np.max(np.abs(W)))
    vertices = int(shapely.get_num_coordinates(geom))
    rounding = AREA_ROUNDING * (vertices + W.shape[0] * W.shape[1]) * extent * extent
    upper = area + dmax * float(geom.length) + 0.5 * np.pi * dmax * dmax * vertices + rounding
    pieces = _piece_losses(W, delta)
    lower = max((area - float(np.sum(pieces)) * (1 + 1e-9) - rounding) * (1 - 1e-12), 0.0)
    return lower, upper * (1 + 1e-12), geom, pieces.sum(axis=1)


def refine_bracket(body, s, poses, poses_at: Callable, motion, r_max, rtol, max_samples):
    """Refine the grid until ``(upper − lower)/lower <= rtol`` (or the cap is reached).

    Every step is halved while that shrinks the width as the h² of the chord deviation
    promises (at least twofold per halving); where it does not (a few steps whose
    curvature bound dominates, as where a running weight's enclosure nears zero), or
    where a group's bound is not finite, or where halving every step would pass the
    cap, only the steps that dominate the width are halved (:func:`_refine_locally`).

    Returns ``(lower, upper, samples, met)``; each bracket is proven, the finest is
    kept, and ``met`` is False when the cap of ``max_samples`` stopped the refinement
    before the width reached ``rtol`` (the bracket is then still proven, only wider).
    """
    previous = np.inf
    while True:
        acc = _grouped_curvature(motion, s, r_max)
        if not np.all(np.isfinite(acc)):
            break
        lower, upper, _, _ = _bracket_on(body, poses, _deltas(s, acc))
        if upper - lower <= rtol * lower:
            return lower, upper, len(s), True
        if 2 * len(s) - 1 > max_samples or not 2 * (upper - lower) <= previous:
            break
        previous = upper - lower
        mid = 0.5 * (s[:-1] + s[1:])
        new = np.asarray(poses_at(mid), dtype=np.float64)
        s2, p2 = np.empty(2 * len(s) - 1), np.empty((2 * len(s) - 1, 3))
        s2[0::2], s2[1::2], p2[0::2], p2[1::2] = s, mid, poses, new
        s, poses = s2, p2
    acc = np.fmin(acc, _step_curvature(motion, s[:-1], s[1:], r_max))
    return _refine_locally(body, s, poses, poses_at, motion, r_max, rtol, max_samples, acc)


def _grouped_curvature(motion, s: np.ndarray, r_max: float) -> np.ndarray:
    """:func:`_curvature` without its splitting fallback: inf where a group is unbounded."""
    n = len(s) - 1
    first = np.arange(0, n, _GROUP)
    last = np.minimum(first + _GROUP, n)
    acc_g = motion.bounds(s[first], s[last], mean_value=False).curvature(r_max)
    acc = np.repeat(acc_g, np.diff(np.r_[first, n]))
    return np.where(np.isfinite(acc), acc, np.inf)


def _step_curvature(motion, a: np.ndarray, b: np.ndarray, r_max: float) -> np.ndarray:
    """A bound on |p''| over each step ``[a, b]`` on its own; inf where it is unbounded."""
    acc = motion.bounds(a, b, mean_value=False).curvature(r_max)
    return np.where(np.isfinite(acc), acc, np.inf)


#: Steps still unbounded at this width get the enclosure's own splitting
#: (:func:`~shapemotion.motion.enclosure.bounded_steps`) instead of more samples.
_SPLIT_WIDTH = 2.0**-20


def _refine_locally(body, s, poses, poses_at, motion, r_max, rtol, max_samples, acc):
    """Halve only the steps that dominate the width, until within rtol or at the cap.

    A half step keeps its parent's curvature bound (a bound on a step bounds it on any
    part) and takes its own where that is smaller, so each halving divides δ_k by at
    least four; the bound of every step stays proven (docs/math.md, "The swept-area
    bracket"). Returns as :func:`refine_bracket`.
    """
    while True:
        acc = _bounded(motion, s, acc, r_max)
        delta = _deltas(s, acc)
        lower, upper, geom, losses = _bracket_on(body, poses, delta)
        if upper - lower <= rtol * lower:
            return lower, upper, len(s), True
        target = rtol * (lower if lower > 0 else float(geom.area))
        split = _dominant(delta, losses, float(geom.length), target)
        # nothing left to halve (what remains is the rounding allowance), or the cap
        if not split.any() or len(s) + int(split.sum()) > max_samples:
            if not np.all(np.isfinite(acc)):  # no more samples: the enclosure splits instead
                acc = _bounded(motion, s, acc, r_max, width=1.0)
                lower, upper, _, _ = _bracket_on(body, poses, _deltas(s, acc))
            return lower, upper, len(s), False
        k = np.flatnonzero(split)
        mid = 0.5 * (s[k] + s[k + 1])
        new = np.asarray(poses_at(mid), dtype=np.float64)
        halves = _step_curvature(motion, np.r_[s[k], mid], np.r_[mid, s[k + 1]], r_max)
        child = np.fmin(np.tile(acc[k], 2), halves)
        s = np.insert(s, k + 1, mid)
        poses = np.insert(poses, k + 1, new, axis=0)
        acc = np.insert(acc, k + 1, child[len(k) :])
        acc[k + np.arange(len(k))] = child[: len(k)]


def _bounded(motion, s, acc, r_max, width=_SPLIT_WIDTH):
    """``acc`` with every step finite where it is narrower than ``width``: there the
    enclosure's own splitting bounds it (wider ones are halved by adding samples); that
    raises DenominatorError where a running weight cannot be excluded from zero."""
    bad = np.flatnonzero(~np.isfinite(acc))
    narrow = bad[s[bad + 1] - s[bad] <= width]
    if not narrow.size:
        return acc
    from shapemotion.motion.enclosure import bounded_steps

    pieces = bounded_steps(motion, s[narrow], s[narrow + 1], mean_value=False)
    step = np.searchsorted(s, pieces.a, side="right") - 1
    worst = np.zeros(len(acc))
    np.maximum.at(worst, step, pieces.curvature(r_max))
    acc = acc.copy()
    acc[narrow] = worst[narrow]
    return acc


def _dominant(delta, losses, perimeter, target):
    """The steps to halve: those whose δ_k alone widens ``upper`` by over a quarter of the
    target, and the largest losses until what remains of them is a quarter of it (none
    when the steps' share of the width is already below that)."""
    with np.errstate(invalid="ignore"):
        split = ~np.isfinite(delta) | (delta * perimeter > 0.25 * target)
    order = np.argsort(losses)[::-1]
    rest = np.cumsum(losses[order][::-1])[::-1]  # losses of this step and all smaller ones
    split[order[rest > 0.25 * target]] = True
    if split.any():
        # at least the largest sixteenth of the contributions, so the rounds stay few
        share = np.nan_to_num(delta * perimeter, nan=np.inf) + losses
        split[np.argsort(share)[::-1][: max(1, len(share) // 16)]] = True
    return split

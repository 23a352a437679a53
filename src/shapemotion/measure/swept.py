"""The region a polygon body covers over a continuous planar motion.

A motion is ``poses_at(s) -> (K, 3)``: world poses ``(x, y, theta)`` of the body's
frame for ``s`` in ``[0, 1]``. The body is a simple polygon, concave or convex,
written in that frame. Between samples every vertex is taken along its chord;
:mod:`shapemotion.measure.region` builds that region, this module chooses the
samples and estimates the error.

Error
-----
Chords are second order in the step, so the area converges like ``h²``.
``error_bound`` is ``|A(h) − A(2h)|``, the area at the final grid against the
area at every other sample: three times the Richardson estimate of the error of
``A(h)`` for a second-order method (deliberately conservative, and still the
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from shapely.geometry.base import BaseGeometry

from shapemotion._validate import number
from shapemotion.errors import InputError
from shapemotion.geometry import validate_polygon
from shapemotion.measure.bracket import refine_bracket
from shapemotion.measure.region import region_geometry
from shapemotion.motion.poses import as_poses, chord_travel, vertices_at

__all__ = ["MAX_SAMPLES", "SweptRegion", "swept_area", "swept_region"]

#: Cap on the samples of an adaptive grid (LIMITS["samples"] is 100,000 per mover).
MAX_SAMPLES = 65_537

# Adaptive grid: the probe that measures the motion, the coarsest step as a
# fraction of the body's size, and the smallest starting grid.
_PROBE = 129
_STEP_OF_SIZE = 1.0 / 8.0
_MIN_START = 17
# Share of the grid spread uniformly in s (the rest follows the motion bound).
# Where the body slows down to turn back, the bound is small but the paths
# curve sharply; with a tenth here, random tests showed errors 1.25x the
# error_bound on coarse grids; with a half, none above 1.08x in 220 motions.
_UNIFORM_SHARE = 0.5
# Floor on error_bound, relative to the area: rounding in GEOS overlay.
_ROUNDING = 1e-12


@dataclass(frozen=True)
class SweptRegion:
    """The region covered by a body over a motion.

    Attributes
    ----------
    geometry : shapely Polygon or MultiPolygon
        World coordinates; holes are real (a body circling a point).
    area : float
        ``geometry.area``.
    error_bound : float
        *Estimated* absolute error of ``area`` against the continuous motion
        (``inf`` when fewer than three samples leave nothing to compare with).
    samples : int
        Number of ``s`` values (poses) finally used.
    area_bounds : tuple of float or None
        ``(lower, upper)``, proven bounds on the area swept by the continuous
        motion (docs/math.md, "The swept-area bracket"), when :func:`swept_region` was given a
        ``bracket``; None otherwise.
    area_bounds_met : bool or None
        With ``area_bounds``: whether they reached the requested relative width
        (False when the cap of :data:`MAX_SAMPLES` stopped the refinement first);
        None without a bracket.
    """

    geometry: BaseGeometry
    area: float
    error_bound: float
    samples: int
    area_bounds: tuple[float, float] | None = None
    area_bounds_met: bool | None = None


# --------------------------------------------------------------------------- validation


def _body(vertices) -> np.ndarray:
    # validate_polygon checks shape, finiteness and simplicity and makes it
    # counter-clockwise, which the sign convention of J relies on.
    v = validate_polygon(vertices, "vertices")
    keep = np.any(v != np.roll(v, -1, axis=0), axis=1)  # zero-length edges sweep nothing
    return v[keep]


def _samples(samples) -> int | None:
    if samples is None:
        return None
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer):
        raise InputError(f"samples: must be an integer or None, got {samples!r}")
    n = int(samples)
    if not 2 <= n <= MAX_SAMPLES:
        raise InputError(f"samples: must be in [2, {MAX_SAMPLES}], got {n}")
    return n


def _call(poses_at: Callable, s: np.ndarray) -> np.ndarray:
    """Evaluate the motion and check what comes back."""
    out = poses_at(s.copy())  # a copy: the callable cannot disturb the grid
    try:
        arr = np.asarray(out, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"poses_at: must return numbers of shape (K, 3), got {out!r}") from exc
    if arr.shape != (len(s), 3):
        raise InputError(
            f"poses_at: for s of shape ({len(s)},) it must return shape ({len(s)}, 3), "
            f"got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        i, j = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"poses_at(s)[{i}][{j}]: must be finite at s = {s[i]!r}, got {arr[i, j]}")
    return arr


def _half(n: int) -> np.ndarray:
    """Indices of every other sample, always keeping the last one."""
    idx = np.arange(0, n, 2)
    return idx if idx[-1] == n - 1 else np.r_[idx, n - 1]


def _finish(geom, area: float, coarse_area: float | None, samples: int) -> SweptRegion:
    err = math.inf if coarse_area is None else abs(area - coarse_area)
    err = max(err, _ROUNDING * area)
    return SweptRegion(geometry=geom, area=area, error_bound=err, samples=samples)


def _fixed(body: np.ndarray, poses: np.ndarray) -> SweptRegion:
    """Swept region through exactly these poses (no refinement possible)."""
    n = len(poses)
    W = vertices_at(poses, body)
    geom = region_geometry(W)
    area = float(geom.area)
    if n == 1:  # no motion: the body itself, exactly
        return SweptRegion(geometry=geom, area=area, error_bound=0.0, samples=1)
    coarse = float(region_geometry(W[_half(n)]).area) if n >= 3 else None
    return _finish(geom, area, coarse, n)


def _monotone_map(x: np.ndarray, y: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """A C¹ monotone cubic through strictly increasing ``(x, y)`` (Fritsch–Butland slopes).

    The grid must be a *smooth* image of a uniform one for the half-grid
    comparison to measure the error: with the broken-line map of np.interp the
    step lengths jump at every probe point and the h² law fails.
    """
    h, d = np.diff(x), np.diff(y) / np.diff(x)
    slope = np.empty_like(y)
    slope[1:-1] = 2.0 / (1.0 / d[:-1] + 1.0 / d[1:])  # harmonic mean: never overshoots
    slope[0], slope[-1] = d[0], d[-1]

    def f(q: np.ndarray) -> np.ndarray:
        i = np.clip(np.searchsorted(x, q, side="right") - 1, 0, len(h) - 1)
        t = (q - x[i]) / h[i]
        h00, h10 = (1 + 2 * t) * (1 - t) ** 2, t * (1 - t) ** 2
        h01, h11 = t * t * (3 - 2 * t), t * t * (t - 1)
        return h00 * y[i] + h[i] * (h10 * slope[i] + h11 * slope[i + 1]) + h01 * y[i + 1]

    return f


def _adaptive(body: np.ndarray, poses_at: Callable, rtol: float) -> SweptRegion:
    """Double a grid that follows the motion until that changes the area by <= rtol."""
    r_max = float(np.max(np.hypot(body[:, 0], body[:, 1])))
    size = float(np.hypot(*np.ptp(body, axis=0)))
    # Measure the motion on a probe: between samples no vertex moves more than
    # |Δd| + r_max·|Δθ| (to first order). The grid is uniform in mu, a
    # parameter that follows that bound: dense where the body moves fast
    # (half of it is spread evenly in s, see _UNIFORM_SHARE).
    sp = np.linspace(0.0, 1.0, _PROBE)
    pp = _call(poses_at, sp)
    step = chord_travel(pp, r_max)
    m = np.r_[0.0, np.cumsum(step)]
    total = float(m[-1])
    mu_probe = sp if total == 0 else (1 - _UNIFORM_SHARE) * m / total + _UNIFORM_SHARE * sp
    # Start where no step moves a vertex more than size/8 (a body turning about
    # its middle: about 15° a step), where the h² behaviour of the chords has
    # set in, so that comparing two grids measures the error.
    per_step = (1 - _UNIFORM_SHARE) * size * _STEP_OF_SIZE
    n = math.ceil(total / per_step) + 1
    n = min(max(n, _MIN_START), (MAX_SAMPLES + 1) // 2)

    s_of_mu = _monotone_map(mu_probe, sp)
    mu = np.linspace(0.0, 1.0, n)
    s = s_of_mu(mu)
    s[0], s[-1] = 0.0, 1.0
    poses = _call(poses_at, s)
    geom = region_geometry(vertices_at(poses, body))
    area, coarse = float(geom.area), None
    while 2 * n - 1 <= MAX_SAMPLES:
        # Insert the midpoints in mu, so the old grid is exactly every other sample.
        mid = 0.5 * (mu[:-1] + mu[1:])
        s_mid = s_of_mu(mid)
        new = _call(poses_at, s_mid)
        n = 2 * n - 1
        merged, mu_all, s_all = np.empty((n, 3)), np.empty(n), np.empty(n)
        merged[0::2], merged[1::2] = poses, new
        mu_all[0::2], mu_all[1::2] = mu, mid
        s_all[0::2], s_all[1::2] = s, s_mid
        poses, mu, s = merged, mu_all, s_all
        coarse, geom = area, region_geometry(vertices_at(poses, body))
        area = float(geom.area)
        if abs(area - coarse) <= rtol * area:
            break
    return _finish(geom, area, coarse, n), s, poses


def _bracketed(region: SweptRegion, body, s, poses, poses_at, bracket, rtol) -> SweptRegion:
    """``region`` with proven ``area_bounds``, refined from its own grid until within rtol."""
    r_max = float(np.max(np.hypot(body[:, 0], body[:, 1])))
    # The chord-deviation bound needs a velocity without jumps inside each step: the
    # motion's breaks (B-spline knots, keyframe joins) become grid points.
    breaks = np.asarray(getattr(bracket, "breaks", ()), dtype=np.float64)
    extra = np.setdiff1d(breaks[(breaks > 0.0) & (breaks < 1.0)], s)
    if extra.size:
        s = np.concatenate([s, extra])
        order = np.argsort(s, kind="stable")
        s, poses = s[order], np.concatenate([poses, _call(poses_at, extra)])[order]
    lower, upper, _, met = refine_bracket(
        body, s, poses, lambda q: _call(poses_at, q), bracket, r_max, rtol, MAX_SAMPLES
    )
    return dataclasses.replace(region, area_bounds=(lower, upper), area_bounds_met=met)


# --------------------------------------------------------------------------- public API


def swept_region(
    vertices,
    poses_at,
    *,
    samples: int | None = None,
    rtol: float = 1e-4,
    bracket=None,
    bracket_rtol: float = 1e-3,
):
    """The region a polygon body covers over a continuous motion.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        A simple polygon (concave allowed, either winding) in the body's frame.
    poses_at : callable or array_like, shape (N, 3)
        Either a vectorised motion ``poses_at(s) -> (K, 3)``: called a few
        times, each with an increasing float64 array ``s`` of shape ``(K,)`` in
        ``[0, 1]`` (0 and 1 included), it returns the world poses
        ``(x, y, theta)`` of the body's frame, theta in radians and *unwrapped*:
        finite, and continuous in ``s`` (a jump of 2π is taken as a fast turn).
        Or the poses themselves, meaning exactly those samples in order (no
        refinement possible; one pose is the body itself).
    samples : int, optional
        With a callable: exactly this many uniform ``s`` values instead of the
        adaptive grid. Not allowed with an array.
    rtol : float
        Adaptive grid only. It starts where no vertex moves more than 1/8 of
        the body's size per step (uniform in a parameter that follows the
        motion bound ``|Δd| + r_max·|Δθ|``, so denser where the body moves
        fast) and doubles until that changes the area by at most
        ``rtol × area``; the error of ``area`` is then about a third of that.
        At most :data:`MAX_SAMPLES` samples (then ``error_bound`` says so).
    bracket : CasteljauEnclosure, optional
        An enclosure of the same motion as ``poses_at``
        (:class:`shapemotion.motion.enclosure.CasteljauEnclosure`): then
        ``area_bounds`` holds proven bounds on the area of the continuous
        motion, computed on the grid used and refined by halving its steps
        until ``upper − lower <= bracket_rtol × lower`` (or MAX_SAMPLES).
    bracket_rtol : float
        Relative width the bracket is refined to (default 1e-3).

    Returns
    -------
    SweptRegion
        ``error_bound = |A(h) − A(2h)|``, the area at the final grid against
        the area at every other sample (see the module notes); ``inf`` with two
        samples.

    Raises
    ------
    ValueError
        Naming the argument: a bad polygon, poses of the wrong shape or with NaN,
        ``poses_at`` returning the wrong shape, a bad ``samples`` or ``rtol``.

    Notes
    -----
    Between samples each vertex is taken along its chord (see the module
    notes); the half-grid comparison measures what the chords miss. Turns
    through more than 2π, motions that come back over themselves and orbits
    that leave a hole are all handled. About 2 ms for 1,000 samples of a
    4-vertex body when every edge leads or trails throughout; a body turning
    about a point inside itself takes the slower union (a few tens of ms).

    Examples
    --------
    >>> import numpy as np
    >>> square = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
    >>> r = swept_region(square, lambda s: np.column_stack([3 * s, 0 * s, 0 * s]))
    >>> round(r.area, 9)  # 1 + 3 × 1
    4.0
    """
    body = _body(vertices)
    rtol = number(rtol, "rtol", positive=True)
    n = _samples(samples)
    bracket_rtol = bracket_rtol if bracket is None else _check_bracket(poses_at, bracket_rtol)
    if not callable(poses_at):
        return _from_array(body, poses_at, samples)
    if n is None:
        region, s, poses = _adaptive(body, poses_at, rtol)
    else:
        s = np.linspace(0.0, 1.0, n)
        poses = _call(poses_at, s)
        region = _fixed(body, poses)
    if bracket is None:
        return region
    return _bracketed(region, body, s, poses, poses_at, bracket, bracket_rtol)


def _check_bracket(poses_at, bracket_rtol) -> float:
    if not callable(poses_at):
        raise InputError(
            "bracket: needs poses_at as a callable (the grid gets refined), got an array of poses"
        )
    return number(bracket_rtol, "bracket_rtol", positive=True)


def _from_array(body: np.ndarray, poses_at, samples) -> SweptRegion:
    if samples is not None:
        raise InputError(
            f"samples: must be None when poses_at is an array of poses, got {samples!r}"
        )
    try:
        poses = as_poses(poses_at, "poses_at")
    except ValueError as exc:
        raise InputError(
            f"{exc} (poses_at must be a callable s -> (K, 3) poses or an (N, 3) array)"
        ) from None
    return _fixed(body, poses)


def swept_area(vertices, poses_at, **kw) -> float:
    """Area of :func:`swept_region` (same arguments).

    Examples
    --------
    >>> import numpy as np
    >>> unit = [(0, 0), (1, 0), (1, 1), (0, 1)]
    >>> round(swept_area(unit, [[0, 0, 0], [0, 2, 0], [0, 4, 0]]), 9)  # 1 + 4 × 1
    5.0
    """
    return swept_region(vertices, poses_at, **kw).area

"""Measures of a run beyond playback: peak speeds, the deviation from the e = 1
motion, the swept region with its bracket, the overlap, and the props' paths."""

from __future__ import annotations

import numpy as np

from shapemotion._bounded_min import bounded_minimum
from shapemotion.motion.poses import compose, inverse
from shapemotion.pipeline.records import PEAK_RTOL, MotionSpec, Peaks, PreparedMover

__all__ = ["peak_speeds"]


def _peak(
    f, s: np.ndarray, rtol: float = 0.0, *, values: np.ndarray | None = None, xatol: float = 1e-12
) -> tuple[float, float]:
    """The largest value of ``f`` (vectorised over s) on [0, 1], and its s.

    The grid ``s`` finds the peak's cell pair; scipy's bounded scalar search refines it
    there (``f`` is smooth on the cell pair, so the peak of the pair is its maximum).
    Values within ``rtol`` of each other count as a tie, won by the smallest s (a
    constant angular speed peaks at s = 0, not where rounding happens to put it).
    ``values`` are ``f(s)`` when the caller has them already.
    """
    g = f(s) if values is None else values
    k = int(np.argmax(g >= g.max() - rtol * abs(g.max())))
    lo, hi = float(s[max(k - 1, 0)]), float(s[min(k + 1, s.size - 1)])
    found = bounded_minimum(lambda x: -f(np.atleast_1d(x))[0], lo, hi, xatol=xatol)
    if -found.fun > g[k] + rtol * abs(g[k]):
        return float(-found.fun), float(found.x)
    return float(g[k]), float(s[k])


def _deviation_from_bezier(motion: MotionSpec) -> tuple[float, float]:
    """Largest centroid distance to the e = 1 motion of the same kind at equal s, and its s.

    On a 2049-point grid, refined by :func:`_peak`.
    """

    def gap(sv):
        return np.hypot(*(motion.poses_at(sv)[:, :2] - motion.bezier_at(sv)[:, :2]).T)

    return _peak(gap, np.linspace(0.0, 1.0, 2049))


#: Peak speeds closer than this (relative) are a tie: rounding, not motion.
def _peak_grid(motion: MotionSpec) -> np.ndarray:
    """2049 evenly spaced s, plus the knots or joins, where the speed may jump or peak."""
    s = np.linspace(0.0, 1.0, 2049)
    if motion.kind == "bspline":
        s = np.union1d(s, motion.knot_vector)
    elif motion.kind == "through":
        s = np.union1d(s, np.arange(motion.control.shape[0]) / (motion.control.shape[0] - 1))
    return s


def peak_speeds(motion: MotionSpec, outline: np.ndarray, duration: float) -> Peaks:
    """Largest speed of any body point, and largest angular speed, over s in [0, 1].

    A body point at ``r`` (principal frame) moves with ``v + ω·J·R(θ)·r``
    (``J`` the quarter turn), from the exact derivatives times ``ds/dt = 1/duration``.
    Its speed is a convex function of r (the norm of an affine map), so over the body
    it is largest at a vertex of the outline's convex hull: only those are checked.
    Dense grid (with the knots or joins), then :func:`_peak`'s bounded refinement.

    Examples
    --------
    A bar 2 × 0.02 turning a quarter turn in place in 2 s (at e = 1, θ is linear in s):
    it turns at 45 °/s, and its corners, √(1 + 0.01²) from the centre, move at
    ``(π/4)·√1.0001 = 0.785437`` units per second.

    >>> spec = MotionSpec(np.array([[0.0, 0, 0], [0, 0, np.pi / 2]]), 1.0, "file", (1, 1),
    ...                   "start", 2, (0.0, 0.0, 0.0))
    >>> bar = np.array([[-1.0, -0.01], [1, -0.01], [1, 0.01], [-1, 0.01]])
    >>> pk = peak_speeds(spec, bar, 2.0)
    >>> round(pk.speed, 6), round(pk.angular_speed_deg, 6)
    (0.785437, 45.0)
    """
    import shapely

    hull = np.asarray(shapely.MultiPoint(np.asarray(outline)).convex_hull.exterior.coords)[:-1]
    rate = 1.0 / float(duration)

    def speed(sv, jet=None):
        jet = motion.derivatives_at(sv, 1) if jet is None else jet
        th, d = jet[0][:, 2], jet[1] * rate
        c, sn = np.cos(th), np.sin(th)
        # world offset of each hull vertex, R(θ) r, shape (K, V)
        ox = c[:, None] * hull[:, 0] - sn[:, None] * hull[:, 1]
        oy = sn[:, None] * hull[:, 0] + c[:, None] * hull[:, 1]
        vx = d[:, 0:1] - d[:, 2:3] * oy  # ω × (ox, oy) = ω·(−oy, ox)
        vy = d[:, 1:2] + d[:, 2:3] * ox
        return np.hypot(vx, vy).max(axis=1)

    def turn(sv, jet=None):
        jet = motion.derivatives_at(sv, 1) if jet is None else jet
        return np.abs(jet[1][:, 2]) * rate

    grid = _peak_grid(motion)
    jet = motion.derivatives_at(grid, 1)  # one pass on the grid serves both peaks
    # s to 1e-9 is ample: at a smooth peak the value's error is of the order of its square
    v, v_s = _peak(speed, grid, PEAK_RTOL, values=speed(grid, jet), xatol=1e-9)
    w, w_s = _peak(turn, grid, PEAK_RTOL, values=turn(grid, jet), xatol=1e-9)
    return Peaks(speed=v, speed_s=v_s, angular_speed_deg=float(np.rad2deg(w)), angular_speed_s=w_s)


def _prop_paths(prop_s, prop_poses) -> tuple:
    """Per prop, (s, transforms) carrying its initial outline to its outline at s."""
    if not prop_s:
        return ()
    s = np.asarray(prop_s)
    poses = np.asarray(prop_poses, dtype=np.float64)  # (K, P, 3), K = 0 the start
    out = []
    for j in range(poses.shape[1]):
        transforms = compose(poses[:, j, :], inverse(poses[0, j, :]))
        transforms[0] = 0.0  # the identity, exactly rather than to rounding
        out.append((s, transforms))
    return tuple(out)


def _overlap(swept, region, obstacles, bounds) -> float:
    """Swept area inside obstacles; only obstacles whose box meets the region's count.

    Far obstacles cannot overlap, and turning thousands of circles into fine
    polygons for a union would cost seconds and gigabytes for nothing.
    """
    if not len(obstacles):
        return 0.0
    x0, y0, x1, y1 = region.geometry.bounds
    near = (bounds[:, 0] <= x1) & (bounds[:, 2] >= x0) & (bounds[:, 1] <= y1) & (bounds[:, 3] >= y0)
    geoms = [swept.obstacle_geometry(o.shape) for o, k in zip(obstacles, near, strict=True) if k]
    return swept.swept_overlap_area(region, geoms) if geoms else 0.0


def _speed_bound(enc):
    """``Track.speed_bound`` from an enclosure: proven sup speeds over steps."""
    from shapemotion.motion.kind_enclosure import speed_bound

    return lambda a, b, r_max: speed_bound(enc, a, b, r_max)


def _swept(swept, p: PreparedMover, enc, rtol: float):
    """The swept region with its proven bracket; the estimate must lie inside it.

    The estimate is refined to a tenth of the bracket's width (at most its default 1e-4),
    so a tight bracket does not shut out an estimate that is only as good as 1e-4.
    """
    area_rtol = min(ESTIMATE_RTOL, rtol / 10.0)
    region = swept.swept_region(
        p.body.outline, p.motion.poses_at, rtol=area_rtol, bracket=enc, bracket_rtol=rtol
    )
    lower, upper = region.area_bounds
    if not lower <= region.area <= upper:  # both come from the same chord regions
        raise RuntimeError(
            f"mover {p.name!r}: swept area {float(region.area)!r} outside its proven "
            f"bracket [{float(lower)!r}, {float(upper)!r}]"
        )
    return region


#: The swept-area estimate's default refinement (relative change per refinement).
ESTIMATE_RTOL = 1e-4

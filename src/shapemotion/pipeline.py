"""One path from a scenario to its results: motion, playback and measures.

``run_scenario(scenario, overrides) -> RunResult`` is what ``shapemotion run``,
the studies, the optimiser and the renderer all call, so a number is computed
in one place only.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from shapemotion import geometry
from shapemotion._version import __version__
from shapemotion.errors import InputError, ScenarioError
from shapemotion.model import FRAMES, LIMITS, MIN_TOLERANCE, Mover, Overrides, Scenario
from shapemotion.motion.bspline import check_knots
from shapemotion.motion.casteljau import DenominatorError, check_weights, rational_bezier
from shapemotion.motion.dispatch import motion_poses
from shapemotion.motion.distance import converged_lengths, object_norm_length, path_length
from shapemotion.motion.interpolants import check_e
from shapemotion.motion.poses import compose, inverse
from shapemotion.scenario.preflight import motion_settings

if TYPE_CHECKING:  # the records' types; the modules load when a run needs them
    from shapemotion.measure import SweptRegion
    from shapemotion.sim import MoverCollision, PropResult

__all__ = [
    "BodyInfo",
    "MotionSpec",
    "MoverResult",
    "Peaks",
    "PreparedMover",
    "RunResult",
    "apply_overrides",
    "peak_speeds",
    "prepare_mover",
    "run_scenario",
]


@dataclass(frozen=True, eq=False)
class BodyInfo:
    """A body's inertia ellipse, its principal-frame outline and convex pieces.

    ``offset`` is the principal frame (centroid, major axis) in the body's own
    frame: ``principal pose = compose(body pose, offset)``.
    """

    area: float
    a: float
    b: float
    e: float
    offset: tuple[float, float, float]
    outline: np.ndarray  # (M, 2), principal frame
    pieces: tuple[np.ndarray, ...]  # convex, principal frame
    r_max: float

    @property
    def size(self) -> float:
        """Twice the largest vertex distance from the centroid."""
        return 2.0 * self.r_max

    @property
    def convex_pieces(self) -> int:
        return len(self.pieces)


def body_info(shape) -> BodyInfo:
    """Inertia ellipse, principal-frame outline and convex pieces of a body shape.

    Built from :func:`shapemotion.geometry.body_frame`, which computes them once per
    shape (the loader already did).
    """
    frame = geometry.body_frame(shape)
    ell = frame.ellipse
    return BodyInfo(
        area=float(ell.area),
        a=float(ell.a),
        b=float(ell.b),
        e=float(ell.e),
        offset=tuple(float(v) for v in np.asarray(ell.offset, dtype=np.float64)),
        outline=frame.outline,
        pieces=frame.pieces,
        r_max=frame.r_max,
    )


@dataclass(frozen=True, eq=False)
class MotionSpec:
    """A resolved motion: principal control poses and the settings that shape it.

    ``kind`` is ``"bezier"``, ``"bspline"`` or ``"through"`` (``control`` are then
    keyframes); ``spline_degree`` and ``knots`` are the B-spline's as the scenario gave
    them (None: degree 3, clamped uniform knots).
    """

    control: np.ndarray  # (n+1, 3) principal-frame control poses (or keyframes), radians
    e: float
    e_source: str  # "body" (from the shape) | "file" (the scenario) | "override"
    weights: tuple[float, ...]
    frame: str
    samples: int
    offset: tuple[float, float, float]
    kind: str = "bezier"
    spline_degree: int | None = None
    knots: tuple[float, ...] | None = None

    @property
    def degree(self) -> int:
        """The motion's polynomial degree: n for a Bézier motion of n + 1 control poses,
        the spline degree for a B-spline, 3 (cubic segments) for a motion through keyframes.
        """
        if self.kind == "bspline":
            return 3 if self.spline_degree is None else int(self.spline_degree)
        if self.kind == "through":
            return 3
        return self.control.shape[0] - 1

    @property
    def knot_vector(self) -> tuple[float, ...] | None:
        """A B-spline's knots (the clamped uniform ones when none were given); else None."""
        if self.kind != "bspline":
            return None
        knots = check_knots(self.knots, self.control.shape[0], self.degree)
        return tuple(float(k) for k in knots)

    def _evaluate(self, s, *, e: float, order: int = 0) -> np.ndarray:
        settings = motion_settings(self.kind, self.weights, self.spline_degree, self.knots)
        return motion_poses(
            self.kind,
            self.control,
            np.atleast_1d(s),
            e=e,
            frame=self.frame,
            order=order,
            **settings,
        )

    def poses_at(self, s) -> np.ndarray:
        """Principal-frame poses at s, shape (K, 3)."""
        return self._evaluate(s, e=self.e)

    def derivatives_at(self, s, order: int = 1) -> np.ndarray:
        """``[pose, d pose/ds, d² pose/ds²]`` up to ``order`` (1 or 2), shape (order+1, K, 3).

        Exact (forward mode through the recursion; docs/math.md, "Derivatives"). At a
        B-spline knot or a keyframe join they are those of the piece to the right.
        """
        return self._evaluate(s, e=self.e, order=order)

    def velocity_at(self, s) -> np.ndarray:
        """``d pose/ds`` of the principal frame at s, shape (K, 3) (per unit of s)."""
        return self.derivatives_at(s, 1)[1]

    def travel_bounds(self, s, r_max: float) -> np.ndarray:
        """Proven bound on how far any body point within ``r_max`` of the centroid moves
        over each step of the sorted grid ``s``, shape (N − 1,): the proven sup of
        |d'| + r_max·|θ'| over the step (docs/math.md, "Guarantees between samples")
        times its width, rounded up."""
        from shapemotion.motion.kind_enclosure import speed_bound

        s = np.asarray(s, dtype=np.float64)
        a, b = s[:-1], s[1:]
        speed = speed_bound(self.enclosure, a, b, float(r_max))
        return np.nextafter(speed * (b - a), np.inf)

    @functools.cached_property
    def enclosure(self):
        """The motion's proven enclosure (``motion.kind_enclosure``), made once."""
        return _enclosure(self)

    def body_poses_at(self, s) -> np.ndarray:
        """Poses of the body's own frame at s (what the scenario file speaks of)."""
        return compose(self.poses_at(s), inverse(np.asarray(self.offset)))

    def bezier_at(self, s) -> np.ndarray:
        """The e = 1 motion of the same kind on the same principal control poses.

        For a Bézier motion that is the classical rational Bézier (evaluated in Bernstein
        form, independently of the recursion); for a B-spline the rational B-spline of
        (x, y, θ), through keyframes the Catmull-Rom spline. At e = 1 every frame gives
        the same motion.
        """
        if self.kind == "bezier":
            return rational_bezier(self.control, np.atleast_1d(s), self.weights)
        return self._evaluate(s, e=1.0)


@dataclass(frozen=True, eq=False)
class PreparedMover:
    name: str
    body: BodyInfo
    motion: MotionSpec


def apply_overrides(scenario: Scenario, overrides: Overrides | None) -> Scenario:
    """Return the scenario with command-line overrides written into its movers.

    Raises
    ------
    InputError
        Naming the field of ``overrides``: an unknown ``mover``, a weight count that
        does not match a mover's poses, or a value out of range.
    """
    if overrides is None:
        return scenario
    o = overrides
    _check_overrides(scenario, o)
    movers = tuple(_override_mover(m, o) for m in scenario.movers)
    playback = scenario.playback
    if o.tolerance is not None:
        playback = replace(playback, tolerance=float(o.tolerance))
    return replace(scenario, movers=movers, playback=playback)


def _check_overrides(scenario: Scenario, o: Overrides) -> None:
    """The overrides' own values (the per-mover checks are in :func:`_override_mover`)."""
    if o.mover is not None and o.mover not in {m.name for m in scenario.movers}:
        names = ", ".join(m.name for m in scenario.movers)
        raise InputError(f"overrides.mover: no mover named {o.mover!r} (movers: {names})")
    if o.e is not None:
        check_e(o.e, "overrides.e")
    if o.frame is not None and o.frame not in FRAMES:
        raise InputError(f"overrides.frame: must be one of {', '.join(FRAMES)}, got {o.frame!r}")
    if o.samples is not None and not 2 <= o.samples <= LIMITS["samples"]:
        raise InputError(f"overrides.samples: must be in [2, {LIMITS['samples']}], got {o.samples}")
    if o.tolerance is not None and not (
        np.isfinite(o.tolerance) and MIN_TOLERANCE <= o.tolerance < 1
    ):
        raise InputError(
            f"overrides.tolerance: must be in [{MIN_TOLERANCE:g}, 1) (relative "
            f"to the mover's size), got {o.tolerance}"
        )


def _override_mover(m: Mover, o: Overrides) -> Mover:
    """``m`` with the overrides that apply to it written in."""
    changes = {}
    if o.samples is not None:
        changes["samples"] = int(o.samples)
    if o.mover is not None and o.mover != m.name:
        return replace(m, **changes)
    if o.e is not None:
        changes["e"] = float(o.e)
    if o.frame is not None:
        changes["frame"] = o.frame
    if o.weights is not None:
        if m.motion == "through":
            raise InputError(
                f'overrides.weights: mover {m.name!r} has motion "through", '
                f"which has no weights (its poses are keyframes)"
            )
        if len(o.weights) != len(m.poses):
            raise InputError(
                f"overrides.weights: mover {m.name!r} has {len(m.poses)} "
                f"control poses, got {len(o.weights)} weights"
            )
        check_weights(o.weights, len(m.poses), "overrides.weights")
        changes["weights"] = tuple(float(w) for w in o.weights)
    return replace(m, **changes)


def prepare_mover(mover: Mover, e_source: str | None = None) -> PreparedMover:
    """Resolve a mover's body and motion (principal control poses, e, weights).

    ``e_source`` says where a set ``mover.e`` came from: ``"file"`` (the default) or
    ``"override"``; an unset e is the body's own, ``"body"``.
    """
    body = body_info(mover.body)
    control = compose(mover.poses_array, np.asarray(body.offset))
    e, source = (body.e, "body") if mover.e is None else (float(mover.e), e_source or "file")
    motion = MotionSpec(
        control=control,
        e=e,
        e_source=source,
        weights=tuple(mover.weights),
        frame=mover.frame,
        samples=int(mover.samples),
        offset=body.offset,
        kind=mover.motion,
        spline_degree=mover.degree,
        knots=mover.knots,
    )
    return PreparedMover(name=mover.name, body=body, motion=motion)


@dataclass(frozen=True, eq=False)
class MoverResult:
    """Everything one run found for one mover.

    ``swept`` and ``swept_overlap_area`` are None when the run was made with
    ``measures=False``. Lengths are in scenario units; ``deviation_s`` is the s of the
    largest centroid distance to the e = 1 Bézier.
    """

    name: str
    body: BodyInfo
    motion: MotionSpec
    s: np.ndarray  # (samples,)
    poses: np.ndarray  # (samples, 3) body-frame poses, radians
    collision: MoverCollision
    swept: SweptRegion | None
    swept_overlap_area: float | None
    path_length: float
    object_norm_length: float
    deviation_from_bezier: float
    deviation_s: float
    peaks: Peaks | None = None


PropPath = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True, eq=False)
class RunResult:
    """One run of a scenario: the scenario as run (overrides applied) and its results."""

    scenario: Scenario
    overrides: Overrides
    movers: tuple[MoverResult, ...]
    props: tuple[PropResult, ...]
    steps: int
    #: per prop, ``(s (K,), transforms (K, 3))``: rigid transforms that carry the
    #: prop's initial world outline to its outline at each s (for rendering).
    prop_paths: tuple[PropPath, ...] = ()
    version: str = __version__

    @property
    def collided(self) -> bool:
        return any(m.collision.collided for m in self.movers)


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
    from scipy.optimize import minimize_scalar

    g = f(s) if values is None else values
    k = int(np.argmax(g >= g.max() - rtol * abs(g.max())))
    lo, hi = float(s[max(k - 1, 0)]), float(s[min(k + 1, s.size - 1)])
    found = minimize_scalar(
        lambda x: -f(np.atleast_1d(x))[0],
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": xatol},
    )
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
PEAK_RTOL = 1e-12


@dataclass(frozen=True)
class Peaks:
    """Largest point speed and angular speed of a mover over its motion, with their s.

    ``speed`` in length units per second, ``angular_speed_deg`` in degrees per second,
    both at the playback duration (s runs from 0 to 1 in ``duration`` seconds).
    """

    speed: float
    speed_s: float
    angular_speed_deg: float
    angular_speed_s: float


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


def _motion_error(sc: Scenario, exc: DenominatorError):
    # the failing motion is the one that raises at that s
    for i, m in enumerate(sc.movers):
        try:
            prepare_mover(m).motion.poses_at(np.array([exc.s]))
        except DenominatorError:
            field = "poses" if m.motion == "through" else "weights"
            return ScenarioError(sc.source or "<scenario>", f"movers[{i}].{field}", exc.message)
    return exc


def run_scenario(
    scenario: Scenario,
    overrides: Overrides | None = None,
    *,
    measures: bool = True,
    swept_rtol: float = 1e-3,
) -> RunResult:
    """Play a scenario back and measure it.

    Parameters
    ----------
    scenario : Scenario
        As returned by :func:`shapemotion.load_scenario`.
    overrides : Overrides, optional
        Command-line changes (``e``, ``weights``, ``frame`` for one mover or all,
        ``samples``, ``tolerance``).
    measures : bool
        Compute the swept region and overlap (the slowest measure); the
        collision results and lengths are always computed.
    swept_rtol : float
        Relative width ``(upper − lower)/lower`` to which the proven bracket on each
        swept area (``SweptRegion.area_bounds``) is refined.

    Returns
    -------
    RunResult
    """
    if not (isinstance(swept_rtol, (int, float)) and math.isfinite(swept_rtol) and swept_rtol > 0):
        raise InputError(f"swept_rtol: must be a positive number, got {swept_rtol!r}")
    overrides = overrides or Overrides()
    sc = apply_overrides(scenario, overrides)
    overridden = overrides.e is not None
    prepared = [
        prepare_mover(m, "override" if overridden and overrides.mover in (None, m.name) else None)
        for m in sc.movers
    ]
    try:
        return _run(sc, overrides, prepared, measures, swept_rtol)
    except DenominatorError as exc:
        # refinement reached an s between the loader's check points: name the mover
        raise _motion_error(sc, exc) from None


def _enclosure(m: MotionSpec):
    """The proven enclosure of a mover's motion (kinds as ``motion.motion_enclosure``)."""
    from shapemotion.motion.kind_enclosure import motion_enclosure

    extra = {"degree": m.degree, "knots": m.knots} if m.kind == "bspline" else {}
    weights = None if m.kind == "through" else m.weights
    return motion_enclosure(m.kind, m.control, e=m.e, weights=weights, frame=m.frame, **extra)


def _speed_bound(enc):
    """``Track.speed_bound`` from an enclosure: proven sup speeds over steps."""
    from shapemotion.motion.kind_enclosure import speed_bound

    return lambda a, b, r_max: speed_bound(enc, a, b, r_max)


def _swept(swept, p: PreparedMover, enc, rtol: float):
    """The swept region with its proven bracket; the estimate must lie inside it."""
    region = swept.swept_region(p.body.outline, p.motion.poses_at, bracket=enc, bracket_rtol=rtol)
    lower, upper = region.area_bounds
    if not lower <= region.area <= upper:  # both come from the same chord regions
        raise RuntimeError(
            f"mover {p.name!r}: swept area {region.area!r} outside its proven "
            f"bracket [{lower!r}, {upper!r}]"
        )
    return region


def _run(
    sc: Scenario, overrides: Overrides, prepared, measures: bool, swept_rtol: float = 1e-3
) -> RunResult:
    from shapemotion import measure as swept
    from shapemotion import sim as playback

    encs = [p.motion.enclosure for p in prepared]
    tracks = [
        playback.Track(
            name=p.name,
            pieces=p.body.pieces,
            r_max=p.body.r_max,
            poses_at=p.motion.poses_at,
            samples=p.motion.samples,
            tolerance=sc.playback.tolerance * p.body.size,
            speed_bound=_speed_bound(enc),
            velocity_at=p.motion.velocity_at,
        )
        for p, enc in zip(prepared, encs, strict=True)
    ]
    prop_s: list[float] = []
    prop_poses: list[list[tuple[float, float, float]]] = []

    def record(_k, s_k, scene):
        prop_s.append(s_k)
        prop_poses.append([(b.position.x, b.position.y, b.angle) for b in scene.props])

    played = playback.play(
        tracks, sc.obstacles, sc.props, sc.playback, observer=record if sc.props else None
    )
    prop_paths = _prop_paths(prop_s, prop_poses)
    bounds = (
        np.array([geometry.shape_bounds(o.shape)[:4] for o in sc.obstacles])
        if sc.obstacles
        else np.zeros((0, 4))
    )
    results = []
    for p, coll, enc in zip(prepared, played.movers, encs, strict=True):
        m = p.motion
        s = np.linspace(0.0, 1.0, m.samples)
        region = overlap = None
        if measures:
            region = _swept(swept, p, enc, swept_rtol)
            overlap = _overlap(swept, region, sc.obstacles, bounds)
        a, b = p.body.a, p.body.b
        (plen, _, _), (olen, _, _) = converged_lengths(
            m.poses_at, [path_length, lambda q, a=a, b=b: object_norm_length(q, a, b)]
        )
        dev, dev_s = _deviation_from_bezier(m)
        peaks = peak_speeds(m, p.body.outline, sc.playback.duration)
        results.append(
            MoverResult(
                name=p.name,
                body=p.body,
                motion=m,
                s=s,
                poses=m.body_poses_at(s),
                collision=coll,
                swept=region,
                swept_overlap_area=overlap,
                path_length=plen,
                object_norm_length=olen,
                deviation_from_bezier=dev,
                deviation_s=dev_s,
                peaks=peaks,
            )
        )
    return RunResult(
        scenario=sc,
        overrides=overrides,
        movers=tuple(results),
        props=tuple(played.props),
        steps=played.steps,
        prop_paths=prop_paths,
    )

"""The typed records of a run: a body, a resolved motion, a mover's and a run's results.

Frozen dataclasses that :func:`shapemotion.pipeline.run_scenario` returns and that
report, render, study and optimize read (never the report's dicts).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shapemotion import geometry
from shapemotion._version import __version__
from shapemotion.model import Overrides, Scenario
from shapemotion.motion.bspline import check_knots
from shapemotion.motion.casteljau import rational_bezier
from shapemotion.motion.dispatch import motion_poses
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
    "PropPath",
    "RunResult",
    "body_info",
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


def _enclosure(m: MotionSpec):
    """The proven enclosure of a mover's motion (kinds as ``motion.motion_enclosure``)."""
    from shapemotion.motion.kind_enclosure import motion_enclosure

    extra = {"degree": m.degree, "knots": m.knots} if m.kind == "bspline" else {}
    weights = None if m.kind == "through" else m.weights
    return motion_enclosure(m.kind, m.control, e=m.e, weights=weights, frame=m.frame, **extra)

"""The scenario model: frozen dataclasses, apart from any file format.

Units: lengths have no fixed unit; **angles in the model are radians** (files use
degrees and :mod:`shapemotion.scenario` converts). Every sequence is a tuple, so
the model is immutable and hashable.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

__all__ = [
    "BODY_TYPES",
    "DEFAULTS",
    "FRAMES",
    "LIMITS",
    "MIN_TOLERANCE",
    "MOTIONS",
    "OBJECTIVES",
    "OBSTACLE_TYPES",
    "PLANNERS",
    "PLAN_KINDS",
    "PROP_TYPES",
    "WORLD_TYPES",
    "Box",
    "CellBlock",
    "Circle",
    "Ellipse",
    "Mover",
    "Obstacle",
    "Optimize",
    "Overrides",
    "Plan",
    "Playback",
    "PolygonShape",
    "PolygonWithHoles",
    "Prop",
    "Scenario",
    "Segment",
    "Shape",
    "Study",
    "VaryPose",
    "WorldFile",
]

FRAMES = ("start", "world", "pair")
#: Motion kinds of a mover (``Mover.motion``): the Bézier-like motion of Eqs. (26-31),
#: a shape-dependent B-spline motion, or a C¹ motion through keyframes (docs/math.md).
MOTIONS = ("bezier", "bspline", "through")

#: Scenario-file names of the shape types, per role (the model class in parentheses):
#: box (Box), polygon (PolygonShape), ellipse (Ellipse), circle (Circle), segment (Segment).
BODY_TYPES = ("box", "polygon", "ellipse")
#: Obstacle types read from a file beside the scenario (scenario.worlds): a ROS map_server
#: occupancy map, GeoJSON, WKT. Each becomes many obstacles (CellBlock, PolygonShape,
#: PolygonWithHoles, Segment).
WORLD_TYPES = ("map", "geojson", "wkt")
OBSTACLE_TYPES = ("circle", "box", "polygon", "segment", "ellipse", *WORLD_TYPES)
PROP_TYPES = ("box", "polygon", "ellipse", "circle")
#: OMPL geometric planners that ``shapemotion plan`` offers (names as on its command line).
#: Not PRM and PRM*: they grow their roadmap in a second thread, which calls the Python
#: validity checker while solve() holds the interpreter, and OMPL 2.0.1's bindings hang.
PLANNERS = (
    "rrtconnect",
    "rrt",
    "rrtstar",
    "informedrrtstar",
    "bitstar",
    "fmt",
    "kpiece",
    "bkpiece",
    "lbkpiece",
)
#: Motion kinds that ``shapemotion plan`` fits to its waypoints.
PLAN_KINDS = ("through", "bspline")
OBJECTIVES = ("swept_area", "object_norm_length", "path_length", "swept_overlap_area")

#: Resource and domain limits: the one place they are set. The loader, the library's
#: public functions and the CLI all read them from here. pymunk has been reported to
#: crash with tens of thousands of static shapes (pymunk issue #168), so obstacle and
#: piece counts are capped well below that.
LIMITS = MappingProxyType(
    {
        "samples": 100_000,  # per mover
        "vertices": 10_000,  # per polygon
        "control_poses": 64,  # per mover (degree <= 63)
        "movers": 64,
        "obstacles": 20_000,
        "props": 1_000,
        "convex_pieces": 30_000,  # all static pieces in one space
        "steps": 1_000_000,
        "segments": 4_096,  # ellipse polygon segments
        "abs_value": 1e9,  # magnitude of any coordinate, length or weight
        "abs_angle_deg": 1e6,  # magnitude of any angle, in degrees
        "weight_ratio": 1e4,  # largest / smallest weight of one motion
        "min_tolerance": 1e-9,  # relative collision tolerance, lower end
        "file_bytes": 64 * 1024 * 1024,
        # cells of one occupancy map: 4× the 2,048² map that loads in < 3 s (docs/scenarios.md)
        "map_cells": 4_096 * 4_096,
        "name_chars": 100,
        "study_points": 256,  # grid points (motions) of one study, from a file or the CLI
        "study_values": 64,  # values of one [study] key (e values, weight lists)
        "trial_rows": 10_000_000,  # scenes x settings of one [family]: rows stream to disk
        "budget": 1_000_000,  # optimiser evaluations
        "evaluations": 2_000_000,  # detection queries of one mover (refinement's cap)
        "frames": 5_000,  # GIF frames
        "fps": 50,  # GIF frames per second (GIF delays are whole centiseconds)
        "pixels": 4_096,  # each side of a rendered image
        "dpi": (10, 1_200),
        "plan_time": 3_600.0,  # seconds one plan may take
    }
)

#: Defaults and domain constants, in model units (angles in radians).
DEFAULTS = MappingProxyType(
    {
        "samples": 101,
        "frame": "start",
        "segments": 64,  # polygon segments of an ellipse body or obstacle
        "prop_mass": 1.0,
        "prop_friction": 0.6,
        "prop_elasticity": 0.0,
        "duration": 4.0,
        "tolerance": 1e-3,
        "gravity": (0.0, 0.0),
        "objective": "swept_area",
        "clearance": 0.0,
        "budget": 200,
        "seed": 0,
        "weight_range": (0.1, 10.0),  # optimiser range of a free weight
        #: s values at which a motion's denominators are checked before a run (at least;
        #: more where the mover has more samples). The CLI's `motion` command uses the same.
        "denominator_samples": 1001,
        "gif_frames": 120,
        "gif_fps": 30,
        "gif_size": (600, 600),
        "png_size": (900, 700),
        "dpi": 100,
        "plan_planner": "rrtconnect",
        "plan_time": 10.0,  # seconds for the whole plan: search, smoothing, repairs
        "plan_kind": "through",
        #: state validity checks an anytime planner (rrtstar, informedrrtstar, bitstar) may spend
        #: once it has a solution: a count, not a time, so that a seed fixes the result
        "plan_checks": 5_000,
    }
)

#: Smallest relative collision tolerance (kept as a name: imported widely).
MIN_TOLERANCE = LIMITS["min_tolerance"]

Point = tuple[float, float]


@dataclass(frozen=True)
class Box:
    """An axis-aligned ``w × h`` rectangle centred on ``center``, turned by ``angle``."""

    size: Point
    center: Point = (0.0, 0.0)
    angle: float = 0.0


@dataclass(frozen=True)
class PolygonShape:
    """A simple polygon, concave or convex, wound either way."""

    vertices: tuple[Point, ...]


@dataclass(frozen=True)
class Ellipse:
    """A solid ellipse with semi-axes ``a`` (along its own x) and ``b``.

    It is approximated by a ``segments``-gon wherever a polygon is needed.
    """

    a: float
    b: float
    segments: int = DEFAULTS["segments"]
    center: Point = (0.0, 0.0)
    angle: float = 0.0


@dataclass(frozen=True)
class Circle:
    center: Point
    radius: float


@dataclass(frozen=True)
class Segment:
    """A segment from ``a`` to ``b``, thickened by ``radius`` (a capsule)."""

    a: Point
    b: Point
    radius: float = 0.0


@dataclass(frozen=True)
class PolygonWithHoles:
    """A polygon with holes: a simple outer ring and simple inner rings inside it.

    Rings are written without a closing vertex, either winding; the holes must not
    overlap each other or cross the shell (they may touch it at single points).
    """

    shell: tuple[Point, ...]
    holes: tuple[tuple[Point, ...], ...]


@dataclass(frozen=True)
class CellBlock:
    """The block of occupancy-map cells ``[i0, i1) × [j0, j1)``, a rectangle.

    Cell ``(i, j)`` (column i, row j counted from the bottom) covers
    ``origin + R(yaw) · ([i, i + 1] × [j, j + 1]) · resolution``. Corners are computed
    from the integer indices, so blocks that share an edge share its coordinates exactly.
    """

    cells: tuple[int, int, int, int]  # (i0, j0, i1, j1), half-open
    origin: Point = (0.0, 0.0)
    yaw: float = 0.0  # radians
    resolution: float = 1.0


Shape = Box | PolygonShape | Ellipse | Circle | Segment | PolygonWithHoles | CellBlock


@dataclass(frozen=True)
class WorldFile:
    """The ``[[obstacles]]`` table that read a world file (``type`` in :data:`WORLD_TYPES`).

    ``file`` is the resolved path (None for an inline ``wkt``); ``options`` the table's
    other keys, sorted, as written. Writing a scenario writes this table back once.
    """

    type: str
    name: str
    file: str | None
    options: tuple[tuple[str, object], ...] = ()


@dataclass(frozen=True)
class Mover:
    """A moving body and its control poses.

    ``poses`` are control poses of the body's **own** frame (the frame its
    vertices are written in), ``(x, y, theta)`` with theta in radians.

    ``motion`` is one of :data:`MOTIONS`: ``"bezier"`` (one Bézier-like motion of
    degree ``len(poses) - 1``), ``"bspline"`` (``poses`` are B-spline control poses;
    ``degree`` None means 3, ``knots`` None means clamped uniform) or ``"through"``
    (``poses`` are keyframes the body passes through; its weights are all 1).
    ``degree`` and ``knots`` are used by ``"bspline"`` only.
    """

    name: str
    body: Box | PolygonShape | Ellipse
    poses: tuple[tuple[float, float, float], ...]
    weights: tuple[float, ...]
    e: float | None = None
    frame: str = DEFAULTS["frame"]
    samples: int = DEFAULTS["samples"]
    motion: str = "bezier"
    degree: int | None = None
    knots: tuple[float, ...] | None = None

    @property
    def poses_array(self) -> np.ndarray:
        return np.asarray(self.poses, dtype=np.float64)

    @property
    def motion_degree(self) -> int:
        """The polynomial degree of the motion: ``len(poses) - 1`` for a Bézier motion,
        the spline degree (default 3) for a B-spline, 3 (cubic segments) through keyframes.
        """
        if self.motion == "bspline":
            return 3 if self.degree is None else int(self.degree)
        if self.motion == "through":
            return 3
        return len(self.poses) - 1


@dataclass(frozen=True)
class Obstacle:
    """A static shape. ``world`` is the world file it was read from, if any."""

    name: str
    shape: Shape
    world: WorldFile | None = None


@dataclass(frozen=True)
class Prop:
    """A dynamic body that movers can push."""

    name: str
    shape: Box | PolygonShape | Ellipse | Circle
    mass: float = DEFAULTS["prop_mass"]
    friction: float = DEFAULTS["prop_friction"]
    elasticity: float = DEFAULTS["prop_elasticity"]


@dataclass(frozen=True)
class Playback:
    """Simulated-time settings.

    ``tolerance`` is relative to each mover's size (twice the largest distance
    of a vertex from its centroid): no contact deeper than ``tolerance × size`` is
    missed between samples, proven under the floating-point assumptions of
    docs/math.md ("Guarantees between samples").
    """

    duration: float = DEFAULTS["duration"]
    steps: int | None = None  # physics steps; None: max(samples - 1, 200)
    tolerance: float = DEFAULTS["tolerance"]
    gravity: Point = DEFAULTS["gravity"]


@dataclass(frozen=True)
class Study:
    """A grid of motion settings to compare (``[study]`` in a scenario file)."""

    e: tuple[float, ...] = ()
    weights: tuple[tuple[float, ...], ...] = ()
    frames: tuple[str, ...] = ()
    mover: str | None = None


@dataclass(frozen=True)
class VaryPose:
    """Bounds for one free control pose; None leaves that component fixed."""

    index: int
    x: tuple[float, float] | None = None
    y: tuple[float, float] | None = None
    theta: tuple[float, float] | None = None  # radians


@dataclass(frozen=True)
class Optimize:
    """An optimisation problem (``[optimize]`` in a scenario file)."""

    mover: str | None = None
    weights: tuple[float, float] | None = None  # range for every free weight
    e: tuple[float, float] | None = None
    poses: tuple[VaryPose, ...] = ()
    objective: str = DEFAULTS["objective"]
    clearance: float = DEFAULTS["clearance"]
    budget: int = DEFAULTS["budget"]
    seed: int = DEFAULTS["seed"]


@dataclass(frozen=True)
class Plan:
    """Settings of ``shapemotion plan`` (``[plan]`` in a scenario file).

    ``start`` and ``goal`` are poses of the body's own frame (radians); None means the
    mover's first and last pose. ``bounds`` is ``(x0, y0, x1, y1)``; None means the
    obstacles' and poses' bounding box grown by the body's size. ``e`` and ``frame``
    None keep the mover's.
    """

    mover: str | None = None
    start: tuple[float, float, float] | None = None
    goal: tuple[float, float, float] | None = None
    bounds: tuple[float, float, float, float] | None = None
    planner: str = DEFAULTS["plan_planner"]
    time: float = DEFAULTS["plan_time"]
    seed: int = DEFAULTS["seed"]
    clearance: float = DEFAULTS["clearance"]
    kind: str = DEFAULTS["plan_kind"]
    e: float | None = None
    frame: str | None = None


@dataclass(frozen=True)
class Scenario:
    name: str
    movers: tuple[Mover, ...]
    obstacles: tuple[Obstacle, ...] = ()
    props: tuple[Prop, ...] = ()
    playback: Playback = field(default_factory=Playback)
    description: str = ""
    study: Study | None = None
    optimize: Optimize | None = None
    source: str | None = None  # the file it came from, if any
    plan: Plan | None = None

    def mover(self, name: str) -> Mover:
        for m in self.movers:
            if m.name == name:
                return m
        names = ", ".join(m.name for m in self.movers)
        raise KeyError(f"no mover named {name!r} (movers: {names})")

    def replace(self, **changes) -> Scenario:
        return replace(self, **changes)


@dataclass(frozen=True)
class Overrides:
    """Run-time changes to a scenario's motions, as given on a command line.

    ``mover`` limits ``e``, ``weights`` and ``frame`` to one mover; None means all.
    ``samples`` replaces every mover's sample count; ``tolerance`` the playback's.
    """

    e: float | None = None
    weights: tuple[float, ...] | None = None
    frame: str | None = None
    mover: str | None = None
    samples: int | None = None
    tolerance: float | None = None

"""The records of playback: what goes in (:class:`Track`), what comes out, and the space.

All are frozen dataclasses. Results (:class:`Contact`, :class:`Clearance`,
:class:`MoverCollision`, :class:`PropResult`, :class:`PlaybackResult`) compare by
value, so two runs of the same scene can be checked for equality.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pymunk

__all__ = [
    "Clearance",
    "Contact",
    "MoverCollision",
    "PlaybackResult",
    "PropResult",
    "Scene",
    "Track",
]


@dataclass(frozen=True, eq=False)
class Track:
    """A prepared mover: its convex pieces and its motion.

    Attributes
    ----------
    name : str
    pieces : tuple of ndarray, shape (K, 2)
        Convex counter-clockwise pieces in the body's principal frame (centroid
        at the origin).
    r_max : float
        Largest vertex distance from the frame origin (the larger of this and
        the pieces' own value is used).
    poses_at : callable
        ``s (K,) in [0, 1] -> poses (K, 3)`` of that frame; pure and deterministic.
    samples : int
        The user's evenly spaced sample count (>= 2): the first detection grid.
    tolerance : float
        Absolute tolerance in length units: no contact deeper than this is missed
        and the clearance is exact to it, *proven* when ``speed_bound`` is given
        (up to the floating-point assumptions of docs/math.md, "Guarantees between
        samples"), resting on an estimate of the motion's speed when it is not.
    velocity_at : callable, optional
        ``s (K,) -> d poses/ds (K, 3)``, the exact derivative of ``poses_at`` (per unit
        of s). The props pass then gives the kinematic body its true velocity; None
        (the default) uses the chord of the poses over each sub-step instead.
    speed_bound : callable, optional
        ``(a (M,), b (M,), r_max) -> (M,)``: a proven upper bound on
        ``sup |x'(s)| + r_max·|θ'(s)|`` over each step ``[a[k], b[k]]``, as
        :func:`shapemotion.motion.kind_enclosure.speed_bound` computes it (the
        pipeline passes one for every mover). None: playback falls back on
        :func:`~shapemotion.sim.bound.path_bound`'s estimate, which no theorem backs.
    """

    name: str
    pieces: tuple[np.ndarray, ...]
    r_max: float
    poses_at: Callable[[np.ndarray], np.ndarray]
    samples: int
    tolerance: float
    speed_bound: Callable[[np.ndarray, np.ndarray, float], np.ndarray] | None = None
    velocity_at: Callable[[np.ndarray], np.ndarray] | None = None


@dataclass(frozen=True)
class Contact:
    """One contact interval of a mover with one obstacle, prop or other mover.

    The mover overlaps the other for ``s`` in ``[s_start, s_end]``, deepest at
    ``s_max_depth``. There, in world coordinates, for the deepest-overlapping
    pair of convex pieces (one of the mover's, one of the other's):

    * ``point`` lies on the boundary of the other's piece,
    * ``mover_point`` on the boundary of the mover's piece,
    * ``normal`` is the unit vector from the mover into the other along which
      the depth is measured: moving the mover by ``−max_depth·normal`` makes
      the two pieces just touch, and no shorter translation separates them;
    * ``max_depth = (mover_point − point)·normal = |mover_point − point| >= 0``.

    For a body of one convex piece (boxes, circles, segments, ellipses, convex
    polygons) the piece's boundary is the body's; a concave body is split into
    convex pieces, and a point may then lie on a cut inside it.
    """

    with_: str
    kind: str  # "obstacle" | "mover" | "prop"
    s_start: float
    s_end: float
    max_depth: float
    s_max_depth: float
    point: tuple[float, float]
    mover_point: tuple[float, float]
    normal: tuple[float, float]


@dataclass(frozen=True)
class Clearance:
    """Smallest signed distance to anything else over the continuous motion.

    Negative means overlap: ``min = −(largest penetration depth)``. All None when
    the scene holds nothing else (no obstacle, prop or other mover). Against a prop,
    on the prop's path from the physics pass (:mod:`shapemotion.sim.prop_contacts`).
    """

    min: float | None
    s: float | None
    with_: str | None


@dataclass(frozen=True)
class MoverCollision:
    """Detection results of one mover.

    ``contact_fraction`` is the measure in s of the union of its contact
    intervals; ``queries`` counts the ``Space.shape_query`` calls made for it.
    """

    name: str
    collided: bool
    first_contact_s: float | None
    contact_fraction: float
    max_depth: float
    contacts: tuple[Contact, ...]
    clearance: Clearance
    queries: int


@dataclass(frozen=True)
class PropResult:
    """What happened to a prop in the physics pass.

    ``final_pose`` is ``(x, y, θ)`` of the prop's centroid frame, which starts at
    ``(cx, cy, 0)``; θ in radians, never wrapped. ``touched_by_mover``: a mover touched
    it (a prop knocked only by another prop was not). ``moved``: it ended more than
    ``MOVED_RTOL`` of its size away, or turned by more than ``MOVED_RTOL`` radians.
    """

    name: str
    touched_by_mover: bool
    moved: bool
    displacement: float
    rotation_deg: float
    final_pose: tuple[float, float, float]


@dataclass(frozen=True)
class PlaybackResult:
    """``steps`` is the physics step count (the pass itself runs only with props)."""

    movers: tuple[MoverCollision, ...]
    props: tuple[PropResult, ...]
    steps: int


@dataclass(frozen=True, eq=False)
class Scene:
    """A pymunk space holding a scene, and what its shapes stand for.

    Attributes
    ----------
    space : pymunk.Space
    movers : tuple of pymunk.Body
        Kinematic, one per track, placed at ``s = 0``; shape filter group ``i + 1``.
    props : tuple of pymunk.Body
        Dynamic, one per prop, at the prop's centroid with angle 0.
    owner : dict
        ``pymunk.Shape -> int``: obstacles ``0 .. n_obstacles − 1``, then movers,
        then props.
    n_obstacles : int
    static_pieces : int
        Static pymunk shapes (convex pieces, circles, segments).
    static_bb : tuple of float or None
        ``(left, bottom, right, top)`` of all obstacles; None without any.
    """

    space: pymunk.Space
    movers: tuple[pymunk.Body, ...]
    props: tuple[pymunk.Body, ...]
    owner: dict
    n_obstacles: int
    static_pieces: int
    static_bb: tuple[float, float, float, float] | None = None

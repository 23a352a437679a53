"""Playback in pymunk: collision detection with a guarantee, and a physics pass for props.

Movers are **kinematic** bodies made of their convex pieces; obstacles are static
shapes; props are dynamic bodies that the movers push. Every mover moves on the
common parameter ``s ∈ [0, 1]`` (simulated time is ``s × duration``).

Detection (:func:`detect_contacts`) never misses a contact deeper than the
tolerance, whatever the sample count:

* Between two parameters ``a < b`` every point of a body travels at most ``δ``
  (an upper bound of ``∫ |x'| + r_max |θ'| ds``, see :func:`path_bound`). A
  signed distance ``d`` to anything else then changes by at most ``δ`` (by
  ``δ_i + δ_j`` between two movers), so on ``[a, b]`` it stays above
  ``(d(a) + d(b) − δ) / 2``.
* One ``Space.shape_query`` per sample and convex piece, with the pieces grown by
  ``R ≥ δ/2`` (``Poly(..., radius=R)``, copies kept outside the space), proves
  both neighbouring steps clear when it finds nothing; whatever it does find
  comes with its exact distance. Only steps where the bound fails are bisected,
  until they are proven clear, both ends are sampled contacts, or ``δ`` is below
  the tolerance (then anything hidden is shallower than half of it).
* Contact intervals are then located by bisection in ``s`` (to ``2.5e-7``), and
  the deepest point of each by branch and bound plus a golden-section polish.
* The clearance, the minimum of the signed distance over the whole motion, has
  its own branch and bound on the same lower bound, with radii large enough to
  measure it, certified to the tolerance.

Two pymunk 7.3 traps are handled here: ``ContactPoint.distance`` has the wrong
sign for pairs chipmunk swaps (circles, segments), so distances are measured from
the contact points; and its GJK misjudges exactly collinear features (see
:data:`NUDGE`).

The physics pass (:func:`simulate_props`) steps the space with the props added.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pymunk

from shapemotion import model
from shapemotion._validate import number
from shapemotion.geometry import convex_pieces, outline, polygon_moments, shape_bounds

__all__ = [
    "Clearance",
    "Contact",
    "MoverCollision",
    "PlaybackResult",
    "PropResult",
    "Scene",
    "Track",
    "build_space",
    "check_limits",
    "detect_contacts",
    "path_bound",
    "physics_steps",
    "play",
    "simulate_props",
]

#: Sub-steps per step in :func:`path_bound`; halving them gives the error estimate.
PATH_SUBSTEPS = 4
#: A step whose chord estimate changes by more than this (relative) when its
#: sub-steps are halved is not yet resolved: it is split in two and bounded again.
PATH_CONVERGED = 0.02
#: Contact boundaries are located to this width in s (well within 1e-6).
S_TOL = 2.5e-7
#: The deepest point of a contact is polished to this width in s.
GOLDEN_TOL = 1e-7
#: Steps narrower than this in s are never split (rounding floor of s itself).
MIN_STEP = 1e-12
#: Safety against endless refinement (a motion that is not continuous).
MAX_EVALUATIONS = 2_000_000
#: Physics sub-steps: a mover may move at most this fraction of the thinnest
#: body per sub-step, and never more than MAX_SUBSTEPS sub-steps per step.
SUBSTEP_FRACTION = 0.1
MAX_SUBSTEPS = 256

#: Chipmunk's GJK (pymunk 7.3) misjudges a pair when a vertex of one shape lies
#: exactly on the line of an edge of the other, as axis-aligned bodies at round
#: coordinates often do: it reports a contact for shapes that are far apart,
#: or the distance to the wrong end of a segment. The query copies of the movers
#: are therefore turned by this angle (radians) about their origin, and each prop
#: by a slightly different one: every distance changes by at most
#: ``NUDGE × r_max``, far below any sensible tolerance, and exact collinearity is gone.
NUDGE = 1e-8

# Collision types of the physics space.
_MOVER, _PROP, _STATIC = 1, 2, 3


# --------------------------------------------------------------------------- data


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
        Absolute tolerance in length units: contacts deeper than this are never
        missed and the clearance is exact to it.
    """

    name: str
    pieces: tuple[np.ndarray, ...]
    r_max: float
    poses_at: Callable[[np.ndarray], np.ndarray]
    samples: int
    tolerance: float


@dataclass(frozen=True)
class Contact:
    """One contact interval of a mover with one obstacle or other mover.

    ``point`` and ``normal`` are in world coordinates at ``s_max_depth``; the
    normal points from the mover to the other. ``max_depth >= 0`` is the depth
    of the deepest overlap of a pair of convex pieces.
    """

    with_: str
    kind: str  # "obstacle" | "mover"
    s_start: float
    s_end: float
    max_depth: float
    s_max_depth: float
    point: tuple[float, float]
    normal: tuple[float, float]


@dataclass(frozen=True)
class Clearance:
    """Smallest signed distance to anything else over the continuous motion.

    Negative means overlap: ``min = −(largest penetration depth)``. All None when
    the scene holds nothing else (no obstacle and no other mover).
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
    ``(cx, cy, 0)``; θ in radians, never wrapped. ``touched``: a mover touched it.
    """

    name: str
    touched: bool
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


# --------------------------------------------------------------------------- validation


def _check_track(t: Track) -> tuple[tuple[np.ndarray, ...], float]:
    """Validated pieces (float64) and the r_max actually used."""
    if not isinstance(t, Track):
        raise TypeError(f"tracks: expected Track, got {type(t).__name__}")
    if not t.pieces:
        raise ValueError(f"mover {t.name!r}: no convex pieces")
    pieces = []
    for k, p in enumerate(t.pieces):
        a = np.asarray(p, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3 or not np.all(np.isfinite(a)):
            raise ValueError(f"mover {t.name!r}: piece {k} must be (K >= 3, 2) finite, "
                             f"got shape {a.shape}")
        pieces.append(a)
    r = number(t.r_max, f"mover {t.name!r}: r_max", positive=True)
    # A too small r_max would break the motion bound: trust the vertices.
    r = max(r, max(float(np.hypot(p[:, 0], p[:, 1]).max()) for p in pieces))
    if isinstance(t.samples, bool) or not isinstance(t.samples, int | np.integer):
        raise ValueError(f"mover {t.name!r}: samples must be an integer, got {t.samples!r}")
    if not 2 <= t.samples <= model.LIMITS["samples"]:
        raise ValueError(f"mover {t.name!r} has {t.samples} samples; it needs at least 2 "
                         f"and the limit is {model.LIMITS['samples']}")
    number(t.tolerance, f"mover {t.name!r}: tolerance", positive=True)
    if not callable(t.poses_at):
        raise TypeError(f"mover {t.name!r}: poses_at must be callable")
    return tuple(pieces), r


def _poses(t: Track, s: np.ndarray) -> np.ndarray:
    """``t.poses_at(s)`` checked: (K, 3) float64, finite."""
    s = np.asarray(s, dtype=np.float64)
    p = np.asarray(t.poses_at(s), dtype=np.float64)
    if p.shape != (len(s), 3):
        raise ValueError(f"mover {t.name!r}: poses_at returned shape {p.shape} "
                         f"for {len(s)} parameters; expected ({len(s)}, 3)")
    if not np.all(np.isfinite(p)):
        k = int(np.flatnonzero(~np.all(np.isfinite(p), axis=1))[0])
        raise ValueError(f"mover {t.name!r}: poses_at gave a non-finite pose {p[k].tolist()} "
                         f"at s = {s[k]!r}")
    return p


def _shape_vertices(shape) -> int:
    if isinstance(shape, model.PolygonShape):
        return len(shape.vertices)
    if isinstance(shape, model.Ellipse):
        return int(shape.segments)
    return 0


def check_limits(tracks: Sequence[Track], obstacles: Sequence[model.Obstacle] = (),
                 props: Sequence[model.Prop] = (), playback: model.Playback | None = None
                 ) -> None:
    """Refuse a scene beyond :data:`shapemotion.model.LIMITS`, cheaply (counts only).

    Raises
    ------
    ValueError
        Naming the count and the limit. Static convex pieces are counted later,
        by :func:`build_space`, as they are made.
    """
    lim = model.LIMITS
    if len(obstacles) > lim["obstacles"]:
        raise ValueError(f"scenario has {len(obstacles)} obstacles; the limit is "
                         f"{lim['obstacles']} (pymunk becomes unstable with very many "
                         f"static shapes)")
    if len(tracks) > lim["movers"]:
        raise ValueError(f"scenario has {len(tracks)} movers; the limit is {lim['movers']}")
    if len(props) > lim["props"]:
        raise ValueError(f"scenario has {len(props)} props; the limit is {lim['props']}")
    for kind, items in (("obstacle", obstacles), ("prop", props)):
        for it in items:
            n = _shape_vertices(it.shape)
            key = "segments" if isinstance(it.shape, model.Ellipse) else "vertices"
            if n > lim[key]:
                raise ValueError(f"{kind} {it.name!r} has {n} {key}; the limit is {lim[key]}")
    if playback is not None:
        number(playback.duration, "playback.duration", positive=True)
        if playback.steps is not None:
            st = playback.steps
            if isinstance(st, bool) or not isinstance(st, int | np.integer) or st < 1:
                raise ValueError(f"playback.steps: must be an integer >= 1, got {st!r}")
            if st > lim["steps"]:
                raise ValueError(f"playback has {st} steps; the limit is {lim['steps']}")


# --------------------------------------------------------------------------- motion bound


def path_bound(track: Track, a, b, r_max: float | None = None, _depth: int = 0) -> np.ndarray:
    """Upper bound on how far any point of the body travels over ``[a, b]``.

    A body point ``p`` (``|p| <= r_max``) moves at speed at most
    ``|x'(s)| + r_max |θ'(s)|``, so its path is at most
    ``L = ∫ |x'| + r_max |θ'| ds``. Chord sums approach ``L`` from below, with
    an error that shrinks four-fold when the sub-steps are halved (for a smooth
    motion). With ``C4`` and ``C2`` the sums over 4 and 2 sub-steps, Richardson
    puts ``L ≈ C4 + (C4 − C2)/3``; the bound returned is ``C4 + (C4 − C2)``, a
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
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    r = float(track.r_max if r_max is None else r_max)
    m = len(a)
    if m == 0:
        return np.zeros(0)
    f = np.linspace(0.0, 1.0, PATH_SUBSTEPS + 1)
    s = a[:, None] + (b - a)[:, None] * f[None, :]
    p = _poses(track, s.ravel()).reshape(m, PATH_SUBSTEPS + 1, 3)

    def chords(q):
        d = np.diff(q, axis=1)
        return (np.hypot(d[..., 0], d[..., 1]) + r * np.abs(d[..., 2])).sum(axis=1)

    fine = chords(p)
    coarse = chords(p[:, ::2])
    gap = np.maximum(fine - coarse, 0.0)
    bound = fine + gap
    bad = (gap > PATH_CONVERGED * fine) & (b - a > MIN_STEP)
    if bad.any():
        if _depth >= 40:
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"mover {track.name!r}: the motion is not continuous near "
                             f"s = {a[k]!r} (its path length does not converge)")
        mid = 0.5 * (a[bad] + b[bad])
        bound[bad] = (path_bound(track, a[bad], mid, r, _depth + 1)
                      + path_bound(track, mid, b[bad], r, _depth + 1))
    return bound


def _subdivide(s: np.ndarray, counts: np.ndarray):
    """Cut step k of the sorted parameters ``s`` into ``counts[k]`` equal parts.

    Returns
    -------
    s_new : ndarray, shape (N',)
    inner : ndarray of int
        Indices in ``s_new`` of the new parameters.
    split : ndarray of bool, shape (N' − 1,)
        Which steps of ``s_new`` come from a cut step (their bounds are new).
    """
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    j = np.arange(int(counts.sum())) - np.repeat(first, counts)
    s_new = np.append(np.repeat(s[:-1], counts) + np.repeat(np.diff(s) / counts, counts) * j,
                      s[-1])
    return s_new, np.flatnonzero(j > 0), np.repeat(counts > 1, counts)


# --------------------------------------------------------------------------- space


def _turned(v: np.ndarray, angle: float) -> list[tuple[float, float]]:
    """Vertices turned by ``angle`` about the origin, as pymunk wants them."""
    c, s = math.cos(angle), math.sin(angle)
    return [(c * x - s * y, s * x + c * y) for x, y in np.asarray(v, dtype=np.float64).tolist()]


def _min_width(v: np.ndarray) -> float:
    """Smallest width of a convex polygon (over its edge normals)."""
    e = np.roll(v, -1, axis=0) - v
    n = np.column_stack([-e[:, 1], e[:, 0]])
    n /= np.hypot(n[:, 0], n[:, 1])[:, None]
    proj = v @ n.T  # (M vertices, M normals)
    return float(np.min(proj.max(axis=0) - proj.min(axis=0)))


def _box_corners(box: model.Box, what: str) -> list[tuple[float, float]]:
    """Corners of a Box, counter-clockwise (what ``geometry.outline`` gives, faster)."""
    try:
        w, h = (float(v) for v in box.size)
        cx, cy = (float(v) for v in box.center)
        th = float(box.angle)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what}: bad Box {box!r}") from exc
    if not (w > 0 and h > 0 and math.isfinite(w) and math.isfinite(h)
            and math.isfinite(cx) and math.isfinite(cy) and math.isfinite(th)):
        raise ValueError(f"{what}: Box needs a finite size > 0, center and angle, got {box!r}")
    c, s = math.cos(th), math.sin(th)
    return [(cx + c * u - s * v, cy + s * u + c * v)
            for u, v in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))]


def _static_shapes(ob: model.Obstacle, body: pymunk.Body
                   ) -> tuple[list[pymunk.Shape], tuple[float, float, float, float]]:
    """pymunk shapes of an obstacle and its bounding box ``(left, bottom, right, top)``."""
    sh = ob.shape
    what = f"obstacle {ob.name!r}"
    if isinstance(sh, model.Circle):
        r = number(sh.radius, f"{what}: radius", positive=True)
        cx, cy = float(sh.center[0]), float(sh.center[1])
        return [pymunk.Circle(body, r, offset=(cx, cy))], (cx - r, cy - r, cx + r, cy + r)
    if isinstance(sh, model.Segment):
        r = float(sh.radius)
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f"{what}: radius must be >= 0, got {sh.radius!r}")
        a = (float(sh.a[0]), float(sh.a[1]))
        b = (float(sh.b[0]), float(sh.b[1]))
        bb = (min(a[0], b[0]) - r, min(a[1], b[1]) - r, max(a[0], b[0]) + r, max(a[1], b[1]) + r)
        return [pymunk.Segment(body, a, b, r)], bb
    if isinstance(sh, model.Box):
        pieces = [_box_corners(sh, what)]
    else:
        try:
            if isinstance(sh, model.Ellipse):
                pieces = [outline(sh).tolist()]  # convex by construction: no need to split
            else:
                pieces = [p.tolist() for p in convex_pieces(outline(sh))]
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{what}: {exc}") from exc
    xs = [q[0] for p in pieces for q in p]
    ys = [q[1] for p in pieces for q in p]
    return ([pymunk.Poly(body, [tuple(q) for q in p]) for p in pieces],
            (min(xs), min(ys), max(xs), max(ys)))


def _prop_body(pr: model.Prop, nudge: float = 0.0
               ) -> tuple[pymunk.Body, list[pymunk.Shape], float]:
    """A dynamic body at the prop's centroid, its shapes and its smallest width.

    The pieces are turned by ``nudge`` about the centroid (see :data:`NUDGE`).
    """
    mass = number(pr.mass, f"prop {pr.name!r}: mass", positive=True)
    sh = pr.shape
    if isinstance(sh, model.Circle):
        r = number(sh.radius, f"prop {pr.name!r}: radius", positive=True)
        body = pymunk.Body(mass, pymunk.moment_for_circle(mass, 0.0, r))
        body.position = (float(sh.center[0]), float(sh.center[1]))
        return body, [pymunk.Circle(body, r)], 2.0 * r
    try:
        verts = outline(sh)
        pieces = convex_pieces(verts)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"prop {pr.name!r}: {exc}") from exc
    area, centroid, _ = polygon_moments(verts)
    local = [p - centroid for p in pieces]
    # Mass spread by area; each piece's moment about the common centroid.
    moment = 0.0
    for p in local:
        pa, pc, _ = polygon_moments(p)
        m_k = mass * pa / area
        moment += pymunk.moment_for_poly(m_k, [tuple(q) for q in (p - pc).tolist()],
                                         offset=(float(pc[0]), float(pc[1])))
    body = pymunk.Body(mass, moment)
    body.position = (float(centroid[0]), float(centroid[1]))
    shapes = [pymunk.Poly(body, _turned(p, nudge)) for p in local]
    return body, shapes, min(_min_width(p) for p in local)


def build_space(tracks: Sequence[Track], obstacles: Sequence[model.Obstacle] = (),
                props: Sequence[model.Prop] = (), *, gravity=(0.0, 0.0)) -> Scene:
    """A pymunk space with static obstacles, kinematic movers (at s = 0) and props.

    Obstacles: Circle -> ``pymunk.Circle``, Segment -> ``pymunk.Segment`` (its
    radius), Box/PolygonShape/Ellipse -> the convex pieces of their outline as
    ``pymunk.Poly`` (Poly would silently take the convex hull of a concave one).
    Static and mover shapes get friction and elasticity 1, so that pymunk's
    products leave each prop's own values in force against them.

    Raises
    ------
    ValueError
        Beyond :data:`shapemotion.model.LIMITS` (checked before anything is
        built; static pieces are counted as they are made), or for bad shapes.
    """
    check_limits(tracks, obstacles, props)
    return _build(tracks, [_check_track(t) for t in tracks], obstacles, props, gravity)


def _build(tracks, checked, obstacles, props, gravity) -> Scene:
    space = pymunk.Space()
    space.gravity = (float(gravity[0]), float(gravity[1]))
    owner: dict = {}
    statics: list[pymunk.Shape] = []
    limit = model.LIMITS["convex_pieces"]
    bb = [math.inf, math.inf, -math.inf, -math.inf]
    for k, ob in enumerate(obstacles):
        made, (x0, y0, x1, y1) = _static_shapes(ob, space.static_body)
        if len(statics) + len(made) > limit:
            raise ValueError(f"scenario has more than {limit} static convex pieces; the limit "
                             f"is {limit} (pymunk becomes unstable with very many static "
                             f"shapes)")
        bb = [min(bb[0], x0), min(bb[1], y0), max(bb[2], x1), max(bb[3], y1)]
        for s in made:
            owner[s] = k
        statics.extend(made)
    space.add(*statics)
    n_obs = len(obstacles)
    movers = []
    for j, (t, (pieces, _)) in enumerate(zip(tracks, checked, strict=True)):
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        p0 = _poses(t, np.zeros(1))[0]
        body.position = (float(p0[0]), float(p0[1]))
        body.angle = float(p0[2])
        shapes = [pymunk.Poly(body, [tuple(q) for q in p.tolist()]) for p in pieces]
        for s in shapes:
            s.filter = pymunk.ShapeFilter(group=j + 1)
            s.friction = s.elasticity = 1.0
            s.collision_type = _MOVER
            owner[s] = n_obs + j
        space.add(body, *shapes)
        movers.append(body)
    scene = Scene(space=space, movers=tuple(movers), props=(), owner=owner,
                  n_obstacles=n_obs, static_pieces=len(statics),
                  static_bb=tuple(bb) if statics else None)
    return _add_props(scene, tracks, props) if props else scene


def _add_props(scene: Scene, tracks, props) -> Scene:
    """The scene with props added and static shapes made physical.

    Static shapes get friction and elasticity 1 only here (pymunk multiplies the
    two values of a pair, so a prop's own values hold against them); detection
    does not need them, and 10,000 obstacles cost a few ms each attribute.
    """
    n_obs = scene.n_obstacles
    owner = scene.owner
    for s in scene.space.static_body.shapes:
        s.friction = s.elasticity = 1.0
        s.collision_type = _STATIC
    bodies = []
    for k, pr in enumerate(props):
        # a different turn per prop, so that two aligned crates are not collinear
        body, shapes, _ = _prop_body(pr, NUDGE * (2.0 + (0.618034 * k) % 1.0))
        for s in shapes:
            s.friction = float(pr.friction)
            s.elasticity = float(pr.elasticity)
            s.collision_type = _PROP
            owner[s] = n_obs + len(tracks) + k
        scene.space.add(body, *shapes)
        bodies.append(body)
    return replace(scene, props=tuple(bodies))


# --------------------------------------------------------------------------- queries


class _Querier:
    """Grown copies of every mover's pieces, kept outside the space, and their queries.

    A query copy shares its mover's filter group, so it never reports its own
    mover. Hits come back as ``{other id: (d, px, py, nx, ny)}`` with ``d`` the
    exact signed distance of the nearest pair of pieces (when ``d <= R``).
    """

    def __init__(self, tracks, checked, scene: Scene):
        self.tracks = tracks
        self.space = scene.space
        self.bodies = scene.movers
        self.owner = scene.owner
        self.n_obs = scene.n_obstacles
        self.qshapes = []
        self.qbodies = []
        for j, (pieces, _) in enumerate(checked):
            qb = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            qs = [pymunk.Poly(qb, _turned(p, NUDGE), radius=0.0) for p in pieces]
            for s in qs:
                s.filter = pymunk.ShapeFilter(group=j + 1)
            self.qbodies.append(qb)
            self.qshapes.append(qs)
        self.radius = [0.0] * len(tracks)
        self.queries = [0] * len(tracks)
        self.r_max = [r for _, r in checked]

    def place(self, j: int, x: float, y: float, th: float) -> None:
        """Move mover j's real body in the space (for the other movers' queries)."""
        body = self.bodies[j]
        body.position = (x, y)
        body.angle = th
        self.space.reindex_shapes_for_body(body)

    def query(self, i: int, x: float, y: float, th: float, R: float) -> dict | None:
        """Hits of mover i's pieces grown by R at pose (x, y, th), or None."""
        found, degenerate = self._query(i, x, y, th, R)
        # Chipmunk's EPA gives a zero normal (and distance 0) when two convex
        # pieces overlap symmetrically, e.g. centred on each other. Nudging the
        # pose by a hair (fixed direction: deterministic) breaks the symmetry and
        # changes every distance by at most the nudge.
        for eps in (1e-9, 1e-7, 1e-5):
            if not degenerate:
                break
            e = eps * self.r_max[i]
            found, degenerate = self._query(i, x + 0.5403 * e, y + 0.8415 * e,
                                            th + 0.3 * eps, R)
        if degenerate:  # pragma: no cover - never seen: count it as a touch
            for x_id in degenerate:
                d, px, py, _, _ = found[x_id]
                found[x_id] = (min(d, 0.0), px, py, 0.0, 0.0)
        return found

    def _query(self, i, x, y, th, R):
        qb = self.qbodies[i]
        qb.position = (x, y)
        qb.angle = th
        shapes = self.qshapes[i]
        if self.radius[i] != R:
            for q in shapes:
                q.unsafe_set_radius(R)
            self.radius[i] = R
        self.queries[i] += len(shapes)
        found: dict = {}
        degenerate: set = set()
        for q in shapes:
            hits = self.space.shape_query(q)
            if hits:
                self.absorb(hits, R, found, degenerate)
        return found or None, degenerate or None

    def absorb(self, hits, R: float, found: dict, degenerate: set) -> None:
        """Fold shape_query hits into ``found``: the nearest pair per other."""
        owner = self.owner
        for h in hits:
            x_id = owner.get(h.shape)
            if x_id is None:
                continue
            cps = h.contact_point_set
            n = cps.normal
            if n.x * n.x + n.y * n.y < 0.25:
                degenerate.add(x_id)
            for cp in cps.points:
                pa, pb = cp.point_a, cp.point_b
                # Measured from the points: pymunk 7.3 reports ContactPoint.distance
                # with the wrong sign when chipmunk swapped the pair (circle and
                # segment obstacles). point_a is on the grown surface.
                d = (pb.x - pa.x) * n.x + (pb.y - pa.y) * n.y + R
                old = found.get(x_id)
                if old is None or d < old[0]:
                    px = 0.5 * (pa.x - R * n.x + pb.x)
                    py = 0.5 * (pa.y - R * n.y + pb.y)
                    found[x_id] = (d, px, py, n.x, n.y)

    def evaluate(self, i: int, s: np.ndarray, R: np.ndarray) -> list:
        """Query mover i at each s (all other movers placed at the same s)."""
        s = np.asarray(s, dtype=np.float64)
        pi = _poses(self.tracks[i], s).tolist()
        others = []
        if len(self.tracks) > 1:
            others = [(j, _poses(t, s).tolist()) for j, t in enumerate(self.tracks) if j != i]
        out = []
        for k, (x, y, th) in enumerate(pi):
            for j, pj in others:
                self.place(j, *pj[k])
            out.append(self.query(i, x, y, th, float(R[k])))
        return out


# --------------------------------------------------------------------------- refinement


class _Engine:
    """Detection for one mover: adaptive points in s, their radii and their hits.

    Points are stored in insertion order; ``D[:, k]`` holds, for every mover,
    the motion bound of the step from point k to its right neighbour.
    """

    def __init__(self, det: _Detector, i: int):
        self.det = det
        self.i = i
        self.n_ids = det.n_obs + det.n_mov
        cap = 1024
        self.n = 0
        self.s = np.empty(cap)
        self.R = np.empty(cap)
        self.vmin = np.empty(cap)
        self.D = np.zeros((det.n_mov, cap))
        self.hits: list = []
        # flat hit table: point, other id, distance, alive
        self.tp: list = []
        self.tx: list = []
        self.td: list = []
        self.lo = np.empty(cap, dtype=np.intp)
        self.hi = np.empty(cap, dtype=np.intp)
        self.dead: list = []
        self.best = (math.inf, None, None)  # (d, s, other id)
        self.extra: list = []  # (s, nearest distance) of evaluations not stored
        self.found: list = []  # contact runs, from contacts()
        self.evaluations = 0
        tol_i = det.tol[i]
        self.tol = tol_i
        self.later = list(range(i + 1, det.n_mov))
        self.others = [j for j in range(det.n_mov) if j != i]
        self.tol_contact = min([tol_i] + [det.tol[j] for j in self.later])
        self.has_targets = det.n_obs > 0 or bool(self.later)
        self.has_others = det.n_obs > 0 or bool(self.others)

    # -- storage
    def _grow(self, need: int) -> None:
        cap = len(self.s)
        if need <= cap:
            return
        new = max(need, 2 * cap)
        for name in ("s", "R", "vmin"):
            a = np.empty(new)
            a[:cap] = getattr(self, name)
            setattr(self, name, a)
        for name in ("lo", "hi"):
            a = np.empty(new, dtype=np.intp)
            a[:cap] = getattr(self, name)
            setattr(self, name, a)
        D = np.zeros((self.D.shape[0], new))
        D[:, :cap] = self.D
        self.D = D

    def _store(self, k: int, R: float, found: dict | None, s: float) -> None:
        """Record the evaluation of point k (new or re-queried)."""
        if k < len(self.hits):
            self.dead.extend(range(self.lo[k], self.hi[k]))
            self.hits[k] = found
        else:
            self.hits.append(found)
        self.R[k] = R
        self.lo[k] = len(self.tp)
        vmin = math.inf
        if found:
            for x_id, rec in found.items():
                self.tp.append(k)
                self.tx.append(x_id)
                self.td.append(rec[0])
                if rec[0] < vmin:
                    vmin = rec[0]
                    if vmin < self.best[0]:
                        self.best = (vmin, s, x_id)
        self.hi[k] = len(self.tp)
        self.vmin[k] = vmin

    def _note(self, found: dict | None, s: float, keep: bool = True) -> None:
        """Keep the best clearance from an evaluation that is not stored.

        With ``keep`` its exact nearest distance also seeds the clearance search.
        """
        if found:
            v = math.inf
            for x_id, rec in found.items():
                v = min(v, rec[0])
                if rec[0] < self.best[0]:
                    self.best = (rec[0], s, x_id)
            if keep:
                self.extra.append((s, v))

    def _eval(self, s, R) -> list:
        self.evaluations += len(s)
        if self.evaluations > MAX_EVALUATIONS:
            raise RuntimeError(f"mover {self.det.tracks[self.i].name!r}: collision refinement "
                               f"did not converge after {MAX_EVALUATIONS} evaluations")
        return self.det.querier.evaluate(self.i, np.asarray(s), np.asarray(R))

    def load_grid(self, s: np.ndarray, D: np.ndarray, R: np.ndarray, found: list) -> None:
        """Take the first grid: parameters, step bounds, radii and hits (None: no hit)."""
        n = len(s)
        self._grow(n)
        self.s[:n] = s
        self.D[:, : n - 1] = D
        self.R[:n] = R
        self.vmin[:n] = math.inf
        self.lo[:n] = 0
        self.hi[:n] = 0
        self.hits = [None] * n
        self.n = n
        for k in [k for k, f in enumerate(found) if f is not None]:
            self._store(k, float(R[k]), found[k], float(s[k]))

    # -- per-iteration state
    def _state(self):
        """Sorted order, step bounds and, per point, a lower bound for unseen others."""
        n = self.n
        s = self.s[:n]
        order = np.argsort(s, kind="stable")
        rank = np.empty(n, dtype=np.intp)
        rank[order] = np.arange(n)
        L = order[:-1]
        D = self.D[:, L]
        di = D[self.i]
        dc = di + (D[self.others].max(axis=0) if self.others else 0.0)
        du = di + (D[self.later].max(axis=0) if self.later else 0.0)
        R = self.R[:n]
        vmin = self.vmin[:n]
        exact = np.isfinite(vmin)  # hit: the nearest distance is known exactly
        vs = np.minimum(vmin, R)[order]
        ex_s = exact[order]
        # Lipschitz in path length P: d(t) >= v(u) − |P(t) − P(u)| for every u,
        # which lifts the bound of a point that hit nothing above its radius.
        P = np.concatenate([[0.0], np.cumsum(dc)])
        fwd = np.maximum.accumulate(vs + P) - P
        bwd = np.maximum.accumulate((vs - P)[::-1])[::-1] + P
        lbs = np.maximum(vs, np.maximum(fwd, bwd))
        # For an other that a point did not hit: its radius where it hit something
        # (the nearest distance may be a contact with someone else), else the
        # lifted bound.
        us = np.where(ex_s, R[order], lbs)
        return order, rank, D, di, du, us

    def _table(self):
        tp = np.asarray(self.tp, dtype=np.intp)
        tx = np.asarray(self.tx, dtype=np.intp)
        td = np.asarray(self.td, dtype=np.float64)
        alive = np.ones(len(tp), dtype=bool)
        if self.dead:
            alive[np.asarray(self.dead, dtype=np.intp)] = False
        return tp[alive], tx[alive], td[alive]

    def refine(self) -> None:
        """Bisect steps until no contact deeper than the tolerance can hide in one."""
        if not self.has_targets:
            return
        while True:
            n = self.n
            order, rank, D, di, du, us = self._state()
            width = np.diff(self.s[:n][order])
            # anything not hit at either end: the worst pair moves by du
            bis = (us[:-1] + us[1:] - du <= 0.0) & (du > self.tol_contact)
            bis |= self._pair_tests(order, rank, D, di, us)
            bis &= width > MIN_STEP
            if not bis.any():
                return
            self._bisect(order, np.flatnonzero(bis))

    def _pair_tests(self, order, rank, D, di, us) -> np.ndarray:
        """Steps that a seen obstacle or later mover may hide a contact (or a gap) in."""
        n = self.n
        out = np.zeros(n - 1, dtype=bool)
        tp, tx, td = self._table()
        det = self.det
        elig = (tx < det.n_obs) | (tx - det.n_obs > self.i)
        tp, tx, td = tp[elig], tx[elig], td[elig]
        if tp.size == 0:
            return out
        K = self.n_ids
        key = tp * K + tx
        srt = np.argsort(key, kind="stable")
        keys, vals = key[srt], td[srt]
        r = rank[tp]
        T = np.concatenate([r[r < n - 1], r[r > 0] - 1])
        X = np.concatenate([tx[r < n - 1], tx[r > 0]])
        pair = np.unique(T * K + X)
        T, X = pair // K, pair % K
        lb_pt = np.empty(n)
        lb_pt[order] = us

        def lookup(p):
            q = p * K + X
            pos = np.clip(np.searchsorted(keys, q), 0, len(keys) - 1)
            hit = keys[pos] == q
            return np.where(hit, vals[pos], lb_pt[p])

        a, b = order[T], order[T + 1]
        va, vb = lookup(a), lookup(b)
        mover = det.n_obs <= X
        jj = np.where(mover, X - det.n_obs, 0)
        dX = di[T] + np.where(mover, D[jj, T], 0.0)
        tolX = np.where(mover, np.minimum(self.tol, det.tol_arr[jj]), self.tol)
        both = (va <= 0.0) & (vb <= 0.0)
        need = (0.5 * (va + vb - dX) < 0.0) & ~both & (dX > tolX)
        # two sampled contacts: refine while a clear gap deeper than tol could hide between
        need |= both & (0.5 * (va + vb + dX) > tolX) & (dX > tolX)
        out[T[need]] = True
        return out

    def _bisect(self, order, T) -> None:
        """Split the sorted steps T at their middles and query the new points."""
        det = self.det
        n = self.n
        a, b = order[T], order[T + 1]
        sa, sb = self.s[a], self.s[b]
        sm = 0.5 * (sa + sb)
        m = len(T)
        Dn = np.stack([path_bound(t, np.concatenate([sa, sm]), np.concatenate([sm, sb]),
                                  det.r_max[j]) for j, t in enumerate(det.tracks)])
        D_left, D_right = Dn[:, :m], Dn[:, m:]
        dcl = D_left[self.i] + (D_left[self.others].max(axis=0) if self.others else 0.0)
        dcr = D_right[self.i] + (D_right[self.others].max(axis=0) if self.others else 0.0)
        # R >= δ/2 on both new steps; the old ends keep their (larger) radii
        Rm = np.maximum(0.5 * np.maximum(dcl, dcr) * (1.0 + 1e-6), 1e-12)
        found = self._eval(sm, Rm)
        self._grow(n + m)
        new = np.arange(n, n + m)
        self.s[new] = sm
        self.D[:, a] = D_left
        self.D[:, new] = D_right
        for idx, k in enumerate(new.tolist()):
            self._store(k, float(Rm[idx]), found[idx], float(sm[idx]))
        self.n = n + m

    # -- clearance
    def _class_bounds(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Bound on the change of the distance to anything else over each step."""
        det = self.det
        d = path_bound(det.tracks[self.i], lo, hi, det.r_max[self.i])
        if self.others:
            d = d + np.max([path_bound(det.tracks[j], lo, hi, det.r_max[j])
                            for j in self.others], axis=0)
        return d

    def _value(self, found, R: float) -> tuple[float, bool]:
        if found:
            return min(rec[0] for rec in found.values()), True
        return R, False

    def clearance(self) -> None:
        """Branch and bound on the smallest distance to anything else, to the tolerance.

        Its own points: a sparse grid, the exact distances already known from
        detection, and bisections of every step whose lower bound
        ``(v(a) + v(b) − δ)/2`` is below the best value − tol. A point where only
        a bound ``v >= R`` is known is re-queried with a larger radius instead.
        The best value is kept in ``self.best`` (every evaluation updates it).
        """
        if not self.has_others:
            return
        det = self.det
        rm = det.r_max[self.i]
        tol = self.tol
        n = self.n
        known = np.isfinite(self.vmin[:n])
        seed_s = self.s[:n][known]
        seed_v = np.minimum(self.vmin[:n], self.R[:n])[known]
        if self.extra:  # the contact search's exact distances (deepest points)
            es, ev = np.array(self.extra, dtype=np.float64).T
            seed_s = np.concatenate([seed_s, es])
            seed_v = np.concatenate([seed_v, ev])
            seed_s, first = np.unique(seed_s, return_index=True)
            seed_v = seed_v[first]
        U = float(seed_v.min()) if seed_v.size else math.inf
        if not math.isfinite(U):
            # Nothing seen yet: grow one query until it finds something.
            R = 0.25 * rm
            while det.r_cap >= R:
                found = self._eval([0.5], [R])[0]
                self._note(found, 0.5)
                if found:
                    U = self._value(found, R)[0]
                    seed_s = np.append(seed_s, 0.5)
                    seed_v = np.append(seed_v, U)
                    break
                R *= 2.0
            else:
                self.has_others = False  # pragma: no cover - nothing anywhere
                return
        scale = min(max(U, 0.25 * rm), 2.0 * rm)
        grid = np.setdiff1d(np.linspace(0.0, 1.0, 17), seed_s)
        R0 = max(U, 0.0) + scale
        vals = []
        for sv, f in zip(grid.tolist(), self._eval(grid, [R0] * len(grid)), strict=True):
            self._note(f, sv)
            vals.append(self._value(f, R0))
        s = np.concatenate([seed_s, grid])
        v = np.concatenate([seed_v, np.array([x for x, _ in vals], dtype=np.float64)])
        ex = np.concatenate([np.ones(seed_s.size, dtype=bool),
                             np.array([e for _, e in vals], dtype=bool)])
        o = np.argsort(s, kind="stable")
        s, v, ex = s[o], v[o], ex[o]
        dc = self._class_bounds(s[:-1], s[1:])
        while True:
            U = float(v[ex].min())
            scale = min(max(U, 0.25 * rm), 2.0 * rm)
            lb = 0.5 * (v[:-1] + v[1:] - dc)
            fail = (lb < U - tol) & (np.diff(s) > MIN_STEP)
            if not fail.any():
                return
            weak = U - tol + 0.5 * dc
            ra = fail & ~ex[:-1] & (v[:-1] < weak)
            rb = fail & ~ex[1:] & (v[1:] < weak)
            adj = np.zeros(len(s))
            adj[:-1] = dc
            adj[1:] = np.maximum(adj[1:], dc)
            req = np.zeros(len(s), dtype=bool)
            req[:-1] |= ra
            req[1:] |= rb
            bis = np.flatnonzero(fail & ~ra & ~rb)
            # Split a failing step in m: as many as a flat minimum near U needs
            # (sub-steps of 2·(min(v) − U + tol)), 2 to 16 of them. Bisection alone
            # would pay for every inner node of the tree on a flat stretch.
            near = np.maximum(np.minimum(v[bis], v[bis + 1]) - U, 0.0) + tol
            m = np.clip(np.ceil(dc[bis] / (2.0 * near)), 2, 16).astype(np.intp)
            # radii beyond U + δ: a miss then proves the step on its own
            rq = np.flatnonzero(req)
            Rq = np.maximum(max(U, 0.0) + np.maximum(scale, 2.0 * adj[rq]), 2.0 * v[rq])
            counts = np.ones(len(s) - 1, dtype=np.intp)
            counts[bis] = m
            s_new, inner, split = _subdivide(s, counts)
            owner = np.repeat(np.arange(len(s) - 1), counts)[inner]
            Rm = max(U, 0.0) + np.maximum(scale, dc[owner] / counts[owner])
            found = self._eval(np.concatenate([s[rq], s_new[inner]]),
                               np.concatenate([Rq, Rm]))
            for k, (idx, Rk) in enumerate(zip(rq.tolist(), Rq.tolist(), strict=True)):
                self._note(found[k], float(s[idx]), keep=False)
                v[idx], ex[idx] = self._value(found[k], Rk)
            if not inner.size:
                continue
            v_new = np.append(np.repeat(v[:-1], counts), v[-1])
            ex_new = np.append(np.repeat(ex[:-1], counts), ex[-1])
            for q, (k, Rk) in enumerate(zip(inner.tolist(), Rm.tolist(), strict=True)):
                f = found[rq.size + q]
                self._note(f, float(s_new[k]), keep=False)
                v_new[k], ex_new[k] = self._value(f, Rk)
            dc_new = np.repeat(dc, counts)
            lo = np.flatnonzero(split)
            dc_new[lo] = self._class_bounds(s_new[lo], s_new[lo + 1])
            s, v, ex, dc = s_new, v_new, ex_new, dc_new

    # -- contact intervals
    def contacts(self) -> list:
        """Runs of sampled contact per other: located, deepest point found."""
        det = self.det
        n = self.n
        order = np.argsort(self.s[:n], kind="stable")
        rank = np.empty(n, dtype=np.intp)
        rank[order] = np.arange(n)
        tp, tx, td = self._table()
        sel = ((tx < det.n_obs) | (tx - det.n_obs > self.i)) & (td <= 0.0)
        tp, tx, td = tp[sel], tx[sel], td[sel]
        if tp.size == 0:
            return []
        r = rank[tp]
        srt = np.lexsort((r, tx))
        r, tx, td = r[srt], tx[srt], td[srt]
        brk = np.flatnonzero((np.diff(tx) != 0) | (np.diff(r) != 1)) + 1
        starts = np.concatenate([[0], brk])
        ends = np.concatenate([brk, [len(r)]]) - 1
        s_sorted = self.s[:n][order]
        D_sorted = self.D[:, order[:-1]]
        out = []
        for a0, b0 in zip(starts.tolist(), ends.tolist(), strict=True):
            x_id = int(tx[a0])
            r0, r1 = int(r[a0]), int(r[b0])
            tol = self.tol if x_id < det.n_obs else min(self.tol, det.tol[x_id - det.n_obs])
            s_lo = (float(s_sorted[r0]) if r0 == 0 else
                    self._boundary(x_id, float(s_sorted[r0 - 1]), float(s_sorted[r0]), tol))
            s_hi = (float(s_sorted[r1]) if r1 == n - 1 else
                    self._boundary(x_id, float(s_sorted[r1 + 1]), float(s_sorted[r1]), tol))
            pts = [(float(s_sorted[t]), float(td[a0 + t - r0])) for t in range(r0, r1 + 1)]
            steps = [self._pair_delta(D_sorted[:, t], x_id) for t in range(r0, r1)]
            d, sd, rec = self._deepest(x_id, pts, steps, s_lo, s_hi, tol)
            out.append((x_id, s_lo, s_hi, d, sd, rec))
        return out

    def _pair_delta(self, Dcol, x_id: int) -> float:
        d = float(Dcol[self.i])
        if x_id >= self.det.n_obs:
            d += float(Dcol[x_id - self.det.n_obs])
        return d

    def _d_at(self, x_id: int, s: float, R: float):
        """(d or None, record) for one other at s; None means farther than R."""
        found = self._eval([s], [R])[0]
        self._note(found, s)
        rec = found.get(x_id) if found else None
        return (None, None) if rec is None else (rec[0], rec)

    def _boundary(self, x_id: int, s_clear: float, s_in: float, tol: float) -> float:
        """Bisect between a clear and a contact parameter; return the contact side."""
        while abs(s_in - s_clear) > S_TOL:
            sm = 0.5 * (s_clear + s_in)
            d, _ = self._d_at(x_id, sm, tol)
            if d is not None and d <= 0.0:
                s_in = sm
            else:
                s_clear = sm
        return s_in

    def _deepest(self, x_id, pts, steps, s_lo, s_hi, tol):
        """Branch and bound on the sampled run, then golden-section around the best.

        ``pts`` are ``(s, d)`` of the run's points, ``steps`` the pair's motion
        bounds between them. Returns ``(d, s, record)`` of the deepest evaluation.
        """
        det = self.det
        j = x_id - det.n_obs if x_id >= det.n_obs else None
        R = max(tol, 1e-12)
        best = [math.inf, None, None]

        def f(sv: float) -> float:
            d, rec = self._d_at(x_id, sv, R)
            if d is None:
                return R  # farther than R: only a lower bound, never the deepest
            if d < best[0]:
                best[:] = [d, sv, rec]
            return d

        ss = np.array([p[0] for p in pts], dtype=np.float64)
        dd = np.array([p[1] for p in pts], dtype=np.float64)
        dl = np.array(steps, dtype=np.float64)
        # The run's points are contacts; refine where a deeper one could hide.
        while len(ss) > 1:
            top = float(dd.min())
            fail = (0.5 * (dd[:-1] + dd[1:] - dl) < top - tol) & (np.diff(ss) > MIN_STEP)
            if not fail.any():
                break
            counts = np.ones(len(dl), dtype=np.intp)
            near = np.maximum(np.minimum(dd[:-1], dd[1:])[fail] - top, 0.0) + tol
            counts[fail] = np.clip(np.ceil(dl[fail] / (2.0 * near)), 2, 16)
            s_new, inner, split = _subdivide(ss, counts)
            d_new = np.append(np.repeat(dd[:-1], counts), dd[-1])
            found = self._eval(s_new[inner], [R] * inner.size)
            for k, fk in zip(inner.tolist(), found, strict=True):
                sv = float(s_new[k])
                self._note(fk, sv)
                rec = fk.get(x_id) if fk else None
                # farther than R: only a lower bound, never the deepest
                d_new[k] = R if rec is None else rec[0]
                if rec is not None and rec[0] < best[0]:
                    best[:] = [rec[0], sv, rec]
            dl_new = np.repeat(dl, counts)
            lo = np.flatnonzero(split)
            bnd = path_bound(det.tracks[self.i], s_new[lo], s_new[lo + 1], det.r_max[self.i])
            if j is not None:
                bnd = bnd + path_bound(det.tracks[j], s_new[lo], s_new[lo + 1], det.r_max[j])
            dl_new[lo] = bnd
            ss, dd, dl = s_new, d_new, dl_new
        k = int(np.argmin(dd))
        f(ss[k])  # its record (point, normal)
        a = max(ss[k - 1] if k > 0 else ss[k], s_lo)
        b = min(ss[k + 1] if k + 1 < len(ss) else ss[k], s_hi)
        if b - a > GOLDEN_TOL:
            phi = (math.sqrt(5.0) - 1.0) / 2.0
            c, e = b - phi * (b - a), a + phi * (b - a)
            fc, fe = f(c), f(e)
            while b - a > GOLDEN_TOL:
                if fc <= fe:
                    b, e, fe = e, c, fc
                    c = b - phi * (b - a)
                    fc = f(c)
                else:
                    a, c, fc = c, e, fe
                    e = a + phi * (b - a)
                    fe = f(e)
        if best[1] is None:  # pragma: no cover - the run's own points are contacts
            best[:] = [dd[k], ss[k], None]
        return best[0], best[1], best[2]


class _Detector:
    def __init__(self, tracks, checked, scene: Scene, names: Sequence[str]):
        self.tracks = list(tracks)
        self.n_mov = len(tracks)
        self.n_obs = scene.n_obstacles
        self.r_max = [r for _, r in checked]
        self.tol = [float(t.tolerance) for t in tracks]
        self.tol_arr = np.asarray(self.tol)
        self.names = list(names) + [t.name for t in tracks]
        self.querier = _Querier(self.tracks, checked, scene)
        self.space = scene.space
        self.static_bb = scene.static_bb

    def _scene_extent(self, poses: list, static_bb) -> float:
        """A radius beyond which nothing else can be: twice the scene's diagonal."""
        lo = np.full(2, math.inf)
        hi = np.full(2, -math.inf)
        if static_bb is not None:
            lo = np.minimum(lo, static_bb[:2])
            hi = np.maximum(hi, static_bb[2:])
        for p, r in zip(poses, self.r_max, strict=True):
            lo = np.minimum(lo, p[:, :2].min(axis=0) - r)
            hi = np.maximum(hi, p[:, :2].max(axis=0) + r)
        return 2.0 * float(np.hypot(*(hi - lo))) + 4.0 * max(self.r_max)

    def _sweep(self, poses: list, radii: list) -> list:
        """The first grid of a lone mover: one bare query per pose and piece.

        This is the hot loop (the throughput target is half of a plain
        ``shape_query`` loop), so it inlines :meth:`_Querier.query`.
        """
        q = self.querier
        qb, shapes = q.qbodies[0], q.qshapes[0]
        shape_query = self.space.shape_query
        out = [None] * len(poses)
        cur = q.radius[0]
        for k, (x, y, th) in enumerate(poses):
            rad = radii[k]
            if cur != rad:
                for sh in shapes:
                    sh.unsafe_set_radius(rad)
                cur = rad
            qb.position = (x, y)
            qb.angle = th
            found = None
            for sh in shapes:
                hits = shape_query(sh)
                if hits:
                    if found is None:
                        found, degenerate = {}, set()
                    q.absorb(hits, rad, found, degenerate)
            if found:
                if degenerate:  # rare: redo it with the nudges of query()
                    q.radius[0] = cur
                    found = q.query(0, x, y, th, rad)
                    cur = q.radius[0]
                out[k] = found
        q.radius[0] = cur
        q.queries[0] += len(poses) * len(shapes)
        return out

    def run(self) -> list:
        q = self.querier
        # The first grid: every mover's own samples, on the common s.
        s = np.unique(np.concatenate([np.linspace(0.0, 1.0, int(t.samples)) for t in self.tracks]))
        poses = [_poses(t, s) for t in self.tracks]
        D = np.stack([path_bound(t, s[:-1], s[1:], r)
                      for t, r in zip(self.tracks, self.r_max, strict=True)])
        self.r_cap = self._scene_extent(poses, self.static_bb)
        engines = [_Engine(self, i) for i in range(self.n_mov)]
        active = [e.has_others for e in engines]
        radii = []
        for i in range(self.n_mov):
            others = [j for j in range(self.n_mov) if j != i]
            dc = D[i] + (D[others].max(axis=0) if others else 0.0)
            adj = np.maximum(np.concatenate([dc, [0.0]]), np.concatenate([[0.0], dc]))
            # R >= δ/2 on both neighbouring steps, rounded up to a power of 2^(1/8):
            # a larger radius is as safe, and a steady motion then keeps one radius
            # instead of paying for a radius change at every sample.
            r = np.maximum(0.5 * adj * (1.0 + 1e-6), 1e-12)
            radii.append(np.exp2(np.ceil(np.log2(r) * 8.0) / 8.0).tolist())
        found = [[None] * len(s) for _ in range(self.n_mov)]
        plist = [p.tolist() for p in poses]
        act = [i for i in range(self.n_mov) if active[i]]
        if self.n_mov == 1:
            if act:
                found[0] = self._sweep(plist[0], radii[0])
        else:
            for k in range(len(s)):
                for j in range(self.n_mov):
                    q.place(j, *plist[j][k])
                for i in act:
                    x, y, th = plist[i][k]
                    found[i][k] = q.query(i, x, y, th, radii[i][k])
        for i in act:
            engines[i].load_grid(s, D, np.asarray(radii[i]), found[i])
            engines[i].refine()
            if engines[i].has_targets:
                engines[i].found = engines[i].contacts()
            engines[i].clearance()
        return engines


def detect_contacts(tracks: Sequence[Track], obstacles: Sequence[model.Obstacle] = (),
                    *, scene: Scene | None = None) -> tuple[MoverCollision, ...]:
    """Every contact of every mover with the obstacles and with the other movers.

    Parameters
    ----------
    tracks : sequence of Track
    obstacles : sequence of model.Obstacle
    scene : Scene, optional
        A space built by :func:`build_space` from the same tracks and obstacles
        and **no props**; built here when omitted.

    Returns
    -------
    tuple of MoverCollision
        One per track, in order. Contacts between two movers are found once and
        reported to both (kind ``"mover"``, normal flipped for the second).
    """
    tracks = list(tracks)
    check_limits(tracks, obstacles)
    return _detect(tracks, [_check_track(t) for t in tracks], obstacles, scene)


def _detect(tracks, checked, obstacles, scene) -> tuple[MoverCollision, ...]:
    if not tracks:
        return ()
    if scene is None:
        scene = _build(tracks, checked, obstacles, (), (0.0, 0.0))
    names = [o.name for o in obstacles]
    det = _Detector(tracks, checked, scene, names)
    engines = det.run()
    n_obs = det.n_obs
    per: list[list[Contact]] = [[] for _ in tracks]
    for i, eng in enumerate(engines):
        if not eng.has_targets or eng.n == 0:
            continue
        for x_id, s0, s1, d, sd, rec in eng.found:
            _, px, py, nx, ny = rec
            depth = max(0.0, -float(d))
            if x_id < n_obs:
                per[i].append(Contact(det.names[x_id], "obstacle", float(s0), float(s1),
                                      depth, float(sd), (float(px), float(py)),
                                      (float(nx), float(ny))))
            else:
                j = x_id - n_obs
                per[i].append(Contact(tracks[j].name, "mover", float(s0), float(s1), depth,
                                      float(sd), (float(px), float(py)),
                                      (float(nx), float(ny))))
                per[j].append(Contact(tracks[i].name, "mover", float(s0), float(s1), depth,
                                      float(sd), (float(px), float(py)),
                                      (-float(nx) + 0.0, -float(ny) + 0.0)))
    out = []
    for i, (t, eng) in enumerate(zip(tracks, engines, strict=True)):
        cs = tuple(sorted(per[i], key=lambda c: (c.s_start, c.s_end, c.kind, c.with_)))
        if eng.has_others and math.isfinite(eng.best[0]):
            d, sb, x_id = eng.best
            clear = Clearance(float(d), float(sb), det.names[x_id])
        else:
            clear = Clearance(None, None, None)
        out.append(MoverCollision(
            name=t.name,
            collided=bool(cs),
            first_contact_s=min(c.s_start for c in cs) if cs else None,
            contact_fraction=_union_length([(c.s_start, c.s_end) for c in cs]),
            max_depth=max((c.max_depth for c in cs), default=0.0),
            contacts=cs,
            clearance=clear,
            queries=int(det.querier.queries[i]),
        ))
    return tuple(out)


def _union_length(intervals) -> float:
    total, end = 0.0, -math.inf
    for a, b in sorted(intervals):
        if b <= end:
            continue
        total += b - max(a, end)
        end = b
    return float(total)


# --------------------------------------------------------------------------- physics


def physics_steps(tracks: Sequence[Track], playback: model.Playback) -> int:
    """``playback.steps``, or ``max(max samples − 1, 200)``."""
    if playback.steps is not None:
        return int(playback.steps)
    return max(max((int(t.samples) for t in tracks), default=2) - 1, 200)


def simulate_props(tracks: Sequence[Track], obstacles: Sequence[model.Obstacle] = (),
                   props: Sequence[model.Prop] = (), playback: model.Playback | None = None,
                   *, observer: Callable[[int, float, Scene], None] | None = None
                   ) -> tuple[tuple[PropResult, ...], int]:
    """Step the physics and let the movers push the props.

    Each step ``s_k -> s_{k+1}`` (``dt = duration / steps``) is cut into
    sub-steps so that no mover point moves more than a tenth of the thinnest
    prop or mover piece per sub-step (at most 256): a fast mover cannot jump over
    a crate, and a crate it hits overlaps it by little. Before each sub-step a
    mover's velocity and angular velocity are the finite difference of its exact
    poses over it; after ``space.step`` its pose
    is reset to the exact pose, so nothing drifts. ``collision_slop`` is 1 % of
    the thinnest body (pymunk's default 0.1 ignores the scene's scale) and the
    solver runs 30 iterations.

    Parameters
    ----------
    observer : callable, optional
        ``observer(k, s_k, scene)`` before the first step (k = 0) and after each
        step k = 1 .. steps.

    Returns
    -------
    props : tuple of PropResult
    steps : int
    """
    tracks = list(tracks)
    playback = model.Playback() if playback is None else playback
    check_limits(tracks, obstacles, props, playback)
    return _simulate(tracks, [_check_track(t) for t in tracks], obstacles, props, playback,
                     observer)


def _simulate(tracks, checked, obstacles, props, playback, observer, scene=None):
    steps = physics_steps(tracks, playback)
    if steps > model.LIMITS["steps"]:
        raise ValueError(f"playback has {steps} steps; the limit is {model.LIMITS['steps']}")
    if not props:
        return (), steps
    if scene is None:
        scene = _build(tracks, checked, obstacles, props, playback.gravity)
    else:  # the detection scene: add the props, put the movers back at s = 0
        scene = _add_props(scene, tracks, props)
        scene.space.gravity = (float(playback.gravity[0]), float(playback.gravity[1]))
        for t, body in zip(tracks, scene.movers, strict=True):
            p0 = _poses(t, np.zeros(1))[0]
            body.position = (float(p0[0]), float(p0[1]))
            body.angle = float(p0[2])
            scene.space.reindex_shapes_for_body(body)
    space = scene.space
    n_obs, n_mov = scene.n_obstacles, len(tracks)
    widths = [_prop_body(p)[2] for p in props]
    widths += [_min_width(p) for pieces, _ in checked for p in pieces]
    h = min(widths)
    space.iterations = 30
    space.collision_slop = 0.01 * h

    touched = [False] * len(props)

    def begin(arbiter, _space, _data):
        for sh in arbiter.shapes:
            k = scene.owner.get(sh, -1) - n_obs - n_mov
            if k >= 0:
                touched[k] = True

    space.on_collision(_MOVER, _PROP, begin=begin)

    duration = float(playback.duration)
    dt = duration / steps
    sk = np.linspace(0.0, 1.0, steps + 1)
    n_sub = np.ones(steps, dtype=np.intp)
    for t, (_, r) in zip(tracks, checked, strict=True):
        p = _poses(t, sk)
        d = np.diff(p, axis=0)
        move = np.hypot(d[:, 0], d[:, 1]) + r * np.abs(d[:, 2])
        n_sub = np.maximum(n_sub, np.ceil(move / (SUBSTEP_FRACTION * h)).astype(np.intp))
    n_sub = np.minimum(n_sub, MAX_SUBSTEPS)
    first = np.concatenate([[0], np.cumsum(n_sub)[:-1]])
    total = int(n_sub.sum())
    within = np.arange(total) - np.repeat(first, n_sub)
    s_sub = np.append(np.repeat(sk[:-1], n_sub)
                      + np.repeat(np.diff(sk) / n_sub, n_sub) * within, 1.0)
    dt_sub = np.repeat(dt / n_sub, n_sub).tolist()
    ends = set((first + n_sub).tolist())  # sub-step indices that finish a step
    mp = [_poses(t, s_sub).tolist() for t in tracks]
    start = [(b.position.x, b.position.y, b.angle) for b in scene.props]
    bodies = scene.movers
    k_step = 0
    if observer is not None:
        observer(0, 0.0, scene)
    for u in range(total):
        h_dt = dt_sub[u]
        for j, body in enumerate(bodies):
            x0, y0, a0 = mp[j][u]
            x1, y1, a1 = mp[j][u + 1]
            body.velocity = ((x1 - x0) / h_dt, (y1 - y0) / h_dt)
            body.angular_velocity = (a1 - a0) / h_dt
        space.step(h_dt)
        for j, body in enumerate(bodies):
            x1, y1, a1 = mp[j][u + 1]
            body.position = (x1, y1)
            body.angle = a1
            space.reindex_shapes_for_body(body)
        if u + 1 in ends:
            k_step += 1
            if observer is not None:
                observer(k_step, float(sk[k_step]), scene)
    for body in bodies:
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
    results = []
    for pr, body, (x0, y0, a0), hit in zip(props, scene.props, start, touched, strict=True):
        x, y, a = body.position.x, body.position.y, body.angle
        results.append(PropResult(
            name=pr.name, touched=bool(hit), displacement=float(math.hypot(x - x0, y - y0)),
            rotation_deg=float(math.degrees(a - a0)), final_pose=(float(x), float(y), float(a)),
        ))
    return tuple(results), steps


#: Below this many obstacles, culling costs more than it saves.
CULL_MIN = 64


def _near_obstacles(tracks, checked, obstacles):
    """The obstacles that could touch a mover or hold its smallest clearance.

    Every body point stays within ``r_max + δ`` of the sampled centroids, with δ
    the motion bound of one grid step, so an obstacle whose box is farther than
    that from the sampled box cannot be touched. The clearance is at most the
    distance ``U`` from a body vertex at some s to a point of any obstacle, so
    an obstacle farther than ``U`` from the motion's box cannot hold the minimum
    either. Dropping the rest leaves contacts and clearance unchanged, and spares
    pymunk thousands of far shapes.
    """
    boxes = np.array([shape_bounds(ob.shape) for ob in obstacles], dtype=np.float64)
    keep = np.zeros(len(obstacles), dtype=bool)
    for t, (pieces, r) in zip(tracks, checked, strict=True):
        s = np.linspace(0.0, 1.0, 257)
        p = _poses(t, s)
        reach = r + float(path_bound(t, s[:-1], s[1:], r).max())
        lo = p[:, :2].min(axis=0) - reach
        hi = p[:, :2].max(axis=0) + reach
        # U from the first piece's vertices at every 32nd sample: any body point to any
        # obstacle point bounds the clearance from above
        q = p[::32]
        c, sn = np.cos(q[:, 2])[:, None], np.sin(q[:, 2])[:, None]
        v = pieces[0]
        qx = (q[:, 0:1] + c * v[:, 0] - sn * v[:, 1]).ravel()
        qy = (q[:, 1:2] + sn * v[:, 0] + c * v[:, 1]).ravel()
        upper = float(np.hypot(boxes[:, 4, None] - qx, boxes[:, 5, None] - qy).min())
        gap_x = np.maximum(0.0, np.maximum(boxes[:, 0] - hi[0], lo[0] - boxes[:, 2]))
        gap_y = np.maximum(0.0, np.maximum(boxes[:, 1] - hi[1], lo[1] - boxes[:, 3]))
        # a small slack on U: the bounds must not drop the obstacle that attains it
        keep |= np.hypot(gap_x, gap_y) <= upper * (1.0 + 1e-9) + 1e-12
    return [ob for ob, k in zip(obstacles, keep, strict=True) if k]


def play(tracks: Sequence[Track], obstacles: Sequence[model.Obstacle] = (),
         props: Sequence[model.Prop] = (), playback: model.Playback | None = None,
         *, observer: Callable[[int, float, Scene], None] | None = None) -> PlaybackResult:
    """Detect every mover's contacts, then push the props in a physics pass.

    Parameters
    ----------
    tracks : sequence of Track
    obstacles : sequence of model.Obstacle
    props : sequence of model.Prop
    playback : model.Playback
        ``duration``, ``steps`` and ``gravity`` are used here; its relative
        ``tolerance`` is already in each Track's absolute tolerance.
    observer : callable, optional
        ``observer(k, s_k, scene)`` at k = 0 and after each physics step (only run
        with props).

    Returns
    -------
    PlaybackResult

    Raises
    ------
    ValueError
        Beyond :data:`shapemotion.model.LIMITS` (counted before any space is
        built), or for invalid tracks, shapes or settings.
    """
    tracks = list(tracks)
    playback = model.Playback() if playback is None else playback
    check_limits(tracks, obstacles, props, playback)
    checked = [_check_track(t) for t in tracks]
    if not props and len(obstacles) >= CULL_MIN and tracks:
        # props can be pushed anywhere, so only a scene without them is culled
        obstacles = _near_obstacles(tracks, checked, list(obstacles))
    # one space for both passes: building 10,000 static shapes costs more than
    # detecting among them
    scene = _build(tracks, checked, obstacles, (), (0.0, 0.0))
    movers = _detect(tracks, checked, obstacles, scene)
    prop_results, steps = _simulate(tracks, checked, obstacles, props, playback, observer,
                                    scene)
    return PlaybackResult(movers=movers, props=prop_results, steps=steps)

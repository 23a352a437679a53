"""The pymunk space of a scene: static obstacles, kinematic movers, dynamic props.

Obstacles become static shapes (Circle -> ``pymunk.Circle``, Segment ->
``pymunk.Segment``, Box/PolygonShape/Ellipse -> the convex pieces of their
outline as ``pymunk.Poly``); movers are kinematic bodies of their convex pieces;
props are dynamic bodies whose mass is spread over their pieces by area.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pymunk

from shapemotion import model
from shapemotion._validate import number
from shapemotion.errors import InputError, LimitError
from shapemotion.geometry import convex_parts, convex_pieces, outline, polygon_moments
from shapemotion.sim.checks import check_limits, check_track, track_poses
from shapemotion.sim.query import NUDGE, turned
from shapemotion.sim.records import Scene, Track

__all__ = [
    "MOVER",
    "PROP",
    "STATIC",
    "add_props",
    "build",
    "build_space",
    "min_width",
    "place_at_start",
    "prop_body",
]

#: Collision types of the physics space.
MOVER, PROP, STATIC = 1, 2, 3


def min_width(v: np.ndarray) -> float:
    """Smallest width of a convex polygon ``v`` (M, 2), over its edge normals."""
    e = np.roll(v, -1, axis=0) - v
    n = np.column_stack([-e[:, 1], e[:, 0]])
    n /= np.hypot(n[:, 0], n[:, 1])[:, None]
    proj = v @ n.T  # (M vertices, M normals)
    return float(np.min(proj.max(axis=0) - proj.min(axis=0)))


def _box_corners(box: model.Box, what: str) -> list[tuple[float, float]]:
    """Corners of a Box, counter-clockwise (what ``geometry.outline`` gives, faster).

    Written here because a scene of 10,000 boxes would otherwise pay for the
    general outline and convex split of each.
    """
    try:
        w, h = (float(v) for v in box.size)
        cx, cy = (float(v) for v in box.center)
        th = float(box.angle)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what}: bad Box {box!r}") from exc
    if not (
        w > 0
        and h > 0
        and math.isfinite(w)
        and math.isfinite(h)
        and math.isfinite(cx)
        and math.isfinite(cy)
        and math.isfinite(th)
    ):
        raise InputError(f"{what}: Box needs a finite size > 0, center and angle, got {box!r}")
    c, s = math.cos(th), math.sin(th)
    return [
        (cx + c * u - s * v, cy + s * u + c * v)
        for u, v in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))
    ]


def _static_shapes(
    ob: model.Obstacle, body: pymunk.Body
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
            raise InputError(f"{what}: radius must be >= 0, got {sh.radius!r}")
        a = (float(sh.a[0]), float(sh.a[1]))
        b = (float(sh.b[0]), float(sh.b[1]))
        bb = (min(a[0], b[0]) - r, min(a[1], b[1]) - r, max(a[0], b[0]) + r, max(a[1], b[1]) + r)
        return [pymunk.Segment(body, a, b, r)], bb
    if isinstance(sh, model.Box):
        pieces = [_box_corners(sh, what)]
    else:
        try:
            if isinstance(sh, model.PolygonShape):
                # pymunk.Poly silently takes the convex hull: a concave outline is split
                pieces = [p.tolist() for p in convex_pieces(outline(sh))]
            else:  # ellipses, map cells, polygons with holes: geometry's convex pieces
                pieces = [p.tolist() for p in convex_parts(sh)]
        except (ValueError, TypeError) as exc:
            raise InputError(f"{what}: {exc}") from exc
    xs = [q[0] for p in pieces for q in p]
    ys = [q[1] for p in pieces for q in p]
    return (
        [pymunk.Poly(body, [tuple(q) for q in p]) for p in pieces],
        (min(xs), min(ys), max(xs), max(ys)),
    )


def prop_body(pr: model.Prop, nudge: float = 0.0) -> tuple[pymunk.Body, list[pymunk.Shape], float]:
    """A dynamic body at the prop's centroid, its shapes and its smallest width.

    The pieces are turned by ``nudge`` about the centroid (see
    :data:`shapemotion.sim.query.NUDGE`).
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
        raise InputError(f"prop {pr.name!r}: {exc}") from exc
    area, centroid, _ = polygon_moments(verts)
    local = [p - centroid for p in pieces]
    # Mass spread by area; each piece's moment about the common centroid.
    moment = 0.0
    for p in local:
        pa, pc, _ = polygon_moments(p)
        m_k = mass * pa / area
        moment += pymunk.moment_for_poly(
            m_k, [tuple(q) for q in (p - pc).tolist()], offset=(float(pc[0]), float(pc[1]))
        )
    body = pymunk.Body(mass, moment)
    body.position = (float(centroid[0]), float(centroid[1]))
    shapes = [pymunk.Poly(body, turned(p, nudge)) for p in local]
    return body, shapes, min(min_width(p) for p in local)


def build_space(
    tracks: Sequence[Track],
    obstacles: Sequence[model.Obstacle] = (),
    props: Sequence[model.Prop] = (),
    *,
    gravity=(0.0, 0.0),
) -> Scene:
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

    Examples
    --------
    >>> from shapemotion.geometry import box_vertices
    >>> t = Track("sq", (box_vertices(1.0, 1.0),), 0.8, lambda s: np.zeros((len(s), 3)), 2, 1e-3)
    >>> build_space([t], [model.Obstacle("post", model.Circle((3.0, 0.0), 0.5))]).static_pieces
    1
    """
    check_limits(tracks, obstacles, props)
    return build(tracks, [check_track(t) for t in tracks], obstacles, props, gravity)


def _add_statics(space: pymunk.Space, obstacles, owner: dict):
    """Add the obstacles' static shapes; their count and bounding box (or None)."""
    statics: list[pymunk.Shape] = []
    limit = model.LIMITS["convex_pieces"]
    bb = [math.inf, math.inf, -math.inf, -math.inf]
    for k, ob in enumerate(obstacles):
        made, (x0, y0, x1, y1) = _static_shapes(ob, space.static_body)
        if len(statics) + len(made) > limit:
            raise LimitError(
                f"scenario has more than {limit} static convex pieces; the limit "
                f"is {limit} (pymunk becomes unstable with very many static "
                f"shapes)"
            )
        bb = [min(bb[0], x0), min(bb[1], y0), max(bb[2], x1), max(bb[3], y1)]
        for s in made:
            owner[s] = k
        statics.extend(made)
    space.add(*statics)
    return len(statics), (tuple(bb) if statics else None)


def build(tracks, checked, obstacles, props, gravity) -> Scene:
    """:func:`build_space` for tracks already checked (``checked[i] = (pieces, r_max)``)."""
    space = pymunk.Space()
    space.gravity = (float(gravity[0]), float(gravity[1]))
    owner: dict = {}
    n_static, static_bb = _add_statics(space, obstacles, owner)
    n_obs = len(obstacles)
    movers = []
    for j, (t, (pieces, _)) in enumerate(zip(tracks, checked, strict=True)):
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        p0 = track_poses(t, np.zeros(1))[0]
        body.position = (float(p0[0]), float(p0[1]))
        body.angle = float(p0[2])
        shapes = [pymunk.Poly(body, [tuple(q) for q in p.tolist()]) for p in pieces]
        for s in shapes:
            s.filter = pymunk.ShapeFilter(group=j + 1)
            s.friction = s.elasticity = 1.0
            s.collision_type = MOVER
            owner[s] = n_obs + j
        space.add(body, *shapes)
        movers.append(body)
    scene = Scene(
        space=space,
        movers=tuple(movers),
        props=(),
        owner=owner,
        n_obstacles=n_obs,
        static_pieces=n_static,
        static_bb=static_bb,
    )
    return add_props(scene, tracks, props) if props else scene


def add_props(scene: Scene, tracks, props) -> Scene:
    """The scene with props added and static shapes made physical.

    Static shapes get friction and elasticity 1 only here (pymunk multiplies the
    two values of a pair, so a prop's own values hold against them); detection
    does not need them, and 10,000 obstacles cost a few ms each attribute.
    """
    n_obs = scene.n_obstacles
    owner = scene.owner
    for s in scene.space.static_body.shapes:
        s.friction = s.elasticity = 1.0
        s.collision_type = STATIC
    bodies = []
    for k, pr in enumerate(props):
        # a different turn per prop, so that two aligned crates are not collinear
        body, shapes, _ = prop_body(pr, NUDGE * (2.0 + (0.618034 * k) % 1.0))
        for s in shapes:
            s.friction = float(pr.friction)
            s.elasticity = float(pr.elasticity)
            s.collision_type = PROP
            owner[s] = n_obs + len(tracks) + k
        scene.space.add(body, *shapes)
        bodies.append(body)
    return replace(scene, props=tuple(bodies))


def place_at_start(scene: Scene, tracks) -> None:
    """Put every mover's body back at its pose at s = 0."""
    for t, body in zip(tracks, scene.movers, strict=True):
        p0 = track_poses(t, np.zeros(1))[0]
        body.position = (float(p0[0]), float(p0[1]))
        body.angle = float(p0[2])
        scene.space.reindex_shapes_for_body(body)

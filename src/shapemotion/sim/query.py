"""Shape queries of the movers, with the workarounds pymunk needs.

Each mover has query copies of its convex pieces, kept outside the space and
grown by a radius ``R`` (``Poly(..., radius=R)``): one ``Space.shape_query`` per
piece then finds everything within ``R`` of the mover, with its signed distance.
What pymunk (7.3/7.4, chipmunk 7) gets wrong, and what is done about it:

* **ContactPoint.distance has the wrong sign** when chipmunk swaps the pair
  internally (circle and segment obstacles against a polygon): distances are
  measured from the contact points instead, ``(point_b − point_a)·n + R``.
* **GJK misjudges exactly collinear features**: when a vertex of one shape lies
  on the line of an edge of the other (axis-aligned bodies at round
  coordinates), it reports a contact for shapes far apart, or the distance to
  the wrong end of a segment. The query copies are turned by :data:`NUDGE`.
* **Symmetric overlaps give a zero normal** (and distance 0) from EPA, e.g. two
  pieces centred on each other: the query is repeated at a pose nudged by a
  hair (see :meth:`Querier.query`).
* **Poly takes the convex hull** of a concave vertex list without a word:
  obstacles and movers are always given as convex pieces (see
  :mod:`shapemotion.sim.space`).
* **Shape.shapes_collide is not used**: it reads the shapes' cached transforms,
  which pymunk updates only for shapes in a space, so for a copy outside the
  space it answered with a contact point for a circle 50 units away.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from shapemotion.sim.checks import track_poses
from shapemotion.sim.records import Scene

__all__ = ["NUDGE", "Querier", "turned"]

#: Angle (radians) by which the query copies of the movers are turned about their
#: origin, and each prop by a slightly different one, so that no vertex lies
#: exactly on the line of an edge (pymunk's GJK trap, above). Every distance
#: changes by at most ``NUDGE × r_max``, far below any sensible tolerance.
NUDGE = 1e-8

#: Pose nudges (relative to r_max) tried, in turn, when EPA gives a zero normal.
_SYMMETRY_NUDGES = (1e-9, 1e-7, 1e-5)


def _pose_setter(body: pymunk.Body):
    """``place(x, y, θ)`` for a body, as ``body.position = ...; body.angle = ...`` does.

    pymunk's property setters go through a Python ``__setattr__`` mixin and an
    assert before the same two chipmunk calls; in the hot loop of
    :meth:`Querier.sweep` that is a third of the time of the query itself. The
    chipmunk functions are called directly when pymunk exposes them.
    """
    try:
        from pymunk._chipmunk import lib

        handle = body._body
        set_position, set_angle = lib.cpBodySetPosition, lib.cpBodySetAngle
    except (ImportError, AttributeError):  # pragma: no cover - another pymunk layout

        def place(x, y, th):
            body.position = (x, y)
            body.angle = th

        return place

    def place(x, y, th):
        set_position(handle, (x, y))
        set_angle(handle, th)

    return place


def turned(v: np.ndarray, angle: float) -> list[tuple[float, float]]:
    """Vertices ``v`` (K, 2) turned by ``angle`` about the origin, as pymunk wants them."""
    c, s = math.cos(angle), math.sin(angle)
    return [(c * x - s * y, s * x + c * y) for x, y in np.asarray(v, dtype=np.float64).tolist()]


class Querier:
    """Grown copies of every mover's pieces, kept outside the space, and their queries.

    A query copy shares its mover's filter group, so it never reports its own
    mover. Hits come back as ``{other id: (d, px, py, nx, ny)}`` with ``d`` the
    exact signed distance of the nearest pair of pieces (when ``d <= R``),
    ``(px, py)`` the midpoint of its witness points and ``(nx, ny)`` the normal
    from the mover to the other. ``None`` means nothing within ``R``.
    """

    def __init__(self, tracks, checked, scene: Scene):
        self.tracks = tracks
        self.space = scene.space
        self.bodies = scene.movers
        self.owner = scene.owner
        self.copy_bodies = []
        self.copy_shapes = []
        for j, (pieces, _) in enumerate(checked):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            shapes = [pymunk.Poly(body, turned(p, NUDGE), radius=0.0) for p in pieces]
            for s in shapes:
                s.filter = pymunk.ShapeFilter(group=j + 1)
            self.copy_bodies.append(body)
            self.copy_shapes.append(shapes)
        self.radius = [0.0] * len(tracks)  # current radius of each mover's copies
        self.queries = [0] * len(tracks)  # shape_query calls per mover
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
        # EPA's zero normal for a symmetric overlap: nudging the pose by a hair
        # (fixed direction: deterministic) breaks the symmetry and changes every
        # distance by at most the nudge.
        for eps in _SYMMETRY_NUDGES:
            if not degenerate:
                break
            e = eps * self.r_max[i]
            found, degenerate = self._query(i, x + 0.5403 * e, y + 0.8415 * e, th + 0.3 * eps, R)
        if degenerate:  # pragma: no cover - never seen: count it as a touch
            for other in degenerate:
                d, px, py, _, _ = found[other]
                found[other] = (min(d, 0.0), px, py, 0.0, 0.0)
        return found

    def set_radius(self, i: int, R: float) -> None:
        """Grow mover i's query copies to radius R (a no-op when it already is)."""
        if self.radius[i] != R:
            for q in self.copy_shapes[i]:
                q.unsafe_set_radius(R)
            self.radius[i] = R

    def _query(self, i, x, y, th, R):
        body = self.copy_bodies[i]
        body.position = (x, y)
        body.angle = th
        shapes = self.copy_shapes[i]
        self.set_radius(i, R)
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
            other = owner.get(h.shape)
            if other is None:
                continue
            cps = h.contact_point_set
            n = cps.normal
            if n.x * n.x + n.y * n.y < 0.25:
                degenerate.add(other)
            for cp in cps.points:
                pa, pb = cp.point_a, cp.point_b
                # Measured from the points, not ContactPoint.distance (its sign is
                # wrong for swapped pairs). point_a is on the grown surface.
                d = (pb.x - pa.x) * n.x + (pb.y - pa.y) * n.y + R
                old = found.get(other)
                if old is None or d < old[0]:
                    px = 0.5 * (pa.x - R * n.x + pb.x)
                    py = 0.5 * (pa.y - R * n.y + pb.y)
                    found[other] = (d, px, py, n.x, n.y)

    def evaluate(self, i: int, s: np.ndarray, R: np.ndarray) -> list:
        """Query mover i at each s (all other movers placed at the same s)."""
        s = np.asarray(s, dtype=np.float64)
        pi = track_poses(self.tracks[i], s).tolist()
        others = []
        if len(self.tracks) > 1:
            others = [(j, track_poses(t, s).tolist()) for j, t in enumerate(self.tracks) if j != i]
        out = []
        for k, (x, y, th) in enumerate(pi):
            for j, pj in others:
                self.place(j, *pj[k])
            out.append(self.query(i, x, y, th, float(R[k])))
        return out

    def sweep(self, poses: list, radii: list) -> list:
        """The first grid of a lone mover (index 0): one bare query per pose and piece.

        This is the hot loop (its throughput is held against a plain
        ``shape_query`` loop), so it inlines :meth:`query` and falls back to it
        only for a degenerate normal.
        """
        body, shapes = self.copy_bodies[0], self.copy_shapes[0]
        shape_query = self.space.shape_query
        place = _pose_setter(body)
        out = [None] * len(poses)
        cur = self.radius[0]
        for k, (x, y, th) in enumerate(poses):
            rad = radii[k]
            if cur != rad:
                for sh in shapes:
                    sh.unsafe_set_radius(rad)
                cur = rad
            place(x, y, th)
            found = None
            for sh in shapes:
                hits = shape_query(sh)
                if hits:
                    if found is None:
                        found, degenerate = {}, set()
                    self.absorb(hits, rad, found, degenerate)
            if found:
                if degenerate:  # rare: redo it with the nudges of query()
                    self.radius[0] = cur
                    found = self.query(0, x, y, th, rad)
                    cur = self.radius[0]
                out[k] = found
        self.radius[0] = cur
        self.queries[0] += len(poses) * len(shapes)
        return out

"""The planner's view of a scenario: the body against the obstacles, with shapely.

Everything here is plain geometry on numpy arrays, free of OMPL, so the validity
checks can be tested on their own. Poses are of the body's **own** frame (the frame
its vertices are written in, as in scenario files), theta in radians; a batch is
``(N, 3)``. The straight segment between two poses is OMPL's SE(2) interpolation:
x, y linear, theta along the shorter arc (docs/plan.md, "Validity").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from shapemotion import geometry
from shapemotion.model import Circle, Segment

__all__ = ["World", "segment_poses", "wrap_angle"]

#: Up to this many obstacles, distances go to all of them; past it, through an STRtree.
DIRECT = 48


def wrap_angle(theta):
    """``theta`` wrapped to ``[-π, π)``: the turn OMPL's SO(2) takes between two yaws.

    Examples
    --------
    >>> round(float(wrap_angle(3 * np.pi / 2)), 12) == round(-np.pi / 2, 12)
    True
    """
    return (np.asarray(theta, dtype=np.float64) + np.pi) % (2.0 * np.pi) - np.pi


def segment_poses(a, b, t) -> np.ndarray:
    """Poses at fractions ``t`` (shape (K,)) of the SE(2) segment from ``a`` to ``b``.

    Examples
    --------
    >>> segment_poses([0, 0, 3.0], [2, 0, -3.0], [0.5]).round(6).tolist()
    [[1.0, 0.0, 3.141593]]
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)[:, None]
    d = b - a
    d[2] = wrap_angle(d[2])
    return a + t * d


def _core(shape):
    """A shape as (geometry, radius): circles and capsules keep their exact round edge."""
    if isinstance(shape, Circle):
        return shapely.Point(shape.center), float(shape.radius)
    if isinstance(shape, Segment):
        a, b = tuple(map(float, shape.a)), tuple(map(float, shape.b))
        core = shapely.Point(a) if a == b else shapely.LineString([a, b])
        return core, float(shape.radius)
    return geometry.shapely_geometry(shape), 0.0


@dataclass(eq=False)
class World:
    """A body's outline and a scenario's obstacles, for distance queries.

    ``distances`` is exact for the polygons that playback uses (boxes, polygons, the
    ellipses' polygons) and for circles and capsules (a point or segment and a
    radius), and is capped at ``look``: nothing nearer than ``look`` means "at least
    ``look``", which is all the segment proof below needs.
    """

    outline: np.ndarray  # (M, 2) body outline in its own frame
    names: tuple[str, ...]
    look: float
    r_ref: float = 0.0  # largest distance of an outline vertex from the own origin
    size: float = 0.0

    def __post_init__(self) -> None:
        self.outline = np.asarray(self.outline, dtype=np.float64)
        self.r_ref = float(np.max(np.hypot(self.outline[:, 0], self.outline[:, 1])))
        self.checks = 0

    @classmethod
    def from_scenario(cls, mover, obstacles, look: float) -> World:
        world = cls(geometry.outline(mover.body), tuple(o.name for o in obstacles), look)
        cores = [_core(o.shape) for o in obstacles]
        world._cores = np.array([c for c, _ in cores], dtype=object)
        world._radii = np.array([r for _, r in cores], dtype=np.float64)
        world._tree = shapely.STRtree(world._cores)
        world._rmax = float(world._radii.max()) if cores else 0.0
        world.size = 2.0 * float(np.max(np.hypot(*(world.outline - world.outline.mean(0)).T)))
        return world

    def placed(self, poses) -> np.ndarray:
        """The body's polygon at each pose: shapely polygons, shape (N,)."""
        p = np.atleast_2d(np.asarray(poses, dtype=np.float64))
        c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]
        x, y = self.outline[:, 0][None, :], self.outline[:, 1][None, :]
        ring = np.stack([c * x - s * y + p[:, :1], s * x + c * y + p[:, 1:2]], axis=-1)
        return shapely.polygons(ring)

    def distances(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Distance from the body at each pose to the nearest obstacle, and which.

        Returns
        -------
        d : ndarray, shape (N,)
            Signed only for round obstacles (a body inside a circle's radius gives
            ``distance - radius < 0``); overlapping polygons give 0. At most ``look``.
        nearest : ndarray of int, shape (N,)
            Index of that obstacle, −1 when none is within ``look``.
        """
        polys = self.placed(poses)
        n = len(polys)
        self.checks += n
        d = np.full(n, self.look)
        nearest = np.full(n, -1)
        if not len(self._cores):
            return d, nearest
        if len(self._cores) <= DIRECT:  # a tree query costs more than a few distances
            dij = shapely.distance(polys[:, None], self._cores[None, :]) - self._radii
            k = np.argmin(dij, axis=1)
            best = dij[np.arange(n), k]
            close = best < d
            d[close] = best[close]
            nearest[close] = k[close]
            return d, nearest
        i, j = self._tree.query(polys, predicate="dwithin", distance=self.look + self._rmax)
        if i.size == 0:
            return d, nearest
        dij = shapely.distance(polys[i], self._cores[j]) - self._radii[j]
        order = np.lexsort((dij, i))  # by pose, then by distance: each pose's first row
        i, j, dij = i[order], j[order], dij[order]
        rows = np.flatnonzero(np.r_[True, i[1:] != i[:-1]])
        hit = i[rows]
        close = dij[rows] < d[hit]
        d[hit[close]] = dij[rows][close]
        nearest[hit[close]] = j[rows][close]
        return d, nearest

    def segment_clear(self, a, b, margin: float, resolution: float) -> bool:
        """Whether the SE(2) segment from ``a`` to ``b`` keeps ``margin`` from every obstacle.

        A body point moves at most ``L = |Δp| + r_ref·|Δθ|`` along the segment
        (docs/plan.md, "Validity"), so distances ``d0``, ``d1`` at the ends of a piece
        prove the whole piece at distance ``≥ (d0 + d1 − L)/2``. Pieces that this
        does not prove are halved, level by level (one batched distance query per
        level), until proven, found closer than ``margin`` at a probe, or shorter
        than ``resolution``; those are accepted on their ends (playback proves the
        final motion in any case).
        """
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        dp = math.hypot(b[0] - a[0], b[1] - a[1])
        dth = abs(float(wrap_angle(b[2] - a[2])))
        total = dp + self.r_ref * dth
        ends, _ = self.distances(np.stack([a, b]))
        if ends.min() < margin:
            return False
        t0, t1 = np.array([0.0]), np.array([1.0])
        d0, d1 = ends[:1], ends[1:]
        while t0.size:
            length = (t1 - t0) * total
            open_ = ((d0 + d1 - length) / 2.0 < margin) & (length > resolution)
            if not open_.any():
                return True
            t0, t1, d0, d1 = t0[open_], t1[open_], d0[open_], d1[open_]
            tm = 0.5 * (t0 + t1)
            dm, _ = self.distances(segment_poses(a, b, tm))
            if dm.min() < margin:
                return False
            t0, t1 = np.r_[t0, tm], np.r_[tm, t1]
            d0, d1 = np.r_[d0, dm], np.r_[dm, d1]
        return True

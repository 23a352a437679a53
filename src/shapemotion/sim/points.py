"""One mover's detection state: its points in s, their query radii and what they hit.

:class:`SamplePoints` stores points in insertion order (new points are appended,
never inserted), so step bounds and hits stay where they were written; sorted
views are computed when needed. :class:`Probe` runs the queries of one mover,
counts them and keeps the smallest distance seen (the clearance candidate).
"""

from __future__ import annotations

import math

import numpy as np

from shapemotion.errors import LimitError
from shapemotion.model import LIMITS

__all__ = ["MAX_EVALUATIONS", "Probe", "SamplePoints"]

#: Queries of one mover beyond which refinement stops with a LimitError. With proven
#: bounds within a small factor of the true speed (motion.kind_enclosure.speed_pieces)
#: refinement needs about (path length)/(tolerance) queries per contact; this is met only
#: by a tolerance far below what the motion's length resolves.
MAX_EVALUATIONS = LIMITS["evaluations"]


class Probe:
    """Counted queries of mover ``index``, and the best (smallest) distance they saw.

    Attributes
    ----------
    best : tuple
        ``(d, s, other id)`` of the smallest signed distance found so far
        (``(inf, None, None)`` before any hit).
    seeds : list of (float, float)
        ``(s, nearest distance)`` of evaluations that are not stored as points
        but whose exact distance seeds the clearance search.
    """

    def __init__(self, querier, index: int, name: str):
        self.querier = querier
        self.index = index
        self.name = name
        self.evaluations = 0
        self.best = (math.inf, None, None)
        self.seeds: list = []

    def evaluate(self, s, R) -> list:
        """Hits (dict or None) of the mover at each parameter ``s`` with radius ``R``."""
        self.evaluations += len(s)
        if self.evaluations > MAX_EVALUATIONS:
            raise LimitError(
                f"mover {self.name!r}: detection needs more than {MAX_EVALUATIONS:,} "
                f"queries at this tolerance; raise [playback] tolerance or --tolerance"
            )
        return self.querier.evaluate(self.index, np.asarray(s), np.asarray(R))

    def consider(self, found: dict | None, s: float) -> None:
        """Keep the smallest distance of ``found`` (at ``s``) if it beats the best."""
        if found:
            for other, rec in found.items():
                if rec[0] < self.best[0]:
                    self.best = (rec[0], s, other)

    def note(self, found: dict | None, s: float, keep: bool = True) -> None:
        """:meth:`consider` an evaluation that is not stored as a point.

        With ``keep`` its exact nearest distance also seeds the clearance search.
        """
        if found:
            self.consider(found, s)
            if keep:
                self.seeds.append((s, min(rec[0] for rec in found.values())))


class SamplePoints:
    """Points in s of one mover, in insertion order, with their radii and hits.

    Attributes
    ----------
    count : int
        Points stored; the arrays below are valid up to it.
    s, radius : ndarray, shape (capacity,)
        Parameter and query radius of each point.
    nearest : ndarray, shape (capacity,)
        Exact smallest distance to anything hit, ``inf`` when nothing was within
        the radius.
    step_bound : ndarray, shape (n_movers, capacity)
        Column k: every mover's motion bound over the step from point k to its
        right neighbour in s.
    hits : list of dict or None
        Per point, the querier's answer.
    The hit table (``hit_point``, ``hit_other``, ``hit_distance``) has one row
    per (point, other) pair hit; point k's rows are ``first_row[k]:end_row[k]``.
    Rows of a point that is queried again are listed in ``stale_rows``.
    """

    def __init__(self, n_movers: int, capacity: int = 1024):
        self.count = 0
        self.s = np.empty(capacity)
        self.radius = np.empty(capacity)
        self.nearest = np.empty(capacity)
        self.step_bound = np.zeros((n_movers, capacity))
        self.first_row = np.empty(capacity, dtype=np.intp)
        self.end_row = np.empty(capacity, dtype=np.intp)
        self.hits: list = []
        self.hit_point: list = []
        self.hit_other: list = []
        self.hit_distance: list = []
        self.stale_rows: list = []

    def grow(self, need: int) -> None:
        """Make room for ``need`` points (at least doubling)."""
        cap = len(self.s)
        if need <= cap:
            return
        new = max(need, 2 * cap)
        for name in ("s", "radius", "nearest"):
            a = np.empty(new)
            a[:cap] = getattr(self, name)
            setattr(self, name, a)
        for name in ("first_row", "end_row"):
            a = np.empty(new, dtype=np.intp)
            a[:cap] = getattr(self, name)
            setattr(self, name, a)
        bounds = np.zeros((self.step_bound.shape[0], new))
        bounds[:, :cap] = self.step_bound
        self.step_bound = bounds

    def store(self, k: int, R: float, found: dict | None) -> None:
        """Record the evaluation of point k (new, or queried again with radius R)."""
        if k < len(self.hits):
            self.stale_rows.extend(range(self.first_row[k], self.end_row[k]))
            self.hits[k] = found
        else:
            self.hits.append(found)
        self.radius[k] = R
        self.first_row[k] = len(self.hit_point)
        nearest = math.inf
        if found:
            for other, rec in found.items():
                self.hit_point.append(k)
                self.hit_other.append(other)
                self.hit_distance.append(rec[0])
                nearest = min(nearest, rec[0])
        self.end_row[k] = len(self.hit_point)
        self.nearest[k] = nearest

    def load_grid(
        self, s: np.ndarray, bounds: np.ndarray, R: np.ndarray, found: list, probe: Probe
    ) -> None:
        """Take the first grid: parameters, step bounds, radii and hits (None: no hit)."""
        n = len(s)
        self.grow(n)
        self.s[:n] = s
        self.step_bound[:, : n - 1] = bounds
        self.radius[:n] = R
        self.nearest[:n] = math.inf
        self.first_row[:n] = 0
        self.end_row[:n] = 0
        self.hits = [None] * n
        self.count = n
        for k in [k for k, f in enumerate(found) if f is not None]:
            self.store(k, float(R[k]), found[k])
            probe.consider(found[k], float(s[k]))

    def sorted_order(self) -> tuple[np.ndarray, np.ndarray]:
        """``order`` (stored index of the k-th smallest s) and its inverse ``rank``."""
        n = self.count
        order = np.argsort(self.s[:n], kind="stable")
        rank = np.empty(n, dtype=np.intp)
        rank[order] = np.arange(n)
        return order, rank

    def hit_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The live rows of the hit table: ``(point, other id, distance)`` arrays."""
        point = np.asarray(self.hit_point, dtype=np.intp)
        other = np.asarray(self.hit_other, dtype=np.intp)
        distance = np.asarray(self.hit_distance, dtype=np.float64)
        alive = np.ones(len(point), dtype=bool)
        if self.stale_rows:
            alive[np.asarray(self.stale_rows, dtype=np.intp)] = False
        return point[alive], other[alive], distance[alive]

"""Detection for one mover: bisect the steps where a contact could hide.

Between two points ``a < b`` a signed distance changes by at most the pair's
motion bound ``δ`` (the mover's own, plus the other mover's), so on ``[a, b]``
it stays above ``(d(a) + d(b) − δ) / 2``. A point that hit nothing within its
radius ``R`` only knows ``d >= R``; a point that hit something knows the
exact distance to what it hit. :meth:`MoverSearch.refine` bisects every step
where that lower bound allows a contact deeper than the tolerance (or, between
two sampled contacts, a clear gap), until none is left or the step is below
:data:`~shapemotion.sim.bound.MIN_STEP`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from shapemotion.sim.bound import MIN_STEP
from shapemotion.sim.points import Probe, SamplePoints

__all__ = ["MoverSearch"]


class _Sorted(NamedTuple):
    """The points of one iteration in increasing s, and the steps between them."""

    order: np.ndarray  # stored index of the k-th smallest s
    rank: np.ndarray  # inverse of order
    step_bounds: np.ndarray  # (n_movers, n − 1): every mover's bound per sorted step
    own: np.ndarray  # (n − 1,): this mover's bound per step
    to_targets: np.ndarray  # (n − 1,): own + the largest bound of a later mover
    unseen: np.ndarray  # (n,): lower bound of the distance to anything a point did not hit


class MoverSearch:
    """Detection state of mover ``index``: its points, its probe and its relations.

    Targets are what this mover's contacts are reported against: every obstacle
    and every *later* mover (a pair of movers is searched once, by the first).
    Others are everything else in the scene (all obstacles and movers), which
    the clearance looks at.
    """

    def __init__(self, detector, index: int):
        self.detector = detector
        self.index = index
        self.n_ids = detector.n_obs + detector.n_mov
        self.tolerance = detector.tol[index]
        self.later = list(range(index + 1, detector.n_mov))
        self.others = [j for j in range(detector.n_mov) if j != index]
        self.contact_tolerance = min([self.tolerance] + [detector.tol[j] for j in self.later])
        self.has_targets = detector.n_obs > 0 or bool(self.later)
        self.has_others = detector.n_obs > 0 or bool(self.others)
        self.points = SamplePoints(detector.n_mov)
        self.probe = Probe(detector.querier, index, detector.tracks[index].name)
        self.found: list = []  # contact runs, see shapemotion.sim.intervals

    # -- motion bounds of this mover against the others
    def to_any(self, bounds: np.ndarray) -> np.ndarray:
        """Own bound plus the largest other mover's, per step (``bounds`` (n_mov, M))."""
        own = bounds[self.index]
        return own + (bounds[self.others].max(axis=0) if self.others else 0.0)

    def bound_to_any(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Bound on the change of the distance to anything else over each step."""
        travel = self.detector.travel
        d = travel[self.index](lo, hi)
        if self.others:
            d = d + np.max([travel[j](lo, hi) for j in self.others], axis=0)
        return d

    def pair_bound(self, bounds_column: np.ndarray, other: int) -> float:
        """Bound of one step for the pair (this mover, other id)."""
        d = float(bounds_column[self.index])
        if other >= self.detector.n_obs:
            d += float(bounds_column[other - self.detector.n_obs])
        return d

    def is_target(self, other: np.ndarray) -> np.ndarray:
        """Which other ids are targets: obstacles and later movers."""
        n_obs = self.detector.n_obs
        return (other < n_obs) | (other - n_obs > self.index)

    # -- refinement
    def _sorted(self) -> _Sorted:
        pts = self.points
        n = pts.count
        order, rank = pts.sorted_order()
        step_bounds = pts.step_bound[:, order[:-1]]
        own = step_bounds[self.index]
        to_any = self.to_any(step_bounds)
        to_targets = own + (step_bounds[self.later].max(axis=0) if self.later else 0.0)
        radius = pts.radius[:n]
        nearest = pts.nearest[:n]
        exact = np.isfinite(nearest)  # hit: the nearest distance is known exactly
        value = np.minimum(nearest, radius)[order]
        # Lipschitz in path length P: d(t) >= v(u) − |P(t) − P(u)| for every u,
        # which lifts the bound of a point that hit nothing above its radius.
        path = np.concatenate([[0.0], np.cumsum(to_any)])
        forward = np.maximum.accumulate(value + path) - path
        backward = np.maximum.accumulate((value - path)[::-1])[::-1] + path
        lifted = np.maximum(value, np.maximum(forward, backward))
        # For an other that a point did not hit: its radius where it hit something
        # (the nearest distance may be a contact with someone else), else the
        # lifted bound.
        unseen = np.where(exact[order], radius[order], lifted)
        return _Sorted(order, rank, step_bounds, own, to_targets, unseen)

    def refine(self) -> None:
        """Bisect steps until no contact deeper than the tolerance can hide in one."""
        if not self.has_targets:
            return
        while True:
            st = self._sorted()
            width = np.diff(self.points.s[: self.points.count][st.order])
            # anything not hit at either end: the worst pair moves by to_targets
            split = (st.unseen[:-1] + st.unseen[1:] - st.to_targets <= 0.0) & (
                st.to_targets > self.contact_tolerance
            )
            split |= self._steps_near_hits(st)
            split &= width > MIN_STEP
            if not split.any():
                return
            self._bisect(st.order, np.flatnonzero(split))

    def _steps_near_hits(self, st: _Sorted) -> np.ndarray:
        """Steps in which a seen obstacle or later mover may hide a contact (or a gap)."""
        n = self.points.count
        out = np.zeros(n - 1, dtype=bool)
        point, other, dist = self.points.hit_table()
        keep = self.is_target(other)
        point, other, dist = point[keep], other[keep], dist[keep]
        if point.size == 0:
            return out
        K = self.n_ids
        key = point * K + other
        srt = np.argsort(key, kind="stable")
        keys, values = key[srt], dist[srt]
        r = st.rank[point]
        # every (step, other) pair with a hit at one of the step's ends
        step = np.concatenate([r[r < n - 1], r[r > 0] - 1])
        ids = np.concatenate([other[r < n - 1], other[r > 0]])
        pair = np.unique(step * K + ids)
        step, ids = pair // K, pair % K
        unseen_at = np.empty(n)
        unseen_at[st.order] = st.unseen

        def distance_at(p):
            """Exact distance of point p to ids where it hit them, else its lower bound."""
            q = p * K + ids
            pos = np.clip(np.searchsorted(keys, q), 0, len(keys) - 1)
            return np.where(keys[pos] == q, values[pos], unseen_at[p])

        va = distance_at(st.order[step])
        vb = distance_at(st.order[step + 1])
        det = self.detector
        mover = det.n_obs <= ids
        j = np.where(mover, ids - det.n_obs, 0)
        move = st.own[step] + np.where(mover, st.step_bounds[j, step], 0.0)
        tol = np.where(mover, np.minimum(self.tolerance, det.tol_arr[j]), self.tolerance)
        both = (va <= 0.0) & (vb <= 0.0)
        need = (0.5 * (va + vb - move) < 0.0) & ~both & (move > tol)
        # two sampled contacts: refine while a clear gap deeper than tol could hide between
        need |= both & (0.5 * (va + vb + move) > tol) & (move > tol)
        out[step[need]] = True
        return out

    def _bisect(self, order: np.ndarray, steps: np.ndarray) -> None:
        """Split the sorted steps at their middles and query the new points."""
        det = self.detector
        pts = self.points
        n = pts.count
        a, b = order[steps], order[steps + 1]
        sa, sb = pts.s[a], pts.s[b]
        mid = 0.5 * (sa + sb)
        m = len(steps)
        lo, hi = np.concatenate([sa, mid]), np.concatenate([mid, sb])
        halves = np.stack([tb(lo, hi) for tb in det.travel])
        left, right = halves[:, :m], halves[:, m:]
        # R >= δ/2 on both new steps; the old ends keep their (larger) radii
        radius = np.maximum(
            0.5 * np.maximum(self.to_any(left), self.to_any(right)) * (1.0 + 1e-6), 1e-12
        )
        found = self.probe.evaluate(mid, radius)
        pts.grow(n + m)
        new = np.arange(n, n + m)
        pts.s[new] = mid
        pts.step_bound[:, a] = left
        pts.step_bound[:, new] = right
        for idx, k in enumerate(new.tolist()):
            pts.store(k, float(radius[idx]), found[idx])
            self.probe.consider(found[idx], float(mid[idx]))
        pts.count = n + m

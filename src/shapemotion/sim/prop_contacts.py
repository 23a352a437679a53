"""Contacts and clearance of the movers with the props, on the poses of the physics pass.

A prop has no motion of its own: physics places it at the end of every sub-step
of :func:`shapemotion.sim.props.simulate`. Here a prop's pose is those poses,
joined **linearly** in (x, y, θ) between consecutive sub-steps, while the mover
is at its exact pose at every s (docs/report.md, "Props"). On that path:

* A point of the prop moves at most ``|Δc| + r_p·|Δθ|`` over a sub-step, in
  proportion to the share of the sub-step; a point of the mover at most its
  track's travel bound (:class:`~shapemotion.sim.bound.TravelBound`). So the signed
  distance ``d`` of the two changes by at most the sum ``δ`` over ``[a, b]``, and
  stays above ``(d(a) + d(b) − δ) / 2`` there, as for obstacles (docs/math.md,
  "Guarantees between samples").
* Steps are bisected until that lower bound cannot hide a contact deeper than
  the tolerance, the clearance (the smallest distance to any prop, so the deepest
  contact) is known to the tolerance, and each contact's ends are bracketed to
  :data:`S_TOL`. Another contact's depth is polished around its deepest knot by a
  bounded scalar search: an estimate.

What this proves is about the interpolated path only: where physics puts a
prop is the solver's answer, which no theorem backs.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from shapemotion import geometry, model
from shapemotion._bounded_min import bounded_minimum
from shapemotion.sim.batch_distance import ccw, placed_batch, signed_distances
from shapemotion.sim.bound import TravelBound
from shapemotion.sim.checks import track_poses
from shapemotion.sim.contact import deepest_pair, placed
from shapemotion.sim.records import Clearance, Contact

__all__ = ["S_TOL", "PropTouch", "merged_clearance", "prop_pieces", "prop_touches"]

#: Contact ends are bracketed to this width in s, as for obstacles.
S_TOL = 2.5e-7
#: Steps narrower than this are not split again (far below any tolerance).
_MIN_WIDTH = 2.0**-44
#: At most this many distance evaluations per mover and prop: a pair that would
#: need more (a prop flung far within a sub-step) keeps the contacts found by then.
_MAX_EVALS = 20_000


class PropTouch(NamedTuple):
    """A mover's contacts with the props, and its smallest signed distance to one.

    ``best`` is ``(d, s, prop name)``, or None when no prop came near enough to
    matter (every prop stayed farther than another prop's sure upper bound).
    """

    contacts: tuple[Contact, ...]
    best: tuple[float, float, str] | None


def prop_pieces(pr: model.Prop) -> tuple[list[tuple[np.ndarray, float]], float]:
    """Convex cores with radii in the prop's centroid frame, and its largest radius.

    The frame is the one physics moves (:func:`shapemotion.sim.space.prop_body`):
    origin at the area centroid, angle 0 at the start.

    >>> cores, r = prop_pieces(model.Prop("c", model.Circle((1.0, 2.0), 0.5)))
    >>> cores[0][0].tolist(), cores[0][1], r
    ([[0.0, 0.0]], 0.5, 0.5)
    """
    sh = pr.shape
    if isinstance(sh, model.Circle):
        r = float(sh.radius)
        return [(np.zeros((1, 2)), r)], r
    verts = geometry.outline(sh)
    _, centroid, _ = geometry.polygon_moments(verts)
    local = [np.asarray(p, dtype=np.float64) - centroid for p in geometry.convex_pieces(verts)]
    r = max(float(np.hypot(p[:, 0], p[:, 1]).max()) for p in local)
    return [(p, 0.0) for p in local], r


class _Pair:
    """One mover against one prop: knots (s, d) refined by the step lower bound."""

    def __init__(self, track, pieces, grid, rates, prop_poses, cores):
        self.track, self.cores = track, [(ccw(c), r) for c, r in cores]
        self.pieces = [ccw(p) for p in pieces]
        self.grid, self.prop_poses = grid, prop_poses
        self.rates = rates  # (T,) bound on d's change per unit s in each sub-step
        self.evals = 0

    def prop_pose_at(self, s: np.ndarray) -> np.ndarray:
        """The prop's poses (K, 3) at s, linear between the physics sub-steps."""
        g = self.grid
        u = np.clip(np.searchsorted(g, s, side="right") - 1, 0, len(g) - 2)
        f = ((s - g[u]) / (g[u + 1] - g[u]))[:, None]
        return self.prop_poses[u] + f * (self.prop_poses[u + 1] - self.prop_poses[u])

    def geometry_at(self, s: float, mover_pose=None):
        """Contact geometry of the deepest pair of pieces at s."""
        if mover_pose is None:
            mover_pose = track_poses(self.track, np.array([s]))[0]
        prop_pose = self.prop_pose_at(np.array([s]))[0]
        other = [(placed(c, prop_pose), r) for c, r in self.cores]
        return deepest_pair([placed(p, mover_pose) for p in self.pieces], other)

    def distances(self, s: np.ndarray) -> np.ndarray:
        """Signed distances (K,) at s, the smallest over the pairs of pieces."""
        self.evals += len(s)
        movers = track_poses(self.track, s)
        props = self.prop_pose_at(s)
        d = np.full(len(s), np.inf)
        for p in self.pieces:
            placed_p = placed_batch(p, movers)
            for core, radius in self.cores:
                d = np.minimum(d, signed_distances(placed_p, placed_batch(core, props), radius))
        return d

    def refine(self, s: np.ndarray, d: np.ndarray, tol: float, best: float):
        """Bisect the steps that could hide what the module docstring lists.

        ``best`` is the smallest distance known to any prop so far: only steps that
        could go below it by more than the tolerance matter to the clearance.
        """
        while self.evals < _MAX_EVALS:
            split = self._to_split(s, d, tol, min(best, float(d.min())))
            if not split.any():
                break
            mid = 0.5 * (s[:-1][split] + s[1:][split])
            s = np.concatenate([s, mid])
            d = np.concatenate([d, self.distances(mid)])
            order = np.argsort(s, kind="stable")
            s, d = s[order], d[order]
        return s, d

    def _to_split(self, s, d, tol, best):
        width = np.diff(s)
        u = np.clip(np.searchsorted(self.grid, s[:-1], side="right") - 1, 0, len(self.grid) - 2)
        low = 0.5 * (d[:-1] + d[1:] - self.rates[u] * width)
        inside = d < 0.0
        change = inside[:-1] != inside[1:]
        need = change & (width > S_TOL)
        need |= ~inside[:-1] & ~inside[1:] & (low < -tol)  # a hidden contact
        need |= low < best - tol  # the clearance, and so the deepest contact
        return need & (width > _MIN_WIDTH)

    def polished(self, s_lo: float, s_hi: float, s0: float, d0: float) -> tuple[float, float]:
        """The smallest d found by a bounded Brent search on ``[s_lo, s_hi]``, or (s0, d0)."""
        if not s_hi - s_lo > S_TOL:
            return s0, d0
        res = bounded_minimum(
            lambda x: self.distances(np.array([x]))[0], s_lo, s_hi, xatol=1e-7, max_evals=40
        )
        return (float(res.x), float(res.fun)) if res.fun < d0 else (s0, d0)


def _runs(inside: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges ``[k0, k1)`` of consecutive True values.

    >>> _runs(np.array([False, True, True, False, True]))
    [(1, 3), (4, 5)]
    """
    edges = np.diff(np.concatenate([[0], inside.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist()
    return list(zip(starts, ends, strict=True))


def _first_distances(pair: _Pair, centre_d, reach, cut):
    """Exact d at the grid points that can matter; a lower bound elsewhere."""
    low = centre_d - reach
    near = low <= cut
    d = low.copy()
    if near.any():
        idx = np.flatnonzero(near)
        d[idx] = pair.distances(pair.grid[idx])
    return d


def prop_touches(tracks, checked, props, grid, mover_poses, prop_poses) -> list[PropTouch]:
    """Every mover's contacts with the props and its smallest distance to one.

    Parameters
    ----------
    tracks, checked : sequences
        The tracks and their checked ``(pieces, r_max)``.
    props : sequence of model.Prop
    grid : ndarray, shape (T + 1,)
        The physics sub-step parameters, from 0 to 1.
    mover_poses : ndarray, shape (M, T + 1, 3)
        Each mover's exact poses on the grid.
    prop_poses : ndarray, shape (T + 1, P, 3)
        Each prop's centroid pose after each sub-step (row 0: the start).

    Returns
    -------
    list of PropTouch
        One per track. Contacts have kind ``"prop"``.
    """
    shapes = [prop_pieces(p) for p in props]
    widths = np.diff(grid)
    out = []
    for i, (t, (pieces, r_m)) in enumerate(zip(tracks, checked, strict=True)):
        travel = TravelBound(t, grid, r_m)(grid[:-1], grid[1:])
        pairs, firsts = [], []
        for k, (cores, r_p) in enumerate(shapes):
            pp = prop_poses[:, k, :]
            step = np.hypot(*np.diff(pp[:, :2], axis=0).T) + r_p * np.abs(np.diff(pp[:, 2]))
            # rounded up by far more than the few roundings in these sums
            rates = (travel + step) / widths * (1.0 + 1e-12)
            centre_d = np.hypot(*(mover_poses[i][:, :2] - pp[:, :2]).T)
            pairs.append(_Pair(t, pieces, grid, rates, pp, cores))
            firsts.append((centre_d, r_m + r_p, float(np.max(travel + step))))
        # any distance above the smallest sure upper bound cannot be the clearance
        cut = max(min(float((c + reach).min()) for c, reach, _ in firsts), 0.0)
        near = [
            (pr, pair, _first_distances(pair, c, reach, cut + move))
            for pr, pair, (c, reach, move) in zip(props, pairs, firsts, strict=True)
            if float((c - reach).min()) <= cut + move
        ]
        # the closest first, so that the others are refined against its distance
        near.sort(key=lambda item: float(item[2].min()))
        contacts: list[Contact] = []
        best = None
        for pr, pair, d in near:
            s, d = pair.refine(grid.copy(), d, float(t.tolerance), cut if best is None else best[0])
            found = _contacts(pair, pr.name, s, d)
            contacts.extend(found)
            k = int(np.argmin(d))
            # every knot with d < 0 lies in a contact, whose exact geometry (and
            # polished depth) then speaks for the clearance
            cands = [(-c.max_depth, c.s_max_depth) for c in found] or [(float(d[k]), float(s[k]))]
            for d_k, s_k in cands:
                if best is None or d_k < best[0]:
                    best = (d_k, s_k, pr.name)
        out.append(PropTouch(tuple(contacts), best))
    return out


def _contacts(pair: _Pair, name: str, s, d) -> list[Contact]:
    found = []
    for k0, k1 in _runs(d < 0.0):
        k = k0 + int(np.argmin(d[k0:k1]))
        # between the deepest knot's neighbours: the depth of a contact that is not
        # the clearance is not refined to the tolerance, only polished (not proven)
        sk, _ = pair.polished(
            float(s[max(k - 1, 0)]), float(s[min(k + 1, len(s) - 1)]), float(s[k]), float(d[k])
        )
        g = pair.geometry_at(sk)
        found.append(
            Contact(
                name,
                "prop",
                float(s[k0]),
                float(s[k1 - 1]),
                max(0.0, -g.signed_distance),
                sk,
                g.point,
                g.mover_point,
                g.normal,
            )
        )
    return found


def merged_clearance(det_clearance: Clearance, touch: PropTouch) -> Clearance:
    """The smaller of the detection clearance and the closest prop's signed distance.

    >>> far = Clearance(2.0, 0.5, "post")
    >>> merged_clearance(far, PropTouch((), (-0.1, 0.25, "crate"))).with_
    'crate'
    """
    if touch.best is None or not math.isfinite(touch.best[0]):
        return det_clearance
    d, s, name = touch.best
    if det_clearance.min is not None and det_clearance.min <= d:
        return det_clearance
    return Clearance(d, s, name)

"""The region swept by a polygon body whose vertices move along chords between samples.

The input is ``W (N, M, 2)``: the body's world vertices at N samples. This is the
geometric core of :func:`shapemotion.measure.swept_region`.

Method (docs/math.md, "Between samples")
----------------------------------------
Between two samples every vertex moves along its chord, so edge ``a -> b`` sweeps
the image of the unit square under the bilinear map

    P(t, u) = (1 - t)·[(1 - u)·a_k + u·b_k] + t·[(1 - u)·a_{k+1} + u·b_{k+1}].

Its Jacobian ``J = det(∂P/∂t, ∂P/∂u)`` is the edge's outward normal velocity
times its length (the body is made counter-clockwise), and it is *affine* in
``(t, u)``: the ``t·u`` term is ``det(Δ, Δ) = 0`` with ``Δ = (b − a)_{k+1} −
(b − a)_k``. So the outward part ``{J ≥ 0}`` is the square cut by one line.

*First entry.* A point outside the first pose that the body ever covers is
entered for the first time through boundary moving outward there. So the swept
region is the first pose plus the images of ``{J ≥ 0}``; trailing edges, the
inward halves of bow-tie quads and all the intermediate poses add nothing and
are never built (a test checks this against the union of everything).

*Bow-ties.* An edge that turns about a point inside it gives a self-crossing
quad. Its outward part is bounded by the envelope of the moving edge, a
parabola tangent to the edge's two positions; the bow-tie is cut at their
crossing and the outward triangle kept (see :func:`_pieces`). The convex hull
of the four corners would instead add a triangle of order ``L²·Δθ`` per step
*outside* the body, an error that does not shrink with the step.

*Assembly.* Every piece is counter-clockwise, and neighbouring pieces share
their common sides exactly, so in the sum of all pieces (a 2-chain) the shared
sides cancel and the winding number of what is left about a point counts the
pieces covering it: the region is where it is >= 1. Three ways, fastest first:

1. every edge leads or trails throughout: one ring, the classical outline
   (:func:`_single_ring`);
2. otherwise that chain boundary, split into loops; when they are simple and
   apart, their nesting decides, else one noding and a winding number per
   face (:func:`_chain_region`). No overlay either way;
3. when the body turns about a point inside itself (many bow-ties: its
   corners run along common circles and the loops cross at every step), the
   pieces of each edge are chained into rings, cut until simple, and unioned
   (:func:`_union`, snap-rounded where GEOS's floating overlay goes wrong).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from shapemotion.measure.loops import _chain_region
from shapemotion.measure.pieces import _cross, _jacobians, _pieces, _rings

__all__ = ["region_geometry"]

# Steps this coarse (turn in radians, vertex move / body size) get a snap-rounded
# union (see _union).
_COARSE_TURN = np.pi / 18
_COARSE_MOVE = 0.25
# Above this share of bow-tie pieces, skip the chain method (see region_geometry).
_BOW_SHARE = 0.05


def _single_ring(W: np.ndarray, J: np.ndarray):
    """Fast path: the region as one ring, when every edge leads or trails throughout.

    If the edges that move outward (J >= 0 on the whole square, every step) form
    one chain and the others never do, the region is the first pose glued to
    their strips: the trailing boundary at s = 0, the path of the chain's first
    vertex, the chain at s = 1 and the path of its last vertex. If that ring is
    simple it is the region; otherwise (or if the premise fails) return None.
    """
    full = np.all(J >= 0, axis=0) & np.any(J > 0, axis=0)
    lead = full.all(axis=0)
    never = np.all(J <= 0, axis=(0, 1))
    if not (np.all(lead | never) and lead.any() and not lead.all()):
        return None
    begins = np.flatnonzero(lead & ~np.roll(lead, 1))
    if len(begins) != 1:
        return None
    m, n_lead = len(lead), int(lead.sum())
    v = (begins[0] + np.arange(m)) % m  # vertices from the chain's first one
    ring = np.concatenate(
        [
            W[:, v[0]],  # path of the chain's first vertex
            W[-1, v[1 : n_lead + 1]],  # the leading edges at the end
            W[-2::-1, v[n_lead]],  # path of its last vertex, backward
            W[0, v[n_lead + 1 :]],  # the trailing boundary at the start
        ]
    )
    poly = shapely.polygons(ring)
    return poly if shapely.is_valid(poly) else None


def region_geometry(W: np.ndarray, *, all_bodies: bool = False) -> BaseGeometry:
    """Swept region of the chord-interpolated motion through the samples ``W (N, M, 2)``.

    ``all_bodies`` also unions every sampled pose (only to test that they are
    redundant).
    """
    if len(W) == 1:
        return shapely.polygons(W[0])
    J = _jacobians(W)
    if not all_bodies:
        ring = _single_ring(W, J)
        # Bow-ties mean turning about a point inside the body: its corners then
        # run along common circles, the chain's loops cross at every step and
        # the union of rings below is the faster way.
        included = J.max(axis=0) > 0
        bow = included & (J[0] * J[1] < 0) & (J[2] * J[3] < 0)
        if ring is None and bow.sum() <= _BOW_SHARE * included.sum():
            try:
                ring = _chain_region(W, J)
            except shapely.errors.GEOSException:  # noding that does not converge
                ring = None
        if ring is not None and shapely.is_valid(ring):
            return _polygonal(ring)
    first, last = shapely.polygons(W[[0, -1]])
    parts = [first, last]
    if all_bodies:
        parts.extend(shapely.polygons(W[1:-1]))
    lower, upper, lok, uok, link, step = _pieces(W, J)
    # A strip that turns through a lot is bound to lap over itself: cut the
    # chains wherever the body has turned another half turn since the last
    # cut, so that most rings are simple at the first try.
    e0, e1 = W[:-1, 1] - W[:-1, 0], W[1:, 1] - W[1:, 0]
    turn = np.abs(np.arctan2(_cross(e0, e1), np.sum(e0 * e1, axis=-1)))
    half_turns = np.floor((np.cumsum(turn) - 0.5 * turn) / np.pi)[step]
    link = link & (half_turns[1:] == half_turns[:-1])
    begins = np.flatnonzero(np.r_[True, ~link]) if len(lower) else np.zeros(0, dtype=int)
    todo = (begins, np.diff(np.r_[begins, len(lower)]))
    while len(todo[0]):
        start, count = todo
        rings = _rings(lower, upper, lok, uok, start, count)
        made = rings != None  # noqa: E711 (elementwise on an object array)
        valid = np.zeros(len(rings), dtype=bool)
        valid[made] = shapely.is_valid(rings[made])
        parts.extend(rings[valid])
        # A ring that is not simple: cut its chain in up to four and try
        # again; a single piece (only from absurdly coarse steps) is repaired.
        bad = made & ~valid
        parts.extend(shapely.make_valid(rings[bad & (count == 1)]))
        split = bad & (count > 1)
        k = np.minimum(count[split], 4)
        s0 = np.repeat(start[split], k)
        n = np.repeat(count[split], k)
        i = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
        kk = np.repeat(k, k)
        lo, hi = s0 + n * i // kk, s0 + n * (i + 1) // kk
        todo = (lo, hi - lo)
    size = float(np.hypot(*np.ptp(W[0], axis=0)))
    moved = float(np.max(np.hypot(*(W[1:] - W[:-1]).transpose(2, 0, 1))))
    coarse = bool(turn.max() > _COARSE_TURN or moved > _COARSE_MOVE * size)
    return _polygonal(_union(parts, coarse=coarse))


def _union(parts, *, coarse: bool) -> BaseGeometry:
    """Union of valid polygons, snap-rounded where GEOS's overlay may go wrong.

    Floating-point overlay can return an invalid result, or even silently drop
    area (libgeos/geos#965, #1344), for the thin folded pieces that coarse
    steps make; one such case is in the tests. Snap-rounding to a grid of
    2^-40 of the extent is robust by construction, at 2-7 times the cost, so
    it is used for coarse steps, and whenever the plain union is invalid.
    """
    parts = np.asarray(parts, dtype=object)
    if not coarse:
        union = shapely.union_all(parts)
        if shapely.is_valid(union):
            return union
    extent = float(np.max(np.ptp(shapely.get_coordinates(parts), axis=0)))
    return shapely.union_all(parts, grid_size=2.0**-40 * extent)


def _polygonal(geom: BaseGeometry) -> BaseGeometry:
    """Keep only the areal parts (overlay can leave stray lines from degenerate input)."""
    if geom.geom_type in ("Polygon", "MultiPolygon"):
        return geom
    parts = shapely.get_parts(shapely.get_parts(geom))  # flattens Multi* inside a collection
    polys = [p for p in parts if p.geom_type == "Polygon" and p.area > 0]
    return shapely.MultiPolygon(polys) if len(polys) != 1 else polys[0]

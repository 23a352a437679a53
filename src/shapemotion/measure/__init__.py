"""The region a polygon body covers over a continuous planar motion.

A motion is ``poses_at(s) -> (K, 3)``: world poses ``(x, y, theta)`` of the body's
frame for ``s`` in ``[0, 1]``. The body is a simple polygon, concave or convex,
written in that frame.

Method (MATH.md, "Between samples")
-----------------------------------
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

Error
-----
Chords are second order in the step, so the area converges like ``h²``.
``error_bound`` is ``|A(h) − A(2h)|``, the area at the final grid against the
area at every other sample: three times the Richardson estimate of the error of
``A(h)`` for a second-order method (deliberately conservative, and still the
right size should convergence drop to first order). It is an estimate, not a
proof: on a grid still short of the h² regime it can fall short (in 220
random motions at default settings the largest error was 1.08 × error_bound,
the median 0.33 ×).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from shapemotion._validate import number
from shapemotion.geometry import outline, validate_polygon
from shapemotion.model import Box, Circle, Ellipse, PolygonShape, Segment
from shapemotion.motion.poses import as_poses, vertices_at

__all__ = [
    "ROUND_SEGMENTS",
    "SweptRegion",
    "obstacle_geometry",
    "swept_area",
    "swept_overlap_area",
    "swept_region",
]

#: Vertices of the polygon of a Circle (and of the disc whose halves cap a
#: Segment) in :func:`obstacle_geometry`. The polygon is area-preserving, so a
#: circle's area is exact to rounding, and its boundary stays within
#: ``r·(2π/n)²/12 ≈ 2.0e-7·r`` of the true circle.
ROUND_SEGMENTS = 4096

#: Cap on the samples of an adaptive grid (LIMITS["samples"] is 100,000 per mover).
MAX_SAMPLES = 65_537

# Adaptive grid: the probe that measures the motion, the coarsest step as a
# fraction of the body's size, and the smallest starting grid.
_PROBE = 129
_STEP_OF_SIZE = 1.0 / 8.0
_MIN_START = 17
# Share of the grid spread uniformly in s (the rest follows the motion bound).
# Where the body slows down to turn back, the bound is small but the paths
# curve sharply; with a tenth here, random tests showed errors 1.25x the
# error_bound on coarse grids; with a half, none above 1.08x in 220 motions.
_UNIFORM_SHARE = 0.5
# Steps this coarse (turn in radians, vertex move / body size) get a snap-rounded
# union (see _union).
_COARSE_TURN = np.pi / 18
_COARSE_MOVE = 0.25
# Above this share of bow-tie pieces, skip the chain method (see _region_geometry).
_BOW_SHARE = 0.05
# Floor on error_bound, relative to the area: rounding in GEOS overlay.
_ROUNDING = 1e-12


@dataclass(frozen=True)
class SweptRegion:
    """The region covered by a body over a motion.

    Attributes
    ----------
    geometry : shapely Polygon or MultiPolygon
        World coordinates; holes are real (a body circling a point).
    area : float
        ``geometry.area``.
    error_bound : float
        Estimated absolute error of ``area`` against the continuous motion
        (``inf`` when fewer than three samples leave nothing to compare with).
    samples : int
        Number of ``s`` values (poses) finally used.
    """

    geometry: BaseGeometry
    area: float
    error_bound: float
    samples: int


# --------------------------------------------------------------------------- validation


def _body(vertices) -> np.ndarray:
    # validate_polygon checks shape, finiteness and simplicity and makes it
    # counter-clockwise, which the sign convention of J relies on.
    v = validate_polygon(vertices, "vertices")
    keep = np.any(v != np.roll(v, -1, axis=0), axis=1)  # zero-length edges sweep nothing
    return v[keep]


def _samples(samples) -> int | None:
    if samples is None:
        return None
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer):
        raise ValueError(f"samples: must be an integer or None, got {samples!r}")
    n = int(samples)
    if not 2 <= n <= MAX_SAMPLES:
        raise ValueError(f"samples: must be in [2, {MAX_SAMPLES}], got {n}")
    return n


def _call(poses_at: Callable, s: np.ndarray) -> np.ndarray:
    """Evaluate the motion and check what comes back."""
    out = poses_at(s.copy())  # a copy: the callable cannot disturb the grid
    try:
        arr = np.asarray(out, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"poses_at: must return numbers of shape (K, 3), got {out!r}") from exc
    if arr.shape != (len(s), 3):
        raise ValueError(
            f"poses_at: for s of shape ({len(s)},) it must return shape ({len(s)}, 3), "
            f"got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        i, j = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"poses_at(s)[{i}][{j}]: must be finite at s = {s[i]!r}, got {arr[i, j]}")
    return arr


# --------------------------------------------------------------------------- the core


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]


def _jacobians(W: np.ndarray) -> np.ndarray:
    """Corner values of J for every edge and step.

    Parameters
    ----------
    W : ndarray, shape (N, M, 2)
        World vertices (counter-clockwise body) at N >= 2 samples; edge j runs
        from vertex j (``a``) to vertex j+1 (``b``).

    Returns
    -------
    ndarray, shape (4, N-1, M)
        ``J`` at ``(t, u) = (0, 0), (0, 1), (1, 0), (1, 1)``; values at rounding
        level are set to 0.
    """
    a0, a1 = W[:-1], W[1:]
    Wb = np.roll(W, -1, axis=1)
    b0, b1 = Wb[:-1], Wb[1:]
    da, db = a1 - a0, b1 - b0
    e0, e1 = b0 - a0, b1 - a1
    J = np.stack([_cross(da, e0), _cross(db, e0), _cross(da, e1), _cross(db, e1)])
    # An edge sliding along itself sweeps nothing and must not become a sliver.
    # The differences da, db carry about eps·|coordinates| of noise each.
    elen = np.hypot(e0[..., 0], e0[..., 1])
    disp = np.hypot(da[..., 0], da[..., 1]) + np.hypot(db[..., 0], db[..., 1])
    coord = float(np.max(np.abs(W)))
    tau = elen * (1e-12 * disp + 64 * np.finfo(float).eps * (coord + elen))
    return np.where(np.abs(J) <= tau, 0.0, J)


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
    ring = np.concatenate([
        W[:, v[0]],  # path of the chain's first vertex
        W[-1, v[1 : n_lead + 1]],  # the leading edges at the end
        W[-2::-1, v[n_lead]],  # path of its last vertex, backward
        W[0, v[n_lead + 1 :]],  # the trailing boundary at the start
    ])
    poly = shapely.polygons(ring)
    return poly if shapely.is_valid(poly) else None


def _nonneg(f0: np.ndarray, f1: np.ndarray):
    """Where ``f0 + x·(f1 − f0) >= 0`` on ``[0, 1]``: ``(lo, hi, zero)``; empty if ``hi <= lo``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        z = f0 / (f0 - f1)
    lo = np.where(f0 >= 0, 0.0, np.where(f1 >= 0, z, 1.0))
    hi = np.where(f1 >= 0, 1.0, np.where(f0 >= 0, z, 0.0))
    return lo, hi, z


def _chain_region(W: np.ndarray, J: np.ndarray):
    """The region as ``{winding >= 1}`` of the boundary of the sum of all pieces.

    Every piece (and the first pose) is a counter-clockwise polygon whose sides
    lie on *carriers*: the edge positions at the samples (parameter u) and the
    vertex chords (parameter t), plus one fold segment. Sides on one carrier
    are added with their directions; what does not cancel, with the folds, is
    the boundary of the 2-chain, whose winding number about a point counts the
    pieces covering it, so the union is where it is >= 1. That takes no overlay
    when the boundary falls into simple loops that do not cross (the common
    case: a front that moves on, with small doubly covered pockets at folds),
    and one noding of the loops when they do. None if the loops cannot be
    formed (they touch at a point), and the caller falls back to a union.
    """
    n, m = W.shape[:2]
    kk, jj = np.nonzero(J.max(axis=0) > 0)  # (step, edge) of every piece
    if len(kk) == 0:
        return None
    J00, J01, J10, J11 = J[:, kk, jj]
    # Parameter intervals of the four sides where J >= 0.
    p0 = _nonneg(J00, J10)  # u = 0: chord of vertex j, t
    p1 = _nonneg(J01, J11)  # u = 1: chord of vertex j+1, t
    s0 = _nonneg(J00, J01)  # t = 0: edge at sample k, u
    s1 = _nonneg(J10, J11)  # t = 1: edge at sample k+1, u
    # Bow-ties are cut at the crossing c = P(0, u1) = P(1, u0) (see _pieces).
    bow = (J00 * J01 < 0) & (J10 * J11 < 0)
    u0, u1 = s0[2], s1[2]
    s0 = (np.where(bow & (J00 < 0), u1, s0[0]), np.where(bow & (J00 > 0), u1, s0[1]))
    s1 = (np.where(bow & (J10 < 0), u0, s1[0]), np.where(bow & (J10 > 0), u0, s1[1]))

    jn = (jj + 1) % m
    seam_k, seam_k1 = kk * m + jj, (kk + 1) * m + jj
    path_j, path_jn = n * m + kk * m + jj, n * m + kk * m + jn
    # Sides in counter-clockwise order: carrier, start and end parameter,
    # direction, and the (t, u) of the start and end in the piece's square.
    zero, one = np.zeros_like(J00), np.ones_like(J00)
    sides = [
        (path_j, p0[0], p0[1], 1, (p0[0], zero), (p0[1], zero)),
        (seam_k1, s1[0], s1[1], 1, (one, s1[0]), (one, s1[1])),
        (path_jn, p1[1], p1[0], -1, (p1[1], one), (p1[0], one)),
        (seam_k, s0[1], s0[0], -1, (zero, s0[1]), (zero, s0[0])),
    ]
    present = np.stack([p0[1] > p0[0], s1[1] > s1[0], p1[1] > p1[0], s0[1] > s0[0]])

    # Carrier events: +d where a side starts covering, -d where it stops.
    keys, params, delta = [], [], []
    for (key, x0, x1, d, _, _), ok in zip(sides, present, strict=True):
        lo, hi = np.minimum(x0, x1)[ok], np.maximum(x0, x1)[ok]
        keys += [key[ok], key[ok]]
        params += [lo, hi]
        delta += [np.full(len(lo), d), np.full(len(lo), -d)]
    # The first pose: every edge a -> b on the sample-0 carriers.
    keys += [np.arange(m), np.arange(m)]
    params += [np.zeros(m), np.ones(m)]
    delta += [np.ones(m, dtype=int), -np.ones(m, dtype=int)]
    keys, params, delta = np.concatenate(keys), np.concatenate(params), np.concatenate(delta)
    order = np.lexsort((params, keys))
    keys, params, delta = keys[order], params[order], delta[order]
    net = np.cumsum(delta)[:-1]  # per elementary interval (each carrier sums to 0)
    seg = (keys[1:] == keys[:-1]) & (params[1:] > params[:-1]) & (net != 0)
    key, x0, x1 = keys[:-1][seg], params[:-1][seg], params[1:][seg]
    x0, x1 = np.where(net[seg] > 0, x0, x1), np.where(net[seg] > 0, x1, x0)

    def carrier_point(key, x):
        # The same formula for every use, so that shared points agree bit for bit.
        is_path = key >= n * m
        c = np.where(is_path, key - n * m, key)
        k, j = c // m, c % m
        a = W[k, j]
        b = np.where(is_path[:, None], W[np.minimum(k + 1, n - 1), j], W[k, (j + 1) % m])
        x = x[:, None]
        return (1 - x) * a + x * b

    starts, ends = [carrier_point(key, x0)], [carrier_point(key, x1)]
    # Folds: where the next present side does not start where this one ends.
    for i in range(4):
        ok_i = present[i]
        nxt = np.full(len(kk), -1)
        for step in (3, 2, 1):  # the nearest present side after i, cyclically
            c = (i + step) % 4
            nxt = np.where(present[c], c, nxt)
        for c in range(4):
            sel = ok_i & (nxt == c)
            if c == i or not sel.any():
                continue
            (ti, ui), (tc, uc) = sides[i][5], sides[c][4]
            gap = sel & ~((ti == tc) & (ui == uc))
            if gap.any():
                starts.append(carrier_point(sides[i][0][gap], sides[i][2][gap]))
                ends.append(carrier_point(sides[c][0][gap], sides[c][1][gap]))
    starts, ends = np.concatenate(starts), np.concatenate(ends)
    return _loops_to_polygon(starts, ends)


def _winding(points: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Winding numbers of ``points (F, 2)`` about the directed segments ``(S, 2)``.

    Counts signed crossings of a ray from each point towards +x; an STRtree
    finds the few segments each ray meets.
    """
    segs = shapely.linestrings(np.stack([starts, ends], axis=1))
    far = float(max(starts[:, 0].max(), ends[:, 0].max())) + 1.0
    rays = shapely.linestrings(
        np.stack([points, np.column_stack([np.full(len(points), far), points[:, 1]])], axis=1)
    )
    f, k = shapely.STRtree(segs).query(rays)
    px, py = points[f, 0], points[f, 1]
    ax, ay, bx, by = starts[k, 0], starts[k, 1], ends[k, 0], ends[k, 1]
    side = (bx - ax) * (py - ay) - (px - ax) * (by - ay)
    up = (ay <= py) & (by > py) & (side > 0)  # crossing upward, point on its left
    down = (by <= py) & (ay > py) & (side < 0)
    return np.bincount(f, weights=up.astype(float) - down, minlength=len(points)).astype(int)


def _winding_fill(lines, starts: np.ndarray, ends: np.ndarray):
    """``{winding >= 1}`` of directed segments, whatever their crossings.

    The linework is noded and polygonized into faces, each face is kept if its
    winding number is >= 1, and the kept faces (a coverage: they share edges
    exactly) are merged. None if some face has a negative winding number.
    """
    faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(shapely.node(lines))))
    if len(faces) == 0:
        return None
    w = _winding(shapely.get_coordinates(shapely.point_on_surface(faces)), starts, ends)
    if np.any(w < 0):
        return None  # negative cover: a piece turned inside out
    return shapely.coverage_union_all(faces[w >= 1])


def _loops_to_polygon(starts: np.ndarray, ends: np.ndarray):
    """``{winding number >= 1}`` of directed segments that close into loops.

    Usually the loops are simple and neither touch nor cross: then the winding
    number is constant between them, and a loop bounds the result where it
    separates winding 0 from 1 (counter-clockwise loops with 0 outside are
    shells, clockwise ones with 1 outside holes; loops deeper inside, around
    regions covered twice, are dropped). Otherwise :func:`_winding_fill`.
    """
    pts, inv = np.unique(np.concatenate([starts, ends]), axis=0, return_inverse=True)
    inv = inv.ravel()
    a, b = inv[: len(starts)], inv[len(starts) :]
    keep = a != b
    a, b = a[keep], b[keep]
    if len(a) == 0:
        return None
    npts = len(pts)
    out_deg = np.bincount(a, minlength=npts)
    if out_deg.max() > 1 or not np.array_equal(out_deg, np.bincount(b, minlength=npts)):
        return None  # loops touching at a point (or a loose end): no loop order
    nxt = np.arange(npts)
    nxt[a] = b
    # Label every loop by its smallest point and rank the points along it by
    # pointer jumping: log2(length) rounds of array operations, no Python loop.
    rounds = int(np.ceil(np.log2(max(npts, 2)))) + 1
    rep, jump = np.arange(npts), nxt.copy()
    for _ in range(rounds):
        rep = np.minimum(rep, rep[jump])
        jump = jump[jump]
    stop = rep == np.arange(npts)
    dist, ptr = np.where(stop, 0, 1), np.where(stop, np.arange(npts), nxt)
    for _ in range(rounds):
        dist = dist + dist[ptr]
        ptr = ptr[ptr]
    idx = a  # every used point starts exactly one segment
    length = np.bincount(rep[idx], minlength=npts)
    pos = (length[rep[idx]] - dist[idx]) % length[rep[idx]]
    idx = idx[np.lexsort((pos, rep[idx]))]
    ring_id = np.unique(rep[idx], return_inverse=True)[1].ravel()
    rings = shapely.linearrings(pts[idx], indices=ring_id)
    polys = shapely.polygons(rings)
    simple = bool(np.all(shapely.is_valid(polys)))
    if simple and len(rings) == 1:
        return polys[0] if shapely.is_ccw(rings[0]) else None
    if simple:
        i, j = shapely.STRtree(rings).query(rings, predicate="intersects")
        simple = not np.any(i != j)
    if not simple:
        return _winding_fill(shapely.multilinestrings(rings), pts[a], pts[b])
    # Winding number just outside each loop: the loops that contain it.
    sign = np.where(shapely.is_ccw(rings), 1, -1)
    first = shapely.points(pts[idx[np.r_[0, np.flatnonzero(np.diff(ring_id)) + 1]]])
    inner, outer = shapely.STRtree(polys).query(first, predicate="within")
    outside = np.bincount(inner, weights=sign[outer], minlength=len(rings))
    if np.any(outside < 0) or np.any(outside + sign < 0):
        return None  # negative cover: a piece turned inside out
    shell = (sign > 0) & (outside == 0)
    hole = (sign < 0) & (outside == 1)
    area = shapely.area(polys)
    holes_of = {int(k): [] for k in np.flatnonzero(shell)}
    for h in np.flatnonzero(hole):
        owners = outer[(inner == h) & shell[outer]]
        holes_of[int(owners[np.argmin(area[owners])])].append(rings[h])
    parts = [shapely.Polygon(rings[k], hs) for k, hs in holes_of.items()]
    return parts[0] if len(parts) == 1 else shapely.MultiPolygon(parts)


def _pieces(W: np.ndarray, J: np.ndarray):
    """Boundaries of the outward pieces ``{J >= 0}``, edge by edge, step by step.

    Returns
    -------
    lower, upper : ndarray, shape (P, 4, 2)
        World points of each piece's lower chain (``t`` increasing) and upper
        chain (``t`` decreasing) in the ``(t, u)`` square; P pieces in
        edge-major order.
    lower_ok, upper_ok : ndarray of bool, shape (P, 4)
        Which chain points exist.
    link : ndarray of bool, shape (P-1,)
        Piece p continues into piece p+1 (same edge, next step, overlapping
        intervals of u on the shared edge position), so they share a ring.
    step : ndarray of int, shape (P,)
        The step of each piece.
    """
    m = J.shape[2]
    jj, kk = np.nonzero((J.max(axis=0) > 0).T)  # edge-major order
    Jp = J[:, kk, jj]
    jb = (jj + 1) % m
    a0, a1, b0, b1 = W[kk, jj], W[kk + 1, jj], W[kk, jb], W[kk + 1, jb]
    p = len(jj)
    lower = np.zeros((p, 4, 2))
    upper = np.zeros((p, 4, 2))
    lower_ok = np.zeros((p, 4), dtype=bool)
    upper_ok = np.zeros((p, 4), dtype=bool)
    # The interval of u swept on the sides t = 0 and t = 1 (empty: lo > hi).
    lo0, hi0 = np.zeros(p), np.ones(p)
    lo1, hi1 = np.zeros(p), np.ones(p)

    # Whole quads (the common case): corners only.
    full = np.all(Jp >= 0, axis=0)
    lower[full, 0], lower[full, 1] = a0[full], a1[full]
    upper[full, 0], upper[full, 1] = b1[full], b0[full]
    lower_ok[full, :2] = upper_ok[full, :2] = True

    # A bow-tie: J changes sign along both t = 0 and t = 1, so the edge turns
    # about a point inside it. The exact outward piece is bounded by the
    # envelope of the moving edge, a parabola from P(0, u0) to P(1, u1) whose
    # tangent lines there, the edge's two positions, meet at the crossing
    # c = P(0, u1) = P(1, u0). Cutting the bow-tie at c (keeping the outward
    # triangle) makes the fold of consecutive steps the polygon of tangents
    # around the envelope, which is simple; the chord P(0, u0)-P(1, u1) would
    # zigzag across it (the chords of steps k and k+1 overlap) and break the
    # ring. The difference, the cap between parabola and c, is O(h³) per step
    # and lies inside the body at that moment.
    with np.errstate(invalid="ignore", divide="ignore"):
        J00, J01, J10, J11 = Jp
        bow = ~full & (J00 * J01 < 0) & (J10 * J11 < 0)
        u0 = np.where(bow, J00 / (J00 - J01), 0.0)  # fold on t = 0; c on t = 1
        u1 = np.where(bow, J10 / (J10 - J11), 0.0)  # fold on t = 1; c on t = 0
    c = (1 - u0)[:, None] * a1 + u0[:, None] * b1
    near_a = bow & (J00 > 0)  # outward towards a: the triangle a_k, a_k+1, c
    lower[near_a, 0], lower[near_a, 1] = a0[near_a], a1[near_a]
    upper[near_a, 0] = c[near_a]
    lower_ok[near_a, :2] = upper_ok[near_a, 0] = True
    hi0[near_a], hi1[near_a] = u1[near_a], u0[near_a]
    near_b = bow & (J00 < 0)  # outward towards b: the triangle c, b_k+1, b_k
    lower[near_b, 0] = c[near_b]
    upper[near_b, 0], upper[near_b, 1] = b1[near_b], b0[near_b]
    lower_ok[near_b, 0] = upper_ok[near_b, :2] = True
    lo0[near_b], lo1[near_b] = u1[near_b], u0[near_b]

    cut = ~full & ~bow
    if cut.any():
        # The fold leaves through a vertex path (or the piece is a corner):
        # clip the square by J >= 0 and take the fold as a chord.
        J00, J01, J10, J11 = Jp[:, cut]
        # Candidate t: the ends and where J changes sign along u = 0 and u = 1.
        # Between them the bounds of {u : J(t, u) >= 0} are linear in t.
        with np.errstate(invalid="ignore", divide="ignore"):
            tz0 = np.where(J00 * J10 < 0, J00 / (J00 - J10), np.nan)
            tz1 = np.where(J01 * J11 < 0, J01 / (J01 - J11), np.nan)
            zero, one = np.zeros_like(J00), np.ones_like(J00)
            t = np.stack([zero, tz0, tz1, one], axis=-1)
            # J along u = 0 and u = 1 at each candidate; exactly 0 at its own zero.
            j0 = np.stack([J00, zero, J00 + tz1 * (J10 - J00), J10], axis=-1)
            j1 = np.stack([J01, J01 + tz0 * (J11 - J01), zero, J11], axis=-1)
            ok = np.isfinite(t) & (np.maximum(j0, j1) >= 0)
            mid = np.clip(j0 / (j0 - j1), 0.0, 1.0)  # J = 0 on the segment t = const
        lo = np.where(j0 >= 0, 0.0, mid)
        hi = np.where(j1 >= 0, 1.0, mid)
        order = np.argsort(np.where(ok, t, 2.0), axis=-1, kind="stable")
        t, lo, hi, ok = (np.take_along_axis(x, order, -1) for x in (t, lo, hi, ok))
        t, lo, hi = (np.where(ok, x, 0.0) for x in (t, lo, hi))

        # The convex-combination form is exact at t, u in {0, 1}, so that
        # neighbouring pieces share their corners bit for bit.
        tt = t[..., None]
        A0, A1, B0, B1 = (x[cut][:, None] for x in (a0, a1, b0, b1))

        def at(u):
            u = u[..., None]
            return (1 - tt) * ((1 - u) * A0 + u * B0) + tt * ((1 - u) * A1 + u * B1)

        lower[cut], upper[cut] = at(lo), at(hi)[:, ::-1]
        lower_ok[cut], upper_ok[cut] = ok, ok[:, ::-1]
        first, last = ok & (t == 0.0), ok & (t == 1.0)
        lo0[cut] = np.where(first, lo, np.inf).min(-1)
        hi0[cut] = np.where(first, hi, -np.inf).max(-1)
        lo1[cut] = np.where(last, lo, np.inf).min(-1)
        hi1[cut] = np.where(last, hi, -np.inf).max(-1)

    same = (jj[1:] == jj[:-1]) & (kk[1:] == kk[:-1] + 1)
    overlap = np.minimum(hi1[:-1], hi0[1:]) - np.maximum(lo1[:-1], lo0[1:])
    return lower, upper, lower_ok, upper_ok, same & (overlap > 1e-9), kk


def _rings(lower, upper, lower_ok, upper_ok, start, count) -> np.ndarray:
    """Polygons of the chains of pieces ``start .. start+count-1`` (arrays (C,)).

    Each ring runs along the lower chains forward, then the upper chains
    backward. Entries are None where fewer than three distinct points remain.
    """
    n4 = 4 * count
    size = 2 * n4
    comp = np.repeat(np.arange(len(count)), size)
    r = np.arange(int(size.sum())) - np.repeat(np.cumsum(size) - size, size)
    c_n4 = n4[comp]
    in_lower = r < c_n4
    q = np.where(in_lower, r, r - c_n4)
    piece = np.where(in_lower, start[comp] + q // 4, start[comp] + count[comp] - 1 - q // 4)
    flat = 4 * piece + q % 4
    pts = np.where(in_lower[:, None], lower.reshape(-1, 2)[flat], upper.reshape(-1, 2)[flat])
    keep = np.where(in_lower, lower_ok.ravel()[flat], upper_ok.ravel()[flat])
    pts, comp = pts[keep], comp[keep]
    # Drop repeats (the corners neighbouring pieces share).
    rep = np.r_[False, np.all(pts[1:] == pts[:-1], axis=1) & (comp[1:] == comp[:-1])]
    pts, comp = pts[~rep], comp[~rep]
    good = np.bincount(comp, minlength=len(count)) >= 3
    out = np.full(len(count), None, dtype=object)
    if good.any():
        sel = good[comp]
        ids = (np.cumsum(good) - 1)[comp[sel]]
        out[good] = shapely.polygons(shapely.linearrings(pts[sel], indices=ids))
    return out


def _region_geometry(W: np.ndarray, *, all_bodies: bool = False) -> BaseGeometry:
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


def _half(n: int) -> np.ndarray:
    """Indices of every other sample, always keeping the last one."""
    idx = np.arange(0, n, 2)
    return idx if idx[-1] == n - 1 else np.r_[idx, n - 1]


def _finish(geom, area: float, coarse_area: float | None, samples: int) -> SweptRegion:
    err = math.inf if coarse_area is None else abs(area - coarse_area)
    err = max(err, _ROUNDING * area)
    return SweptRegion(geometry=geom, area=area, error_bound=err, samples=samples)


def _fixed(body: np.ndarray, poses: np.ndarray) -> SweptRegion:
    """Swept region through exactly these poses (no refinement possible)."""
    n = len(poses)
    W = vertices_at(poses, body)
    geom = _region_geometry(W)
    area = float(geom.area)
    if n == 1:  # no motion: the body itself, exactly
        return SweptRegion(geometry=geom, area=area, error_bound=0.0, samples=1)
    coarse = float(_region_geometry(W[_half(n)]).area) if n >= 3 else None
    return _finish(geom, area, coarse, n)


def _monotone_map(x: np.ndarray, y: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """A C¹ monotone cubic through strictly increasing ``(x, y)`` (Fritsch–Butland slopes).

    The grid must be a *smooth* image of a uniform one for the half-grid
    comparison to measure the error: with the broken-line map of np.interp the
    step lengths jump at every probe point and the h² law fails.
    """
    h, d = np.diff(x), np.diff(y) / np.diff(x)
    slope = np.empty_like(y)
    slope[1:-1] = 2.0 / (1.0 / d[:-1] + 1.0 / d[1:])  # harmonic mean: never overshoots
    slope[0], slope[-1] = d[0], d[-1]

    def f(q: np.ndarray) -> np.ndarray:
        i = np.clip(np.searchsorted(x, q, side="right") - 1, 0, len(h) - 1)
        t = (q - x[i]) / h[i]
        h00, h10 = (1 + 2 * t) * (1 - t) ** 2, t * (1 - t) ** 2
        h01, h11 = t * t * (3 - 2 * t), t * t * (t - 1)
        return h00 * y[i] + h[i] * (h10 * slope[i] + h11 * slope[i + 1]) + h01 * y[i + 1]

    return f


def _adaptive(body: np.ndarray, poses_at: Callable, rtol: float) -> SweptRegion:
    """Double a grid that follows the motion until that changes the area by <= rtol."""
    r_max = float(np.max(np.hypot(body[:, 0], body[:, 1])))
    size = float(np.hypot(*np.ptp(body, axis=0)))
    # Measure the motion on a probe: between samples no vertex moves more than
    # |Δd| + r_max·|Δθ| (to first order). The grid is uniform in mu, a
    # parameter that follows that bound: dense where the body moves fast
    # (half of it is spread evenly in s, see _UNIFORM_SHARE).
    sp = np.linspace(0.0, 1.0, _PROBE)
    pp = _call(poses_at, sp)
    step = np.hypot(*np.diff(pp[:, :2], axis=0).T) + r_max * np.abs(np.diff(pp[:, 2]))
    m = np.r_[0.0, np.cumsum(step)]
    total = float(m[-1])
    mu_probe = sp if total == 0 else (1 - _UNIFORM_SHARE) * m / total + _UNIFORM_SHARE * sp
    # Start where no step moves a vertex more than size/8 (a body turning about
    # its middle: about 15° a step), where the h² behaviour of the chords has
    # set in, so that comparing two grids measures the error.
    per_step = (1 - _UNIFORM_SHARE) * size * _STEP_OF_SIZE
    n = math.ceil(total / per_step) + 1
    n = min(max(n, _MIN_START), (MAX_SAMPLES + 1) // 2)

    s_of_mu = _monotone_map(mu_probe, sp)
    mu = np.linspace(0.0, 1.0, n)
    s = s_of_mu(mu)
    s[0], s[-1] = 0.0, 1.0
    poses = _call(poses_at, s)
    geom = _region_geometry(vertices_at(poses, body))
    area, coarse = float(geom.area), None
    while 2 * n - 1 <= MAX_SAMPLES:
        # Insert the midpoints in mu, so the old grid is exactly every other sample.
        mid = 0.5 * (mu[:-1] + mu[1:])
        new = _call(poses_at, s_of_mu(mid))
        n = 2 * n - 1
        merged, mu_all = np.empty((n, 3)), np.empty(n)
        merged[0::2], merged[1::2] = poses, new
        mu_all[0::2], mu_all[1::2] = mu, mid
        poses, mu = merged, mu_all
        coarse, geom = area, _region_geometry(vertices_at(poses, body))
        area = float(geom.area)
        if abs(area - coarse) <= rtol * area:
            break
    return _finish(geom, area, coarse, n)


# --------------------------------------------------------------------------- public API


def swept_region(vertices, poses_at, *, samples: int | None = None, rtol: float = 1e-4):
    """The region a polygon body covers over a continuous motion.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        A simple polygon (concave allowed, either winding) in the body's frame.
    poses_at : callable or array_like, shape (N, 3)
        Either a vectorised motion ``poses_at(s) -> (K, 3)``: called a few
        times, each with an increasing float64 array ``s`` of shape ``(K,)`` in
        ``[0, 1]`` (0 and 1 included), it returns the world poses
        ``(x, y, theta)`` of the body's frame, theta in radians and *unwrapped*:
        finite, and continuous in ``s`` (a jump of 2π is taken as a fast turn).
        Or the poses themselves, meaning exactly those samples in order (no
        refinement possible; one pose is the body itself).
    samples : int, optional
        With a callable: exactly this many uniform ``s`` values instead of the
        adaptive grid. Not allowed with an array.
    rtol : float
        Adaptive grid only. It starts where no vertex moves more than 1/8 of
        the body's size per step (uniform in a parameter that follows the
        motion bound ``|Δd| + r_max·|Δθ|``, so denser where the body moves
        fast) and doubles until that changes the area by at most
        ``rtol × area``; the error of ``area`` is then about a third of that.
        At most :data:`MAX_SAMPLES` samples (then ``error_bound`` says so).

    Returns
    -------
    SweptRegion
        ``error_bound = |A(h) − A(2h)|``, the area at the final grid against
        the area at every other sample (see the module notes); ``inf`` with two
        samples.

    Raises
    ------
    ValueError
        Naming the argument: a bad polygon, poses of the wrong shape or with NaN,
        ``poses_at`` returning the wrong shape, a bad ``samples`` or ``rtol``.

    Notes
    -----
    Between samples each vertex is taken along its chord (see the module
    notes); the half-grid comparison measures what the chords miss. Turns
    through more than 2π, motions that come back over themselves and orbits
    that leave a hole are all handled. About 2 ms for 1,000 samples of a
    4-vertex body when every edge leads or trails throughout; a body turning
    about a point inside itself takes the slower union (a few tens of ms).

    Examples
    --------
    >>> import numpy as np
    >>> square = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
    >>> r = swept_region(square, lambda s: np.column_stack([3 * s, 0 * s, 0 * s]))
    >>> round(r.area, 9)  # 1 + 3 × 1
    4.0
    """
    body = _body(vertices)
    rtol = number(rtol, "rtol", positive=True)
    n = _samples(samples)
    if callable(poses_at):
        if n is None:
            return _adaptive(body, poses_at, rtol)
        return _fixed(body, _call(poses_at, np.linspace(0.0, 1.0, n)))
    if n is not None:
        raise ValueError(
            f"samples: must be None when poses_at is an array of poses, got {samples!r}"
        )
    try:
        poses = as_poses(poses_at, "poses_at")
    except ValueError as exc:
        raise ValueError(
            f"{exc} (poses_at must be a callable s -> (K, 3) poses or an (N, 3) array)"
        ) from None
    return _fixed(body, poses)


def swept_area(vertices, poses_at, **kw) -> float:
    """Area of :func:`swept_region` (same arguments).

    Examples
    --------
    >>> import numpy as np
    >>> unit = [(0, 0), (1, 0), (1, 1), (0, 1)]
    >>> round(swept_area(unit, [[0, 0, 0], [0, 2, 0], [0, 4, 0]]), 9)  # 1 + 4 × 1
    5.0
    """
    return swept_region(vertices, poses_at, **kw).area


def obstacle_geometry(shape) -> BaseGeometry:
    """A model shape as a shapely geometry in world coordinates.

    Parameters
    ----------
    shape : Box | PolygonShape | Ellipse | Circle | Segment
        Box, PolygonShape and Ellipse become the same polygons as
        :func:`shapemotion.geometry.outline` (an Ellipse its own
        ``segments``-gon, area-preserving). A Circle, and a Segment with
        ``radius > 0`` (a capsule), use :data:`ROUND_SEGMENTS` = 4096
        area-preserving vertices: areas exact to rounding, boundary within
        ``2.0e-7·r``, so any overlap with them is within ~1e-6 relative. A
        Segment of radius 0 is a LineString (a Point if ``a == b``): no area.

    Returns
    -------
    shapely Polygon, LineString or Point

    Raises
    ------
    ValueError
        For anything that is not a model shape, or invalid dimensions.

    Examples
    --------
    >>> from shapemotion.model import Box
    >>> obstacle_geometry(Box((2.0, 1.0), center=(1.0, 0.0))).area
    2.0
    """
    if isinstance(shape, Segment):
        try:
            r = float(shape.radius)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"Segment.radius: must be a number, got {shape.radius!r}") from exc
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f"Segment.radius: must be finite and >= 0, got {shape.radius!r}")
        if r == 0:
            pts = np.array([shape.a, shape.b], dtype=np.float64)
            if pts.shape != (2, 2) or not np.all(np.isfinite(pts)):
                raise ValueError(f"Segment: expected finite a, b = (x, y), got {shape!r}")
            if np.array_equal(pts[0], pts[1]):
                return shapely.Point(pts[0])
            return shapely.LineString(pts)
        return shapely.Polygon(outline(shape, segments=ROUND_SEGMENTS))
    if isinstance(shape, Circle):
        return shapely.Polygon(outline(shape, segments=ROUND_SEGMENTS))
    if isinstance(shape, Box | PolygonShape | Ellipse):
        return shapely.Polygon(outline(shape))
    raise ValueError(
        f"shape: expected a Box, PolygonShape, Ellipse, Circle or Segment, got {shape!r}"
    )


def swept_overlap_area(region, obstacle_geoms) -> float:
    """Area of the swept region inside the union of obstacles.

    Parameters
    ----------
    region : SweptRegion or shapely geometry
    obstacle_geoms : iterable of shapely geometries (or model shapes)
        In world coordinates; model shapes go through :func:`obstacle_geometry`.
        Overlapping obstacles are counted once.

    Returns
    -------
    float
        ``area(region ∩ ⋃ obstacles)``; 0.0 for no obstacles.

    Examples
    --------
    >>> import shapely
    >>> swept_overlap_area(shapely.box(0, 0, 4, 1), [shapely.box(3, 0, 5, 2)])
    1.0
    """
    if isinstance(region, SweptRegion):
        geom = region.geometry
    elif isinstance(region, BaseGeometry):
        geom = region
    else:
        raise ValueError(f"region: expected a SweptRegion or a shapely geometry, got {region!r}")
    if isinstance(obstacle_geoms, BaseGeometry) or not isinstance(obstacle_geoms, Iterable):
        raise ValueError(
            f"obstacle_geoms: expected an iterable of geometries, got {obstacle_geoms!r}"
        )
    geoms = []
    for i, g in enumerate(obstacle_geoms):
        if isinstance(g, BaseGeometry):
            geoms.append(g)
        elif isinstance(g, Box | PolygonShape | Ellipse | Circle | Segment):
            geoms.append(obstacle_geometry(g))
        else:
            raise ValueError(f"obstacle_geoms[{i}]: expected a shapely geometry, got {g!r}")
    if not geoms:
        return 0.0
    union = shapely.union_all(np.asarray(geoms, dtype=object))
    return float(shapely.intersection(geom, union).area)

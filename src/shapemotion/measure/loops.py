"""The chain method: the region as ``{winding >= 1}`` of the boundary of all pieces.

See :mod:`shapemotion.measure.region` for the method.
"""

from __future__ import annotations

import numpy as np
import shapely

from shapemotion.measure.pieces import _nonneg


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

    starts, ends = [_carrier_point(W, key, x0)], [_carrier_point(W, key, x1)]
    f_starts, f_ends = _folds(W, sides, present)
    starts, ends = np.concatenate(starts + f_starts), np.concatenate(ends + f_ends)
    return _loops_to_polygon(starts, ends)


def _carrier_point(W: np.ndarray, key: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Point at parameter ``x`` on carrier ``key`` (a sample edge or a vertex chord).

    The same formula for every use, so that shared points agree bit for bit.
    """
    n, m = W.shape[:2]
    is_path = key >= n * m
    c = np.where(is_path, key - n * m, key)
    k, j = c // m, c % m
    a = W[k, j]
    b = np.where(is_path[:, None], W[np.minimum(k + 1, n - 1), j], W[k, (j + 1) % m])
    x = x[:, None]
    return (1 - x) * a + x * b


def _folds(W: np.ndarray, sides, present: np.ndarray):
    """Fold segments: where the next present side does not start where this one ends."""
    starts, ends = [], []
    for i in range(4):
        ok_i = present[i]
        nxt = np.full(present.shape[1], -1)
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
                starts.append(_carrier_point(W, sides[i][0][gap], sides[i][2][gap]))
                ends.append(_carrier_point(W, sides[c][0][gap], sides[c][1][gap]))
    return starts, ends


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

"""Convexity and the split of a simple polygon into convex pieces (for pymunk).

``pymunk.Poly`` silently takes the convex hull of what it is given, so every
concave polygon becomes several convex pieces before it reaches pymunk.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import shapely

from shapemotion.geometry.validity import (
    COLLINEAR_TOL,
    drop_collinear,
    points,
    turn_sines,
    validate_polygon,
)

__all__ = ["convex_pieces", "is_convex", "merged_pieces", "triangle_indices"]


def is_convex(vertices) -> bool:
    """Whether the vertices form a convex polygon (either winding).

    Straight-on (collinear) vertices are allowed. False, never an error, for
    polygons that are not simple or not convex: a bow-tie, a pentagram (all turns
    alike but winding twice), a fold-back, a repeated consecutive vertex or
    collinear points.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)

    Raises
    ------
    ValueError
        Only for a wrong shape or NaN/inf.

    Examples
    --------
    >>> is_convex([(0, 0), (2, 0), (2, 1), (0, 1)])
    True
    >>> is_convex([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
    False
    """
    v = points(vertices, "vertices")
    if len(v) < 3:
        return False
    sin, cos = turn_sines(v)
    if not np.all(np.isfinite(sin)):
        return False  # a zero-length edge
    straight = np.abs(sin) <= COLLINEAR_TOL
    if np.any(straight & (cos < 0)) or straight.all():
        return False  # folds back, or all collinear
    turns = sin[~straight]
    if not (np.all(turns > 0) or np.all(turns < 0)):
        return False
    # All turns one way and one full turn in total: simple and convex.
    total = float(np.sum(np.arctan2(sin, cos)))
    return abs(abs(total) - 2.0 * math.pi) < 1e-6


def convex_pieces(vertices) -> list[np.ndarray]:
    """Split a simple polygon into strictly convex counter-clockwise pieces.

    A convex polygon is returned whole (only its collinear vertices dropped).
    A concave one is triangulated (GEOS constrained Delaunay, which adds no
    vertices) and the triangles are merged greedily across diagonals while the
    union stays convex (Hertel–Mehlhorn): at most ``2r + 1`` pieces for ``r``
    reflex vertices, and at most 4 times the minimum. Strictly convex merges are
    tried first and straight ones after, which keeps an L-shape at 2 pieces.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        Validated with :func:`validate_polygon`; either winding.

    Returns
    -------
    list of ndarray, shape (K, 2)
        Pieces that tile the polygon exactly (no overlaps, no gaps; their
        vertices are polygon vertices), each counter-clockwise with no collinear
        or repeated vertices, as ``pymunk.Poly`` needs: it takes the convex hull
        of what it is given.

    Examples
    --------
    >>> from shapemotion.geometry import polygon_area
    >>> L = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    >>> [len(p) for p in convex_pieces(L)], sum(polygon_area(p) for p in convex_pieces(L))
    ([4, 4], 3.0)
    """
    v = validate_polygon(vertices)
    if is_convex(v):
        return [drop_collinear(v)]
    return merged_pieces(v, triangle_indices(shapely.Polygon(v), v))


def merged_pieces(v: np.ndarray, tris: np.ndarray) -> list[np.ndarray]:
    """Convex CCW pieces from CCW triangles ``tris`` (T, 3) of vertices ``v`` (M, 2).

    The triangles are merged across diagonals while the union stays convex
    (Hertel–Mehlhorn, :func:`_hertel_mehlhorn`), then straight-on vertices are dropped.
    """
    faces = _hertel_mehlhorn(v, tris)
    # Drop straight-on vertices of all faces at once (merges across a diagonal
    # that meets the boundary straight leave one), then split into pieces.
    sizes = np.array([len(f) for f in faces])
    flat = np.fromiter(itertools.chain.from_iterable(faces), dtype=np.intp, count=sizes.sum())
    first = np.repeat(np.cumsum(sizes) - sizes, sizes)
    pos = np.arange(len(flat)) - first
    size = np.repeat(sizes, sizes)
    a = v[flat[first + (pos - 1) % size]]
    b = v[flat]
    c = v[flat[first + (pos + 1) % size]]
    ux, uy, wx, wy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1], c[:, 0] - b[:, 0], c[:, 1] - b[:, 1]
    sine = (ux * wy - uy * wx) / (np.hypot(ux, uy) * np.hypot(wx, wy))
    keep = ~((np.abs(sine) <= COLLINEAR_TOL) & (ux * wx + uy * wy > 0))
    kept = np.add.reduceat(keep, np.cumsum(sizes) - sizes)
    pieces = np.split(b[keep], np.cumsum(kept)[:-1])
    # A chain of nearly straight vertices may need a second look.
    return [
        piece if k == m else drop_collinear(piece)
        for piece, k, m in zip(pieces, kept, sizes, strict=True)
    ]


def triangle_indices(polygon, v: np.ndarray) -> np.ndarray:
    """CCW triangles of a shapely polygon (holes allowed) as indices into ``v`` (T, 3).

    GEOS's constrained Delaunay triangulation keeps every ring edge and adds no
    vertex, so each corner is one of ``v`` (the rings' vertices).
    """
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(polygon))
    corners = shapely.get_coordinates(tris).reshape(len(tris), 4, 2)[:, :3]
    index = {(x, y): k for k, (x, y) in enumerate(v.tolist())}
    try:
        t = np.array([[index[x, y] for x, y in tri] for tri in corners.tolist()], dtype=np.intp)
    except KeyError as exc:  # pragma: no cover - GEOS does not add vertices
        raise RuntimeError(f"triangulation added a vertex {exc.args[0]}") from exc
    p0, p1, p2 = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    signed = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (
        p2[:, 0] - p0[:, 0]
    )
    t[signed < 0] = t[signed < 0][:, ::-1]
    return t


def _hertel_mehlhorn(v: np.ndarray, tris: np.ndarray) -> list[list[int]]:
    """Merge CCW triangles across diagonals while the result stays convex.

    Half-edge ``h = 3 t + k`` runs from ``tris[t, k]`` to ``tris[t, k + 1]``.
    Merging two faces across a diagonal relinks four pointers, so the whole
    pass is linear in the number of triangles.
    """
    n_t = len(tris)
    org = tris.ravel()
    dst = np.roll(tris, -1, axis=1).ravel()
    h = np.arange(3 * n_t)
    nxt = (3 * (h // 3) + (h % 3 + 1) % 3).tolist()
    prv = (3 * (h // 3) + (h % 3 + 2) % 3).tolist()
    # twin of (u -> v) is (v -> u), found by sorting integer edge keys
    n = len(v)
    key = org.astype(np.int64) * n + dst
    order = np.argsort(key)
    want = dst.astype(np.int64) * n + org
    pos = np.clip(np.searchsorted(key[order], want), 0, len(key) - 1)
    twin = np.where(key[order][pos] == want, order[pos], -1)
    diagonals = np.flatnonzero(twin > h).tolist()
    twin = twin.tolist()
    org = org.tolist()
    dst = dst.tolist()
    xy = v.tolist()

    def sine(a: int, b: int, c: int) -> float:
        (ax, ay), (bx, by), (cx, cy) = xy[a], xy[b], xy[c]
        ux, uy, wx, wy = bx - ax, by - ay, cx - bx, cy - by
        return (ux * wy - uy * wx) / (math.hypot(ux, uy) * math.hypot(wx, wy))

    alive = [True] * (3 * n_t)
    for min_sine in (COLLINEAR_TOL, -COLLINEAR_TOL):  # strictly convex merges first
        for e in diagonals:
            if not alive[e]:
                continue
            t = twin[e]
            u, w = org[e], dst[e]
            # the boundary of the merged face at u: in along prv[e], out along nxt[t]
            if sine(org[prv[e]], u, dst[nxt[t]]) <= min_sine:
                continue
            if sine(org[prv[t]], w, dst[nxt[e]]) <= min_sine:
                continue
            nxt[prv[e]], prv[nxt[t]] = nxt[t], prv[e]
            nxt[prv[t]], prv[nxt[e]] = nxt[e], prv[t]
            alive[e] = alive[t] = False

    faces = []
    seen = [False] * (3 * n_t)
    for start in range(3 * n_t):
        if seen[start] or not alive[start]:
            continue
        face, e = [], start
        while not seen[e]:
            seen[e] = True
            face.append(org[e])
            e = nxt[e]
        faces.append(face)
    return faces

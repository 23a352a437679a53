"""Polygon validity: shape of the input, repeated vertices, zero area and self-intersection.

Every function takes vertices as an array of shape ``(M, 2)`` (float64 after
validation) and returns new arrays; nothing is modified in place. A polygon may
be written with or without a closing copy of its first vertex.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from shapemotion.errors import InputError
from shapemotion.motion.poses import as_points

__all__ = [
    "AREA_RTOL",
    "COLLINEAR_TOL",
    "as_point",
    "drop_collinear",
    "points",
    "polygon_area",
    "shoelace",
    "turn_sines",
    "validate_polygon",
]

#: has zero area: its orientation and moments are rounding noise.
AREA_RTOL = 1e-12
#: A turn whose |sine| is at most this is straight (a collinear vertex).
COLLINEAR_TOL = 1e-12


def as_point(value, name: str = "center") -> np.ndarray:
    """One finite point ``(x, y)`` as a float64 array of shape (2,), or a ValueError."""
    try:
        c = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected (x, y), got {value!r}") from exc
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise InputError(f"{name}: expected two finite numbers (x, y), got {value!r}")
    return c


def points(vertices, name: str) -> np.ndarray:
    """(M, 2) finite float64, without a closing duplicate of the first vertex."""
    arr = np.array(as_points(vertices, name))  # a copy: callers get new arrays
    if len(arr) >= 2 and np.array_equal(arr[0], arr[-1]):
        arr = arr[:-1]
    return arr


def _fmt(p) -> str:
    return f"({float(p[0])!r}, {float(p[1])!r})"


def shoelace(v: np.ndarray) -> float:
    # Shifting to the first vertex first avoids cancellation far from the origin.
    d = v - v[0]
    x, y = d[:, 0], d[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def turn_sines(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sine and cosine of the turn at every vertex (edge i-1 -> edge i).

    Zero-length edges give NaN.
    """
    e = np.roll(v, -1, axis=0) - v
    ep = np.roll(e, 1, axis=0)
    cross = ep[:, 0] * e[:, 1] - ep[:, 1] * e[:, 0]
    dot = ep[:, 0] * e[:, 0] + ep[:, 1] * e[:, 1]
    norm = np.hypot(ep[:, 0], ep[:, 1]) * np.hypot(e[:, 0], e[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        return cross / norm, dot / norm


def drop_collinear(v: np.ndarray) -> np.ndarray:
    """Drop vertices where the boundary goes straight on (|sin turn| <= tol, no fold)."""
    while len(v) > 3:
        sin, cos = turn_sines(v)
        straight = (np.abs(sin) <= COLLINEAR_TOL) & (cos > 0)
        if not straight.any():
            break
        v = v[~straight]
    return v


def polygon_area(vertices) -> float:
    """Signed shoelace area: positive when the vertices run counter-clockwise.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        A closing duplicate of the first vertex is allowed (it adds nothing).

    Returns
    -------
    float
        ``½ Σ (x_i y_{i+1} − x_{i+1} y_i)``; 0.0 for fewer than 3 vertices.

    Examples
    --------
    >>> polygon_area([(0, 0), (2, 0), (2, 1), (0, 1)])
    2.0
    >>> polygon_area([(0, 0), (0, 1), (2, 1), (2, 0)])
    -2.0
    """
    v = points(vertices, "vertices")
    return shoelace(v) if len(v) >= 3 else 0.0


def validate_polygon(vertices, name: str = "vertices") -> np.ndarray:
    """Check that ``vertices`` form a simple polygon and return it counter-clockwise.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        Either winding; a closing duplicate of the first vertex is dropped.
    name : str
        Argument name used in error messages.

    Returns
    -------
    ndarray, shape (M, 2)
        float64, counter-clockwise, starting at the same first vertex. Collinear
        vertices are kept.

    Raises
    ------
    ValueError
        For a wrong shape, NaN/inf, fewer than 3 distinct vertices, a repeated
        vertex, zero area (``|area| <= 1e-12 × max(width, height)²`` of the
        bounding box), or a self-intersection: two non-adjacent edges meeting,
        or two adjacent edges folding back onto each other.

    Notes
    -----
    Simplicity is decided by GEOS (``shapely.is_simple``, robust predicates): for
    10,000 vertices about 3 ms for a smooth outline and 0.15 s for a very spiky
    one. Only a failing polygon pays for locating the offending pair of edges
    (up to ~0.7 s at that size).

    Examples
    --------
    >>> validate_polygon([(0, 0), (0, 1), (1, 1), (1, 0)]).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> validate_polygon([(0, 0), (1, 1), (1, 0), (0, 1)])
    Traceback (most recent call last):
    ...
    shapemotion.errors.InputError: vertices: self-intersecting (edge 0-1 crosses edge 2-3)
    """
    v = points(vertices, name)
    m = len(v)
    if m < 3:
        raise InputError(f"{name}: a polygon needs at least 3 vertices, got {m}")

    # Repeated vertices, consecutive or not: sort the rows (stably) and compare
    # neighbours; report the earliest index that repeats an earlier vertex.
    order = np.lexsort((v[:, 1], v[:, 0]))
    s = v[order]
    same = np.all(s[1:] == s[:-1], axis=1)
    if same.any():
        distinct = m - int(same.sum())
        if distinct < 3:
            raise InputError(
                f"{name}: a polygon needs at least 3 distinct vertices, got {distinct}"
            )
        run_start = np.maximum.accumulate(np.where(np.r_[True, ~same], np.arange(m), 0))
        dup = np.flatnonzero(np.r_[False, same])
        j_all = order[dup]
        k = int(np.argmin(j_all))
        j, i = int(j_all[k]), int(order[run_start[dup[k]]])
        raise InputError(f"{name}[{j}]: repeats vertex {i} {_fmt(v[i])}")

    area = shoelace(v)
    size = float(np.max(np.ptp(v, axis=0)))
    if abs(area) <= AREA_RTOL * size * size:
        # A balanced bow-tie also has zero signed area: name its crossing instead.
        if not _collinear(v, size):
            _check_simple(v, name)
        raise InputError(f"{name}: zero area")

    _check_simple(v, name)
    if area < 0:
        v = np.concatenate([v[:1], v[:0:-1]])  # reverse, keeping vertex 0 first
    return v


def _collinear(v: np.ndarray, size: float) -> bool:
    d = v - v[0]
    far = d[np.argmax(np.hypot(d[:, 0], d[:, 1]))]
    u = far / math.hypot(far[0], far[1])
    return float(np.max(np.abs(d[:, 0] * u[1] - d[:, 1] * u[0]))) <= AREA_RTOL * size


def _edges_meet(v: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Whether edges ``i`` and ``j`` (from vertex k to k + 1) meet, by orientation signs.

    The pairs must have overlapping bounding boxes (collinear edges then overlap).
    """
    out = np.empty(len(i), dtype=bool)
    w = np.roll(v, -1, axis=0)

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    step = 1 << 18  # bounded memory for the millions of candidates of spiky polygons
    for s in range(0, len(i), step):
        a0, a1, b0, b1 = (
            v[i[s : s + step]],
            w[i[s : s + step]],
            v[j[s : s + step]],
            w[j[s : s + step]],
        )
        out[s : s + step] = (orient(a0, a1, b0) * orient(a0, a1, b1) <= 0) & (
            orient(b0, b1, a0) * orient(b0, b1, a1) <= 0
        )
    return out


def _check_simple(v: np.ndarray, name: str) -> None:
    m = len(v)
    # Adjacent edges share a vertex; they are bad only if they fold back. A
    # near-fold (tiny turn sine, reversing direction) is treated as a fold.
    sin, cos = turn_sines(v)
    fold = (np.abs(sin) <= COLLINEAR_TOL) & (cos < 0)
    if fold.any():
        i = int(np.flatnonzero(fold)[0])
        a, b = (i - 1) % m, (i + 1) % m
        raise InputError(f"{name}: self-intersecting (edge {a}-{i} folds back onto edge {i}-{b})")
    if shapely.is_simple(shapely.linearrings(v)):
        return
    # Not simple: find the first offending pair of edges for the message.
    segs = shapely.linestrings(np.stack([v, np.roll(v, -1, axis=0)], axis=1))
    i, j = shapely.STRtree(segs).query(segs)  # pairs with overlapping boxes
    gap = (j - i) % m
    keep = (i < j) & (gap != 1) & (gap != m - 1)
    i, j = i[keep], j[keep]
    # Screen with float orientation tests (fast, may err at the rounding level),
    # then confirm with GEOS's robust predicate, which alone is ~10× slower.
    likely = _edges_meet(v, i, j)
    found = None
    for sel in (likely, ~likely):
        confirmed = np.flatnonzero(shapely.intersects(segs[i[sel]], segs[j[sel]]))
        if len(confirmed):
            k = np.flatnonzero(sel)[confirmed]
            pairs = np.column_stack([i[k], j[k]])
            found = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))[0]]
            break
    if found is not None:
        ei, ej = int(found[0]), int(found[1])
        if shapely.crosses(segs[ei], segs[ej]):
            how = "crosses"
        elif shapely.touches(segs[ei], segs[ej]):
            how = "touches"
        else:
            how = "overlaps"
        raise InputError(
            f"{name}: self-intersecting (edge {ei}-{(ei + 1) % m} {how} edge {ej}-{(ej + 1) % m})"
        )
    # Adjacent edges meeting in more than their shared vertex (an exact fold
    # missed by the tolerance above).
    nxt = np.roll(segs, -1)
    dims = shapely.get_dimensions(shapely.intersection(segs, nxt))
    if (dims >= 1).any():
        i = int(np.flatnonzero(dims >= 1)[0])
        raise InputError(
            f"{name}: self-intersecting (edge {i}-{(i + 1) % m} folds back onto "
            f"edge {(i + 1) % m}-{(i + 2) % m})"
        )
    raise InputError(f"{name}: self-intersecting")

"""Polygon geometry: validation, exact area moments, the inertia ellipse and convex pieces.

Every function takes vertices as an array of shape ``(M, 2)`` (float64 after
validation) and returns new arrays; nothing is modified in place. A polygon may
be written with or without a closing copy of its first vertex.

The inertia ellipse (paper, Section 2 and Fig. 1) has the same second area
moments as the polygon: with ``λmax ≥ λmin`` the eigenvalues of the central
second-moment matrix divided by the area, ``a = 2·sqrt(λmax)`` and
``b = 2·sqrt(λmin)``, so Eq. (4) holds and Eq. (5) applies to the polygon.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely

from shapemotion._validate import number
from shapemotion.model import LIMITS, Box, Circle, Ellipse, PolygonShape, Segment
from shapemotion.motion.poses import as_points

__all__ = [
    "InertiaEllipse",
    "box_vertices",
    "convex_pieces",
    "ellipse_vertices",
    "inertia_ellipse",
    "is_convex",
    "outline",
    "polygon_area",
    "polygon_moments",
    "radius_max",
    "to_principal",
    "validate_polygon",
]

#: A polygon whose |area| is at most this times its squared bounding-box size
#: has zero area: its orientation and moments are rounding noise.
AREA_RTOL = 1e-12
#: A turn whose |sine| is at most this is straight (a collinear vertex).
COLLINEAR_TOL = 1e-12
#: Eigenvalues closer than this (relative) make the ellipse a disc: angle 0.
ISOTROPY_RTOL = 1e-9


# --------------------------------------------------------------------------- helpers


def _points(vertices, name: str) -> np.ndarray:
    """(M, 2) finite float64, without a closing duplicate of the first vertex."""
    arr = np.array(as_points(vertices, name))  # a copy: callers get new arrays
    if len(arr) >= 2 and np.array_equal(arr[0], arr[-1]):
        arr = arr[:-1]
    return arr


def _fmt(p) -> str:
    return f"({float(p[0])!r}, {float(p[1])!r})"


def _shoelace(v: np.ndarray) -> float:
    # Shifting to the first vertex first avoids cancellation far from the origin.
    d = v - v[0]
    x, y = d[:, 0], d[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _turn_sines(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def _drop_collinear(v: np.ndarray) -> np.ndarray:
    """Drop vertices where the boundary goes straight on (|sin turn| <= tol, no fold)."""
    while len(v) > 3:
        sin, cos = _turn_sines(v)
        straight = (np.abs(sin) <= COLLINEAR_TOL) & (cos > 0)
        if not straight.any():
            break
        v = v[~straight]
    return v


def _center(center, name: str = "center") -> np.ndarray:
    try:
        c = np.asarray(center, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected (x, y), got {center!r}") from exc
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise ValueError(f"{name}: expected two finite numbers (x, y), got {center!r}")
    return c


def _place(local: np.ndarray, center, angle) -> np.ndarray:
    c = _center(center)
    th = number(angle, "angle")
    co, si = math.cos(th), math.sin(th)
    x, y = local[:, 0], local[:, 1]
    return np.column_stack([c[0] + co * x - si * y, c[1] + si * x + co * y])


def _segments(segments, name: str = "segments") -> int:
    if isinstance(segments, bool) or not isinstance(segments, int | np.integer):
        raise ValueError(f"{name}: must be an integer, got {segments!r}")
    n = int(segments)
    if not 3 <= n <= LIMITS["segments"]:
        raise ValueError(f"{name}: must be in [3, {LIMITS['segments']}], got {n}")
    return n


def _area_preserving_scale(n: int) -> float:
    # An n-gon inscribed in a circle of radius r has area (n/2) r² sin(2π/n);
    # this factor on r makes it π r².
    step = 2.0 * math.pi / n
    return math.sqrt(step / math.sin(step))


# --------------------------------------------------------------------------- area, validation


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
    v = _points(vertices, "vertices")
    return _shoelace(v) if len(v) >= 3 else 0.0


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
    ValueError: vertices: self-intersecting (edge 0-1 crosses edge 2-3)
    """
    v = _points(vertices, name)
    m = len(v)
    if m < 3:
        raise ValueError(f"{name}: a polygon needs at least 3 vertices, got {m}")

    # Repeated vertices, consecutive or not: sort the rows (stably) and compare
    # neighbours; report the earliest index that repeats an earlier vertex.
    order = np.lexsort((v[:, 1], v[:, 0]))
    s = v[order]
    same = np.all(s[1:] == s[:-1], axis=1)
    if same.any():
        distinct = m - int(same.sum())
        if distinct < 3:
            raise ValueError(
                f"{name}: a polygon needs at least 3 distinct vertices, got {distinct}"
            )
        run_start = np.maximum.accumulate(np.where(np.r_[True, ~same], np.arange(m), 0))
        dup = np.flatnonzero(np.r_[False, same])
        j_all = order[dup]
        k = int(np.argmin(j_all))
        j, i = int(j_all[k]), int(order[run_start[dup[k]]])
        raise ValueError(f"{name}[{j}]: repeats vertex {i} {_fmt(v[i])}")

    area = _shoelace(v)
    size = float(np.max(np.ptp(v, axis=0)))
    if abs(area) <= AREA_RTOL * size * size:
        # A balanced bow-tie also has zero signed area: name its crossing instead.
        if not _collinear(v, size):
            _check_simple(v, name)
        raise ValueError(f"{name}: zero area")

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
    sin, cos = _turn_sines(v)
    fold = (np.abs(sin) <= COLLINEAR_TOL) & (cos < 0)
    if fold.any():
        i = int(np.flatnonzero(fold)[0])
        a, b = (i - 1) % m, (i + 1) % m
        raise ValueError(f"{name}: self-intersecting (edge {a}-{i} folds back onto edge {i}-{b})")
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
        raise ValueError(
            f"{name}: self-intersecting (edge {ei}-{(ei + 1) % m} {how} edge {ej}-{(ej + 1) % m})"
        )
    # Adjacent edges meeting in more than their shared vertex (an exact fold
    # missed by the tolerance above).
    nxt = np.roll(segs, -1)
    dims = shapely.get_dimensions(shapely.intersection(segs, nxt))
    if (dims >= 1).any():
        i = int(np.flatnonzero(dims >= 1)[0])
        raise ValueError(
            f"{name}: self-intersecting (edge {i}-{(i + 1) % m} folds back onto "
            f"edge {(i + 1) % m}-{(i + 2) % m})"
        )
    raise ValueError(f"{name}: self-intersecting")


# --------------------------------------------------------------------------- moments


def _raw_moments(d: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """Signed ∫1, ∫x, ∫y, ∫x², ∫xy, ∫y² over the polygon by Green's theorem."""
    x0, y0 = d[:, 0], d[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    c = x0 * y1 - x1 * y0
    return (
        float(np.sum(c)) / 2.0,
        float(np.sum((x0 + x1) * c)) / 6.0,
        float(np.sum((y0 + y1) * c)) / 6.0,
        float(np.sum((x0 * x0 + x0 * x1 + x1 * x1) * c)) / 12.0,
        float(np.sum((x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * c)) / 24.0,
        float(np.sum((y0 * y0 + y0 * y1 + y1 * y1) * c)) / 12.0,
    )


def polygon_moments(vertices) -> tuple[float, np.ndarray, np.ndarray]:
    """Area, centroid and central second-moment matrix per unit area of a polygon.

    Exact closed forms from Green's theorem, for either winding. The polygon is
    not checked for self-intersection (use :func:`validate_polygon` for that).

    Parameters
    ----------
    vertices : array_like, shape (M, 2)

    Returns
    -------
    area : float
        ``> 0`` whatever the winding.
    centroid : ndarray, shape (2,)
    cov : ndarray, shape (2, 2)
        ``[[mean x², mean xy], [mean xy, mean y²]]`` about the centroid: the
        central second area moments divided by the area. Its eigenvalues are
        ``a²/4`` and ``b²/4`` of the inertia ellipse (Eq. 4).

    Raises
    ------
    ValueError
        For a wrong shape, NaN/inf, fewer than 3 vertices or zero area.

    Examples
    --------
    >>> area, c, cov = polygon_moments([(0, 0), (2, 0), (2, 1), (0, 1)])
    >>> area, c.tolist(), (cov * 12).round(12).tolist()  # mean x² = w²/12
    (2.0, [1.0, 0.5], [[4.0, 0.0], [0.0, 1.0]])
    """
    v = _points(vertices, "vertices")
    if len(v) < 3:
        raise ValueError(f"vertices: a polygon needs at least 3 vertices, got {len(v)}")
    # Pass 1 about the vertex mean finds the centroid; pass 2 about the centroid
    # gets the second moments without the cancellation of ∫x²/A − cx².
    origin = v.mean(axis=0)
    s, sx, sy, *_ = _raw_moments(v - origin)
    size = float(np.max(np.ptp(v, axis=0)))
    if not abs(s) > AREA_RTOL * size * size:
        raise ValueError("vertices: zero area")
    centroid = origin + np.array([sx, sy]) / s
    s, sx, sy, sxx, sxy, syy = _raw_moments(v - centroid)
    # Dividing by the signed area makes the winding irrelevant.
    mx, my = sx / s, sy / s  # ~0: the residual of pass 1
    cov = np.array([[sxx / s - mx * mx, sxy / s - mx * my], [sxy / s - mx * my, syy / s - my * my]])
    return abs(s), centroid + np.array([mx, my]), cov


# --------------------------------------------------------------------------- inertia ellipse


@dataclass(frozen=True)
class InertiaEllipse:
    """The inertia ellipse of a polygon and its principal frame (paper, Fig. 1).

    Attributes
    ----------
    area : float
        Area of the polygon (> 0); it equals ``π a b`` only for an ellipse.
    centroid : tuple of float
        Area centroid, in the vertex frame.
    a, b : float
        Semi-axes, ``a = 2·sqrt(λmax) ≥ b = 2·sqrt(λmin) > 0`` (Eq. 4).
    e : float
        ``b / a`` in (0, 1].
    angle : float
        Direction of the major axis in the vertex frame, radians in (−π/2, π/2];
        exactly 0.0 when the eigenvalues agree to a relative 1e-9 (disc, square).
    """

    area: float
    centroid: tuple[float, float]
    a: float
    b: float
    e: float
    angle: float

    @property
    def offset(self) -> np.ndarray:
        """The principal frame as a pose in the vertex frame, ``(cx, cy, angle)``, shape (3,).

        A principal pose ``P`` corresponds to the vertex-frame pose
        ``compose(P, inverse(offset))``, and a vertex-frame pose ``V`` to the
        principal pose ``compose(V, offset)``.
        """
        return np.array([self.centroid[0], self.centroid[1], self.angle])

    def principal_vertices(self, vertices) -> np.ndarray:
        """``vertices`` in the principal frame; see :func:`to_principal`."""
        return to_principal(vertices, self)


def to_principal(vertices, ellipse: InertiaEllipse) -> np.ndarray:
    """Express vertex-frame points in the principal frame of ``ellipse``.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        Points in the vertex frame (any points, not only the polygon's).
    ellipse : InertiaEllipse

    Returns
    -------
    ndarray, shape (M, 2)
        ``R(−angle) (p − centroid)``: centroid at the origin, major axis along +x.

    Examples
    --------
    >>> ell = inertia_ellipse(box_vertices(2.0, 4.0))  # tall box: major axis along y
    >>> ell.angle == np.pi / 2, to_principal([(0.0, 2.0)], ell).round(12).tolist()
    (True, [[2.0, 0.0]])
    """
    p = as_points(vertices, "vertices")
    c, s = math.cos(ellipse.angle), math.sin(ellipse.angle)
    dx = p[:, 0] - ellipse.centroid[0]
    dy = p[:, 1] - ellipse.centroid[1]
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy])


def inertia_ellipse(vertices) -> InertiaEllipse:
    """The inertia ellipse of a simple polygon, concave or convex, either winding.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
        Validated with :func:`validate_polygon`.

    Returns
    -------
    InertiaEllipse
        ``a = 2·sqrt(λmax)``, ``b = 2·sqrt(λmin)`` with λ the eigenvalues of the
        central second-moment matrix per unit area, so that Eq. (5) gives the mean
        squared displacement of the polygon's points for any shape.

    Examples
    --------
    >>> ell = inertia_ellipse(box_vertices(4.0, 0.4, angle=0.3))
    >>> bool(np.isclose(ell.a, 2 * np.sqrt(16 / 12))), round(ell.angle, 12)
    (True, 0.3)
    """
    v = validate_polygon(vertices)
    area, centroid, cov = polygon_moments(v)
    p, q, r = cov[0, 0], cov[0, 1], cov[1, 1]
    if abs(q) <= 1e-14 * (p + r):
        q = 0.0  # rounding noise: axis-aligned shapes get exactly 0 or π/2
    mean, half_gap = 0.5 * (p + r), math.hypot(0.5 * (p - r), q)
    lmax, lmin = mean + half_gap, mean - half_gap
    c = (float(centroid[0]), float(centroid[1]))
    if 2.0 * half_gap <= ISOTROPY_RTOL * lmax:
        angle = 0.0  # no preferred axis: pick one deterministically
    else:
        angle = 0.5 * math.atan2(2.0 * q, p - r)
        if angle <= -0.5 * math.pi:  # atan2(-0.0, x < 0) is -π
            angle += math.pi
        # mean - half_gap loses ~(a/b)² relative digits in λmin for thin shapes;
        # the moments recomputed in the principal frame lose only ~a/b.
        frame = InertiaEllipse(area, c, 1.0, 1.0, 1.0, angle)
        pcov = polygon_moments(to_principal(v, frame))[2]
        lmax, lmin = float(pcov[0, 0]), float(pcov[1, 1])
    if not lmin > 0:
        raise ValueError(f"vertices: degenerate second moments (λmin = {lmin})")
    a, b = 2.0 * math.sqrt(lmax), 2.0 * math.sqrt(lmin)
    return InertiaEllipse(area, c, a, b, b / a, angle)


# --------------------------------------------------------------------------- convexity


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
    v = _points(vertices, "vertices")
    if len(v) < 3:
        return False
    sin, cos = _turn_sines(v)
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
    >>> L = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    >>> [len(p) for p in convex_pieces(L)], sum(polygon_area(p) for p in convex_pieces(L))
    ([4, 4], 3.0)
    """
    v = validate_polygon(vertices)
    if is_convex(v):
        return [_drop_collinear(v)]
    faces = _hertel_mehlhorn(v, _triangulate(v))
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
        piece if k == m else _drop_collinear(piece)
        for piece, k, m in zip(pieces, kept, sizes, strict=True)
    ]


def _triangulate(v: np.ndarray) -> np.ndarray:
    """Counter-clockwise triangles of a CCW simple polygon, as vertex indices (T, 3)."""
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(shapely.Polygon(v)))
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


# --------------------------------------------------------------------------- shapes


def box_vertices(w, h, center=(0.0, 0.0), angle=0.0) -> np.ndarray:
    """Corners of a ``w × h`` rectangle centred on ``center`` and turned by ``angle``.

    Parameters
    ----------
    w, h : float
        Width (along the box's own x) and height, > 0.
    center : array_like, shape (2,)
    angle : float
        Radians, counter-clockwise.

    Returns
    -------
    ndarray, shape (4, 2)
        Counter-clockwise, starting at the corner ``(−w/2, −h/2)`` (own frame).

    Examples
    --------
    >>> box_vertices(2, 1).tolist()
    [[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]]
    """
    hw, hh = 0.5 * number(w, "w", positive=True), 0.5 * number(h, "h", positive=True)
    local = np.array([[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]])
    return _place(local, center, angle)


def ellipse_vertices(a, b, segments=64, center=(0.0, 0.0), angle=0.0) -> np.ndarray:
    """An area-preserving polygon of the ellipse with semi-axes ``a`` (own x) and ``b``.

    Vertex ``k`` lies at parameter ``t = 2πk/n`` on the ellipse with radii scaled
    by ``sqrt((2π/n) / sin(2π/n))``, so the polygon's **area is exactly π a b**
    (an inscribed n-gon would have ``(n/2) a b sin(2π/n)``). Being an affine image
    of a regular n-gon, its second-moment matrix is diagonal with ratio ``a²:b²``,
    so its inertia ellipse has exactly ``e = b/a`` and semi-axes within
    ``O(1/n²)`` of ``a, b``.

    Parameters
    ----------
    a, b : float
        Semi-axes, > 0 (``a < b`` is allowed).
    segments : int
        Number of vertices, in ``[3, LIMITS["segments"]]``.
    center : array_like, shape (2,)
    angle : float
        Radians: direction of the ``a`` axis.

    Returns
    -------
    ndarray, shape (segments, 2)
        Counter-clockwise, vertex 0 on the ``+a`` axis.

    Examples
    --------
    >>> v = ellipse_vertices(2.0, 1.0, 16)
    >>> round(polygon_area(v) / np.pi, 12)
    2.0
    """
    a, b = number(a, "a", positive=True), number(b, "b", positive=True)
    n = _segments(segments)
    k = _area_preserving_scale(n)
    t = 2.0 * np.pi * np.arange(n) / n
    local = np.column_stack([k * a * np.cos(t), k * b * np.sin(t)])
    return _place(local, center, angle)


def _capsule(p, q, r: float, segments: int) -> np.ndarray:
    p, q = _center(p, "Segment.a"), _center(q, "Segment.b")
    d = q - p
    length = math.hypot(d[0], d[1])
    if length == 0.0:
        return ellipse_vertices(r, r, segments, p)
    # Each cap is half of an area-preserving 2m-gon of the disc, turned so that
    # its ends fall on the sides; the sides are then at distance r·scale.
    m = max(2, (segments + 1) // 2)
    rr = r * _area_preserving_scale(2 * m)
    heading = math.atan2(d[1], d[0])
    phi = heading - 0.5 * math.pi + np.pi * np.arange(m + 1) / m
    ring = np.cos(phi), np.sin(phi)
    cap_q = np.column_stack([q[0] + rr * ring[0], q[1] + rr * ring[1]])
    cap_p = np.column_stack([p[0] - rr * ring[0], p[1] - rr * ring[1]])
    return np.concatenate([cap_q, cap_p])


def outline(shape, segments: int = 64) -> np.ndarray:
    """The polygon of a model shape, with its center and angle applied.

    Parameters
    ----------
    shape : Box | PolygonShape | Ellipse | Circle | Segment
        A Segment must have ``radius > 0``: it becomes a capsule (a rectangle
        between two half-discs). A point-like Segment (``a == b``) is a disc.
    segments : int
        Vertices of a Circle polygon, and of the full disc whose halves cap a
        Segment (rounded up to even). An Ellipse uses its own ``segments``.
        Round shapes use area-preserving radii (see :func:`ellipse_vertices`).

    Returns
    -------
    ndarray, shape (M, 2)
        Counter-clockwise and simple.

    Raises
    ------
    ValueError
        For a Segment of radius 0 (it has no area) or invalid dimensions.
    TypeError
        For anything that is not a model shape.

    Examples
    --------
    >>> from shapemotion.model import Box
    >>> outline(Box((2.0, 1.0), center=(1.0, 0.0))).tolist()
    [[0.0, -0.5], [2.0, -0.5], [2.0, 0.5], [0.0, 0.5]]
    """
    if isinstance(shape, Box):
        if len(shape.size) != 2:
            raise ValueError(f"Box.size: expected (w, h), got {shape.size!r}")
        return box_vertices(shape.size[0], shape.size[1], shape.center, shape.angle)
    if isinstance(shape, PolygonShape):
        return validate_polygon(shape.vertices, "PolygonShape.vertices")
    if isinstance(shape, Ellipse):
        return ellipse_vertices(shape.a, shape.b, shape.segments, shape.center, shape.angle)
    if isinstance(shape, Circle):
        r = number(shape.radius, "Circle.radius", positive=True)
        return ellipse_vertices(r, r, segments, shape.center)
    if isinstance(shape, Segment):
        r = number(shape.radius, "Segment.radius")
        if not r > 0:
            raise ValueError(f"Segment.radius: must be > 0 for an outline (no area), got {r}")
        return _capsule(shape.a, shape.b, r, _segments(segments))
    raise TypeError(f"shape: expected Box, PolygonShape, Ellipse, Circle or Segment, got {shape!r}")


def radius_max(vertices, center=(0.0, 0.0)) -> float:
    """Largest distance of a vertex from ``center``.

    Parameters
    ----------
    vertices : array_like, shape (M, 2)
    center : array_like, shape (2,)

    Returns
    -------
    float

    Examples
    --------
    >>> radius_max([(3, 4), (1, 0)])
    5.0
    """
    p = as_points(vertices, "vertices")
    if len(p) == 0:
        raise ValueError("vertices: expected at least one point, got none")
    c = _center(center)
    return float(np.max(np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])))


def shape_bounds(shape) -> tuple[float, float, float, float, float, float]:
    """``(xmin, ymin, xmax, ymax, px, py)``: a box that contains the shape, and a point of it.

    Cheap (no outline is built) and conservative: it may be larger than the
    tight box, never smaller.
    """
    if isinstance(shape, Circle):
        (x, y), r = shape.center, shape.radius
        return x - r, y - r, x + r, y + r, x, y
    if isinstance(shape, Segment):
        (ax, ay), (bx, by), r = shape.a, shape.b, shape.radius
        return min(ax, bx) - r, min(ay, by) - r, max(ax, bx) + r, max(ay, by) + r, ax, ay
    if isinstance(shape, Box):
        (w, h), (x, y) = shape.size, shape.center
        c, sn = abs(math.cos(shape.angle)), abs(math.sin(shape.angle))
        hx, hy = 0.5 * (w * c + h * sn), 0.5 * (w * sn + h * c)
        return x - hx, y - hy, x + hx, y + hy, x, y
    if isinstance(shape, Ellipse):
        # the area-preserving polygon reaches at most 1.6 × the semi-axis (a triangle)
        (x, y), r = shape.center, 1.6 * max(shape.a, shape.b)
        return x - r, y - r, x + r, y + r, x, y
    v = np.asarray(shape.vertices, dtype=np.float64)
    lo, hi = v.min(axis=0), v.max(axis=0)
    return lo[0], lo[1], hi[0], hi[1], v[0, 0], v[0, 1]

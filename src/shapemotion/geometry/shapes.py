"""Every model shape as vertices, pymunk shapes and shapely geometry: the one dispatch.

The model has seven shape types (:data:`shapemotion.model.Shape`). Each is described
once here, in :data:`_KINDS`: its scenario-file name, its outline polygon and its
bounding box. Everything else (pymunk shapes, shapely geometry, convex parts, the
principal frame of a body) is built from those, so no other module needs to ask
which type a shape is.

pymunk and shapely are imported inside the functions that need them, so that
``import shapemotion`` (and the model) stays light.

Results are cached per shape (model shapes are frozen and hashable): a polygon is
validated and split once, however many stages of a run ask for it. Cached arrays
are read-only; copy one before changing it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shapemotion._validate import number
from shapemotion.errors import InputError
from shapemotion.geometry.cells import cell_bounds, cell_corners
from shapemotion.geometry.convex import convex_pieces, is_convex
from shapemotion.geometry.holes import holed_pieces, holed_polygon, keyhole_ring
from shapemotion.geometry.moments import InertiaEllipse, inertia_ellipse, to_principal
from shapemotion.geometry.validity import as_point, validate_polygon
from shapemotion.model import (
    DEFAULTS,
    LIMITS,
    Box,
    CellBlock,
    Circle,
    Ellipse,
    PolygonShape,
    PolygonWithHoles,
    Segment,
)

__all__ = [
    "ROUND_SEGMENTS",
    "BodyFrame",
    "body_frame",
    "box_vertices",
    "convex_parts",
    "ellipse_vertices",
    "outline",
    "piece_bound",
    "piece_count",
    "pymunk_shapes",
    "shape_bounds",
    "shapely_geometry",
    "type_name",
    "vertex_count",
]

#: Vertices of the area-preserving polygon standing for a Circle (and a capsule's
#: caps) in :func:`shapely_geometry`. Its area is exact to rounding and its boundary
#: stays within ``r·(2π/n)²/12 ≈ 2.0e-7·r`` of the true circle.
ROUND_SEGMENTS = 4096

#: Enough cache entries for every obstacle and prop of one scenario at the limits:
#: the cache then never holds more than a largest scenario, which a run holds anyway.
_CACHE_SIZE = LIMITS["obstacles"] + LIMITS["props"] + LIMITS["movers"]


def _place(local: np.ndarray, center, angle) -> np.ndarray:
    c = as_point(center)
    th = number(angle, "angle")
    co, si = math.cos(th), math.sin(th)
    x, y = local[:, 0], local[:, 1]
    return np.column_stack([c[0] + co * x - si * y, c[1] + si * x + co * y])


def _segments(segments, name: str = "segments") -> int:
    if isinstance(segments, bool) or not isinstance(segments, int | np.integer):
        raise InputError(f"{name}: must be an integer, got {segments!r}")
    n = int(segments)
    if not 3 <= n <= LIMITS["segments"]:
        raise InputError(f"{name}: must be in [3, {LIMITS['segments']}], got {n}")
    return n


def _area_preserving_scale(n: int) -> float:
    # An n-gon inscribed in a circle of radius r has area (n/2) r² sin(2π/n);
    # this factor on r makes it π r².
    step = 2.0 * math.pi / n
    return math.sqrt(step / math.sin(step))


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
    >>> from shapemotion.geometry import polygon_area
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
    p, q = as_point(p, "Segment.a"), as_point(q, "Segment.b")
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


# --------------------------------------------------------------------------- the dispatch


@dataclass(frozen=True)
class _Kind:
    """What differs between shape types; every public function below reads only this."""

    name: str  # the scenario-file ``type``
    outline: Callable  # (shape, segments) -> (M, 2) CCW polygon
    bounds: Callable  # shape -> (xmin, ymin, xmax, ymax, px, py)
    count: Callable = lambda shape: 0  # what the vertices or segments limit counts
    pymunk: Callable | None = None  # (shape, body) -> pymunk shapes; None: convex Polys
    convex: bool = False  # its outline is convex by construction (no split needed)
    pieces: Callable | None = None  # shape -> convex pieces; None: split the outline
    shapely: Callable | None = None  # shape -> shapely geometry; None: Polygon(outline)
    bound: Callable = lambda shape: 1  # at most this many convex pieces, cheaply

    @property
    def round(self) -> bool:
        """A Circle or Segment: pymunk has its own shape for it, shapely needs many vertices."""
        return self.pymunk is not None


def _box_outline(shape: Box, segments: int) -> np.ndarray:
    if len(shape.size) != 2:
        raise InputError(f"Box.size: expected (w, h), got {shape.size!r}")
    return box_vertices(shape.size[0], shape.size[1], shape.center, shape.angle)


def _polygon_outline(shape: PolygonShape, segments: int) -> np.ndarray:
    return validate_polygon(shape.vertices, "PolygonShape.vertices")


def _ellipse_outline(shape: Ellipse, segments: int) -> np.ndarray:
    return ellipse_vertices(shape.a, shape.b, shape.segments, shape.center, shape.angle)


def _circle_outline(shape: Circle, segments: int) -> np.ndarray:
    r = number(shape.radius, "Circle.radius", positive=True)
    return ellipse_vertices(r, r, segments, shape.center)


def _segment_outline(shape: Segment, segments: int) -> np.ndarray:
    r = number(shape.radius, "Segment.radius")
    if not r > 0:
        raise InputError(f"Segment.radius: must be > 0 for an outline (no area), got {r}")
    return _capsule(shape.a, shape.b, r, _segments(segments))


#: Area-preserving outlines of round shapes reach slightly beyond the radius: by this
#: factor at the default 64 segments (8e-4), less for more segments.
_ROUND_REACH = _area_preserving_scale(DEFAULTS["segments"])


def _circle_bounds(shape: Circle):
    (x, y), r = shape.center, shape.radius * _ROUND_REACH
    return x - r, y - r, x + r, y + r, x, y


def _segment_bounds(shape: Segment):
    (ax, ay), (bx, by), r = shape.a, shape.b, shape.radius * _ROUND_REACH
    return min(ax, bx) - r, min(ay, by) - r, max(ax, bx) + r, max(ay, by) + r, ax, ay


def _box_bounds(shape: Box):
    (w, h), (x, y) = shape.size, shape.center
    c, sn = abs(math.cos(shape.angle)), abs(math.sin(shape.angle))
    hx, hy = 0.5 * (w * c + h * sn), 0.5 * (w * sn + h * c)
    return x - hx, y - hy, x + hx, y + hy, x, y


def _ellipse_bounds(shape: Ellipse):
    # the area-preserving polygon reaches at most 1.6 × the semi-axis (a triangle)
    (x, y), r = shape.center, 1.6 * max(shape.a, shape.b)
    return x - r, y - r, x + r, y + r, x, y


def _polygon_bounds(shape: PolygonShape):
    v = np.asarray(shape.vertices, dtype=np.float64)
    lo, hi = v.min(axis=0), v.max(axis=0)
    return lo[0], lo[1], hi[0], hi[1], v[0, 0], v[0, 1]


def _circle_pymunk(shape: Circle, body) -> list:
    import pymunk

    r = number(shape.radius, "Circle.radius", positive=True)
    c = as_point(shape.center, "Circle.center")
    return [pymunk.Circle(body, r, offset=(float(c[0]), float(c[1])))]


def _segment_pymunk(shape: Segment, body) -> list:
    import pymunk

    r = _segment_radius(shape)
    a, b = as_point(shape.a, "Segment.a"), as_point(shape.b, "Segment.b")
    return [pymunk.Segment(body, (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), r)]


def _segment_radius(shape: Segment) -> float:
    r = number(shape.radius, "Segment.radius")
    if r < 0:
        raise InputError(f"Segment.radius: must be finite and >= 0, got {shape.radius!r}")
    return r


def _holed_outline(shape: PolygonWithHoles, segments: int) -> np.ndarray:
    holed_polygon(shape.shell, shape.holes, "PolygonWithHoles")
    return keyhole_ring(shape.shell, shape.holes)


def _holed_bounds(shape: PolygonWithHoles):
    return _polygon_bounds(PolygonShape(shape.shell))


def _holed_count(shape: PolygonWithHoles) -> int:
    return len(shape.shell) + sum(len(h) for h in shape.holes)


_KINDS: dict[type, _Kind] = {
    Box: _Kind("box", _box_outline, _box_bounds, convex=True),
    PolygonShape: _Kind(
        "polygon",
        _polygon_outline,
        _polygon_bounds,
        count=lambda shape: len(shape.vertices),
        bound=lambda shape: max(1, len(shape.vertices) - 2),
    ),
    # a triangulation of n vertices in h + 1 rings has n + 2h - 2 triangles
    PolygonWithHoles: _Kind(
        "polygon_with_holes",
        _holed_outline,
        _holed_bounds,
        count=_holed_count,
        pieces=lambda shape: holed_pieces(shape.shell, shape.holes, "PolygonWithHoles"),
        shapely=lambda shape: holed_polygon(shape.shell, shape.holes, "PolygonWithHoles"),
        bound=lambda shape: _holed_count(shape) + 2 * len(shape.holes) - 2,
    ),
    CellBlock: _Kind("cells", lambda shape, _: cell_corners(shape), cell_bounds, convex=True),
    Ellipse: _Kind(
        "ellipse",
        _ellipse_outline,
        _ellipse_bounds,
        count=lambda shape: int(shape.segments),
        convex=True,
    ),
    Circle: _Kind("circle", _circle_outline, _circle_bounds, pymunk=_circle_pymunk, convex=True),
    Segment: _Kind(
        "segment", _segment_outline, _segment_bounds, pymunk=_segment_pymunk, convex=True
    ),
}


def _kind(shape) -> _Kind:
    kind = _KINDS.get(type(shape))
    if kind is None:
        raise TypeError(
            "shape: expected Box, PolygonShape, Ellipse, Circle, Segment, PolygonWithHoles or "
            f"CellBlock, got {shape!r}"
        )
    return kind


def _cached(fn):
    """``functools.lru_cache`` for functions of a shape, bypassed for unhashable input.

    A shape built with lists instead of tuples cannot be a key; it is computed afresh.
    """
    cached = functools.lru_cache(maxsize=_CACHE_SIZE)(fn)

    @functools.wraps(fn)
    def wrapper(shape, *args, **kwargs):
        try:
            hash(shape)
        except TypeError:
            return fn(shape, *args, **kwargs)
        return cached(shape, *args, **kwargs)

    wrapper.cache_clear = cached.cache_clear
    wrapper.cache_info = cached.cache_info
    return wrapper


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False  # shared through the cache
    return a


# --------------------------------------------------------------------------- public


def type_name(shape) -> str:
    """The scenario-file ``type`` of a model shape.

    Examples
    --------
    >>> from shapemotion.model import PolygonShape
    >>> type_name(PolygonShape(((0, 0), (1, 0), (0, 1))))
    'polygon'
    """
    return _kind(shape).name


@_cached
def outline(shape, segments: int = DEFAULTS["segments"]) -> np.ndarray:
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
        Counter-clockwise and simple; read-only (cached per shape). A
        PolygonWithHoles gives its keyhole ring (:func:`~shapemotion.geometry.holes.
        keyhole_ring`, for drawing); its pieces and shapely geometry keep the holes.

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
    return _frozen(_kind(shape).outline(shape, segments))


def vertex_count(shape) -> int:
    """Vertices the file gives a polygon (or segments an ellipse); 0 for the others.

    What the ``vertices`` and ``segments`` limits count, without building anything.
    """
    return _kind(shape).count(shape)


@_cached  # culling and the overlap ask for every obstacle's box on every run
def shape_bounds(shape) -> tuple[float, float, float, float, float, float]:
    """``(xmin, ymin, xmax, ymax, px, py)``: a box that contains the shape, and a point of it.

    Cheap (no outline is built) and conservative: it may be larger than the
    tight box, never smaller, also for the outline polygons of round shapes with at
    least ``DEFAULTS["segments"]`` (64) vertices, which reach ~8e-4 r beyond r.

    Examples
    --------
    >>> from shapemotion.model import Box
    >>> shape_bounds(Box((2.0, 1.0), center=(1.0, 2.0)))
    (0.0, 1.5, 2.0, 2.5, 1.0, 2.0)
    """
    return _kind(shape).bounds(shape)


@_cached
def convex_parts(shape) -> tuple[np.ndarray, ...]:
    """Convex counter-clockwise pieces (world frame) that tile a shape with area.

    A Box, Ellipse, Circle or capsule is one piece (its outline); a polygon is
    split by :func:`shapemotion.geometry.convex.convex_pieces`. Read-only arrays.

    Raises
    ------
    ValueError
        For a Segment of radius 0 (no area) or invalid dimensions.

    Examples
    --------
    >>> from shapemotion.model import PolygonShape
    >>> L = PolygonShape(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)))
    >>> [len(p) for p in convex_parts(L)]
    [4, 4]
    """
    kind = _kind(shape)
    if kind.pieces is not None:
        return tuple(_frozen(p) for p in kind.pieces(shape))
    verts = outline(shape)
    if kind.convex or is_convex(verts):
        return (verts,)
    return tuple(_frozen(p) for p in convex_pieces(verts))


def piece_count(shape) -> int:
    """How many convex pieces :func:`pymunk_shapes` makes of a shape (1 but for polygons)."""
    return 1 if _kind(shape).round else len(convex_parts(shape))


def piece_bound(shape) -> int:
    """At most how many convex pieces a shape makes, without splitting it.

    Examples
    --------
    >>> from shapemotion.model import PolygonShape
    >>> piece_bound(PolygonShape(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2))))
    4
    """
    return _kind(shape).bound(shape)


def pymunk_shapes(shape, body) -> list:
    """pymunk shapes of a model shape on ``body``, in the body's coordinates.

    Circle -> ``pymunk.Circle`` (offset to its center), Segment -> ``pymunk.Segment``
    with its radius, and Box, PolygonShape, Ellipse -> one ``pymunk.Poly`` per convex
    piece: ``pymunk.Poly`` would silently take the convex hull of a concave polygon.

    Parameters
    ----------
    shape : Box | PolygonShape | Ellipse | Circle | Segment
    body : pymunk.Body
        Typically ``space.static_body`` with world coordinates.

    Returns
    -------
    list of pymunk.Shape
    """
    kind = _kind(shape)
    if kind.pymunk is not None:
        return kind.pymunk(shape, body)
    import pymunk

    return [pymunk.Poly(body, [tuple(q) for q in p.tolist()]) for p in convex_parts(shape)]


def shapely_geometry(shape, round_segments: int = ROUND_SEGMENTS):
    """A model shape as a shapely geometry in world coordinates.

    Box, PolygonShape and Ellipse become their :func:`outline` polygon (an Ellipse
    its own ``segments``-gon, area-preserving). A Circle, and a Segment with
    ``radius > 0`` (a capsule), use ``round_segments`` area-preserving vertices. A
    Segment of radius 0 is a LineString (a Point if ``a == b``): no area.

    Returns
    -------
    shapely Polygon, LineString or Point

    Examples
    --------
    >>> from shapemotion.model import Box
    >>> shapely_geometry(Box((2.0, 1.0), center=(1.0, 0.0))).area
    2.0
    """
    import shapely

    kind = _kind(shape)
    if kind.shapely is not None:
        return kind.shapely(shape)
    if kind.name == "segment" and _segment_radius(shape) == 0:
        a, b = as_point(shape.a, "Segment.a"), as_point(shape.b, "Segment.b")
        return shapely.Point(a) if np.array_equal(a, b) else shapely.LineString([a, b])
    return shapely.Polygon(outline(shape, round_segments) if kind.round else outline(shape))


@dataclass(frozen=True, eq=False)
class BodyFrame:
    """A body shape in its principal frame (paper, Fig. 1): computed once per shape.

    Attributes
    ----------
    ellipse : InertiaEllipse
        In the shape's own (vertex) frame; ``ellipse.offset`` is the principal frame.
    outline : ndarray, shape (M, 2)
        The outline in the principal frame (centroid at 0, major axis along +x).
    pieces : tuple of ndarray, shape (K, 2)
        Convex pieces of ``outline``, counter-clockwise.
    r_max : float
        Largest distance of an outline vertex from the centroid.
    """

    ellipse: InertiaEllipse
    outline: np.ndarray
    pieces: tuple[np.ndarray, ...]
    r_max: float


@_cached
def body_frame(shape) -> BodyFrame:
    """Inertia ellipse, principal outline and convex pieces of a body shape, cached.

    The loader, the denominator preflight and the run all ask for these; with the
    cache they are computed once per body.

    Raises
    ------
    ValueError
        For a degenerate shape (zero area, degenerate second moments).

    Examples
    --------
    >>> from shapemotion.model import Box
    >>> bf = body_frame(Box((4.0, 0.4)))
    >>> round(bf.ellipse.e, 12), bf.r_max == float(np.hypot(2.0, 0.2))
    (0.1, True)
    """
    verts = outline(shape)
    ell = inertia_ellipse(verts)
    local = _frozen(to_principal(verts, ell))
    pieces = tuple(_frozen(np.asarray(p, dtype=np.float64)) for p in convex_pieces(local))
    r_max = float(np.hypot(local[:, 0], local[:, 1]).max())
    return BodyFrame(ell, local, pieces, r_max)

"""Polygon geometry: validation, exact area moments, the inertia ellipse, convex pieces,
and the one place that turns model shapes into vertices, pymunk shapes and shapely geometry.

- :mod:`~shapemotion.geometry.validity`: simple-polygon checks and signed area.
- :mod:`~shapemotion.geometry.moments`: area moments and the inertia ellipse (Eq. 4).
- :mod:`~shapemotion.geometry.convex`: convexity and the split into convex pieces.
- :mod:`~shapemotion.geometry.holes`: polygons with holes (validity, convex pieces).
- :mod:`~shapemotion.geometry.cells`: occupancy-map cells as blocks (rectangles).
- :mod:`~shapemotion.geometry.shapes`: every model shape as an outline, pymunk shapes,
  shapely geometry, convex parts and (for bodies) its principal frame; cached per shape.

Every function takes vertices as an array of shape ``(M, 2)`` and returns new (or
read-only cached) arrays; nothing is modified in place.
"""

from shapemotion.geometry.cells import cell_blocks, cell_corners
from shapemotion.geometry.convex import convex_pieces, is_convex
from shapemotion.geometry.holes import holed_pieces, holed_polygon
from shapemotion.geometry.moments import (
    InertiaEllipse,
    inertia_ellipse,
    polygon_moments,
    radius_max,
    to_principal,
)
from shapemotion.geometry.shapes import (
    ROUND_SEGMENTS,
    BodyFrame,
    body_frame,
    box_vertices,
    convex_parts,
    ellipse_vertices,
    outline,
    piece_bound,
    piece_count,
    pymunk_shapes,
    shape_bounds,
    shapely_geometry,
    type_name,
    vertex_count,
)
from shapemotion.geometry.validity import polygon_area, validate_polygon

__all__ = [
    "ROUND_SEGMENTS",
    "BodyFrame",
    "InertiaEllipse",
    "body_frame",
    "box_vertices",
    "cell_blocks",
    "cell_corners",
    "convex_parts",
    "convex_pieces",
    "ellipse_vertices",
    "holed_pieces",
    "holed_polygon",
    "inertia_ellipse",
    "is_convex",
    "outline",
    "piece_bound",
    "piece_count",
    "polygon_area",
    "polygon_moments",
    "pymunk_shapes",
    "radius_max",
    "shape_bounds",
    "shapely_geometry",
    "to_principal",
    "type_name",
    "validate_polygon",
    "vertex_count",
]

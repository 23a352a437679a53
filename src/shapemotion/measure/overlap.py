"""Obstacles as shapely geometry, and the area of a swept region inside them."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from shapemotion.errors import InputError
from shapemotion.geometry import outline, shapely_geometry
from shapemotion.measure.swept import SweptRegion
from shapemotion.model import (
    Box,
    CellBlock,
    Circle,
    Ellipse,
    PolygonShape,
    PolygonWithHoles,
    Segment,
)

__all__ = ["ROUND_SEGMENTS", "obstacle_geometry", "swept_overlap_area"]

#: Vertices of the polygon of a Circle (and of the disc whose halves cap a
#: Segment) in :func:`obstacle_geometry`. The polygon is area-preserving, so a
#: circle's area is exact to rounding, and its boundary stays within
#: ``r·(2π/n)²/12 ≈ 2.0e-7·r`` of the true circle.
ROUND_SEGMENTS = 4096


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
            raise InputError(f"Segment.radius: must be a number, got {shape.radius!r}") from exc
        if not (math.isfinite(r) and r >= 0):
            raise InputError(f"Segment.radius: must be finite and >= 0, got {shape.radius!r}")
        if r == 0:
            pts = np.array([shape.a, shape.b], dtype=np.float64)
            if pts.shape != (2, 2) or not np.all(np.isfinite(pts)):
                raise InputError(f"Segment: expected finite a, b = (x, y), got {shape!r}")
            if np.array_equal(pts[0], pts[1]):
                return shapely.Point(pts[0])
            return shapely.LineString(pts)
        return shapely.Polygon(outline(shape, segments=ROUND_SEGMENTS))
    if isinstance(shape, Circle):
        return shapely.Polygon(outline(shape, segments=ROUND_SEGMENTS))
    if isinstance(shape, Box | PolygonShape | Ellipse):
        return shapely.Polygon(outline(shape))
    if isinstance(shape, PolygonWithHoles | CellBlock):
        return shapely_geometry(shape)  # holes kept
    raise InputError(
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
        raise InputError(f"region: expected a SweptRegion or a shapely geometry, got {region!r}")
    if isinstance(obstacle_geoms, BaseGeometry) or not isinstance(obstacle_geoms, Iterable):
        raise InputError(
            f"obstacle_geoms: expected an iterable of geometries, got {obstacle_geoms!r}"
        )
    geoms = []
    for i, g in enumerate(obstacle_geoms):
        if isinstance(g, BaseGeometry):
            geoms.append(g)
        elif isinstance(
            g, Box | PolygonShape | Ellipse | Circle | Segment | PolygonWithHoles | CellBlock
        ):
            geoms.append(obstacle_geometry(g))
        else:
            raise InputError(f"obstacle_geoms[{i}]: expected a shapely geometry, got {g!r}")
    if not geoms:
        return 0.0
    union = shapely.union_all(np.asarray(geoms, dtype=object))
    return float(shapely.intersection(geom, union).area)

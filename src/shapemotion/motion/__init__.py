"""Motions: poses, the interpolants of Eq. (25), the object-norm distance and the
weighted de Casteljau recursion. Pure numpy: no pymunk, no matplotlib, no I/O."""

from shapemotion.errors import DenominatorError
from shapemotion.motion.casteljau import casteljau, rational_bezier
from shapemotion.motion.distance import (
    object_norm_length,
    path_length,
    shape_distance,
    shape_distance_components,
)
from shapemotion.motion.interpolants import interpolants
from shapemotion.motion.poses import compose, inverse, relative, transform_points, vertices_at

__all__ = [
    "DenominatorError",
    "casteljau",
    "compose",
    "interpolants",
    "inverse",
    "object_norm_length",
    "path_length",
    "rational_bezier",
    "relative",
    "shape_distance",
    "shape_distance_components",
    "transform_points",
    "vertices_at",
]

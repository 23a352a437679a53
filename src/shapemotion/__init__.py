"""shapemotion: shape-dependent planar motions and their physical playback.

The math (pure numpy) imports without pymunk or matplotlib being loaded.
"""

from shapemotion._version import __version__
from shapemotion.casteljau import DenominatorError, casteljau, rational_bezier
from shapemotion.distance import (
    object_norm_length,
    path_length,
    shape_distance,
    shape_distance_components,
)
from shapemotion.interpolants import interpolants
from shapemotion.poses import compose, inverse, relative, transform_points, vertices_at

__all__ = [
    "DenominatorError",
    "__version__",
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

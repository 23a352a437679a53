"""Motions: poses, the interpolants of Eq. (25), the object-norm distance, the
weighted de Casteljau recursion, B-spline motions and motions through keyframes, each
with exact derivatives. Pure numpy: no pymunk, no matplotlib, no I/O (docs/math.md)."""

from shapemotion.errors import DenominatorError
from shapemotion.motion._checks import FRAMES
from shapemotion.motion.bspline import bspline, clamped_uniform_knots
from shapemotion.motion.casteljau import casteljau, rational_bezier
from shapemotion.motion.dispatch import KINDS, motion_poses
from shapemotion.motion.distance import (
    object_norm_length,
    path_length,
    shape_distance,
    shape_distance_components,
)
from shapemotion.motion.interpolants import interpolants
from shapemotion.motion.poses import compose, inverse, relative, transform_points, vertices_at
from shapemotion.motion.through import catmull_rom_tangents, through

__all__ = [
    "FRAMES",
    "KINDS",
    "DenominatorError",
    "bspline",
    "casteljau",
    "catmull_rom_tangents",
    "clamped_uniform_knots",
    "compose",
    "interpolants",
    "inverse",
    "motion_poses",
    "object_norm_length",
    "path_length",
    "rational_bezier",
    "relative",
    "shape_distance",
    "shape_distance_components",
    "through",
    "transform_points",
    "vertices_at",
]

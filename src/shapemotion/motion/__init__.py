"""Motions: poses, the interpolants of Eq. (25), the object-norm distance, the
weighted de Casteljau recursion, B-spline motions and motions through keyframes, each
with exact derivatives; the :class:`Motion` value over them and the table of kinds.
Pure numpy: no pymunk, no matplotlib, no I/O (docs/math.md)."""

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
from shapemotion.motion.kinds import Kind, kind_names, kind_row, register_kind, unregister_kind
from shapemotion.motion.poses import compose, inverse, relative, transform_points, vertices_at
from shapemotion.motion.through import catmull_rom_tangents, through
from shapemotion.motion.value import Motion

__all__ = [
    "FRAMES",
    "KINDS",
    "DenominatorError",
    "Kind",
    "Motion",
    "bspline",
    "casteljau",
    "catmull_rom_tangents",
    "clamped_uniform_knots",
    "compose",
    "interpolants",
    "inverse",
    "kind_names",
    "kind_row",
    "motion_poses",
    "object_norm_length",
    "path_length",
    "rational_bezier",
    "register_kind",
    "relative",
    "shape_distance",
    "shape_distance_components",
    "through",
    "transform_points",
    "unregister_kind",
    "vertices_at",
]

"""shapemotion: shape-dependent planar motions and their physical playback.

The math (pure numpy) imports without pymunk, shapely or matplotlib; the rest of
the public names load their modules on first use.
"""

from importlib import import_module

from shapemotion._version import __version__
from shapemotion.errors import DenominatorError, ScenarioError, ShapemotionError
from shapemotion.motion import (
    Motion,
    bspline,
    casteljau,
    compose,
    interpolants,
    inverse,
    object_norm_length,
    path_length,
    rational_bezier,
    relative,
    shape_distance,
    shape_distance_components,
    through,
    transform_points,
    vertices_at,
)

_LAZY = {
    "inertia_ellipse": "shapemotion.geometry",
    "convex_pieces": "shapemotion.geometry",
    "InertiaEllipse": "shapemotion.geometry",
    "load_scenario": "shapemotion.scenario",
    "scenario_from_dict": "shapemotion.scenario",
    "scenario_to_toml": "shapemotion.scenario",
    "Overrides": "shapemotion.model",
    "Scenario": "shapemotion.model",
    "run_scenario": "shapemotion.pipeline",
    "RunResult": "shapemotion.pipeline",
    "swept_region": "shapemotion.measure",
    "fit_motion": "shapemotion.fit",
    "FitResult": "shapemotion.fit",
    "SweptRegion": "shapemotion.measure",
}

__all__ = [
    "DenominatorError",
    "Motion",
    "ScenarioError",
    "ShapemotionError",
    "__version__",
    "bspline",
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
    "through",
    "transform_points",
    "vertices_at",
    *sorted(_LAZY),
]


def __getattr__(name):
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'shapemotion' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))

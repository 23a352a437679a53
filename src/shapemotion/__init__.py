"""shapemotion: shape-dependent planar motions and their physical playback.

The math (pure numpy) is importable without pymunk or matplotlib being loaded.
"""

from shapemotion._version import __version__
from shapemotion.poses import compose, inverse, relative, transform_points, vertices_at

__all__ = [
    "__version__",
    "compose",
    "inverse",
    "relative",
    "transform_points",
    "vertices_at",
]

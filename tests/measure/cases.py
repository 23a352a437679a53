"""Bodies and motions shared by the tests of shapemotion.measure."""

from __future__ import annotations

import numpy as np
import shapely

from shapemotion.motion.poses import vertices_at

L_SHAPE = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]  # area 3, notch [1,2]x[1,2]


def rect(w, h):
    return [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]


PLANK = rect(4.0, 0.2)  # half-length 2, half-width 0.1
SQUARE = rect(2.0, 2.0)  # half-side 1, half-diagonal sqrt(2)


def linear(p0, p1):
    """Constant-speed motion from pose p0 to pose p1 (theta blended linearly)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    return lambda s: p0 + np.asarray(s)[:, None] * (p1 - p0)


def spin(angle):
    return linear([0, 0, 0], [0, 0, angle])


def naive_area(vertices, poses) -> float:
    """The naive answer: union of the sampled polygons only."""
    return shapely.union_all(shapely.polygons(vertices_at(poses, vertices))).area


def polygon_disc(r, n):
    t = 2 * np.pi * np.arange(n) / n
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def wavy(s):
    """A curved path that turns the body by 60° on the way (paper-like)."""
    s = np.asarray(s)
    return np.column_stack([20 * s, 6 * s + 8 * np.sin(np.pi * s), -np.pi / 3 * s])


def wiggle(s):
    return np.column_stack([5 * s + np.sin(7 * s), 2 * np.sin(5 * s), 3 * np.sin(4 * s)])

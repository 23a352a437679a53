"""Shared tracks and shapes for the sim tests: hand-built straight (analytic) motions."""

from __future__ import annotations

import math

import numpy as np

from shapemotion import model
from shapemotion import sim as pb
from shapemotion.geometry import box_vertices

SQUARE = box_vertices(0.5, 0.5)  # side 0.5, centred: r_max = sqrt(2)/4
R_SQ = math.hypot(0.25, 0.25)
TOL = 1e-3  # absolute tolerance used throughout (about 0.0014 × the square's size)


def straight(p0, p1):
    """Constant-speed motion from pose p0 to pose p1 (theta blended linearly)."""
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    return lambda s: a + np.asarray(s, dtype=np.float64)[:, None] * (b - a)


def square(name, p0, p1, samples=11, tol=TOL):
    return pb.Track(name, (SQUARE,), R_SQ, straight(p0, p1), samples, tol)


def obstacle(name, shape):
    return model.Obstacle(name, shape)

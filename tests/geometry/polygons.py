"""Test polygons shared by the geometry tests: stars with a known kernel point, an L."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

L_SHAPE = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
SETTINGS = settings(max_examples=60, deadline=None)


def rotation(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def star(weights, radii, phase=0.0, center=(0.0, 0.0)) -> np.ndarray:
    """A polygon that is star-shaped about ``center`` (every angular gap < π)."""
    w = np.asarray(weights, dtype=float)
    ang = phase + 2 * np.pi * np.cumsum(w) / w.sum()
    r = np.asarray(radii, dtype=float)
    return np.column_stack([center[0] + r * np.cos(ang), center[1] + r * np.sin(ang)])


@st.composite
def star_polygons(draw, max_n: int = 24):
    """Random star-shaped polygons, mostly concave, with the kernel point they were built on.

    Gap weights in [0.6, 1] keep every angular gap below π for n ≥ 3, so the
    fan from the center is a triangulation and the polygon is simple.
    """
    n = draw(st.integers(3, max_n))
    weights = draw(st.lists(st.floats(0.6, 1.0), min_size=n, max_size=n))
    radii = draw(st.lists(st.floats(0.2, 2.0), min_size=n, max_size=n))
    phase = draw(st.floats(0, 2 * np.pi))
    center = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    return star(weights, radii, phase, center), center


def fan_mean(vertices, center, f) -> float:
    """Exact mean of a quadratic ``f(points (K, 2)) -> (K,)`` over a star polygon.

    Independent of Green's theorem: the fan of triangles from the kernel point,
    each integrated by the edge-midpoint rule, which is exact for degree 2.
    """
    v = np.asarray(vertices, dtype=float)
    c = np.asarray(center, dtype=float)
    p, q = v, np.roll(v, -1, axis=0)
    area = 0.5 * ((p[:, 0] - c[0]) * (q[:, 1] - c[1]) - (p[:, 1] - c[1]) * (q[:, 0] - c[0]))
    assert np.all(area > 0)
    mids = [(c + p) / 2, (p + q) / 2, (q + c) / 2]
    tri_mean = sum(f(m) for m in mids) / 3
    return float(np.sum(area * tri_mean) / np.sum(area))


def turn_sines(piece) -> np.ndarray:
    p = np.asarray(piece)
    e = np.roll(p, -1, axis=0) - p
    ep = np.roll(e, 1, axis=0)
    cross = ep[:, 0] * e[:, 1] - ep[:, 1] * e[:, 0]
    return cross / (np.linalg.norm(ep, axis=1) * np.linalg.norm(e, axis=1))

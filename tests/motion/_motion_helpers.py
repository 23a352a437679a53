"""Shared strategies and reference derivatives for the motion tests."""

from __future__ import annotations

import numpy as np

FRAMES = ("start", "world", "pair")


def random_control(rng, count, spread=3.0, turn=1.0):
    """A plausible motion: x increasing, y wandering, angles drifting (radians)."""
    x = np.cumsum(rng.uniform(0.5, spread, count))
    y = rng.uniform(-spread, spread, count)
    t = np.cumsum(rng.uniform(-turn, turn, count))
    return np.column_stack([x, y, t])


def random_knots(rng, count, degree, min_gap=0.03):
    """Clamped knots with interior knots at least ``min_gap`` apart (some repeated)."""
    inner_count = count - degree - 1
    while True:
        inner = np.sort(rng.uniform(min_gap, 1 - min_gap, inner_count))
        if inner_count == 0 or np.all(np.diff(np.r_[0, inner, 1]) >= min_gap):
            break
    if inner_count >= 2 and degree >= 2:
        inner[1] = inner[0]  # one double knot: multiplicity 2 <= degree
    return np.r_[np.zeros(degree + 1), inner, np.ones(degree + 1)]


def central_diff(f, s, h):
    """Fourth-order central difference of ``f`` (s -> (K, 3)): error O(h⁴)."""
    return (-f(s + 2 * h) + 8 * f(s + h) - 8 * f(s - h) + f(s - 2 * h)) / (12 * h)


def forward_diff(f, s, h):
    """Fourth-order one-sided (right) difference, for points where f' jumps."""
    return (
        -25 * f(s) + 48 * f(s + h) - 36 * f(s + 2 * h) + 16 * f(s + 3 * h) - 3 * f(s + 4 * h)
    ) / (12 * h)


def assert_rel(got, want, rel, what=""):
    """``|got − want| <= rel · max|want|`` per component (x, y, theta)."""
    scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
    err = np.abs(got - want).max(axis=0) / scale
    assert np.all(err <= rel), f"{what}: relative errors {err} > {rel}"

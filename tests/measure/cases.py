"""Bodies and motions shared by the tests of shapemotion.measure."""

from __future__ import annotations

import itertools
import math

import numpy as np
import shapely
from scipy.integrate import quad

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


# ---------------------------------------------------------------- closed forms


def plank_spin_area(half_len=2.0, half_w=0.1, turn=math.pi / 2) -> float:
    """A plank turning through ``turn`` (< π) about its centroid.

    At radius ρ the plank covers two opposite arcs of directions around its
    axis, |φ| <= α(ρ) = asin(w/ρ) (for l < ρ <= R = hypot(l, w) the arc loses
    its middle |φ| < acos(l/ρ), but turning through more than 2·acos(l/R)
    fills that gap). Turning through Φ widens each arc to Φ + 2α; the arcs are
    π apart, so the covered angle is c(ρ) = min(2π, 2Φ + 4α), and 2π for ρ <= w.
    Area = ∫_0^R ρ·c(ρ) dρ.
    """
    w, l = half_w, half_len
    big_r = math.hypot(l, w)

    def covered(rho):
        if rho <= w:
            return 2 * math.pi
        return min(2 * math.pi, 2 * turn + 4 * math.asin(w / rho))

    knots = [0.0, w, w * math.sqrt(2), l, big_r]
    pieces = itertools.pairwise(knots)
    return sum(quad(lambda r: r * covered(r), a, b, limit=200)[0] for a, b in pieces)


# A square of half-side 1 turning through 45° about its centre. For ρ <= 1
# it covers the whole circle of radius ρ. For 1 < ρ <= √2 it covers, near each
# corner, the directions with ρ|cos φ| <= 1 and ρ|sin φ| <= 1: an arc of width
# π/2 − 2·acos(1/ρ). The turn widens each of the four arcs by π/4, at most up
# to the π/2 between corners: c(ρ) = min(2π, 3π − 8·acos(1/ρ)), which is 2π up
# to ρ1 = sec(π/8). With ∫ρ·acos(1/ρ)dρ = F(ρ) = ρ²/2·acos(1/ρ) − √(ρ²−1)/2,
#   A = π·ρ1² + (3π/2)(2 − ρ1²) − 8[F(√2) − F(ρ1)],
#   F(√2) = π/4 − 1/2,  F(ρ1) = ρ1²·π/16 − tan(π/8)/2,
# and the ρ1² terms cancel: A = π + 4 − 4·tan(π/8) = π + 8 − 4√2 ≈ 5.48474.
SQUARE_45 = math.pi + 8 - 4 * math.sqrt(2)
# Through 90° or more every direction at every ρ <= √2 is covered (each corner
# arc widens by >= π/2): the disc of radius √2, area 2π.
SQUARE_90_PLUS = 2 * math.pi

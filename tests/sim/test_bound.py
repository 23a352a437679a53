"""The motion bound (sim.bound)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shapemotion import sim as pb
from sim.helpers import R_SQ, SQUARE, TOL, straight


def test_path_bound_covers_an_arc():
    # A point 1 from the frame origin while the frame turns by 2π in place travels
    # exactly 2π; the bound is r_max·|Δθ| whatever the step.
    t = pb.Track("spin", (SQUARE,), 1.0, straight((0, 0, 0), (0, 0, 2 * math.pi)), 2, TOL)
    assert pb.path_bound(t, [0.0], [1.0])[0] == pytest.approx(2 * math.pi)

    # The frame's origin on a circle of radius 2 (one turn): arc length 4π; chords
    # of a coarse step would give 0, the bound must not be below 4π (and its
    # safety margin, 3× the Richardson error estimate, stays within a few %).
    def circle(s):
        s = np.asarray(s, dtype=np.float64)
        return np.column_stack([2 * np.cos(2 * np.pi * s), 2 * np.sin(2 * np.pi * s), 0 * s])

    c = pb.Track("circle", (SQUARE,), R_SQ, circle, 2, TOL)
    b = pb.path_bound(c, [0.0], [1.0])[0]
    assert 4 * math.pi <= b <= 4 * math.pi * 1.03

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


def test_chord_bound_is_translation_plus_turn():
    # steps (0,0,0) -> (3,4,0.5) -> (3,4,-0.5): |Δd| = 5 then 0; r_max·|Δθ| = 2·0.5, then 2·1
    from shapemotion.sim.bound import chord_bound

    poses = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.5], [3.0, 4.0, -0.5]])
    assert chord_bound(poses, 2.0).tolist() == [6.0, 2.0]


def test_path_bound_counts_a_jump():
    # x jumps from 0 to 1 at s = 0.3: the chords of the step holding the jump never
    # shrink, so it is split down to MIN_STEP and the jump's full length is counted;
    # the step [0.5, 1] does not move at all.
    t = pb.Track(
        "jump",
        (SQUARE,),
        R_SQ,
        lambda s: np.column_stack([(np.asarray(s) > 0.3) * 1.0, 0 * s, 0 * s]),
        2,
        TOL,
    )
    b = pb.path_bound(t, [0.0, 0.5], [1.0, 1.0])
    assert b[0] >= 1.0 and b[1] == 0.0


def test_subdivide_cuts_only_the_steps_asked():
    # steps [0, 1] in 1 part and [1, 4] in 3: new parameters 2 and 3, steps 1..3 are new
    from shapemotion.sim.bound import subdivide

    s_new, inner, split = subdivide(np.array([0.0, 1.0, 4.0]), np.array([1, 3]))
    assert s_new.tolist() == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert inner.tolist() == [2, 3]
    assert split.tolist() == [False, True, True, True]

"""The swept-area bracket where a few steps' curvature bounds dominate its width.

A degree-6 rational Bézier with weights up to 3000 (e = 0.05, frame pair) races
through its ends: near s = 0 and s = 1 the body crosses a whole control leg in
about 1e-4 of s, so |p''| reaches ~7e9 there (~90 in the middle), and the
enclosure of a running weight nears zero on wide steps. Halving every step
leaves the bracket vacuous at the sample cap; halving only the dominant steps
(measure/bracket.py) must reach 1e-2 within 30 s.
"""

from __future__ import annotations

import math
import time

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from shapemotion.errors import DenominatorError
from shapemotion.measure import swept_region
from shapemotion.motion.kind_enclosure import motion_enclosure

DEG = math.pi / 180
CONTROL = [
    [0, 0, 0],
    [3, 2, 40 * DEG],
    [6, -1, 100 * DEG],
    [9, 3, 30 * DEG],
    [12, 0, -60 * DEG],
    [15, 2, 20 * DEG],
    [18, 0, 90 * DEG],
]
WEIGHTS = [1, 3000, 2, 500, 1, 3000, 1]
PLANK = [(-2, -0.2), (2, -0.2), (2, 0.2), (-2, 0.2)]


def test_the_steep_bezier_gets_a_bracket_within_1e_2_in_30_s():
    enc = motion_enclosure("bezier", CONTROL, e=0.05, weights=WEIGHTS, frame="pair")
    start = time.perf_counter()
    r = swept_region(PLANK, enc.poses_at, samples=101, bracket=enc, bracket_rtol=1e-2)
    elapsed = time.perf_counter() - start
    lower, upper = r.area_bounds
    assert r.area_bounds_met is True
    assert upper - lower <= 1e-2 * lower
    assert elapsed < 30.0
    # An independent estimate: the chord area on a grid graded towards both ends
    # (u⁴ spacing within 0.01 of them), where chords cut ~7e9·h²/8 of the path:
    # with ~60,000 samples its error is far below the bracket's ~0.5 width.
    u = np.linspace(0.0, 1.0, 20001)
    s = np.unique(np.r_[u, 0.01 * u**4, 1.0 - 0.01 * u**4])
    reference = swept_region(PLANK, enc.poses_at(s)).area
    assert lower <= reference <= upper


poses = st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-3, 3))


@settings(max_examples=8, deadline=None)
@given(st.lists(poses, min_size=2, max_size=5), st.floats(0.1, 1.0), st.integers(0, 2**31))
def test_local_halving_brackets_a_fine_reference(ctrl, e, seed):
    # the local refinement on its own (refine_bracket takes it only where uniform
    # halving stalls), from a 9-sample grid, against the chord area on 16,385 samples
    from shapemotion.measure.bracket import _refine_locally, _step_curvature

    w = np.exp(np.random.default_rng(seed).uniform(-1, 1, len(ctrl)))
    enc = motion_enclosure("bezier", np.array(ctrl), e=e, weights=w, frame="pair")
    body = np.array(PLANK, dtype=float)
    s = np.linspace(0.0, 1.0, 9)
    try:
        acc = _step_curvature(enc, s[:-1], s[1:], math.hypot(2, 0.2))
        lower, upper, _, met = _refine_locally(
            body, s, enc.poses_at(s), enc.poses_at, enc, math.hypot(2, 0.2), 1e-3, 65537, acc
        )
    except DenominatorError:
        return
    reference = swept_region(PLANK, enc.poses_at, samples=16385).area
    # the reference's own chord error is ~h² ≈ 4e-9 relative
    assert lower <= reference * (1 + 1e-7) and reference * (1 - 1e-7) <= upper
    assert not met or upper - lower <= 1e-3 * lower

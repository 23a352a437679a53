"""Tests of the proven swept-area bracket (shapemotion.measure.bracket).

Closed forms (worked in tests/measure/test_swept.py) must lie inside the bracket;
for random de Casteljau motions, an 8,193-sample chord area (error ~1e-8, far
below the bracket's 1e-3 width) must lie inside it too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from measure.cases import PLANK, SQUARE, SQUARE_45, plank_spin_area, rect
from shapemotion.errors import DenominatorError
from shapemotion.measure import swept_region
from shapemotion.motion.enclosure import CasteljauEnclosure

DEG = math.pi / 180


def bracketed(vertices, control, e=1.0, weights=None, frame="start", **kw):
    enc = CasteljauEnclosure(control, e=e, weights=weights, frame=frame)
    return swept_region(vertices, enc.poses_at, bracket=enc, **kw), enc


@pytest.mark.parametrize(
    ("vertices", "control", "exact"),
    [
        # 2 × 1 rectangle along x by 5 (e = 1: a straight line): 2 + 5·1 = 7.
        (rect(2, 1), [[0, 0, 0], [5, 0, 0]], 7.0),
        # the square of half-side 1 turning 45° about its centre (d ≡ 0 for any e)
        (SQUARE, [[0, 0, 0], [0, 0, math.pi / 4]], SQUARE_45),
        # the 4 × 0.2 plank turning a quarter turn about its centroid
        (PLANK, [[1, 2, 0], [1, 2, math.pi / 2]], plank_spin_area()),
    ],
)
@pytest.mark.parametrize("samples", [None, 101])
def test_closed_forms_lie_inside(vertices, control, exact, samples):
    r, _ = bracketed(vertices, control, e=0.4, samples=samples)
    lower, upper = r.area_bounds
    assert lower <= exact <= upper
    assert upper - lower <= 1e-3 * lower  # refined to the default bracket_rtol
    assert lower <= r.area <= upper


def test_refines_until_within_rtol():
    # 5 samples of a curved, turning motion: far too coarse for 1e-4, so the
    # bracket must refine its own grid; the width then meets the request.
    ctrl = [[2, 4, 0], [8, 15, -30 * DEG], [20, 10, -60 * DEG]]
    coarse, _ = bracketed(
        rect(4, 0.4), ctrl, e=0.1, weights=(1, 5, 1), samples=5, bracket_rtol=1e-4
    )
    lower, upper = coarse.area_bounds
    assert upper - lower <= 1e-4 * lower
    fine, _ = bracketed(rect(4, 0.4), ctrl, e=0.1, weights=(1, 5, 1), samples=16385)
    assert lower <= fine.area <= upper


poses = st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-3, 3))


@settings(max_examples=12)
@given(
    st.lists(poses, min_size=2, max_size=4),
    st.floats(0.1, 1.0),
    st.sampled_from(["start", "world"]),
    st.integers(0, 2**31),
)
def test_a_fine_reference_lies_inside(ctrl, e, frame, seed):
    ctrl = np.array(ctrl)
    w = np.exp(np.random.default_rng(seed).uniform(-1, 1, len(ctrl)))
    try:
        r, enc = bracketed(rect(2, 0.5), ctrl, e=e, weights=w, frame=frame)
    except DenominatorError:
        return
    lower, upper = r.area_bounds
    ref = swept_region(rect(2, 0.5), enc.poses_at, samples=8193)
    # the reference's own chord error is ~h² ≈ 1.5e-8 relative, far inside 1e-3
    assert lower <= ref.area * (1 + 1e-7) and ref.area * (1 - 1e-7) <= upper
    assert lower <= r.area <= upper


def test_bracket_needs_a_callable_and_a_positive_rtol():
    enc = CasteljauEnclosure([[0, 0, 0], [1, 0, 0]], e=1.0)
    with pytest.raises(ValueError, match="bracket"):
        swept_region(rect(1, 1), [[0, 0, 0], [1, 0, 0]], bracket=enc)
    with pytest.raises(ValueError, match="bracket_rtol"):
        swept_region(rect(1, 1), enc.poses_at, bracket=enc, bracket_rtol=0.0)
    assert swept_region(rect(1, 1), enc.poses_at).area_bounds is None


@pytest.mark.parametrize(
    ("kind", "frame", "extra"),
    [
        ("bspline", "start", {"degree": 2, "weights": [1, 2, 1, 0.5, 1]}),
        ("bspline", "pair", {"degree": 3}),
        ("through", "world", {}),
        ("through", "pair", {}),
    ],
)
def test_other_kinds_bracket_a_fine_reference(kind, frame, extra):
    # e = 0.3: a B-spline's velocity jumps at its knots, which the bracket must
    # not straddle. The reference is the chord area on 16,385 samples.
    from shapemotion.motion.kind_enclosure import motion_enclosure

    ctrl = [[0, 0, 0], [3, 2, 0.5], [6, 1, 1.5], [9, 3, 1.0], [12, 0, 2.0]]
    enc = motion_enclosure(kind, ctrl, e=0.3, frame=frame, **extra)
    region = swept_region(PLANK, enc.poses_at, bracket=enc)
    lower, upper = region.area_bounds
    reference = swept_region(PLANK, enc.poses_at, samples=16385).area
    assert lower <= reference <= upper
    assert lower <= region.area <= upper
    assert upper - lower <= 1e-3 * lower


def test_the_report_carries_the_bracket_around_the_swept_area(report_validator):
    import shapemotion as sm
    from conftest import SCENARIOS
    from shapemotion import report
    from shapemotion.errors import InputError

    sc = sm.load_scenario(SCENARIOS / "paper-two-poses.toml")
    rep = report.run_to_dict(sm.run_scenario(sc, swept_rtol=1e-2))
    report_validator.validate(rep)
    for m in rep["movers"]:
        lower, upper = m["swept_area_bounds"]
        assert lower <= m["swept_area"] <= upper
        assert upper - lower <= 1e-2 * lower
    with pytest.raises(InputError, match="swept_rtol"):
        sm.run_scenario(sc, swept_rtol=0.0)


# A 4e-6 × 4e-7 plank at (2, 4): its area, 1.6e-12, is far below the rounding
# allowance of the chord region's area (docs/math.md, "The swept-area bracket"),
# which scales with the squared distance from the origin and does not shrink as
# the grid is refined, so no grid under the sample cap can reach 1e-3.
TINY = [(-2e-6, -2e-7), (2e-6, -2e-7), (2e-6, 2e-7), (-2e-6, 2e-7)]
TINY_MOVE = [[2, 4, 0], [2 + 18e-6, 4 + 6e-6, -60 * DEG]]


def test_the_sample_cap_stopping_the_bracket_is_reported():
    from shapemotion.measure.bracket import AREA_ROUNDING

    r, _ = bracketed(TINY, TINY_MOVE, e=0.1)
    lower, upper = r.area_bounds
    assert r.area_bounds_met is False
    assert upper - lower > 1e-3 * lower  # the width target really is missed
    assert lower <= r.area <= upper
    # the allowance alone (4 body vertices, extent > 4) is wider than the target
    assert 1e-3 * r.area < AREA_ROUNDING * 4 * 16


def test_a_bracket_that_reaches_its_width_says_so():
    r, _ = bracketed(rect(2, 1), [[0, 0, 0], [5, 0, 0]], e=0.4, bracket_rtol=1e-4)
    lower, upper = r.area_bounds
    assert r.area_bounds_met is True
    assert upper - lower <= 1e-4 * lower
    assert (
        swept_region(rect(2, 1), lambda s: np.column_stack([5 * s, 0 * s, 0 * s])).area_bounds_met
        is None
    )


def _tiny_scenario(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(
        'name = "tiny"\n[[movers]]\nname = "speck"\n'
        'body = { type = "box", size = [4e-6, 4e-7] }\n'
        "poses = [[2, 4, 0], [2.000018, 4.000006, -60]]\ne = 0.1\nsamples = 11\n",
        encoding="utf-8",
    )
    return path


def test_the_report_says_when_the_cap_stopped_the_bracket(tmp_path, report_validator):
    import shapemotion as sm
    from conftest import SCENARIOS
    from shapemotion import report

    rep = report.run_to_dict(sm.run_scenario(sm.load_scenario(_tiny_scenario(tmp_path))))
    report_validator.validate(rep)
    (m,) = rep["movers"]
    assert m["swept_area_bounds_met"] is False
    note = "width target not met"
    assert note in report.to_text(rep) and note in report.to_markdown(rep)
    ok = report.run_to_dict(sm.run_scenario(sm.load_scenario(SCENARIOS / "paper-two-poses.toml")))
    assert [m["swept_area_bounds_met"] for m in ok["movers"]] == [True]
    assert note not in report.to_text(ok) and note not in report.to_markdown(ok)


def test_run_format_text_prints_the_note(tmp_path, capsys):
    from shapemotion.cli import main

    assert main(["run", str(_tiny_scenario(tmp_path)), "--format", "text"]) == 0
    assert "width target not met" in capsys.readouterr().out

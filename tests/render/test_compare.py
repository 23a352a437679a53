"""render.compare: compare.png from typed study records."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from render.support import PAPER_THREE, assert_figure, layout_problems, post_scenario
from shapemotion.model import Box, Mover
from shapemotion.render import compare
from shapemotion.render.compare import MotionTrace, StudyPoint, compare_png


def study_records():
    xs = np.linspace(0, 10, 50)
    points, traces = [], []
    for wts in ("1,1,1", "1,5,1"):
        for e in (0.1, 0.5, 1.0):
            bad = e == 1.0
            points.append(
                StudyPoint("plank", e, wts, "start", bad, -0.2 if bad else 0.3 + e, 70 + 10 * e)
            )
            traces.append(
                MotionTrace("plank", e, wts, bad, np.column_stack([xs, np.sin(xs / 3) * (1 + e)]))
            )
    points.append(StudyPoint("plank", 0.3, "1,0.25,1", "start", None, None, None))  # failed
    return points, traces


def with_a_second_mover(sc):
    """A crate that crosses the plank's path; no study row is about it."""
    crate = Mover("crate", Box((1.0, 1.0)), ((12.0, 2.0, 0.0), (12.0, 14.0, 0.5)), (1.0, 1.0))
    return dataclasses.replace(sc, movers=(*sc.movers, crate))


def test_compare_png_is_a_figure():
    points, traces = study_records()
    assert_figure(compare_png(points, traces, post_scenario(1.0)))


@pytest.mark.parametrize(
    ("size", "dpi"), [((1500, 520), 100), ((900, 400), 100), ((3000, 1000), 200)]
)
def test_compare_layout(size, dpi):
    points, traces = study_records()
    fig = compare.build_figure(points, traces, post_scenario(1.0), size=size, dpi=dpi)
    assert layout_problems(fig) == []


def test_panel_a_shows_the_other_movers():
    """The crate is drawn in panel (a): its path (x = 12 from y = 2 to 14) and its
    outlines at both ends, and the legend names it; the plank, which the rows are
    about, is not drawn a second time."""
    points, traces = study_records()
    sc = with_a_second_mover(post_scenario(1.0))
    ax = compare.build_figure(points, traces, sc).axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]
    assert len(lines) == 1
    x, y = lines[0].get_data()
    assert np.allclose(x, 12.0) and y.min() == pytest.approx(2.0) and y.max() == pytest.approx(14)
    ends = [c for c in ax.collections if len(c.get_paths()) == 2]
    assert len(ends) == 1
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("other movers" in t for t in labels)
    # Without the crate there is nothing to add.
    ax1 = compare.build_figure(points, traces, post_scenario(1.0)).axes[0]
    assert not [ln for ln in ax1.get_lines() if ln.get_linestyle() == ":"]


def test_motion_trace_shapes_its_path():
    t = MotionTrace("m", 0.5, "1,1", False, [[0, 0], [1, 2], [3, 4]])
    assert t.xy.shape == (3, 2) and t.xy.dtype == np.float64
    _ = PAPER_THREE

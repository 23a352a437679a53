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


# ---------------------------------------------------------------- drawn against what varies


def frames_study():
    """Two rows at one e that differ only in the frame; frame start collides."""
    xs = np.linspace(0, 10, 50)
    points = [
        StudyPoint("plank", 0.1, "1,1,1", "pair", False, 0.6, 25.6),
        StudyPoint("plank", 0.1, "1,1,1", "start", True, -0.2, 20.3),
    ]
    traces = [
        MotionTrace("plank", 0.1, "1,1,1", False, np.column_stack([xs, xs / 3]), frame="pair"),
        MotionTrace("plank", 0.1, "1,1,1", True, np.column_stack([xs, -xs / 3]), frame="start"),
    ]
    return points, traces


def _rgb(colour) -> tuple:
    from matplotlib.colors import to_rgb

    return tuple(round(c, 6) for c in to_rgb(colour))


def test_frames_study_colours_paths_by_frame_without_an_e_colour_bar():
    points, traces = frames_study()
    fig = compare.build_figure(points, traces, post_scenario(1.0))
    assert len(fig.axes) == 3  # no colour bar for the single e
    ax = fig.axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "frame pair" in legend and "frame start" in legend
    # the path that goes down (frame start) has the legend's colour for frame start
    by_label = {
        t.get_text(): h
        for t, h in zip(ax.get_legend().get_texts(), ax.get_legend().legend_handles, strict=True)
    }
    down = next(ln for ln in ax.get_lines() if ln.get_ydata()[-1] < -1)
    assert _rgb(down.get_color()) == _rgb(by_label["frame start"].get_color())
    assert _rgb(down.get_color()) != _rgb(by_label["frame pair"].get_color())
    assert "frame" in ax.get_title() and "coloured by e" not in ax.get_title()


def test_frames_study_plots_values_per_frame_not_against_a_degenerate_e():
    points, traces = frames_study()
    fig = compare.build_figure(points, traces, post_scenario(1.0))
    compare.F.layout(fig)
    for ax, want in ((fig.axes[1], [25.6, 20.3]), (fig.axes[2], [0.6, -0.2])):
        assert ax.get_xlabel() == "frame"
        ticks = [t.get_text().replace("\u00a0", " ") for t in ax.get_xticklabels()]
        assert ticks == ["frame pair", "frame start"]
        # each row's value sits at its frame's column
        got = {}
        for ln in ax.get_lines():
            for x, y in zip(*ln.get_data(), strict=True):
                got.setdefault(float(x), float(y))
        assert got.get(0.0) == pytest.approx(want[0]) and got.get(1.0) == pytest.approx(want[1])


def test_colliding_marker_has_its_series_colour():
    points, traces = frames_study()
    fig = compare.build_figure(points, traces, post_scenario(1.0))
    ax = fig.axes[1]
    crosses = [ln for ln in ax.get_lines() if ln.get_marker() == "x" and len(ln.get_xdata())]
    assert len(crosses) == 1
    handles = dict(zip(*reversed(ax.get_legend_handles_labels()), strict=True))
    assert _rgb(crosses[0].get_color()) == _rgb(handles["frame start"].get_color())
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("collided") for t in legend)


def _panel_pixels(fig, ax) -> np.ndarray:
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    bb = ax.get_window_extent()
    h = rgba.shape[0]
    return rgba[int(h - bb.y1) : int(h - bb.y0), int(bb.x0) : int(bb.x1)]


def test_identical_series_both_stay_visible():
    # two weight sets with equal values at every e: the second must not hide the first
    points = [
        StudyPoint("plank", e, wts, "start", False, 0.3 + e, 70 + 10 * e)
        for wts in ("1,1,1", "1,5,1")
        for e in (0.1, 0.5, 1.0)
    ]
    fig = compare.build_figure(points, [], post_scenario(1.0))
    px = _panel_pixels(fig, fig.axes[1]).astype(int)
    for name in ("blue", "orange"):
        want = np.array([int(compare.OI[name][i : i + 2], 16) for i in (1, 3, 5)])
        near = np.abs(px - want).sum(axis=-1) < 30
        assert near.sum() > 50, name


def test_e_study_keeps_e_axis_and_colour_bar():
    points, traces = study_records()
    fig = compare.build_figure(points, traces, post_scenario(1.0))
    assert len(fig.axes) == 4  # the e colour bar
    assert fig.axes[1].get_xlabel() == "e"
    assert "coloured by e" in fig.axes[0].get_title()

"""render.optimize_plot: optimize.png from runs and an EvaluationSeries."""

from __future__ import annotations

import numpy as np
import pytest

from render.support import assert_figure, layout_problems, post_scenario
from shapemotion.model import Overrides
from shapemotion.pipeline import run_scenario
from shapemotion.render import optimize_plot
from shapemotion.render.optimize_plot import EvaluationSeries, optimize_png


@pytest.fixture(scope="module")
def runs():
    return run_scenario(post_scenario(1.0)), run_scenario(post_scenario(1.0), Overrides(e=0.1))


def series():
    # Baseline infeasible (it hits the post), a denominator failure, then feasible points.
    return EvaluationSeries(
        [0, 1, 2, 3, 4], [80.0, None, 75.0, 72.5, float("nan")], [False, False, True, True, False]
    )


def test_series_stores_none_and_nan_as_nan():
    s = series()
    assert np.isnan(s.objective[[1, 4]]).all() and s.objective[2] == 75.0
    assert s.feasible.dtype == bool and s.index.dtype == np.int64


def test_series_lengths_must_agree():
    with pytest.raises(ValueError, match="one length"):
        EvaluationSeries([0, 1], [1.0], [True, True])


def test_optimize_png_is_a_figure(runs):
    base, best = runs
    kw = {"mover": "plank", "history": series(), "objective": "swept_area", "clearance": 0.1}
    assert_figure(optimize_png(baseline=base, best=best, **kw))
    assert_figure(optimize_png(baseline=base, best=None, **kw))


@pytest.mark.parametrize(
    ("size", "dpi"), [((1400, 600), 100), ((900, 500), 100), ((2800, 1200), 200)]
)
def test_optimize_layout_keeps_panel_a_readable(runs, size, dpi):
    """No title or legend over data or labels (panel (a)'s legend used to touch
    its x label), and panel (a) keeps at least half the figure's height."""
    base, best = runs
    fig = optimize_plot.build_figure(
        baseline=base,
        best=best,
        mover="plank",
        history=series(),
        objective="swept_area",
        clearance=0.1,
        size=size,
        dpi=dpi,
    )
    assert layout_problems(fig) == []
    assert fig.axes[0].get_position().height > 0.5


def test_best_feasible_so_far_is_a_running_minimum(runs):
    base, best = runs
    fig = optimize_plot.build_figure(
        baseline=base,
        best=best,
        mover="plank",
        history=series(),
        objective="swept_area",
        clearance=0.1,
    )
    (step,) = [ln for ln in fig.axes[1].get_lines() if ln.get_label() == "best feasible so far"]
    x, y = step.get_data()
    # feasible: 75 at 2 and 72.5 at 3 (evaluations 0 and 1 are infeasible)
    assert list(x) == [2, 3, 4] and list(y) == [75.0, 72.5, 72.5]


def _greyish(px: np.ndarray) -> np.ndarray:
    """Pixels that read as an obstacle: a mid grey, neither white nor a hue."""
    px = px.astype(int)
    return (px.max(axis=-1) - px.min(axis=-1) < 40) & (px.max(axis=-1) < 215)


def test_overlap_of_the_swept_regions_never_looks_like_an_obstacle(runs):
    """Sample the PNG at points inside both swept regions and outside every obstacle:
    they must not be grey (shaded regions used to blend to the obstacles' grey)."""
    import shapely

    base, best = runs
    fig = optimize_plot.build_figure(
        baseline=base,
        best=best,
        mover="plank",
        history=series(),
        objective="swept_area",
        clearance=0.1,
    )
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    ax = fig.axes[0]
    both = base.movers[0].swept.geometry.intersection(best.movers[0].swept.geometry)
    both = both.difference(shapely.Point(6.75, 8.3).buffer(0.6))  # away from the post
    assert both.area > 1.0
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = both.bounds
    pts = rng.uniform((x0, y0), (x1, y1), size=(4000, 2))
    pts = pts[shapely.contains_xy(both.buffer(-0.05), pts[:, 0], pts[:, 1])][:400]
    assert len(pts) >= 100
    pix = ax.transData.transform(pts)
    h = rgba.shape[0]
    sampled = rgba[(h - pix[:, 1]).astype(int), pix[:, 0].astype(int)]
    assert _greyish(sampled).mean() < 0.05
    # and the check does see grey: the post itself is sampled grey
    post = ax.transData.transform([[6.75, 8.3]])[0]
    assert _greyish(rgba[int(h - post[1]), int(post[0])][None])[0]


def test_swept_regions_are_told_apart_by_outline_and_hatch(runs):
    base, best = runs
    fig = optimize_plot.build_figure(
        baseline=base,
        best=best,
        mover="plank",
        history=series(),
        objective="swept_area",
        clearance=0.1,
    )
    swept = [p for p in fig.axes[0].patches if "swept region" in p.get_label()]
    assert len(swept) == 2
    hatches = {p.get_hatch() for p in swept}
    assert len(hatches) == 2 and None not in hatches
    assert all(p.get_facecolor()[3] == 0.0 for p in swept)  # no fill to blend


def test_keyframe_mover_legend_says_keyframes():
    from render.test_png import _keyframe_run

    run = _keyframe_run()
    fig = optimize_plot.build_figure(
        baseline=run,
        best=None,
        mover="bar",
        history=series(),
        objective="swept_area",
        clearance=0.1,
    )
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert "baseline keyframes" in labels
    assert not any("control" in t for t in labels)

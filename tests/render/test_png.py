"""render.png: the static figure of a run, its layout at many sizes, many obstacles."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from render.support import assert_figure, layout_problems, post_scenario
from shapemotion.model import Box, Circle, Mover, Obstacle, Scenario
from shapemotion.pipeline import run_scenario
from shapemotion.render import png
from shapemotion.render.png import render_png


def test_png_is_a_non_blank_figure(hit):
    data = render_png(hit, size=(360, 280))
    assert_figure(data, (360, 280))
    a = np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))
    # The touched post is vermillion; the path is drawn in the mover's blue.
    assert np.all(np.abs(a.astype(int) - (213, 94, 0)) <= 2, axis=-1).sum() > 20
    assert np.all(np.abs(a.astype(int) - (0, 114, 178)) <= 2, axis=-1).sum() > 20


def test_png_without_measures():
    res = run_scenario(post_scenario(0.3), measures=False)
    assert_figure(render_png(res, size=(300, 240)), (300, 240))


@pytest.mark.parametrize(
    ("size", "dpi"),
    [
        ((400, 300), 100),
        ((900, 700), 100),
        ((4096, 4096), 1200),
        ((1600, 400), 100),
        ((300, 900), 100),
        ((4096, 2048), 100),
        ((640, 480), 300),
    ],
)
def test_png_title_and_legend_inside_the_canvas_and_off_the_data(hit, size, dpi):
    fig = png.build_figure(hit, size=size, dpi=dpi)
    assert layout_problems(fig) == []
    ax = fig.axes[0]
    # Equal scales survive the layout.
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    bb = ax.get_window_extent()
    assert (x1 - x0) / bb.width == pytest.approx((y1 - y0) / bb.height, rel=1e-3)


@pytest.mark.parametrize(("size", "dpi"), [((16, 16), 100), ((200, 150), 100), ((100, 80), 1200)])
def test_png_too_small_for_a_legend_keeps_the_data(hit, size, dpi):
    """Thumbnails leave out the legend (and the title where it cannot fit)
    rather than squeezing the axes to nothing or cutting text."""
    fig = png.build_figure(hit, size=size, dpi=dpi)
    assert layout_problems(fig) == []
    assert not fig.legends
    assert_figure(png.render_png(hit, size=size, dpi=dpi), size, min_colours=3)


def test_png_equal_scales_show_everything(hit):
    """Every bound of the scene lies inside the axes' limits."""
    from shapemotion.render.scene import Scene

    fig = png.build_figure(hit, size=(500, 500), dpi=100)
    layout_problems(fig)  # draws it
    x0, x1, y0, y1 = Scene(hit).bounds()
    ax = fig.axes[0]
    assert ax.get_xlim()[0] <= x0 and ax.get_xlim()[1] >= x1
    assert ax.get_ylim()[0] <= y0 and ax.get_ylim()[1] >= y1


def many_posts(n: int) -> Scenario:
    """A plank passing above a 200-column field of n small circles."""
    k = np.arange(n)
    posts = tuple(
        Obstacle(f"p{i}", Circle((0.2 * (i % 200), -2.0 - 0.2 * (i // 200)), 0.05)) for i in k
    )
    plank = Mover("plank", Box((4.0, 0.4)), ((0.0, 2.0, 0.0), (40.0, 2.0, 0.0)), (1.0, 1.0))
    return Scenario("posts", (plank,), posts)


@pytest.mark.slow
def test_png_with_20000_obstacles_draws_them():
    """20,000 posts make a whole figure. Their speed (one collection, not 45 s of one
    patch each) is benchmarks/render.py's to measure, and the structure is
    test_obstacles_are_one_collection_each_kind's: a timed test fails on a loaded machine."""
    res = run_scenario(many_posts(20_000), measures=False)
    data = render_png(res, size=(900, 700))
    assert_figure(data, (900, 700), min_colours=10)


def test_obstacles_are_one_collection_each_kind(hit):
    from matplotlib.collections import PolyCollection

    res = run_scenario(many_posts(300), measures=False)
    ax = png.build_figure(res, size=(400, 300)).axes[0]
    assert len(ax.patches) == 0  # no patch per obstacle
    polys = [
        c for c in ax.collections if isinstance(c, PolyCollection) and len(c.get_paths()) == 300
    ]
    assert len(polys) == 1


def test_touched_thin_wall_gets_a_wide_vermillion_edge():
    plank = Mover("plank", Box((4.0, 0.4)), ((0.0, 0.0, 0.0), (20.0, 0.0, 0.0)), (1.0, 1.0))
    walls = (
        Obstacle("thin", Box((0.01, 6.0), center=(10.0, 0.0))),
        Obstacle("far", Box((0.01, 6.0), center=(30.0, 0.0))),
    )
    res = run_scenario(Scenario("thin", (plank,), walls), measures=False)
    ax = png.build_figure(res, size=(500, 300)).axes[0]
    (coll,) = [c for c in ax.collections if len(c.get_paths()) == 2]
    edges = coll.get_edgecolors()
    widths = coll.get_linewidths()
    assert np.allclose(edges[0][:3], (213 / 255, 94 / 255, 0), atol=0.01)  # hit: vermillion
    assert widths[0] >= 2.0 and widths[1] < widths[0]
    assert not np.allclose(edges[1][:3], edges[0][:3])


def test_thin_wall_contact_marker_is_drawn_on_the_wall():
    # Issue 12: the marker of thin-wall.toml's contact was drawn 0.27 to the right of
    # the 0.01-thick wall (x in [5.945, 5.955]). The drawn marker must sit on the wall.
    from conftest import SCENARIOS
    from shapemotion.render.png import build_figure
    from shapemotion.scenario import load_scenario

    res = run_scenario(load_scenario(SCENARIOS / "thin-wall.toml"), measures=False)
    fig = build_figure(res)
    ax = fig.axes[0]
    marks = [a for a in ax.collections + ax.lines if a.get_label() == "contact points"]
    assert len(marks) == 1
    art = marks[0]
    xy = np.asarray(art.get_offsets() if hasattr(art, "get_offsets") else art.get_xydata())
    assert xy.shape[0] >= 1
    assert np.all((xy[:, 0] >= 5.945 - 1e-9) & (xy[:, 0] <= 5.955 + 1e-9))


# ---------------------------------------------------------------- a keyframe motion's words


def _keyframe_run():
    from shapemotion.model import Box, Mover, Scenario
    from shapemotion.pipeline import run_scenario

    m = Mover(
        "bar",
        Box((2.0, 0.2)),
        ((0.0, 0.0, 0.0), (3.0, 1.0, 0.5), (6.0, 0.0, 1.0)),
        (1.0, 1.0, 1.0),
        e=0.2,
        motion="through",
    )
    return run_scenario(Scenario(name="keys", movers=(m,)))


def test_keyframe_motion_is_not_called_a_control_polygon_nor_given_weights():
    from shapemotion.render import png

    fig = png.build_figure(_keyframe_run())
    texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    texts.append(fig.axes[0].get_title().replace("\n", " "))
    joined = " | ".join(texts)
    assert "keyframes" in joined
    assert "control polygon" not in joined and "weights" not in joined


def test_gif_legend_names_keyframes_for_a_keyframe_motion():
    from shapemotion.render import gif_legend
    from shapemotion.render.scene import Scene

    labels = [it.label for it in gif_legend.items(Scene(_keyframe_run()))]
    assert "keyframes" in labels and "control poses" not in labels


# ---------------------------------------------------------------- tick labels on thumbnails


def _tick_label_boxes(fig):
    """Drawn tick labels and axis labels of the run's axes, as window boxes."""
    r = fig.canvas.get_renderer()
    ax = fig.axes[0]
    box = ax.get_window_extent(r)
    ticks = []
    for t in ax.get_xticklabels() + ax.get_yticklabels():
        if not (t.get_visible() and t.get_text()):
            continue
        bb = t.get_window_extent(r)
        cx, cy = (bb.x0 + bb.x1) / 2, (bb.y0 + bb.y1) / 2
        if box.x0 - 1 <= cx <= box.x1 + 1 or box.y0 - 1 <= cy <= box.y1 + 1:
            ticks.append(bb)
    labels = [a.label.get_window_extent(r) for a in (ax.xaxis, ax.yaxis) if a.label.get_text()]
    return ticks, labels


def _overlap(a, b) -> bool:
    return min(a.x1, b.x1) - max(a.x0, b.x0) > 1 and min(a.y1, b.y1) - max(a.y0, b.y0) > 1


@pytest.mark.parametrize(
    ("size", "dpi"), [((60, 50), 100), ((40, 40), 100), ((90, 70), 100), ((200, 150), 300)]
)
def test_tiny_png_tick_labels_do_not_spill(hit, size, dpi):
    from shapemotion.render import figure as F

    fig = png.build_figure(hit, size=size, dpi=dpi)
    F.layout(fig)
    ticks, labels = _tick_label_boxes(fig)
    canvas = fig.bbox
    for bb in ticks:
        assert bb.x0 >= canvas.x0 - 1 and bb.x1 <= canvas.x1 + 1
        assert bb.y0 >= canvas.y0 - 1 and bb.y1 <= canvas.y1 + 1
    boxes = ticks + labels
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert not _overlap(a, b)


def test_tick_labels_kept_where_they_fit(hit):
    from shapemotion.render import figure as F

    fig = png.build_figure(hit, size=(900, 700))
    F.layout(fig)
    ticks, labels = _tick_label_boxes(fig)
    assert len(ticks) >= 6 and len(labels) == 2

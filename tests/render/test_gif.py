"""render.gif: frames, palette, timing, contacts, trail, legend, chunked encoding."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from PIL import Image, ImageDraw

from render.support import DEG, frames_rgb, has, mask, post_scenario, rgb_codes
from shapemotion.errors import LimitError
from shapemotion.model import Box, Mover, Obstacle, Scenario, Segment
from shapemotion.pipeline import run_scenario
from shapemotion.render import gif
from shapemotion.render.gif import render_gif
from shapemotion.render.palette import GIF_COLOURS, palette_rows
from shapemotion.render.scene import Scene

FRAMES = 41  # s = k/40: frames 10 and 11 (s = 0.25, 0.275) fall inside the contact


@pytest.fixture(scope="module")
def hit_gif(hit):
    return render_gif(hit, frames=FRAMES, fps=20, size=(240, 200), progress=False)


def durations(data: bytes) -> list[int]:
    im = Image.open(io.BytesIO(data))
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        out.append(im.info["duration"])
    return out


def test_gif_frame_count_size_and_timing(hit_gif):
    im = Image.open(io.BytesIO(hit_gif))
    assert im.format == "GIF"
    assert im.n_frames == FRAMES
    assert im.size == (240, 200)
    assert durations(hit_gif) == [50] * FRAMES  # 20 fps: 5 cs each, exactly
    assert im.info["loop"] == 0
    assert frames_rgb(hit_gif).shape == (FRAMES, 200, 240, 3)


@pytest.mark.parametrize(("frames", "fps"), [(120, 30), (50, 50), (7, 7), (10, 24)])
def test_gif_plays_for_frames_over_fps(hit, frames, fps):
    # 120 frames at 30 fps are 4.00 s: 400 cs, from delays of 3 and 4 cs (33.3 ms
    # average), where one rounded delay of 30 ms would give 3.6 s.
    # Wide enough for the caption, so no two frames are equal (Pillow merges those).
    data = render_gif(hit, frames=frames, fps=fps, size=(200, 120), progress=False)
    d = np.array(durations(data))
    assert np.all(d % 10 == 0)  # whole centiseconds
    assert abs(d.sum() / 1000.0 - frames / fps) <= 0.01
    ideal = 1000.0 / fps
    assert np.all((d >= math.floor(ideal / 10) * 10) & (d <= math.ceil(ideal / 10) * 10))


@pytest.mark.parametrize("fps", [51, 60, 100])
def test_gif_refuses_fps_above_50(hit, fps):
    with pytest.raises(LimitError, match=r"fps: at most 50 .*centiseconds"):
        render_gif(hit, frames=3, fps=fps, size=(48, 48), progress=False)


def test_gif_palette_is_the_fixed_palette(hit_gif):
    im = Image.open(io.BytesIO(hit_gif))
    pal = np.asarray(im.getpalette(), dtype=np.uint8).reshape(-1, 3)
    rows = np.asarray(palette_rows(), dtype=np.uint8)
    assert len(rows) == GIF_COLOURS
    assert np.array_equal(pal[: len(rows)], rows)
    # Every pixel of every frame is a palette colour: no dithering, no blending.
    assert np.isin(np.unique(rgb_codes(frames_rgb(hit_gif))), rgb_codes(rows)).all()


def test_gif_frames_differ(hit_gif):
    f = frames_rgb(hit_gif)
    for k in range(1, len(f)):
        assert not np.array_equal(f[k], f[k - 1]), k


def test_gif_scene_colours_are_exact(hit_gif):
    f = frames_rgb(hit_gif)
    for k in (0, FRAMES // 2, FRAMES - 1):
        for name in ("mover", "obstacle", "control", "prop", "text", "axes"):
            assert has(f[k], name), (k, name)
    assert has(f[-1], "trail")


def test_legend_explains_every_mark(hit):
    """Below the axes, in every frame: a swatch of each scene colour (the yellow
    axis cross, the ghost outlines, the contact highlight among them)."""
    size = (480, 420)
    anim = gif.Animation(Scene(hit), np.linspace(0, 1, 3), size, 100)
    assert anim.legend is not None
    labels = [it.label for row in anim.legend.rows for _, it in row]
    assert {
        "plank",
        "control poses",
        "principal axes (a, b)",
        "obstacle",
        "obstacle in contact",
        "contact point",
        "prop",
    } <= set(labels)
    f = frames_rgb(render_gif(hit, frames=3, size=size, progress=False))
    top = anim.raster.axes_box[3]  # below the axes' data area
    for frame in f:
        band = frame[top:]
        for name in ("mover", "axes", "control", "obstacle", "contact", "prop", "trail"):
            assert has(band, name), name


def test_no_legend_when_the_image_is_too_small(hit):
    anim = gif.Animation(Scene(hit), np.linspace(0, 1, 2), (64, 48), 100)
    assert anim.legend is None


def test_contact_frames_show_the_highlight(hit, hit_gif):
    f = frames_rgb(hit_gif)
    s = np.linspace(0, 1, FRAMES)
    (c,) = hit.movers[0].collision.contacts
    assert c.with_ == "post"
    top = gif.Animation(Scene(hit), s[:2], (240, 200), 100).raster.axes_box[3]
    inside = np.flatnonzero((s >= c.s_start) & (s <= c.s_end))
    assert inside.size >= 1
    for k in inside:
        assert has(f[k][:top], "contact"), k
    lo = np.concatenate([[0.0], s[:-1]])
    outside = np.flatnonzero((lo > c.s_end) | (s < c.s_start))
    assert outside.size > FRAMES // 2
    for k in outside:
        assert not has(f[k][:top], "contact"), k  # the legend's swatch is below top


def test_thin_hit_wall_is_highlighted_at_least_three_pixels_wide():
    """A 0.01-thick wall across the plank's path: about 0.03 px at this scale, so
    its fill covers no pixel; while hit it must still show 3 px of vermillion."""
    plank = Mover("plank", Box((4.0, 0.4)), ((0.0, 0.0, 0.0), (20.0, 0.0, 0.0)), (1.0, 1.0))
    wall = Obstacle("wall", Box((0.01, 6.0), center=(10.0, 0.0)))
    res = run_scenario(Scenario("thin", (plank,), (wall,)), measures=False)
    (c,) = res.movers[0].collision.contacts
    frames = 21
    s = np.linspace(0, 1, frames)
    k = int(np.flatnonzero((s >= c.s_start) & (s <= c.s_end))[0])
    f = frames_rgb(render_gif(res, frames=frames, size=(300, 200), progress=False))
    anim = gif.Animation(Scene(res), s[:2], (300, 200), 100)
    top = anim.raster.axes_box[3]
    hot = mask(f[k][:top], "contact")
    wall_px = 6.0 * anim.raster.px_per_unit
    # Columns vermillion over most of the wall's length (not the contact dot).
    cols = np.flatnonzero(hot.sum(axis=0) > 0.6 * wall_px)
    assert cols.size >= 3
    x = anim.raster.px(np.array([[10.0, 0.0]]))[0, 0]
    assert abs(cols.mean() - x) < 1.5


def test_clear_motion_never_shows_the_highlight(clear):
    f = frames_rgb(render_gif(clear, frames=9, size=(160, 160), progress=False))
    top = gif.Animation(Scene(clear), np.linspace(0, 1, 2), (160, 160), 100).raster.axes_box[3]
    assert len(f) == 9
    assert not any(has(fr[:top], "contact") for fr in f)
    assert all(has(fr, "obstacle") for fr in f)


def test_trail_is_continuous_between_sparse_frames(hit):
    """With 3 frames the body jumps far between frames; the trail must still be
    the whole swept region, not three stamps."""
    size = (300, 260)
    f = frames_rgb(render_gif(hit, frames=3, size=size, progress=False))[-1]
    raster = gif.Animation(Scene(hit), np.linspace(0, 1, 3), size, 100).raster
    region = hit.movers[0].swept.geometry.buffer(-0.12)  # a few pixels inside the edge
    m = Image.new("L", size, 0)
    for poly in getattr(region, "geoms", [region]):
        ImageDraw.Draw(m).polygon(
            raster.px(np.asarray(poly.exterior.coords)).ravel().tolist(), fill=1
        )
    inside = np.asarray(m).astype(bool)
    assert inside.sum() > 1500
    assert mask(f, "background")[inside].sum() == 0


def test_gif_encoded_in_chunks_equals_one_piece(hit, monkeypatch):
    kw = {"frames": 7, "size": (64, 48), "progress": False, "fps": 30}
    whole = render_gif(hit, **kw)
    monkeypatch.setattr(gif, "GIF_CHUNK", 3)  # chunks of 3, 3 and 1 frames
    pieces = render_gif(hit, **kw)
    im = Image.open(io.BytesIO(pieces))
    assert im.n_frames == 7
    assert im.info["loop"] == 0
    assert np.array_equal(frames_rgb(pieces), frames_rgb(whole))
    assert durations(pieces) == durations(whole)  # the delays continue across chunks


def test_two_movers_segment_wall_and_palette_colours():
    d = DEG
    a = Mover("a", Box((2.0, 0.4)), ((0, 0, 0), (6, 3, -20 * d), (10, 0, -40 * d)), (1.0, 1.0, 1.0))
    b = Mover("b", Box((1.0, 0.5)), ((0, 6, 0), (10, 6, 30 * d)), (1.0, 1.0), e=0.5)
    sc = Scenario(
        "two",
        (a, b),
        (
            Obstacle("wall", Segment((-2, -2), (12, -2))),
            Obstacle("cap", Segment((-2, 8), (12, 8), 0.2)),
        ),
    )
    res = run_scenario(sc, measures=False)
    f = frames_rgb(render_gif(res, frames=5, size=(160, 140), progress=False))
    for name in ("mover", "mover2", "trail", "trail2", "obstacle", "obstacle_edge"):
        assert has(f[-1], name), name


def test_props_follow_their_recorded_path(hit):
    """prop_paths[i] = (s, transforms) carries the prop's initial outline along."""
    import dataclasses

    s = np.linspace(0, 1, 11)
    tr = np.column_stack([-8 * s, 4 * s, np.zeros_like(s)])  # 8 left, 4 up
    moved = dataclasses.replace(hit, prop_paths=((s, tr),))
    size = (200, 200)
    top = gif.Animation(Scene(hit), s[:2], size, 100).raster.axes_box[3]
    f = frames_rgb(render_gif(moved, frames=3, size=size, progress=False))[:, :top]
    still = frames_rgb(render_gif(hit, frames=3, size=size, progress=False))[:, :top]

    def centre(frame):
        m = mask(frame, "prop")
        assert m.any()
        return np.argwhere(m).mean(axis=0)  # (row, col)

    assert np.allclose(centre(still[0]), centre(still[-1]))
    assert np.allclose(centre(f[0]), centre(still[0]))
    d_row, d_col = centre(f[-1]) - centre(f[0])
    assert d_col < -20 and d_row < -10  # left and up on screen
    assert d_col == pytest.approx(2 * d_row, rel=0.1)


def test_gif_progress_bar(hit, capsys):
    render_gif(hit, frames=3, size=(64, 64), progress=False)
    assert capsys.readouterr().err == ""
    render_gif(hit, frames=3, size=(64, 64), progress=True)
    assert "render:" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("kw", "msg"),
    [
        ({"frames": 0}, "frames"),
        ({"frames": 2.5}, "frames"),
        ({"fps": 0}, "fps"),
        ({"size": (600,)}, "size"),
        ({"size": (8, 600)}, r"size\[0\]"),
        ({"dpi": -1}, "dpi"),
        ({"size": (600, 4097)}, r"size\[1\]"),
        ({"frames": 5001}, "frames"),
        ({"dpi": 1201}, "dpi"),
    ],
)
def test_gif_rejects_bad_options(hit, kw, msg):
    with pytest.raises(ValueError, match=msg):
        render_gif(hit, progress=False, **kw)


def test_frames_limit_comes_from_the_model(hit, set_limit):
    set_limit("frames", 4)
    with pytest.raises(LimitError, match=r"frames: must be in \[1, 4\], got 5"):
        render_gif(hit, frames=5, size=(48, 48), progress=False)
    _ = post_scenario  # the scenario behind `hit`, see render/support.py


def test_long_title_is_wrapped_inside_the_gif():
    import dataclasses

    from render.support import frames_rgb, post_scenario
    from shapemotion.pipeline import run_scenario
    from shapemotion.render import render_gif
    from shapemotion.render.raster import Raster

    name = "a-rather-long-scenario-name-for-the-plank-past-the-post-study-v2"
    sc = dataclasses.replace(post_scenario(0.1), name=name)
    frame = frames_rgb(render_gif(run_scenario(sc), frames=2, size=(300, 300)))[0]
    band = frame[:40]  # the title's rows, above the axes
    dark = band.max(axis=-1) < 100
    assert dark.any()  # the title is drawn
    assert not dark[:, -5:].any()  # and ends before the right edge (it used to run off)
    r = Raster((0.0, 10.0, 0.0, 10.0), (300, 300), 100, name)
    assert r.title_lines >= 2
    one = Raster((0.0, 10.0, 0.0, 10.0), (300, 300), 100, "short")
    assert one.title_lines == 1 and r.caption_xy[1] > one.caption_xy[1]  # caption below it

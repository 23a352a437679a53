"""Off-screen rendering: GIF frames and palette, PNG figures, paper figures, headless runs."""

from __future__ import annotations

import dataclasses
import io
import math
import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image, ImageDraw

from shapemotion import render
from shapemotion.model import (
    Box,
    Circle,
    Mover,
    Obstacle,
    Overrides,
    Playback,
    Prop,
    Scenario,
    Segment,
)
from shapemotion.pipeline import run_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
DEG = math.pi / 180.0
PAPER_THREE = ((2.0, 4.0, 0.0), (8.0, 15.0, -30 * DEG), (20.0, 10.0, -60 * DEG))


def post_scenario(e: float) -> Scenario:
    """A 4 × 0.4 plank on the paper's three-pose motion past a post: e = 1 hits it,
    e = 0.1 clears it (by about 0.68). A prop sits out of the way."""
    plank = Mover("plank", Box((4.0, 0.4)), PAPER_THREE, (1.0, 1.0, 1.0), e=e, samples=101)
    return Scenario(
        name="post",
        movers=(plank,),
        obstacles=(Obstacle("post", Circle((6.75, 8.3), 0.3)),),
        props=(Prop("crate", Box((1.0, 1.0), center=(18.0, 3.0))),),
        playback=Playback(duration=4.0),
    )


@pytest.fixture(scope="module")
def hit():
    res = run_scenario(post_scenario(1.0))
    assert res.movers[0].collision.collided
    return res


@pytest.fixture(scope="module")
def clear():
    res = run_scenario(post_scenario(1.0), Overrides(e=0.1))
    assert not res.movers[0].collision.collided
    return res


def frames_rgb(gif: bytes) -> np.ndarray:
    return iio.imread(gif, index=None, plugin="pillow", mode="RGB")


def rgb_codes(a: np.ndarray) -> np.ndarray:
    """Each RGB triple of (..., 3) as one integer (fast np.unique)."""
    a = np.asarray(a, dtype=np.int32).reshape(-1, 3)
    return (a[:, 0] << 16) | (a[:, 1] << 8) | a[:, 2]


def has(frame: np.ndarray, name: str) -> bool:
    return bool(np.any(np.all(frame == np.array(render.PALETTE[name], np.uint8), axis=-1)))


# ----------------------------------------------------------------------------- GIF


FRAMES = 41  # s = k/40: frames 10 and 11 (s = 0.25, 0.275) fall inside the contact


@pytest.fixture(scope="module")
def hit_gif(hit):
    return render.render_gif(hit, frames=FRAMES, fps=20, size=(240, 200), progress=False)


def test_gif_frame_count_size_and_timing(hit_gif):
    im = Image.open(io.BytesIO(hit_gif))
    assert im.format == "GIF"
    assert im.n_frames == FRAMES
    assert im.size == (240, 200)
    assert im.info["duration"] == 50  # 20 fps
    assert im.info["loop"] == 0
    assert frames_rgb(hit_gif).shape == (FRAMES, 200, 240, 3)


def test_gif_palette_is_the_fixed_palette(hit_gif):
    im = Image.open(io.BytesIO(hit_gif))
    pal = np.asarray(im.getpalette(), dtype=np.uint8).reshape(-1, 3)
    rows = np.asarray(render._palette_rows(), dtype=np.uint8)
    assert len(rows) == render.GIF_COLOURS
    assert np.array_equal(pal[: len(rows)], rows)
    assert len({tuple(r) for r in rows.tolist()}) == len(rows)  # all distinct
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
    assert not has(f[0], "contact")


def test_contact_frames_show_the_highlight(hit, hit_gif):
    f = frames_rgb(hit_gif)
    s = np.linspace(0, 1, FRAMES)
    (c,) = hit.movers[0].collision.contacts
    assert c.with_ == "post"
    inside = np.flatnonzero((s >= c.s_start) & (s <= c.s_end))
    assert inside.size >= 1
    for k in inside:
        assert has(f[k], "contact"), k
    lo = np.concatenate([[0.0], s[:-1]])
    outside = np.flatnonzero((lo > c.s_end) | (s < c.s_start))
    assert outside.size > FRAMES // 2
    for k in outside:
        assert not has(f[k], "contact"), k


def test_clear_motion_never_shows_the_highlight(clear):
    f = frames_rgb(render.render_gif(clear, frames=9, size=(160, 160), progress=False))
    assert len(f) == 9
    assert not any(has(fr, "contact") for fr in f)
    assert all(has(fr, "obstacle") for fr in f)


def test_trail_is_continuous_between_sparse_frames(hit):
    """With 3 frames the body jumps far between frames; the trail must still be
    the whole swept region, not three stamps."""
    size = (300, 260)
    f = frames_rgb(render.render_gif(hit, frames=3, size=size, progress=False))[-1]
    raster = render._Raster(render._Scene(hit).bounds(), size, 100, "post")
    region = hit.movers[0].swept.geometry.buffer(-0.12)  # a few pixels inside the edge
    mask = Image.new("L", size, 0)
    for poly in getattr(region, "geoms", [region]):
        ImageDraw.Draw(mask).polygon(raster.px(np.asarray(poly.exterior.coords)).ravel().tolist(),
                                     fill=1)
    inside = np.asarray(mask).astype(bool)
    assert inside.sum() > 2000
    white = np.all(f == np.array(render.PALETTE["background"], np.uint8), axis=-1)
    assert white[inside].sum() == 0


def test_gif_encoded_in_chunks_equals_one_piece(hit, monkeypatch):
    kw = {"frames": 7, "size": (64, 48), "progress": False}
    whole = render.render_gif(hit, **kw)
    monkeypatch.setattr(render, "_GIF_CHUNK", 3)  # chunks of 3, 3 and 1 frames
    pieces = render.render_gif(hit, **kw)
    im = Image.open(io.BytesIO(pieces))
    assert im.n_frames == 7
    assert im.info["loop"] == 0
    assert np.array_equal(frames_rgb(pieces), frames_rgb(whole))


def test_two_movers_segment_wall_and_palette_colours():
    d = DEG
    a = Mover("a", Box((2.0, 0.4)), ((0, 0, 0), (6, 3, -20 * d), (10, 0, -40 * d)),
              (1.0, 1.0, 1.0))
    b = Mover("b", Box((1.0, 0.5)), ((0, 6, 0), (10, 6, 30 * d)), (1.0, 1.0), e=0.5)
    sc = Scenario("two", (a, b), (Obstacle("wall", Segment((-2, -2), (12, -2))),
                                  Obstacle("cap", Segment((-2, 8), (12, 8), 0.2))))
    res = run_scenario(sc, measures=False)
    f = frames_rgb(render.render_gif(res, frames=5, size=(160, 140), progress=False))
    for name in ("mover", "mover2", "trail", "trail2", "obstacle", "obstacle_edge"):
        assert has(f[-1], name), name
    assert_figure(render.render_png(res, size=(300, 240)), (300, 240))


def test_props_follow_their_recorded_path(hit):
    """prop_paths[i] = (s, transforms) carries the prop's initial outline along."""
    s = np.linspace(0, 1, 11)
    tr = np.column_stack([-8 * s, 4 * s, np.zeros_like(s)])  # 8 left, 4 up
    moved = dataclasses.replace(hit, prop_paths=((s, tr),))
    f = frames_rgb(render.render_gif(moved, frames=3, size=(200, 200), progress=False))
    still = frames_rgb(render.render_gif(hit, frames=3, size=(200, 200), progress=False))

    def centre(frame):
        m = np.all(frame == np.array(render.PALETTE["prop"], np.uint8), axis=-1)
        assert m.any()
        return np.argwhere(m).mean(axis=0)  # (row, col)

    assert np.allclose(centre(still[0]), centre(still[-1]))
    assert np.allclose(centre(f[0]), centre(still[0]))
    d_row, d_col = centre(f[-1]) - centre(f[0])
    assert d_col < -20 and d_row < -10  # left and up on screen
    assert d_col == pytest.approx(2 * d_row, rel=0.1)


def test_gif_progress_bar(hit, capsys):
    render.render_gif(hit, frames=3, size=(64, 64), progress=False)
    assert capsys.readouterr().err == ""
    render.render_gif(hit, frames=3, size=(64, 64), progress=True)
    assert "render:" in capsys.readouterr().err


@pytest.mark.parametrize(("kw", "msg"), [
    ({"frames": 0}, "frames"), ({"frames": 2.5}, "frames"), ({"fps": 0}, "fps"),
    ({"size": (600,)}, "size"), ({"size": (8, 600)}, r"size\[0\]"), ({"dpi": -1}, "dpi"),
])
def test_gif_rejects_bad_options(hit, kw, msg):
    with pytest.raises(ValueError, match=msg):
        render.render_gif(hit, progress=False, **kw)


# ----------------------------------------------------------------------------- PNG


def assert_figure(data: bytes, size=None, min_colours: int = 50) -> None:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    im = Image.open(io.BytesIO(data))
    im.verify()
    im = Image.open(io.BytesIO(data)).convert("RGB")
    if size is not None:
        assert im.size == size
    a = np.asarray(im)
    assert len(np.unique(rgb_codes(a))) >= min_colours
    assert (a < 250).any(axis=-1).mean() > 0.02  # not (nearly) all white


def test_png_is_a_non_blank_figure(hit):
    data = render.render_png(hit, size=(360, 280))
    assert_figure(data, (360, 280))
    a = np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))
    # The touched post is vermillion; the path is drawn in the mover's blue.
    assert np.all(np.abs(a.astype(int) - (213, 94, 0)) <= 2, axis=-1).sum() > 20
    assert np.all(np.abs(a.astype(int) - (0, 114, 178)) <= 2, axis=-1).sum() > 20


def test_png_without_measures(hit):
    res = run_scenario(post_scenario(0.3), measures=False)
    assert_figure(render.render_png(res, size=(300, 240)), (300, 240))


def test_paper_figures_all_present():
    figs = render.paper_figures(SCENARIOS)
    assert sorted(figs) == sorted(render.PAPER_FIGURES)
    assert len(figs) == 10
    for data in figs.values():
        assert_figure(data)


def test_compare_png():
    xs = np.linspace(0, 10, 50)
    rows, paths = [], []
    for wts in ("1,1,1", "1,5,1"):
        for e in (0.1, 0.5, 1.0):
            bad = e == 1.0
            rows.append({"mover": "plank", "e": e, "weights": wts, "frame": "start",
                         "collided": bad, "min_clearance": -0.2 if bad else 0.3 + e,
                         "swept_area": 70 + 10 * e})
            paths.append({"mover": "plank", "e": e, "weights": wts, "collided": bad,
                          "xy": np.column_stack([xs, np.sin(xs / 3) * (1 + e)])})
    rows.append({"mover": "plank", "e": 0.3, "weights": "1,0.25,1", "frame": "start",
                 "collided": False, "min_clearance": None, "swept_area": None})
    data = render.compare_png(rows, paths, post_scenario(1.0))
    assert_figure(data)


# ----------------------------------------------------------------------------- headless


HEADLESS = """
import math, sys
import shapemotion, shapemotion.render
assert "matplotlib" not in sys.modules, "matplotlib imported at import time"
from shapemotion.model import Box, Circle, Mover, Obstacle, Scenario
from shapemotion.pipeline import run_scenario
d = math.pi / 180
plank = Mover("plank", Box((4.0, 0.4)), ((2, 4, 0), (8, 15, -30 * d), (20, 10, -60 * d)),
              (1.0, 1.0, 1.0), e=1.0)
sc = Scenario("post", (plank,), (Obstacle("post", Circle((6.75, 8.3), 0.3)),))
gif = shapemotion.render.render_gif(run_scenario(sc, measures=False), frames=3, size=(80, 80))
assert gif[:6] == b"GIF89a", gif[:6]
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
print("ok", len(gif))
"""


def test_renders_without_display_or_backend():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    proc = subprocess.run(["env", "-u", "DISPLAY", "-u", "MPLBACKEND", sys.executable, "-c",
                           HEADLESS], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("ok")


def test_installed_paper_scenarios_match_the_shipped_ones():
    # `shapemotion figures` works outside a checkout from copies installed with the package;
    # they must not drift from scenarios/.
    from importlib.resources import files

    from conftest import SCENARIOS

    for name in ("paper-two-poses.toml", "paper-three-poses.toml"):
        installed = (files("shapemotion") / "paper" / name).read_text()
        assert installed == (SCENARIOS / name).read_text(), name

"""Shared scenarios and image checks for the render tests (imported as ``render.support``:
tests/ is on sys.path and tests/render is a namespace package)."""

from __future__ import annotations

import io
import math

import imageio.v3 as iio
import numpy as np
from PIL import Image

from shapemotion.model import Box, Circle, Mover, Obstacle, Playback, Prop, Scenario
from shapemotion.render.palette import PALETTE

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


def frames_rgb(gif: bytes) -> np.ndarray:
    return iio.imread(gif, index=None, plugin="pillow", mode="RGB")


def rgb_codes(a: np.ndarray) -> np.ndarray:
    """Each RGB triple of (..., 3) as one integer (fast np.unique)."""
    a = np.asarray(a, dtype=np.int32).reshape(-1, 3)
    return (a[:, 0] << 16) | (a[:, 1] << 8) | a[:, 2]


def mask(frame: np.ndarray, name: str) -> np.ndarray:
    return np.all(frame == np.array(PALETTE[name], np.uint8), axis=-1)


def has(frame: np.ndarray, name: str) -> bool:
    return bool(mask(frame, name).any())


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


def _inside(bb, canvas, tol=0.5) -> bool:
    return (
        bb.x0 >= canvas.x0 - tol
        and bb.y0 >= canvas.y0 - tol
        and bb.x1 <= canvas.x1 + tol
        and bb.y1 <= canvas.y1 + tol
    )


def _apart(a, b, tol=0.5) -> bool:
    return a.x1 <= b.x0 + tol or b.x1 <= a.x0 + tol or a.y1 <= b.y0 + tol or b.y1 <= a.y0 + tol


def layout_problems(fig) -> list[str]:
    """Titles, captions and legends outside the canvas or over an axes' data area,
    and legends over tick labels or axis labels. Empty when the layout is clean."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.canvas.draw()
    r = fig.canvas.get_renderer()
    canvas = fig.bbox
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    data = [ax.get_window_extent(r) for ax in axes]
    texts = [t for t in (fig._suptitle, fig._supxlabel) if t is not None and t.get_text()]
    out = []
    for t in texts + [ax.title for ax in axes if ax.get_title()]:
        bb = t.get_window_extent(r)
        if not _inside(bb, canvas):
            out.append(f"text {t.get_text()[:30]!r} {bb.bounds} outside the canvas")
        out += [
            f"text {t.get_text()[:30]!r} over axes {k}"
            for k, d in enumerate(data)
            if not _apart(bb, d)
        ]
    for ax, leg in [(ax, ax.get_legend()) for ax in axes] + [(axes[0], g) for g in fig.legends]:
        if leg is None:
            continue
        bb = leg.get_window_extent(r)
        if not _inside(bb, canvas):
            out.append(f"legend of {ax.get_title()[:20]!r} {bb.bounds} outside the canvas")
        out += [
            f"legend of {ax.get_title()[:20]!r} over axes {k}"
            for k, d in enumerate(data)
            if not _apart(bb, d)
        ]
        out += [
            f"legend of {ax.get_title()[:20]!r} over {t.get_text()[:20]!r}"
            for t in texts
            if not _apart(bb, t.get_window_extent(r))
        ]
        labels = [a.get_xaxis().label for a in axes] + [a.get_yaxis().label for a in axes]
        out += [
            f"legend of {ax.get_title()[:20]!r} over label {lab.get_text()!r}"
            for lab in labels
            if lab.get_text() and not _apart(bb, lab.get_window_extent(r), tol=-1.0)
        ]
        for a, d in zip(axes, data, strict=True):
            # Only the drawn ticks: matplotlib also lists labels of ticks beyond the limits.
            ticks = [(t, t.get_window_extent(r)) for t in a.get_xticklabels() + a.get_yticklabels()]
            for tl, tb in ticks:
                cx, cy = 0.5 * (tb.x0 + tb.x1), 0.5 * (tb.y0 + tb.y1)
                shown = d.x0 - 1 <= cx <= d.x1 + 1 or d.y0 - 1 <= cy <= d.y1 + 1
                if tl.get_text() and shown and not _apart(bb, tb):
                    out.append(f"legend of {ax.get_title()[:20]!r} over tick {tl.get_text()!r}")
    return out

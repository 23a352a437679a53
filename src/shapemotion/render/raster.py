"""The GIF's pixel layer: the static frame drawn once by matplotlib, its
data → pixel transform, PIL drawing helpers and the trail's sub-steps."""

from __future__ import annotations

import math

import numpy as np

from shapemotion.render.palette import grey_lut

# Trail sub-steps: the body is stamped at s values such that no vertex moves more
# than this many pixels between stamps, so the trail is continuous.
TRAIL_STEP_PX = 1.25
MAX_SUBSTEPS = 512  # per frame and mover


def fit(a: np.ndarray, h: int, w: int, fill) -> np.ndarray:
    """Crop or pad a (H', W') array to exactly (h, w) (guards dpi rounding)."""
    if a.shape[:2] == (h, w):
        return a
    out = np.full((h, w), fill, dtype=a.dtype)
    hh, ww = min(h, a.shape[0]), min(w, a.shape[1])
    out[:hh, :ww] = a[:hh, :ww]
    return out


class Raster:
    """The static frame drawn by matplotlib (in grey levels), and its data → pixel transform.

    Parameters
    ----------
    bounds : (x0, x1, y0, y1)
        Data box that must be visible; it is widened to equal x and y scales.
    size : (int, int)
        Width and height in pixels.
    dpi : float
    title : str
        Top left.
    legend_px : float
        Height of the band kept free below the tick labels for the legend.
    """

    def __init__(self, bounds, size, dpi, title: str, legend_px: float = 0.0):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        w, h = size
        self.w, self.h = w, h
        self.font_px = font_px(size)
        scale = min(w, h) / 600.0
        pt = 72.0 / dpi  # points per pixel
        fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi, facecolor="white")
        FigureCanvasAgg(fig)
        title = _wrapped_title(fig, title, self.font_px, h)
        lines = title.count("\n") + 1
        # Margins in pixels: tick labels left and below, the title and caption above.
        band = min(1.2 * (lines + 1) * self.font_px + 4, (0.3 if lines == 1 else 0.4) * h)
        left, bottom = min(52 * max(scale, 0.7), 0.2 * w), min(34 * max(scale, 0.7), 0.2 * h)
        self.legend_top = h - legend_px  # PIL row where the legend band starts
        bottom += legend_px
        right = min(10.0, 0.05 * w)
        aw, ah = w - left - right, max(h - bottom - band, 1.0)
        ax = fig.add_axes((left / w, bottom / h, aw / w, ah / h))
        # Equal scales: widen the data box to the axes' pixel aspect ratio.
        x0, x1, y0, y1 = bounds
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        unit = max((x1 - x0) / aw, (y1 - y0) / ah)  # data units per pixel
        ax.set_xlim(cx - 0.5 * unit * aw, cx + 0.5 * unit * aw)
        ax.set_ylim(cy - 0.5 * unit * ah, cy + 0.5 * unit * ah)
        ax.tick_params(labelsize=max(8.0, 11 * scale) * pt, color="0.3", labelcolor="0.2", length=3)
        ax.grid(True, color="0.9", linewidth=0.8)
        ax.set_axisbelow(True)
        for sp in ax.spines.values():
            sp.set_color("0.3")
        fig.text(
            6 / w, 1 - 4 / h, title, ha="left", va="top", color="black", fontsize=self.font_px * pt
        )
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        grey = fit(rgba[..., :3].mean(axis=2).round().astype(np.uint8), h, w, 255)
        self.index = grey_lut()[grey]
        self._m = ax.transData.get_affine().get_matrix()
        # Interior of the axes in pixels (rows, cols), where the trail may go.
        x0, y0, x1, y1 = ax.get_window_extent().extents
        inside = np.zeros((h, w), dtype=bool)
        r0, r1 = max(0, math.ceil(h - y1)), min(h, math.floor(h - y0))
        c0, c1 = max(0, math.ceil(x0)), min(w, math.floor(x1))
        inside[r0:r1, c0:c1] = True
        #: The axes' data area in PIL pixels: (left, top, right, bottom).
        self.axes_box = (c0, r0, c1, r1)
        # The trail covers the background and the light grid lines.
        self.free = inside & (grey >= 200)
        self.caption_xy = (6, 4 + (1.25 + 1.2 * (lines - 1)) * self.font_px)
        self.title_lines = lines
        self.px_per_unit = float(math.hypot(self._m[0, 0], self._m[1, 0]))
        fig.clf()

    def px(self, xy: np.ndarray) -> np.ndarray:
        """Data (…, 2) → PIL pixel coordinates (…, 2), pixel centres at integers."""
        m = self._m
        x, y = xy[..., 0], xy[..., 1]
        u = m[0, 0] * x + m[0, 1] * y + m[0, 2] - 0.5
        v = self.h - (m[1, 0] * x + m[1, 1] * y + m[1, 2]) - 0.5
        return np.stack([u, v], axis=-1)


def _wrapped_title(fig, title: str, px: float, h: int) -> str:
    """The title wrapped to the image's width (measured, at its font), in as many lines as
    fit in 40 % of the height with the caption below; the last shown line ends in "…"."""
    from shapemotion.render.figure import wrap_to

    if not title:
        return title
    w = fig.bbox.width
    text = wrap_to(fig, title, px * 72.0 / fig.dpi, max(w - 12.0, 1.0) / w)
    lines = text.split("\n")
    room = max(1, int((0.4 * h - 4) / (1.2 * px)) - 1)
    if len(lines) > room:
        lines = [*lines[: room - 1], lines[room - 1].rstrip() + "…"]
    return "\n".join(lines)


def font_px(size) -> int:
    """Caption and title height in pixels for an image of ``size``."""
    return max(11, round(15 * min(size) / 600.0))


def font(px: int):
    """A PIL font of ``px`` pixels: matplotlib's DejaVu Sans, so GIF text matches PNG text."""
    from matplotlib import font_manager
    from PIL import ImageFont

    try:
        path = font_manager.findfont("DejaVu Sans", fallback_to_default=True)
        return ImageFont.truetype(path, px)
    except OSError:  # pragma: no cover - matplotlib always ships DejaVu Sans
        return ImageFont.load_default()


def poly(draw, pts: np.ndarray, fill=None, outline=None, width: int = 1) -> None:
    """Draw a polygon (M, 2) in PIL pixels; skipped when it has under 3 vertices."""
    flat = pts.reshape(-1).tolist()
    if len(flat) >= 6:
        draw.polygon(flat, fill=fill, outline=outline, width=width)


def substeps(mover, s: np.ndarray, raster: Raster) -> list[np.ndarray]:
    """For each frame k, the s values whose stamps fill the trail from s[k-1] to s[k].

    The number of stamps comes from the proven bound on how far any body point travels
    over the frame (the one playback uses), so no point of the body jumps by more than
    ``TRAIL_STEP_PX`` between stamps (up to ``MAX_SUBSTEPS``).
    """
    out = [s[:1]]
    if s.size < 2:
        return out
    ds = np.diff(s)
    travel = mover.motion.travel_bounds(s, float(mover.body.r_max)) * raster.px_per_unit
    n = np.clip(np.ceil(travel / TRAIL_STEP_PX), 1, MAX_SUBSTEPS).astype(int)
    for k in range(1, s.size):
        j = np.arange(1, n[k - 1] + 1) / n[k - 1]
        out.append(s[k - 1] + ds[k - 1] * j)
    return out

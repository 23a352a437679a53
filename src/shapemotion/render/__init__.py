"""Headless rendering: GIF animations, static PNG figures, the paper's figures.

Everything is drawn off-screen. matplotlib is used through ``Figure`` and
``FigureCanvasAgg`` only (pyplot is never imported), so no display and no
``MPLBACKEND`` are needed; matplotlib, Pillow and imageio are imported when a
function here is first called, never when :mod:`shapemotion` is imported.

GIF design (the point of this module is speed): matplotlib draws the static
frame once (axes, ticks, labels, title) in grey levels; obstacles and the faint
control-pose outlines are rasterised once; each frame then only composites the
trail mask, the static layers and the moving parts, drawn with
``PIL.ImageDraw`` straight into **palette indices**. Every frame therefore uses
the fixed palette :data:`PALETTE` exactly: no quantisation per frame, no
dithering noise in flat areas, and every scene colour can be found in the GIF
by its exact RGB value.
"""

from __future__ import annotations

import io
import math
import sys
from collections.abc import Sequence

import numpy as np

from shapemotion._validate import number

__all__ = [
    "GIF_COLOURS",
    "GREY_LEVELS",
    "PALETTE",
    "PAPER_A",
    "PAPER_E",
    "PAPER_FIGURES",
    "compare_png",
    "optimize_png",
    "paper_figures",
    "render_gif",
    "render_png",
]

#: Scene colours of the GIF, in palette order (index = position). Okabe–Ito
#: colour-blind-safe hues; trails are 25 % tints of their mover's colour.
PALETTE: dict[str, tuple[int, int, int]] = {
    "background": (255, 255, 255),
    "text": (0, 0, 0),
    "obstacle": (153, 153, 153),
    "obstacle_edge": (77, 77, 77),
    "contact": (213, 94, 0),  # vermillion: obstacle highlight and contact points
    "control": (187, 187, 187),  # faint outlines of the control poses
    "axes": (240, 228, 66),  # yellow: principal axes U, V drawn on the body
    "prop": (0, 158, 115),  # bluish green
    "mover": (0, 114, 178),  # blue
    "mover2": (230, 159, 0),  # orange
    "mover3": (204, 121, 167),  # reddish purple
    "mover4": (86, 180, 233),  # sky blue
    "trail": (191, 220, 236),
    "trail2": (249, 231, 191),
    "trail3": (242, 222, 233),
    "trail4": (213, 236, 250),
}
#: Grey levels appended after the scene colours, for matplotlib's anti-aliased
#: static frame (text, ticks). Scene colours never appear in the static frame.
GREY_LEVELS = 46
#: Entries in the GIF colour table (a power of two: 6-bit LZW codes).
GIF_COLOURS = 64
_MOVER_KEYS = ("mover", "mover2", "mover3", "mover4")
_TRAIL_KEYS = ("trail", "trail2", "trail3", "trail4")
_IDX = {name: i for i, name in enumerate(PALETTE)}

#: Semi-major axis of the object drawn in the paper figures (the paper does not
#: print its size): an ellipse with a = 2 and b = e·a, whose inertia ellipse is itself.
PAPER_A = 2.0
#: Section 5, Eq. (33).
PAPER_E = (0.1, 0.3, 0.5, 0.8)
PAPER_FIGURES = ("fig4a.png", "fig4b.png", "fig4c.png", "fig5a.png", "fig5b.png", "fig6a.png",
                 "fig6b.png", "fig7a.png", "fig7b.png", "fig7c.png")

# Matplotlib colours (PNG figures): the same Okabe–Ito set.
_OI = {
    "blue": "#0072B2", "vermillion": "#D55E00", "orange": "#E69F00", "green": "#009E73",
    "sky": "#56B4E9", "purple": "#CC79A7", "yellow": "#F0E442", "grey": "#999999",
    "dark": "#4D4D4D",
}
_MOVER_MPL = (_OI["blue"], _OI["orange"], _OI["purple"], _OI["sky"])

# Trail sub-steps: the body is stamped at s values such that no vertex moves more
# than this many pixels between stamps, so the trail is continuous.
_TRAIL_STEP_PX = 1.25
_MAX_SUBSTEPS = 512  # per frame and mover
_GIF_CHUNK = 64  # frames encoded at a time


# --------------------------------------------------------------------------- helpers


def _palette_rows() -> list[tuple[int, int, int]]:
    """The GIF palette: scene colours, a grey ramp, unused fillers; 64 distinct entries.

    Every entry is distinct so that Pillow's GIF writer keeps the indices as they
    are (it remaps duplicate colours, slowly).
    """
    rows = list(PALETTE.values())
    seen = set(rows)
    for g in _grey_values():
        c = (int(g), int(g), int(g))
        rows.append(c if c not in seen else (int(g), int(g), int(g) ^ 1))
        seen.add(rows[-1])
    k = 0
    while len(rows) < GIF_COLOURS:  # fillers, never drawn
        c = (1 + k % 250, 0, 1 + k // 250)
        k += 1
        if c not in seen:
            rows.append(c)
            seen.add(c)
    return rows


def _palette_bytes() -> bytes:
    return bytes(np.asarray(_palette_rows(), dtype=np.uint8).ravel())


def _grey_values() -> np.ndarray:
    """Grey levels strictly between black and white (those two are scene colours)."""
    return np.round(np.linspace(0, 255, GREY_LEVELS + 2)[1:-1]).astype(np.uint8)


def _grey_lut() -> np.ndarray:
    """Map every 8-bit grey value to the palette index of its nearest grey."""
    levels = np.concatenate([[0], _grey_values(), [255]]).astype(np.int16)
    nearest = np.argmin(np.abs(np.arange(256)[:, None] - levels[None, :]), axis=1)
    index = np.concatenate([[_IDX["text"]], len(PALETTE) + np.arange(GREY_LEVELS),
                            [_IDX["background"]]])
    return index[nearest].astype(np.uint8)


def _check_int(value, name: str, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"{name}: must be an integer, got {value!r}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{name}: must be in [{lo}, {hi}], got {value}")
    return int(value)


def _check_size(size, lo: int = 16, hi: int = 8192) -> tuple[int, int]:
    try:
        w, h = size
    except (TypeError, ValueError) as exc:
        raise ValueError(f"size: expected (width, height) in pixels, got {size!r}") from exc
    return _check_int(w, "size[0]", lo, hi), _check_int(h, "size[1]", lo, hi)


def _place(outline: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """World vertices (K, M, 2) of a principal-frame outline at poses (K, 3)."""
    from shapemotion.motion.poses import vertices_at

    return vertices_at(np.atleast_2d(poses), outline)


def _fmt_w(weights) -> str:
    return ", ".join(f"{float(w):g}" for w in weights)


def _shape_geometry(shape):
    """("polygon", (M, 2)) or ("line", (2, 2)) world geometry of a model shape."""
    from shapemotion import geometry
    from shapemotion.model import Segment

    if isinstance(shape, Segment) and not float(shape.radius) > 0:
        return "line", np.array([shape.a, shape.b], dtype=np.float64)
    return "polygon", geometry.outline(shape)


def _contacts(mover) -> list:
    coll = getattr(mover, "collision", None)
    return list(getattr(coll, "contacts", ()) or ())


def _prop_path(result, i: int):
    paths = getattr(result, "prop_paths", ()) or ()
    if i < len(paths) and paths[i] is not None:
        s, tr = paths[i]
        s, tr = np.asarray(s, dtype=np.float64), np.asarray(tr, dtype=np.float64)
        if s.size and tr.shape == (s.size, 3):
            return s, tr
    return None


def _prop_transforms(path, s: np.ndarray) -> np.ndarray:
    """Rigid transforms (K, 3) of a prop at s, interpolated in its recorded path."""
    if path is None:
        return np.zeros((s.size, 3))
    ps, tr = path
    order = np.argsort(ps, kind="stable")
    ps, tr = ps[order], tr[order]
    return np.column_stack([np.interp(s, ps, tr[:, k]) for k in range(3)])


class _Scene:
    """World-space geometry of a run, in the form every renderer needs."""

    def __init__(self, result):
        sc = result.scenario
        self.name = str(getattr(sc, "name", "") or "")
        pb = getattr(sc, "playback", None)
        self.duration = float(getattr(pb, "duration", 1.0) or 1.0)
        self.obstacles = [(o.name, *_shape_geometry(o.shape)) for o in sc.obstacles]
        self.movers = list(result.movers)
        #: (name, initial world outline, recorded path or None, transform at s = 1)
        self.props = []
        results = list(getattr(result, "props", ()) or ())
        for i, p in enumerate(getattr(sc, "props", ()) or ()):
            _, geom = _shape_geometry(p.shape)
            path = _prop_path(result, i)
            if path is not None:
                final = _prop_transforms(path, np.ones(1))[0]
            else:
                final = _final_transform(geom, results[i] if i < len(results) else None)
            self.props.append((p.name, geom, path, final))

    def bounds(self, extra: Sequence[np.ndarray] = ()) -> tuple[float, float, float, float]:
        pts = [g for _, _, g in self.obstacles]
        s = np.linspace(0.0, 1.0, 257)
        for m in self.movers:
            pts.append(_place(m.body.outline, m.motion.poses_at(s)).reshape(-1, 2))
            pts.append(_place(m.body.outline, m.motion.control).reshape(-1, 2))
            pts.extend(np.asarray(c.point, dtype=np.float64)[None, :] for c in _contacts(m)
                       if c.point is not None)
        for _, geom, path, final in self.props:
            pts.append(_transform_points(final, geom).reshape(-1, 2))
            if path is None:
                pts.append(geom)
            else:
                pts.append(_transform_points(_prop_transforms(path, s), geom).reshape(-1, 2))
        pts.extend(extra)
        allp = np.concatenate([np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in pts])
        allp = allp[np.all(np.isfinite(allp), axis=1)]
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = max(float(np.max(hi - lo)), 1e-9)
        pad = 0.04 * span
        return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def _final_transform(geom: np.ndarray, prop_result) -> np.ndarray:
    """The rigid transform carrying a prop's initial outline to its final one.

    From ``PropResult.final_pose``, the pose of the prop's centroid frame, which
    starts at ``(cx, cy, 0)``; the identity when it is unknown.
    """
    from shapemotion import geometry
    from shapemotion.motion.poses import compose

    final = getattr(prop_result, "final_pose", None)
    if final is None:
        return np.zeros(3)
    _, c, _ = geometry.polygon_moments(geom)
    return compose(np.asarray(final, dtype=np.float64), np.array([-c[0], -c[1], 0.0]))


def _transform_points(tr: np.ndarray, pts: np.ndarray) -> np.ndarray:
    from shapemotion.motion.poses import transform_points

    return transform_points(np.atleast_2d(tr), pts)


def _frame_contacts(movers, s: np.ndarray, obstacle_names) -> tuple[list, list]:
    """Per frame: obstacle indices in contact, and contact points to draw.

    Frame k stands for the s range (s[k-1], s[k]] that its trail stamps cover
    (frame 0 for s = 0 alone), so a contact shorter than a frame is still shown.
    """
    index = {name: i for i, name in enumerate(obstacle_names)}
    lo = np.concatenate([[s[0]], s[:-1]])
    hi = s
    first = np.zeros(s.size, dtype=bool)
    first[0] = True
    hit = [set() for _ in s]
    points = [[] for _ in s]
    for m in movers:
        for c in _contacts(m):
            a, b = float(c.s_start), float(c.s_end)
            on = (a <= hi) & ((b > lo) | (first & (b >= lo)))
            k_on = np.flatnonzero(on)
            j = index.get(getattr(c, "with_", None))
            pt = None if c.point is None else (float(c.point[0]), float(c.point[1]))
            for k in k_on:
                if j is not None:
                    hit[k].add(j)
                if pt is not None:
                    points[k].append(pt)
    return hit, points


# --------------------------------------------------------------------------- GIF


class _Raster:
    """The static frame drawn by matplotlib, and its data → pixel transform."""

    def __init__(self, bounds, size, dpi, title: str):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        w, h = size
        self.w, self.h = w, h
        scale = min(w, h) / 600.0
        self.font_px = max(11, round(15 * scale))
        # Margins in pixels: tick labels left and below, the title and caption above.
        band = min(2.4 * self.font_px + 4, 0.3 * h)
        left, bottom = min(52 * max(scale, 0.7), 0.2 * w), min(34 * max(scale, 0.7), 0.2 * h)
        right = min(10.0, 0.05 * w)
        aw, ah = w - left - right, h - bottom - band
        fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi, facecolor="white")
        FigureCanvasAgg(fig)
        ax = fig.add_axes((left / w, bottom / h, aw / w, ah / h))
        # Equal scales: widen the data box to the axes' pixel aspect ratio.
        x0, x1, y0, y1 = bounds
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        unit = max((x1 - x0) / aw, (y1 - y0) / ah)  # data units per pixel
        ax.set_xlim(cx - 0.5 * unit * aw, cx + 0.5 * unit * aw)
        ax.set_ylim(cy - 0.5 * unit * ah, cy + 0.5 * unit * ah)
        pt = 72.0 / dpi  # points per pixel
        ax.tick_params(labelsize=max(8.0, 11 * scale) * pt, color="0.3", labelcolor="0.2",
                       length=3)
        ax.grid(True, color="0.9", linewidth=0.8)
        ax.set_axisbelow(True)
        for sp in ax.spines.values():
            sp.set_color("0.3")
        fig.text(6 / w, 1 - 4 / h, title, ha="left", va="top", color="black",
                 fontsize=self.font_px * pt)
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        grey = _fit(rgba[..., :3].mean(axis=2).round().astype(np.uint8), h, w, 255)
        self.index = _grey_lut()[grey]
        m = ax.transData.get_affine().get_matrix()
        self._m = m
        # Interior of the axes in pixels (rows, cols), where the trail may go.
        x0, y0, x1, y1 = ax.get_window_extent().extents
        inside = np.zeros((h, w), dtype=bool)
        r0, r1 = max(0, math.ceil(h - y1)), min(h, math.floor(h - y0))
        c0, c1 = max(0, math.ceil(x0)), min(w, math.floor(x1))
        inside[r0:r1, c0:c1] = True
        # The trail covers the background and the light grid lines.
        self.free = inside & (grey >= 200)
        self.caption_xy = (6, 4 + 1.25 * self.font_px)
        self.px_per_unit = float(math.hypot(m[0, 0], m[1, 0]))
        fig.clf()

    def px(self, xy: np.ndarray) -> np.ndarray:
        """Data (…, 2) → PIL pixel coordinates (…, 2), pixel centres at integers."""
        m = self._m
        x, y = xy[..., 0], xy[..., 1]
        u = m[0, 0] * x + m[0, 1] * y + m[0, 2] - 0.5
        v = self.h - (m[1, 0] * x + m[1, 1] * y + m[1, 2]) - 0.5
        return np.stack([u, v], axis=-1)


def _fit(a: np.ndarray, h: int, w: int, fill) -> np.ndarray:
    """Crop or pad a (H', W') array to exactly (h, w) (guards dpi rounding)."""
    if a.shape[:2] == (h, w):
        return a
    out = np.full((h, w), fill, dtype=a.dtype)
    hh, ww = min(h, a.shape[0]), min(w, a.shape[1])
    out[:hh, :ww] = a[:hh, :ww]
    return out


def _font(px: int):
    from matplotlib import font_manager
    from PIL import ImageFont

    try:
        path = font_manager.findfont("DejaVu Sans", fallback_to_default=True)
        return ImageFont.truetype(path, px)
    except OSError:  # pragma: no cover - matplotlib always ships DejaVu Sans
        return ImageFont.load_default()


def _poly(draw, pts: np.ndarray, fill=None, outline=None, width: int = 1) -> None:
    flat = pts.reshape(-1).tolist()
    if len(flat) >= 6:
        draw.polygon(flat, fill=fill, outline=outline, width=width)


def _substeps(mover, s: np.ndarray, raster: _Raster) -> list[np.ndarray]:
    """For each frame k, the s values whose stamps fill the trail from s[k-1] to s[k]."""
    r_px = float(np.hypot(*mover.body.outline.T).max()) * raster.px_per_unit
    fine_per = 8
    out = [s[:1]]
    if s.size < 2:
        return out
    ds = np.diff(s)
    fine = (s[:-1, None] + ds[:, None] * np.arange(fine_per + 1)[None, :] / fine_per)
    q = mover.motion.poses_at(fine.ravel()).reshape(fine.shape[0], fine_per + 1, 3)
    step = (np.hypot(*np.diff(q[..., :2], axis=1).transpose(2, 0, 1)) * raster.px_per_unit
            + r_px * np.abs(np.diff(q[..., 2], axis=1)))
    n = np.clip(np.ceil(step.sum(axis=1) / _TRAIL_STEP_PX), 1, _MAX_SUBSTEPS).astype(int)
    for k in range(1, s.size):
        j = np.arange(1, n[k - 1] + 1) / n[k - 1]
        out.append(s[k - 1] + ds[k - 1] * j)
    return out


def render_gif(result, *, frames: int = 120, fps: float = 30, size=(600, 600), dpi: float = 100,
               progress=None) -> bytes:
    """Animate a run as a GIF.

    Each frame shows the obstacles (vermillion while a mover touches them), the
    region swept so far as a light trail, every mover at its pose with its
    principal axes (U and V lines through the centroid, of lengths a and b),
    the control poses as faint outlines, the contact points, the props at their
    pose, and a caption with s, the time ``s × duration`` and each mover's e.

    Parameters
    ----------
    result : RunResult
        From :func:`shapemotion.pipeline.run_scenario`.
    frames : int
        Number of frames, at s = 0, 1/(frames−1), …, 1; in [1, 10000].
    fps : float
        Frames per second, in (0, 100] (GIF delays are whole centiseconds).
    size : (int, int)
        Width and height in pixels.
    dpi : float
        Resolution of the matplotlib static frame (sets the size of its text).
    progress : bool or None
        A tqdm bar on stderr: None shows it only when stderr is a terminal,
        False never, True always.

    Returns
    -------
    bytes
        The GIF (looping), every frame in the fixed palette :data:`PALETTE`
        followed by a grey ramp.

    Notes
    -----
    A frame k counts as a contact frame when a contact interval of a mover
    meets the s range (s[k−1], s[k]] that the frame's trail stamps cover, so
    contacts shorter than one frame step are still shown.
    """
    import imageio.v3 as iio
    from PIL import Image, ImageDraw

    frames = _check_int(frames, "frames", 1, 10_000)
    fps = number(fps, "fps", positive=True, hi=100.0)
    w, h = _check_size(size)
    dpi = number(dpi, "dpi", positive=True, hi=2400.0)
    scene = _Scene(result)
    if not scene.movers:
        raise ValueError("result: no movers to render")
    s = np.linspace(0.0, 1.0, frames)
    raster = _Raster(scene.bounds(), (w, h), dpi, scene.name)

    # Static layers: obstacles, then the control outlines, as an overlay.
    overlay = Image.new("L", (w, h), 255)
    od = ImageDraw.Draw(overlay)
    obstacle_px = []
    for _, kind, geom in scene.obstacles:
        p = raster.px(geom)
        obstacle_px.append((kind, p))
        if kind == "line":
            od.line(p.reshape(-1).tolist(), fill=_IDX["obstacle_edge"], width=3)
        else:
            _poly(od, p, fill=_IDX["obstacle"], outline=_IDX["obstacle_edge"])
    for m in scene.movers:
        for verts in _place(m.body.outline, m.motion.control):
            _poly(od, raster.px(verts), outline=_IDX["control"])
    overlay = np.asarray(overlay)
    over = overlay != 255

    # Moving parts, evaluated once for all frames.
    mover_px, axes_px, trail_px = [], [], []
    for m in scene.movers:
        poses = m.motion.poses_at(s)
        mover_px.append(raster.px(_place(m.body.outline, poses)))
        a, b = float(m.body.a), float(m.body.b)
        c, si = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        ends = np.stack([
            np.stack([-c, -si, c, si], axis=1) * (a / 2),
            np.stack([si, -c, -si, c], axis=1) * (b / 2),
        ], axis=1).reshape(frames, 2, 2, 2) + poses[:, None, None, :2]
        axes_px.append(raster.px(ends))
        sub = _substeps(m, s, raster)
        counts = [x.size for x in sub]
        stamps = raster.px(_place(m.body.outline, m.motion.poses_at(np.concatenate(sub))))
        trail_px.append(np.split(stamps, np.cumsum(counts)[:-1]))
    props_px = []
    for _, geom, path, _ in scene.props:
        props_px.append(raster.px(_transform_points(_prop_transforms(path, s), geom)))
    hit, points = _frame_contacts(scene.movers, s, [o[0] for o in scene.obstacles])

    font = _font(raster.font_px)
    trail = Image.new("L", (w, h), 0)
    td = ImageDraw.Draw(trail)
    trail_lut = np.zeros(256, dtype=np.uint8)
    for i in range(len(scene.movers)):
        trail_lut[i + 1] = _IDX[_TRAIL_KEYS[i % len(_TRAIL_KEYS)]]
    line_w = max(1, round(min(w, h) / 300))
    dot_r = max(2.5, min(w, h) / 120)
    es = [f"{float(m.motion.e):.3g}" for m in scene.movers]
    if len(scene.movers) == 1:
        e_text = f"e = {es[0]}"
    else:
        e_text = "e: " + ", ".join(f"{m.name} {e}" for m, e in zip(scene.movers, es, strict=True))

    digits = max(3, math.ceil(math.log10(max(frames - 1, 1))))  # distinct captions
    chunk = np.empty((min(frames, _GIF_CHUNK), h, w), dtype=np.uint8)
    parts: list[bytes] = []
    bar = _progress_bar(progress, frames)
    try:
        for k in range(frames):
            for i in range(len(scene.movers)):
                for verts in trail_px[i][k]:
                    _poly(td, verts, fill=i + 1)
            tr = np.asarray(trail)
            f = raster.index.copy()
            on = (tr != 0) & raster.free
            f[on] = trail_lut[tr[on]]
            f[over] = overlay[over]
            img = Image.fromarray(f)
            d = ImageDraw.Draw(img)
            d.fontmode = "1"  # no anti-aliasing: values stay palette indices
            for j in sorted(hit[k]):
                kind, p = obstacle_px[j]
                if kind == "line":
                    d.line(p.reshape(-1).tolist(), fill=_IDX["contact"], width=3)
                else:
                    _poly(d, p, fill=_IDX["contact"], outline=_IDX["obstacle_edge"])
            for pp in props_px:
                _poly(d, pp[k], fill=_IDX["prop"], outline=_IDX["text"])
            for i in range(len(scene.movers)):
                colour = _IDX[_MOVER_KEYS[i % len(_MOVER_KEYS)]]
                _poly(d, mover_px[i][k], fill=colour, outline=_IDX["text"])
                for seg in axes_px[i][k]:
                    d.line(seg.reshape(-1).tolist(), fill=_IDX["axes"], width=line_w)
            for x, y in points[k]:
                u, v = raster.px(np.array([x, y]))
                d.ellipse((u - dot_r, v - dot_r, u + dot_r, v + dot_r), fill=_IDX["contact"],
                          outline=_IDX["text"])
            t = s[k] * scene.duration
            d.text(raster.caption_xy, f"s = {s[k]:.{digits}f}    t = {t:.2f} s    {e_text}",
                   fill=_IDX["text"], font=font)
            chunk[k % _GIF_CHUNK] = np.asarray(img)
            if k % _GIF_CHUNK == _GIF_CHUNK - 1 or k == frames - 1:
                n = k % _GIF_CHUNK + 1
                parts.append(iio.imwrite(
                    "<bytes>", chunk[:n], extension=".gif", plugin="pillow", mode="L",
                    is_batch=True, palette=_palette_bytes(), duration=1000.0 / fps, loop=0,
                    optimize=False))
            bar.update(1)
    finally:
        bar.close()
    return _join_gifs(parts)


def _gif_split(data: bytes) -> tuple[bytes, bytes]:
    """Split a GIF into its head (header, colour table, extensions before the
    first frame) and its frame blocks (without the trailer)."""
    if data[:6] not in (b"GIF87a", b"GIF89a") or data[-1:] != b"\x3b":
        raise ValueError("not a complete GIF")
    pos = 13
    flags = data[10]
    if flags & 0x80:
        pos += 3 * (2 << (flags & 7))
    while pos < len(data):
        block = data[pos]
        if block == 0x2C or block == 0x3B or (block == 0x21 and data[pos + 1] == 0xF9):
            break  # an image, the end, or a frame's graphic control extension
        if block != 0x21:
            raise ValueError(f"unexpected GIF block 0x{block:02x} at byte {pos}")
        pos += 2
        while data[pos] != 0:  # data sub-blocks
            pos += data[pos] + 1
        pos += 1
    return data[:pos], data[pos:-1]


def _join_gifs(parts: list[bytes]) -> bytes:
    """One GIF from GIFs encoded in chunks with the same size, palette and loop.

    Encoding in chunks keeps memory at one chunk of frames (Pillow's writer holds
    every frame it is given until it is done).
    """
    if len(parts) == 1:
        return parts[0]
    head, body = _gif_split(parts[0])
    out = [head, body]
    out.extend(_gif_split(p)[1] for p in parts[1:])
    out.append(b"\x3b")
    return b"".join(out)


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _progress_bar(progress, total: int):
    if progress is None:
        progress = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not progress:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc="render", unit="frame", leave=False, file=sys.stderr)


# --------------------------------------------------------------------------- matplotlib figures


def _figure(size, dpi):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", facecolor="white")
    fig.clf()
    return buf.getvalue()


def _geom_patch(geom, **kw):
    """A matplotlib PathPatch for a shapely (Multi)Polygon, holes included."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    polys = getattr(geom, "geoms", [geom])
    verts, codes = [], []
    for poly in polys:
        if poly.is_empty or not hasattr(poly, "exterior"):
            continue
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)
            if len(xy) < 3:
                continue
            verts.append(xy)
            codes.append([Path.MOVETO] + [Path.LINETO] * (len(xy) - 2) + [Path.CLOSEPOLY])
    if not verts:
        return None
    return PathPatch(Path(np.concatenate(verts), np.concatenate(codes)), **kw)


def _draw_obstacles(ax, scene: _Scene, hit=frozenset()) -> None:
    from matplotlib.patches import Polygon

    for j, (_, kind, geom) in enumerate(scene.obstacles):
        colour = _OI["vermillion"] if j in hit else _OI["grey"]
        if kind == "line":
            ax.plot(geom[:, 0], geom[:, 1], color=colour, lw=2.5, zorder=2)
        else:
            ax.add_patch(Polygon(geom, closed=True, facecolor=colour, edgecolor=_OI["dark"],
                                 lw=0.8, zorder=2))


def render_png(result, *, size=(900, 700), dpi: float = 100) -> bytes:
    """A static figure of a run (paper Fig. 4b style).

    Shows each mover's centroid path and control polygon, its swept region (when
    the run measured it), the body at 11 evenly spaced s, the obstacles (those
    touched in vermillion), contact points (×), props at start (dotted) and end,
    and a legend with each mover's e and weights.

    Parameters
    ----------
    result : RunResult
    size : (int, int)
        Width and height in pixels.
    dpi : float

    Returns
    -------
    bytes
        A PNG.
    """
    from matplotlib.patches import Patch, Polygon

    w, h = _check_size(size)
    dpi = number(dpi, "dpi", positive=True, hi=2400.0)
    scene = _Scene(result)
    fig = _figure((w, h), dpi)
    ax = fig.add_subplot()
    names = [o[0] for o in scene.obstacles]
    touched = {names.index(c.with_) for m in scene.movers for c in _contacts(m)
               if getattr(c, "with_", None) in names}
    _draw_obstacles(ax, scene, touched)
    s_dense = np.linspace(0.0, 1.0, 401)
    s11 = np.linspace(0.0, 1.0, 11)
    labelled = False
    for i, m in enumerate(scene.movers):
        colour = _MOVER_MPL[i % len(_MOVER_MPL)]
        region = getattr(getattr(m, "swept", None), "geometry", None)
        if region is not None:
            patch = _geom_patch(region, facecolor=colour, alpha=0.15, edgecolor="none",
                                zorder=1)
            if patch is not None:
                ax.add_patch(patch)
        for verts in _place(m.body.outline, m.motion.poses_at(s11)):
            ax.add_patch(Polygon(verts, closed=True, fill=False, edgecolor=colour, lw=1.0,
                                 zorder=3))
        path = m.motion.poses_at(s_dense)
        ctrl = m.motion.control
        w_txt = _fmt_w(m.motion.weights)
        ax.plot(path[:, 0], path[:, 1], color=colour, lw=1.8, zorder=4,
                label=f"{m.name}: e = {float(m.motion.e):.3g}, weights ({w_txt}), "
                      f"frame {m.motion.frame}")
        ax.plot(ctrl[:, 0], ctrl[:, 1], ls="--", marker="o", ms=4, color=_OI["dark"], lw=0.9,
                zorder=4, label="control polygon (principal-frame centroids)" if i == 0 else None)
        pts = [c.point for c in _contacts(m) if c.point is not None]
        if pts:
            pts = np.asarray(pts, dtype=np.float64)
            ax.plot(pts[:, 0], pts[:, 1], "X", mfc="white", mec="black", ms=9, mew=1.2,
                    ls="none", zorder=6, label="contact points" if not labelled else None)
            labelled = True
    for k, (_, geom, path, final) in enumerate(scene.props):
        start = geom if path is None else _transform_points(
            _prop_transforms(path, np.zeros(1)), geom)[0]
        ax.add_patch(Polygon(start, closed=True, fill=False, edgecolor=_OI["green"], ls=":",
                             lw=1.2, zorder=3, label="props at the start" if k == 0 else None))
        ax.add_patch(Polygon(_transform_points(final, geom)[0], closed=True,
                             facecolor=_OI["green"], alpha=0.6, edgecolor=_OI["green"], zorder=3,
                             label="props at the end" if k == 0 else None))
    bounds = scene.bounds()
    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    ax.grid(True, color="0.92")
    ax.set_axisbelow(True)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    title = scene.name or "motion"
    region = ("swept region, " if any(getattr(getattr(m, "swept", None), "geometry", None)
                                      is not None for m in scene.movers) else "")
    ax.set_title(f"{title}: path, control polygon, {region}the body at 11 evenly spaced s",
                 fontsize=10)
    handles = ax.get_legend_handles_labels()[0]
    if touched:
        handles.append(Patch(facecolor=_OI["vermillion"], edgecolor=_OI["dark"],
                             label="obstacle touched"))
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    _tight(fig)
    _equal_fill(fig, ax, bounds)
    return _png(fig)


def _tight(fig) -> None:
    """tight_layout, quietly (it warns, and does nothing, when the figure is tiny)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.tight_layout()


def _equal_fill(fig, ax, bounds) -> None:
    """Equal x and y scales, widening the data box to the laid-out axes."""
    pos = ax.get_position()
    aw, ah = pos.width * fig.bbox.width, pos.height * fig.bbox.height
    x0, x1, y0, y1 = bounds
    unit = max((x1 - x0) / aw, (y1 - y0) / ah)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    ax.set_xlim(cx - 0.5 * unit * aw, cx + 0.5 * unit * aw)
    ax.set_ylim(cy - 0.5 * unit * ah, cy + 0.5 * unit * ah)


# --------------------------------------------------------------------------- paper figures


def _paper_controls(scenarios_dir) -> tuple[np.ndarray, np.ndarray]:
    """Principal control poses (radians) of the shipped two- and three-pose paper scenarios."""
    from pathlib import Path

    from shapemotion.pipeline import prepare_mover
    from shapemotion.scenario import load_scenario

    out = []
    for name in ("paper-two-poses.toml", "paper-three-poses.toml"):
        sc = load_scenario(Path(scenarios_dir) / name)
        # The paper's poses are those of the principal frame (centroid, major axis).
        out.append(np.asarray(prepare_mover(sc.movers[0]).motion.control, dtype=np.float64))
    two, three = out
    if two.shape != (2, 3) or three.shape != (3, 3):
        raise ValueError(f"{scenarios_dir}: the paper scenarios must have 2 and 3 control poses, "
                         f"got {two.shape[0]} and {three.shape[0]}")
    return two, three


def _ellipse(a: float, b: float, n: int = 72) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([a * np.cos(t), b * np.sin(t)])


def _paper_axes(fig, caption: str):
    # Fixed margins (tight_layout would cost a full layout pass per figure).
    fig.subplots_adjust(left=0.085, right=0.98, top=0.93, bottom=0.17)
    ax = fig.add_subplot()
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, color="0.92")
    ax.set_axisbelow(True)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.text(0.5, 0.012, _wrap(caption, 110), ha="center", va="bottom", fontsize=7.5)
    return ax


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _finish(fig, ax, title: str) -> bytes:
    ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=7.5, framealpha=0.9)
    return _png(fig)


def _e_colours(n: int):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.05, 0.8, n)]


def _mark_control(ax, ctrl, label="control poses") -> None:
    ax.plot(ctrl[:, 0], ctrl[:, 1], "s", color="black", ms=5, zorder=5, label=label)
    for i, p in enumerate(ctrl):
        ax.annotate(f"P{i}", (p[0], p[1]), xytext=(5, 5), textcoords="offset points",
                    fontsize=8)


def paper_figures(scenarios_dir) -> dict[str, bytes]:
    """The paper's Figures 4(a–c), 5(a–b), 6(a–b) and 7(a–c) as PNG bytes.

    Built from the control poses of the shipped ``paper-two-poses.toml`` and
    ``paper-three-poses.toml`` (Eqs. 32 and 34) with e from Eq. (33) and the
    weight sets of Section 5. Paths depend on e alone, not on the object's size;
    where an object is drawn (Fig. 4b, 4c) it is an ellipse with a = 2 and
    b = e·a (the paper does not print the size), whose inertia ellipse is itself.

    Parameters
    ----------
    scenarios_dir : str or Path
        The folder holding the shipped paper scenarios.

    Returns
    -------
    dict
        ``{"fig4a.png": bytes, …}`` with the keys of :data:`PAPER_FIGURES`.
    """
    from matplotlib.patches import Polygon

    from shapemotion.motion.casteljau import casteljau, rational_bezier

    two, three = _paper_controls(scenarios_dir)
    s = np.linspace(0.0, 1.0, 401)
    s11 = np.linspace(0.0, 1.0, 11)
    size, dpi = (720, 560), 110
    out: dict[str, bytes] = {}
    note = ("object: any shape whose inertia ellipse has b/a = e "
            "(the path does not depend on its size)")

    # Fig. 4a: four e and the straight line.
    fig = _figure(size, dpi)
    ax = _paper_axes(fig, f"Two-position interpolations, weights (1, 1); {note}.")
    for e, col in zip(PAPER_E, _e_colours(4), strict=True):
        p = casteljau(two, s, e=e, weights=(1, 1))
        ax.plot(p[:, 0], p[:, 1], color=col, lw=1.8, label=f"shape-dependent, e = {e}")
    line = rational_bezier(two, s, (1, 1))
    ax.plot(line[:, 0], line[:, 1], color=_OI["vermillion"], lw=1.6,
            label="straight line (linear interpolation)")
    _mark_control(ax, two)
    out["fig4a.png"] = _finish(fig, ax, "Fig. 4(a)  two positions, various e, w = (1, 1)")

    # Fig. 4b / 4c: the object at eleven positions.
    for key, e, col, tag in (("fig4b.png", 0.1, _OI["blue"], "4(b)"),
                             ("fig4c.png", 0.5, _OI["green"], "4(c)")):
        fig = _figure(size, dpi)
        ax = _paper_axes(fig, f"Object: ellipse a = {PAPER_A:g}, b = e·a = {e * PAPER_A:g} "
                              f"(the paper does not print the size); weights (1, 1).")
        p = casteljau(two, s, e=e, weights=(1, 1))
        ax.plot(p[:, 0], p[:, 1], color=col, lw=1.4, label=f"path, e = {e}")
        body = _ellipse(PAPER_A, e * PAPER_A)
        for k, verts in enumerate(_place(body, casteljau(two, s11, e=e, weights=(1, 1)))):
            ax.add_patch(Polygon(verts, closed=True, fill=False, edgecolor=col, lw=1.0,
                                 label="object at s = 0, 0.1, …, 1" if k == 0 else None))
        _mark_control(ax, two)
        ax.autoscale_view()
        out[key] = _finish(fig, ax, f"Fig. {tag}  e = {e} with the object at eleven positions")

    # Fig. 5a / 5b: unequal weights vs the rational linear interpolation.
    for key, wts, tag in (("fig5a.png", (1, 0.25), "5(a)"), ("fig5b.png", (1, 5), "5(b)")):
        fig = _figure(size, dpi)
        ax = _paper_axes(fig, f"e = 0.1, weights ({_fmt_w(wts)}); markers at s = 0, 0.1, …, 1; "
                              f"dotted: equal weights for reference; {note}.")
        for wset, ls, lw, alpha in (((1, 1), ":", 1.0, 0.7), (wts, "-", 1.8, 1.0)):
            p = casteljau(two, s, e=0.1, weights=wset)
            q = rational_bezier(two, s, wset)
            pm = casteljau(two, s11, e=0.1, weights=wset)
            qm = rational_bezier(two, s11, wset)
            lab = wset == wts
            ax.plot(p[:, 0], p[:, 1], ls=ls, lw=lw, alpha=alpha, color=_OI["blue"],
                    label=f"shape-dependent, e = 0.1, w = ({_fmt_w(wset)})")
            ax.plot(q[:, 0], q[:, 1], ls=ls, lw=lw, alpha=alpha, color=_OI["vermillion"],
                    label=f"rational linear, w = ({_fmt_w(wset)})")
            if lab:
                ax.plot(pm[:, 0], pm[:, 1], "o", ms=3.5, color=_OI["blue"])
                ax.plot(qm[:, 0], qm[:, 1], "o", ms=3.5, color=_OI["vermillion"])
        _mark_control(ax, two)
        out[key] = _finish(fig, ax, f"Fig. {tag}  e = 0.1, w = ({_fmt_w(wts)}) vs linear "
                                    f"(rational) interpolation")

    # Fig. 6a: three poses, four e and the quadratic Bézier.
    fig = _figure(size, dpi)
    ax = _paper_axes(fig, f"Three-position Bézier-like motions, weights (1, 1, 1); {note}.")
    for e, col in zip(PAPER_E, _e_colours(4), strict=True):
        p = casteljau(three, s, e=e, weights=(1, 1, 1))
        ax.plot(p[:, 0], p[:, 1], color=col, lw=1.8, label=f"Bézier-like, e = {e}")
    q = rational_bezier(three, s, (1, 1, 1))
    ax.plot(q[:, 0], q[:, 1], color=_OI["vermillion"], lw=1.6, label="quadratic Bézier")
    ax.plot(three[:, 0], three[:, 1], ls="--", color="0.5", lw=0.8)
    _mark_control(ax, three)
    out["fig6a.png"] = _finish(fig, ax, "Fig. 6(a)  three positions, various e, w = (1, 1, 1)")

    # Fig. 6b: control triangle and curved control triangle for e = 0.1.
    fig = _figure(size, dpi)
    ax = _paper_axes(fig, "e = 0.1, weights (1, 1, 1); curved sides: two-position "
                          f"shape-dependent motions P0–P1, P1–P2, P0–P2 (w = (1, 1)); {note}.")
    tri = three[[0, 1, 2, 0]]
    ax.plot(tri[:, 0], tri[:, 1], color=_OI["vermillion"], lw=1.0, ls="--",
            label="Bézier control triangle")
    for k, (i, j) in enumerate(((0, 1), (1, 2), (0, 2))):
        p = casteljau(three[[i, j]], s, e=0.1, weights=(1, 1))
        ax.plot(p[:, 0], p[:, 1], color=_OI["blue"], lw=1.0, ls="--",
                label="curved control triangle (e = 0.1)" if k == 0 else None)
    p = casteljau(three, s, e=0.1, weights=(1, 1, 1))
    ax.plot(p[:, 0], p[:, 1], color=_OI["blue"], lw=2.0, label="Bézier-like motion, e = 0.1")
    ax.plot(q[:, 0], q[:, 1], color=_OI["vermillion"], lw=2.0, label="quadratic Bézier")
    _mark_control(ax, three)
    out["fig6b.png"] = _finish(fig, ax, "Fig. 6(b)  control triangle and curved control "
                                        "triangle, e = 0.1")

    # Fig. 7a–c: weights on the Bézier-like motion vs the rational quadratic Bézier.
    for key, wts, tag in (("fig7a.png", (1, 1, 1), "7(a)"), ("fig7b.png", (1, 0.25, 1), "7(b)"),
                          ("fig7c.png", (1, 5, 1), "7(c)")):
        fig = _figure(size, dpi)
        ax = _paper_axes(fig, f"e = 0.1, weights ({_fmt_w(wts)}); {note}.")
        p = casteljau(three, s, e=0.1, weights=wts)
        q = rational_bezier(three, s, wts)
        ax.plot(p[:, 0], p[:, 1], color=_OI["blue"], lw=1.8,
                label=f"Bézier-like, e = 0.1, w = ({_fmt_w(wts)})")
        ax.plot(q[:, 0], q[:, 1], color=_OI["vermillion"], lw=1.8,
                label=f"rational quadratic Bézier, w = ({_fmt_w(wts)})")
        ax.plot(three[:, 0], three[:, 1], ls="--", color="0.5", lw=0.8)
        _mark_control(ax, three)
        out[key] = _finish(fig, ax, f"Fig. {tag}  e = 0.1 vs rational quadratic Bézier, "
                                    f"w = ({_fmt_w(wts)})")
    return out


# --------------------------------------------------------------------------- comparison studies


def compare_png(rows, paths, scenario, *, size=(1500, 520), dpi: float = 100) -> bytes:
    """Three panels comparing the motions of a study.

    (a) every centroid path over the obstacles, coloured by e (cividis),
    colliding ones dashed; (b) swept area against e (× collided),
    one line per weight set (and frame, and mover when there are several);
    (c) minimum clearance against e, with a zero line.

    Parameters
    ----------
    rows : list of dict
        Keys ``mover, e, weights`` (str such as ``"1,0.25,1"``, or a sequence of
        numbers), ``frame,
        collided, min_clearance`` (float or None), ``swept_area`` (float or None).
    paths : list of dict
        Keys ``mover, e, weights, collided, xy`` ((K, 2) centroid path).
    scenario : Scenario
        For the obstacles.

    Returns
    -------
    bytes
        A PNG.
    """
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import ListedColormap, Normalize
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon

    w, h = _check_size(size)
    dpi = number(dpi, "dpi", positive=True, hi=2400.0)
    rows, paths = list(rows), list(paths)
    es = [float(r["e"]) for r in rows] + [float(p["e"]) for p in paths]
    lo, hi = (min(es), max(es)) if es else (0.0, 1.0)
    if hi - lo < 1e-12:
        lo, hi = lo - 0.05, hi + 0.05
    norm = Normalize(lo, hi)
    # cividis without its palest yellows, which vanish on white.
    cmap = ListedColormap(colormaps["cividis"](np.linspace(0.0, 0.82, 256)), "cividis_dark")
    fig = _figure((w, h), dpi)
    ax_a, ax_b, ax_c = fig.subplots(1, 3, gridspec_kw={"width_ratios": (1.25, 1, 1)})

    for o in getattr(scenario, "obstacles", ()) or ():
        kind, geom = _shape_geometry(o.shape)
        if kind == "line":
            ax_a.plot(geom[:, 0], geom[:, 1], color=_OI["grey"], lw=2.5)
        else:
            ax_a.add_patch(Polygon(geom, closed=True, facecolor=_OI["grey"],
                                   edgecolor=_OI["dark"], lw=0.8))
    for p in sorted(paths, key=lambda p: float(p["e"])):
        xy = np.asarray(p["xy"], dtype=np.float64).reshape(-1, 2)
        if not xy.size:
            continue
        col = cmap(norm(float(p["e"])))
        bad = bool(p.get("collided"))
        ax_a.plot(xy[:, 0], xy[:, 1], color=col, lw=1.4, ls=(0, (4, 2)) if bad else "-")
    ax_a.set_aspect("equal", adjustable="datalim")
    ax_a.autoscale_view()
    ax_a.set_title("(a) centroid paths, coloured by e", fontsize=10)
    ax_a.set_xlabel("x")
    ax_a.set_ylabel("y")
    fig.colorbar(ScalarMappable(norm, cmap), ax=ax_a, label="e", shrink=0.85)
    ax_a.legend(handles=[Line2D([], [], color="0.3", ls="-", label="clear"),
                         Line2D([], [], color="0.3", ls=(0, (4, 2)), label="collided")],
                fontsize=7.5, loc="best")

    movers = {str(r.get("mover")) for r in rows}
    frames = {str(r.get("frame")) for r in rows}
    groups: dict[tuple, list] = {}
    for r in rows:
        wts = r.get("weights")
        wts = wts if isinstance(wts, str) else _fmt_w(wts)
        key = (str(r.get("mover")), wts, str(r.get("frame")))
        groups.setdefault(key, []).append(r)
    colours = [_OI[k] for k in ("blue", "orange", "green", "purple", "sky", "vermillion",
                                "yellow", "dark")]
    for g, (key, grp) in enumerate(sorted(groups.items())):
        grp = sorted(grp, key=lambda r: float(r["e"]))
        mover, wts, frame = key
        label = f"w = ({wts})"
        if len(frames) > 1:
            label += f", frame {frame}"
        if len(movers) > 1:
            label = f"{mover}: {label}"
        col = colours[g % len(colours)]
        e = np.array([float(r["e"]) for r in grp])
        bad = np.array([bool(r.get("collided")) for r in grp])
        for ax, field in ((ax_b, "swept_area"), (ax_c, "min_clearance")):
            y = np.array([np.nan if r.get(field) is None else float(r[field]) for r in grp])
            if np.all(np.isnan(y)):
                continue
            ax.plot(e, y, "-o", color=col, ms=4, lw=1.4, label=label)
            if bad.any():
                ax.plot(e[bad], y[bad], "x", color="black", ms=8, mew=1.8, zorder=5)
    ax_b.set_title("(b) swept area against e (× collided)", fontsize=10)
    ax_b.set_xlabel("e")
    ax_b.set_ylabel("swept area")
    ax_c.axhline(0.0, color="black", lw=0.9)
    ax_c.set_title("(c) minimum clearance against e (× collided)", fontsize=10)
    ax_c.set_xlabel("e")
    ax_c.set_ylabel("minimum clearance")
    for ax in (ax_b, ax_c):
        ax.grid(True, color="0.92")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7.5, loc="best")
    name = getattr(scenario, "name", "")
    if name:
        fig.suptitle(f"{name}: comparison study", fontsize=11)
    _tight(fig)
    return _png(fig)


# --------------------------------------------------------------------------- optimize.png
# (a) the baseline and the best motion of the optimised mover: obstacles, both swept
# regions, both centroid paths and their control poses; (b) the objective against the
# evaluation index, feasible and infeasible candidates marked.


def _draw_geom(ax, geom, **kw) -> None:
    kind = getattr(geom, "geom_type", "")
    if kind in ("LineString", "LinearRing"):
        xy = np.asarray(geom.coords)
        ax.plot(xy[:, 0], xy[:, 1], color=kw.get("edgecolor", _OI["dark"]), lw=2.0, zorder=3)
        return
    if kind == "Point":
        ax.plot([geom.x], [geom.y], "o", color=kw.get("edgecolor", _OI["dark"]), ms=3, zorder=3)
        return
    patch = _geom_patch(geom, **kw)
    if patch is not None:
        ax.add_patch(patch)


def _named_mover(run, name):
    return next(m for m in run.movers if m.name == name)


def _draw_motion(ax, mr, colour: str, label: str, dashed: bool) -> None:
    from shapemotion.motion.poses import vertices_at

    if mr.swept is not None:
        _draw_geom(ax, mr.swept.geometry, facecolor=colour, edgecolor=colour, alpha=0.22,
                   lw=0.6, zorder=1, label=f"{label} swept region "
                   f"(area {mr.swept.area:.4g})")
    s = np.linspace(0.0, 1.0, 400)
    c = mr.motion.poses_at(s)
    ax.plot(c[:, 0], c[:, 1], ls="--" if dashed else "-", color=colour, lw=1.6, zorder=4,
            label=f"{label} centroid path")
    ctrl = mr.motion.control
    ax.plot(ctrl[:, 0], ctrl[:, 1], ls=":", marker="s", ms=4, color=colour, lw=0.8,
            alpha=0.8, zorder=4, label=f"{label} control poses")
    for q in (c[0], c[-1]):
        v = np.asarray(vertices_at(q[None, :], mr.body.outline)).reshape(-1, 2)
        v = np.vstack([v, v[:1]])
        ax.plot(v[:, 0], v[:, 1], color=colour, lw=0.9, zorder=4)


def _finite(v):
    return v is not None and math.isfinite(v)


def optimize_png(*, baseline, best, mover: str, history, objective: str, clearance: float,
                 size=(1400, 600), dpi: float = 100) -> bytes:
    """Draw ``optimize.png``.

    Parameters
    ----------
    baseline, best : RunResult or None
        Runs (with swept regions) of the scenario as given and of the best
        feasible candidate; ``best`` None when there is none.
    mover : str
        The optimised mover.
    history : sequence of optimize.Evaluation
        Every evaluation, index 0 the baseline.
    objective : str
        Its name, for the labels.
    clearance : float
        The margin, for the caption.

    Returns
    -------
    bytes
        A PNG.
    """
    from shapemotion.measure import obstacle_geometry

    fig = _figure(size, dpi)
    ax, bx = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1.0]})

    # (a) the motions
    sc = baseline.scenario
    for k, ob in enumerate(sc.obstacles):
        _draw_geom(ax, obstacle_geometry(ob.shape), facecolor=_OI["grey"],
                   edgecolor=_OI["dark"], lw=0.8, zorder=3,
                   label="obstacles" if k == 0 else None)
    mb = _named_mover(baseline, mover)
    _draw_motion(ax, mb, _OI["vermillion"], "baseline", dashed=True)
    if best is not None:
        _draw_motion(ax, _named_mover(best, mover), _OI["blue"], "best", dashed=False)
    ax.set_aspect("equal", adjustable="box")
    ax.margins(0.04)
    ax.autoscale_view()
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=7, ncols=2,
              frameon=False)
    title = f"(a) {sc.name}: mover {mover!r}, swept regions shaded"
    if best is None:
        title += " (no feasible candidate)"
    ax.set_title(title, fontsize=10)

    # (b) the objective against evaluation
    idx = np.array([h.index for h in history])
    val = np.array([h.objective if _finite(h.objective) else np.nan for h in history])
    ok = np.array([h.feasible for h in history], dtype=bool)
    bad_val = ~ok & np.isfinite(val)
    no_val = ~ok & ~np.isfinite(val)
    bx.scatter(idx[ok], val[ok], s=14, color=_OI["blue"], label="feasible", zorder=3)
    if bad_val.any():
        bx.scatter(idx[bad_val], val[bad_val], s=22, marker="x", color=_OI["purple"],
                   label="infeasible (collides or inside the margin)", zorder=3)
    finite = val[np.isfinite(val)]
    if no_val.any():
        top = finite.max() if finite.size else 1.0
        span = (finite.max() - finite.min()) if finite.size > 1 else abs(top) or 1.0
        bx.scatter(idx[no_val], np.full(no_val.sum(), top + 0.05 * span), s=18, marker="v",
                   color=_OI["dark"], label="not evaluable (vanishing denominator)", zorder=3)
    if ok.any():
        run_best = np.where(ok, val, np.inf)
        run_best = np.minimum.accumulate(run_best)
        shown = np.isfinite(run_best)
        bx.step(idx[shown], run_best[shown], where="post", color=_OI["blue"], lw=1.2, alpha=0.7,
                label="best feasible so far")
    if history and _finite(history[0].objective):
        bx.axhline(history[0].objective, color=_OI["vermillion"], ls="--", lw=1.0, label="baseline")
    from matplotlib.ticker import MaxNLocator

    bx.xaxis.set_major_locator(MaxNLocator(integer=True))
    bx.set_xlabel("evaluation")
    bx.set_ylabel(objective)
    bx.grid(True, lw=0.3, alpha=0.5)
    bx.legend(loc="best", fontsize=8, framealpha=0.85)
    bx.set_title(f"(b) {objective} per evaluation (clearance margin {clearance:g})",
                 fontsize=10)

    fig.tight_layout()
    return _png(fig)

"""GIF animations of a run (:func:`render_gif`).

The point of this module is speed: matplotlib draws the static frame once
(axes, ticks, labels, title) in grey levels; obstacles and the faint
control-pose outlines are rasterised once; each frame then only composites the
trail mask, the static layers and the moving parts, drawn with
``PIL.ImageDraw`` straight into **palette indices**. Every frame therefore uses
the fixed palette :data:`~shapemotion.render.palette.PALETTE` exactly: no
quantisation per frame, no dithering noise in flat areas, and every scene
colour can be found in the GIF by its exact RGB value.
"""

from __future__ import annotations

import math

import numpy as np

from shapemotion._progress import progress_bar
from shapemotion.errors import InputError
from shapemotion.model import LIMITS
from shapemotion.render import gif_legend
from shapemotion.render.options import check_dpi, check_fps, check_int, check_size, gif_delays
from shapemotion.render.palette import IDX, MOVER_KEYS, TRAIL_KEYS, palette_bytes
from shapemotion.render.raster import Raster, font, font_px, poly, substeps
from shapemotion.render.scene import Scene, frame_contacts, place, prop_transforms, transform_points

GIF_CHUNK = 64  # frames encoded at a time
#: Thinnest a hit obstacle is drawn, in pixels, so a 0.01-thick wall still shows.
HIT_MIN_PX = 3


def render_gif(
    result, *, frames: int = 120, fps: float = 30, size=(600, 600), dpi: float = 100, progress=None
) -> bytes:
    """Animate a run as a GIF.

    Each frame shows the obstacles (vermillion, at least :data:`HIT_MIN_PX`
    pixels wide, while a mover touches them), the region swept so far as a
    light trail, every mover at its pose with its principal axes (yellow U and
    V lines through the centroid, of lengths a and b), the control poses as
    faint outlines, the contact points, the props at their pose, a caption
    with s, the time ``s × duration`` and each mover's e, and a legend
    naming each of these marks (left out when the image is too small for it).

    Parameters
    ----------
    result : RunResult
        From :func:`shapemotion.pipeline.run_scenario`.
    frames : int
        Number of frames, at s = 0, 1/(frames−1), …, 1; in [1, ``LIMITS["frames"]``].
    fps : float
        Frames per second, in [0.01, ``LIMITS["fps"]`` = 50]. A GIF stores each
        frame's delay in whole centiseconds and browsers play delays under
        2 cs as 10 cs, hence the cap; delays of 3 and 4 cs are mixed (at
        30 fps) so that the animation lasts ``frames / fps`` seconds to within
        a centisecond.
    size : (int, int)
        Width and height in pixels, each in [16, ``LIMITS["pixels"]``].
    dpi : float
        Resolution of the matplotlib static frame (sets the size of its text),
        in ``LIMITS["dpi"]``.
    progress : bool or None
        A tqdm bar on stderr: None shows it only when stderr is a terminal,
        False never, True always.

    Returns
    -------
    bytes
        The GIF (looping), every frame in the fixed palette
        :data:`~shapemotion.render.palette.PALETTE` followed by a grey ramp.

    Raises
    ------
    LimitError
        frames, fps, size or dpi above its limit.
    ValueError
        Any other bad option, or a result without movers.

    Notes
    -----
    A frame k counts as a contact frame when a contact interval of a mover
    meets the s range (s[k−1], s[k]] that the frame's trail stamps cover, so
    contacts shorter than one frame step are still shown.

    Examples
    --------
    >>> gif = render_gif(run_scenario(load_scenario("scenarios/three-pose-post.toml")),
    ...                  frames=60, fps=30)   # doctest: +SKIP
    """
    frames = check_int(frames, "frames", 1, LIMITS["frames"])
    fps = check_fps(fps)
    w, h = check_size(size)
    dpi = check_dpi(dpi)
    scene = Scene(result)
    if not scene.movers:
        raise InputError("result: no movers to render")
    anim = Animation(scene, np.linspace(0.0, 1.0, frames), (w, h), dpi)
    return _encode(anim, gif_delays(frames, fps), progress)


class Animation:
    """Everything a frame needs, precomputed in pixels for all frames."""

    def __init__(self, scene: Scene, s: np.ndarray, size, dpi):
        from PIL import ImageDraw

        w, h = size
        self.scene, self.s, self.size = scene, s, size
        self.font = font(font_px(size))
        self.legend_font = font(max(10, round(0.85 * font_px(size))))
        self.legend = gif_legend.layout(gif_legend.items(scene), self.legend_font, w, 0.2 * h)
        self.raster = Raster(
            scene.bounds(), size, dpi, scene.name, self.legend.height if self.legend else 0.0
        )
        self.line_w = max(1, round(min(w, h) / 300))
        self.dot_r = max(2.5, min(w, h) / 120)
        self._static_layers()
        self._moving_parts()
        self.hit, self.points = frame_contacts(scene.movers, s, [o[0] for o in scene.obstacles])
        self.trail = _new_image(size, 0)
        self.trail_draw = ImageDraw.Draw(self.trail)
        self.trail_lut = np.zeros(256, dtype=np.uint8)
        for i in range(len(scene.movers)):
            self.trail_lut[i + 1] = IDX[TRAIL_KEYS[i % len(TRAIL_KEYS)]]
        self.caption = _caption_parts(scene, s)

    def _static_layers(self) -> None:
        """Obstacles, control outlines and the legend, as an overlay (255 = none)."""
        from PIL import ImageDraw

        raster = self.raster
        overlay = _new_image(self.size, 255)
        od = ImageDraw.Draw(overlay)
        self.obstacle_px = []
        for _, kind, geom in self.scene.obstacles:
            p = raster.px(geom)
            self.obstacle_px.append((kind, p))
            if kind == "line":
                od.line(p.reshape(-1).tolist(), fill=IDX["obstacle_edge"], width=3)
            else:
                poly(od, p, fill=IDX["obstacle"], outline=IDX["obstacle_edge"])
        for m in self.scene.movers:
            for verts in place(m.body.outline, m.motion.control):
                poly(od, raster.px(verts), outline=IDX["control"])
        if self.legend is not None:
            od.fontmode = "1"  # no anti-aliasing: values stay palette indices
            gif_legend.draw(od, self.legend, raster.legend_top, self.legend_font, self.line_w)
        self.overlay = np.asarray(overlay)
        self.over = self.overlay != 255

    def _moving_parts(self) -> None:
        """Mover outlines, axis lines, trail stamps and prop outlines in pixels, per frame."""
        raster, s = self.raster, self.s
        self.mover_px, self.axes_px, self.trail_px = [], [], []
        for m in self.scene.movers:
            poses = m.motion.poses_at(s)
            self.mover_px.append(raster.px(place(m.body.outline, poses)))
            a, b = float(m.body.a), float(m.body.b)
            c, si = np.cos(poses[:, 2]), np.sin(poses[:, 2])
            ends = (
                np.stack(
                    [
                        np.stack([-c, -si, c, si], axis=1) * (a / 2),
                        np.stack([si, -c, -si, c], axis=1) * (b / 2),
                    ],
                    axis=1,
                ).reshape(s.size, 2, 2, 2)
                + poses[:, None, None, :2]
            )
            self.axes_px.append(raster.px(ends))
            sub = substeps(m, s, raster)
            counts = [x.size for x in sub]
            stamps = raster.px(place(m.body.outline, m.motion.poses_at(np.concatenate(sub))))
            self.trail_px.append(np.split(stamps, np.cumsum(counts)[:-1]))
        self.props_px = [
            raster.px(transform_points(prop_transforms(path, s), geom))
            for _, geom, path, _ in self.scene.props
        ]

    def frame(self, k: int) -> np.ndarray:
        """Frame k as palette indices (h, w)."""
        from PIL import Image, ImageDraw

        for i in range(len(self.scene.movers)):
            for verts in self.trail_px[i][k]:
                poly(self.trail_draw, verts, fill=i + 1)
        tr = np.asarray(self.trail)
        f = self.raster.index.copy()
        on = (tr != 0) & self.raster.free
        f[on] = self.trail_lut[tr[on]]
        f[self.over] = self.overlay[self.over]
        img = Image.fromarray(f)
        d = ImageDraw.Draw(img)
        d.fontmode = "1"  # no anti-aliasing: values stay palette indices
        self._draw_hits(d, k)
        for pp in self.props_px:
            poly(d, pp[k], fill=IDX["prop"], outline=IDX["text"])
        for i in range(len(self.scene.movers)):
            colour = IDX[MOVER_KEYS[i % len(MOVER_KEYS)]]
            poly(d, self.mover_px[i][k], fill=colour, outline=IDX["text"])
            for seg in self.axes_px[i][k]:
                d.line(seg.reshape(-1).tolist(), fill=IDX["axes"], width=self.line_w)
        r = self.dot_r
        for x, y in self.points[k]:
            u, v = self.raster.px(np.array([x, y]))
            d.ellipse((u - r, v - r, u + r, v + r), fill=IDX["contact"], outline=IDX["text"])
        d.text(self.raster.caption_xy, self.caption(k), fill=IDX["text"], font=self.font)
        return np.asarray(img)

    def _draw_hits(self, d, k: int) -> None:
        # The edge is drawn HIT_MIN_PX wide in the highlight colour: a wall thinner
        # than a pixel has no fill to colour, and would not show otherwise.
        for j in sorted(self.hit[k]):
            kind, p = self.obstacle_px[j]
            if kind == "line":
                d.line(p.reshape(-1).tolist(), fill=IDX["contact"], width=HIT_MIN_PX)
            else:
                # PIL draws a polygon's wide outline inside it (nothing for a sliver), so
                # the edge is drawn as a closed line, centred on it.
                poly(d, p, fill=IDX["contact"])
                ring = np.vstack([p, p[:1]]).reshape(-1).tolist()
                d.line(ring, fill=IDX["contact"], width=HIT_MIN_PX, joint="curve")


def _new_image(size, fill: int):
    from PIL import Image

    return Image.new("L", tuple(size), fill)


def _caption_parts(scene: Scene, s: np.ndarray):
    """A function of the frame index giving its caption: s, t and each mover's e."""
    es = [f"{float(m.motion.e):.3g}" for m in scene.movers]
    if len(scene.movers) == 1:
        e_text = f"e = {es[0]}"
    else:
        e_text = "e: " + ", ".join(f"{m.name} {e}" for m, e in zip(scene.movers, es, strict=True))
    digits = max(3, math.ceil(math.log10(max(s.size - 1, 1))))  # distinct captions

    def caption(k: int) -> str:
        t = s[k] * scene.duration
        return f"s = {s[k]:.{digits}f}    t = {t:.2f} s    {e_text}"

    return caption


def _encode(anim: Animation, delays_cs: np.ndarray, progress) -> bytes:
    """Encode the frames in chunks of GIF_CHUNK and join them into one GIF."""
    import imageio.v3 as iio

    frames = anim.s.size
    w, h = anim.size
    chunk = np.empty((min(frames, GIF_CHUNK), h, w), dtype=np.uint8)
    parts: list[bytes] = []
    bar = progress_bar(frames, progress, desc="render", unit="frame", leave=False)
    try:
        for k in range(frames):
            chunk[k % GIF_CHUNK] = anim.frame(k)
            if k % GIF_CHUNK == GIF_CHUNK - 1 or k == frames - 1:
                n = k % GIF_CHUNK + 1
                # Pillow takes delays in ms and stores ms // 10: whole centiseconds pass exactly.
                ms = [10 * int(c) for c in delays_cs[k + 1 - n : k + 1]]
                if n == 1:
                    ms = ms[0]  # Pillow takes a list only for several frames
                parts.append(
                    iio.imwrite(
                        "<bytes>",
                        chunk[:n],
                        extension=".gif",
                        plugin="pillow",
                        mode="L",
                        is_batch=True,
                        palette=palette_bytes(),
                        duration=ms,
                        loop=0,
                        optimize=False,
                    )
                )
            bar.update(1)
    finally:
        bar.close()
    return join_gifs(parts)


def gif_split(data: bytes) -> tuple[bytes, bytes]:
    """Split a GIF into its head (header, colour table, extensions before the
    first frame) and its frame blocks (without the trailer)."""
    if data[:6] not in (b"GIF87a", b"GIF89a") or data[-1:] != b"\x3b":
        raise InputError("not a complete GIF")
    pos = 13
    flags = data[10]
    if flags & 0x80:
        pos += 3 * (2 << (flags & 7))
    while pos < len(data):
        block = data[pos]
        if block == 0x2C or block == 0x3B or (block == 0x21 and data[pos + 1] == 0xF9):
            break  # an image, the end, or a frame's graphic control extension
        if block != 0x21:
            raise InputError(f"unexpected GIF block 0x{block:02x} at byte {pos}")
        pos += 2
        while data[pos] != 0:  # data sub-blocks
            pos += data[pos] + 1
        pos += 1
    return data[:pos], data[pos:-1]


def join_gifs(parts: list[bytes]) -> bytes:
    """One GIF from GIFs encoded in chunks with the same size, palette and loop.

    Encoding in chunks keeps memory at one chunk of frames (Pillow's writer holds
    every frame it is given until it is done).
    """
    if len(parts) == 1:
        return parts[0]
    head, body = gif_split(parts[0])
    out = [head, body]
    out.extend(gif_split(p)[1] for p in parts[1:])
    out.append(b"\x3b")
    return b"".join(out)

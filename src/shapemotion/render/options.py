"""Checks of the rendering options (frames, fps, size, dpi) against ``model.LIMITS``,
and the GIF frame delays."""

from __future__ import annotations

import numpy as np

from shapemotion._validate import number
from shapemotion.errors import InputError, LimitError
from shapemotion.model import LIMITS


def check_int(value, name: str, lo: int, hi: int) -> int:
    """``value`` as an int in [lo, hi]; ValueError (LimitError above ``hi``) otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputError(f"{name}: must be an integer, got {value!r}")
    if int(value) > hi:
        raise LimitError(f"{name}: must be in [{lo}, {hi}], got {value}")
    if int(value) < lo:
        raise InputError(f"{name}: must be in [{lo}, {hi}], got {value}")
    return int(value)


def check_size(size, lo: int = 16) -> tuple[int, int]:
    """(width, height) in pixels, each side in [lo, LIMITS["pixels"]]."""
    try:
        w, h = size
    except (TypeError, ValueError) as exc:
        raise InputError(f"size: expected (width, height) in pixels, got {size!r}") from exc
    hi = LIMITS["pixels"]
    return check_int(w, "size[0]", lo, hi), check_int(h, "size[1]", lo, hi)


def check_dpi(dpi) -> float:
    """dpi as a float in LIMITS["dpi"]."""
    lo, hi = LIMITS["dpi"]
    value = number(dpi, "dpi", positive=True)
    if value > hi:
        raise LimitError(f"dpi: must be in [{lo}, {hi}], got {dpi}")
    if value < lo:
        raise InputError(f"dpi: must be in [{lo}, {hi}], got {dpi}")
    return value


#: Slowest frame rate: one frame a 655.35 s is the longest delay a GIF can store.
MIN_FPS = 0.01


def check_fps(fps) -> float:
    """fps as a float in [MIN_FPS, LIMITS["fps"]].

    GIF frame delays are whole centiseconds, and browsers play delays of 0 or
    1 cs as 10 cs: above 50 fps (2 cs a frame) the animation would play slower
    than asked, not faster, so higher rates are refused.
    """
    value = number(fps, "fps", positive=True)
    hi = LIMITS["fps"]
    if value > hi:
        raise LimitError(
            f"fps: at most {hi} (GIF delays are whole centiseconds and "
            f"browsers slow down delays under 2 cs), got {fps}"
        )
    if value < MIN_FPS:
        raise InputError(
            f"fps: at least {MIN_FPS} (the longest GIF frame delay is 655 s), got {fps}"
        )
    return value


def gif_delays(frames: int, fps: float) -> np.ndarray:
    """Per-frame GIF delays in centiseconds, shape (frames,), summing to frames/fps.

    A GIF stores each delay in whole centiseconds. Rounding 100/fps per frame
    drifts (30 fps → 3 cs → 33.3 fps); instead frame k ends at
    ``round((k + 1)·100/fps)`` cs, so the rounding is spread over the frames
    and the total is within half a centisecond of ``frames / fps`` seconds.

    Examples
    --------
    >>> gif_delays(6, 30).tolist()
    [3, 4, 3, 3, 4, 3]
    """
    ends = np.floor(np.arange(1, frames + 1) * (100.0 / fps) + 0.5).astype(np.int64)
    return np.diff(ends, prepend=0)

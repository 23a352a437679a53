"""render.options: option checks against model.LIMITS, and GIF delays."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion.errors import LimitError
from shapemotion.render.options import MIN_FPS, check_dpi, check_fps, check_size, gif_delays


def test_delays_at_30_fps_by_hand():
    # 100/30 = 3.33 cs: frame ends at round(3.33 k) = 3, 7, 10, 13, 17, 20 cs.
    assert gif_delays(6, 30).tolist() == [3, 4, 3, 3, 4, 3]
    assert gif_delays(120, 30).sum() == 400  # 4.00 s, where 120 × 3 cs would give 3.60 s


@given(st.integers(1, 5000), st.floats(MIN_FPS, 50.0))
def test_delays_sum_to_frames_over_fps(frames, fps):
    d = gif_delays(frames, fps)
    assert d.shape == (frames,)
    assert abs(d.sum() - 100.0 * frames / fps) <= 0.5 + 1e-9  # within half a centisecond
    ideal = 100.0 / fps
    assert np.all((d >= math.floor(ideal)) & (d <= math.ceil(ideal)))
    assert d.min() >= 2  # browsers slow down 0 and 1 cs delays


@pytest.mark.parametrize("fps", [50.000001, 60, 100])
def test_fps_above_the_limit(fps):
    with pytest.raises(LimitError, match="fps: at most 50"):
        check_fps(fps)


def test_fps_limit_is_read_from_the_model(set_limit):
    set_limit("fps", 25)
    with pytest.raises(LimitError, match="at most 25"):
        check_fps(30)
    assert check_fps(25) == 25.0


@pytest.mark.parametrize("fps", [0, -1, 0.001, float("nan")])
def test_bad_fps(fps):
    with pytest.raises(ValueError, match="fps"):
        check_fps(fps)


def test_size_and_dpi_limits():
    assert check_size((16, 4096)) == (16, 4096)
    with pytest.raises(LimitError, match=r"size\[0\]: must be in \[16, 4096\], got 4097"):
        check_size((4097, 100))
    with pytest.raises(ValueError, match=r"size\[1\]"):
        check_size((100, 15))
    assert check_dpi(1200) == 1200.0
    with pytest.raises(LimitError, match="dpi"):
        check_dpi(1201)
    with pytest.raises(ValueError, match="dpi"):
        check_dpi(5)

"""render.palette: the GIF's fixed colour table."""

from __future__ import annotations

import numpy as np

from shapemotion.render.palette import (
    GIF_COLOURS,
    GREY_LEVELS,
    IDX,
    PALETTE,
    grey_lut,
    palette_bytes,
    palette_rows,
)


def test_rows_are_distinct_scene_colours_first():
    rows = palette_rows()
    assert len(rows) == GIF_COLOURS
    assert len(set(rows)) == GIF_COLOURS  # Pillow remaps duplicates, slowly
    assert rows[: len(PALETTE)] == list(PALETTE.values())
    assert len(palette_bytes()) == 3 * GIF_COLOURS


def test_grey_lut_maps_to_the_nearest_grey():
    lut = grey_lut()
    rows = np.asarray(palette_rows(), dtype=int)
    assert lut[0] == IDX["text"] and lut[255] == IDX["background"]
    for g in (1, 60, 127, 128, 200, 254):
        grey = rows[lut[g]]
        assert grey[0] == grey[1]  # a grey (the blue channel may be flipped by 1)
        # no palette grey is nearer (by hand: levels are 255/47 ≈ 5.4 apart)
        assert abs(int(grey[0]) - g) <= 255 / (GREY_LEVELS + 1) / 2 + 1

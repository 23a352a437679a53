"""Colours: the GIF's fixed palette (scene colours and a grey ramp) and the PNG colours.

Both use the Okabe–Ito colour-blind-safe hues, so a mover is the same blue in a
GIF and in a PNG.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GIF_COLOURS", "GREY_LEVELS", "PALETTE"]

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
MOVER_KEYS = ("mover", "mover2", "mover3", "mover4")
TRAIL_KEYS = ("trail", "trail2", "trail3", "trail4")
#: Palette index of each scene colour.
IDX = {name: i for i, name in enumerate(PALETTE)}

#: Matplotlib colours (PNG figures): the same Okabe–Ito set.
OI = {
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "orange": "#E69F00",
    "green": "#009E73",
    "sky": "#56B4E9",
    "purple": "#CC79A7",
    "yellow": "#F0E442",
    "grey": "#999999",
    "dark": "#4D4D4D",
}
MOVER_MPL = (OI["blue"], OI["orange"], OI["purple"], OI["sky"])


def palette_rows() -> list[tuple[int, int, int]]:
    """The GIF palette: scene colours, a grey ramp, unused fillers; 64 distinct entries.

    Every entry is distinct so that Pillow's GIF writer keeps the indices as they
    are (it remaps duplicate colours, slowly).

    Returns
    -------
    list of (int, int, int)
        :data:`GIF_COLOURS` RGB rows, :data:`PALETTE` first.
    """
    rows = list(PALETTE.values())
    seen = set(rows)
    for g in grey_values():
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


def palette_bytes() -> bytes:
    """:func:`palette_rows` as the 192 bytes of a GIF colour table."""
    return bytes(np.asarray(palette_rows(), dtype=np.uint8).ravel())


def grey_values() -> np.ndarray:
    """Grey levels strictly between black and white (those two are scene colours)."""
    return np.round(np.linspace(0, 255, GREY_LEVELS + 2)[1:-1]).astype(np.uint8)


def grey_lut() -> np.ndarray:
    """Map every 8-bit grey value to the palette index of its nearest grey, shape (256,)."""
    levels = np.concatenate([[0], grey_values(), [255]]).astype(np.int16)
    nearest = np.argmin(np.abs(np.arange(256)[:, None] - levels[None, :]), axis=1)
    index = np.concatenate(
        [[IDX["text"]], len(PALETTE) + np.arange(GREY_LEVELS), [IDX["background"]]]
    )
    return index[nearest].astype(np.uint8)

"""Occupancy grids as rectangles: the occupied cells covered by few axis-aligned blocks.

A rectangle of cells is convex, so each block is one pymunk piece. One piece per cell
would put a 2,048² map of walls far over the piece limit; blocks keep it to about
the number of wall runs (docs/scenarios.md, "World files").
"""

from __future__ import annotations

import math

import numpy as np

from shapemotion.errors import InputError
from shapemotion.model import CellBlock

__all__ = ["cell_blocks", "cell_bounds", "cell_corners"]


def cell_blocks(mask) -> np.ndarray:
    """Disjoint blocks of cells that cover exactly the True cells of ``mask``.

    Every row's maximal runs of True cells are found at once (``np.diff``); a run
    that repeats, with the same columns, in the next row extends the block above
    it. Walls, rooms and box-shaped clutter thus become one block each; only
    staircase (diagonal) edges need one block per row.

    Parameters
    ----------
    mask : array_like of bool, shape (H, W)
        ``mask[j, i]`` is cell ``(i, j)``: column i, row j counted from the bottom
        (as in a ROS ``OccupancyGrid``, not as in the image).

    Returns
    -------
    ndarray of int64, shape (K, 4)
        ``(i0, j0, i1, j1)`` per block, half-open: cells ``i0 <= i < i1``,
        ``j0 <= j < j1``. Ordered by ``j1``, then ``i0``.

    Examples
    --------
    >>> m = np.array([[1, 1, 0], [1, 1, 0], [0, 1, 1]], dtype=bool)
    >>> cell_blocks(m).tolist()
    [[0, 0, 2, 2], [1, 2, 3, 3]]
    """
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise ValueError(f"mask: expected a 2-D array, got shape {m.shape}")
    h, w = m.shape
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = m
    d = np.diff(padded, axis=1)
    rows_s, starts = np.nonzero(d == 1)
    _, ends = np.nonzero(d == -1)  # row-major order: the k-th end closes the k-th start
    bounds = np.searchsorted(rows_s, np.arange(h + 1))
    out: list[tuple[int, int, int, int]] = []
    open_: dict[tuple[int, int], int] = {}
    s_list, e_list = starts.tolist(), ends.tolist()
    for j in range(h):
        a, b = bounds[j], bounds[j + 1]
        now: dict[tuple[int, int], int] = {}
        for run in zip(s_list[a:b], e_list[a:b], strict=True):
            now[run] = open_.pop(run, j)
        for (i0, i1), j0 in open_.items():
            out.append((i0, j0, i1, j))
        open_ = now
    out.extend((i0, j0, i1, h) for (i0, i1), j0 in open_.items())
    blocks = np.array(out, dtype=np.int64).reshape(-1, 4)
    return blocks[np.lexsort((blocks[:, 0], blocks[:, 3]))]


def cell_corners(block: CellBlock) -> np.ndarray:
    """The four corners (4, 2) of a block of map cells, counter-clockwise.

    Each corner is ``origin + R(yaw) · (i, j) · resolution`` from its integer indices
    (docs/scenarios.md, "World files"): never accumulated, so the corners that two
    neighbouring blocks share are the same floats.

    Examples
    --------
    >>> from shapemotion.model import CellBlock
    >>> cell_corners(CellBlock((2, 0, 4, 1), origin=(1.0, -1.0), resolution=0.5)).tolist()
    [[2.0, -1.0], [3.0, -1.0], [3.0, -0.5], [2.0, -0.5]]
    """
    return np.array(_cell_xy(block), dtype=np.float64)


def _cell_xy(block: CellBlock) -> list[tuple[float, float]]:
    # plain floats: the bounds of thousands of blocks are asked for on every run
    try:
        i0, j0, i1, j1 = (int(k) for k in block.cells)
        (ox, oy), res, yaw = (float(v) for v in block.origin), float(block.resolution), block.yaw
        yaw = float(yaw)
    except (TypeError, ValueError) as exc:
        raise InputError(f"CellBlock: bad fields {block!r}") from exc
    if not (i0 < i1 and j0 < j1):
        raise InputError(f"CellBlock.cells: expected i0 < i1 and j0 < j1, got {block.cells!r}")
    if not (res > 0 and all(map(math.isfinite, (ox, oy, res, yaw)))):
        raise InputError(f"CellBlock: needs a finite origin and yaw, resolution > 0: {block!r}")
    ij = ((i0 * res, j0 * res), (i1 * res, j0 * res), (i1 * res, j1 * res), (i0 * res, j1 * res))
    if yaw == 0.0:  # the common case, exact to one rounding per coordinate
        return [(ox + i, oy + j) for i, j in ij]
    c, sn = math.cos(yaw), math.sin(yaw)
    return [(ox + (c * i - sn * j), oy + (sn * i + c * j)) for i, j in ij]


def cell_bounds(block: CellBlock) -> tuple[float, float, float, float, float, float]:
    """``(xmin, ymin, xmax, ymax, px, py)`` of a block: its box and its first corner."""
    xy = _cell_xy(block)
    xs, ys = [p[0] for p in xy], [p[1] for p in xy]
    return min(xs), min(ys), max(xs), max(ys), xy[0][0], xy[0][1]

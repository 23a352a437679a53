"""A 2,048² occupancy map with walls and clutter loads fast and stays within the limits."""

from __future__ import annotations

import time

import numpy as np
import pytest
import shapely
from PIL import Image

import shapemotion as sm
from shapemotion.geometry import cell_corners, piece_count
from shapemotion.model import LIMITS

N, ROOM, DOOR = 2048, 128, 40


def _rooms_with_clutter(seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    occ = np.zeros((N, N), dtype=bool)
    for k in range(0, N + 1, ROOM):
        occ[max(0, k - 1) : k + 2, :] = True
        occ[:, max(0, k - 1) : k + 2] = True
    for k in range(ROOM, N, ROOM):
        for c in range(ROOM // 2 - DOOR // 2, N, ROOM):
            occ[k - 1 : k + 2, c : c + DOOR] = False
            occ[c : c + DOOR, k - 1 : k + 2] = False
    for _ in range(5000):  # clutter, overlapping as it falls
        x, y = rng.integers(0, N - 20, size=2)
        w, h = rng.integers(2, 20, size=2)
        occ[y : y + h, x : x + w] = True
    return occ


@pytest.mark.slow
def test_a_2048_map_loads_in_under_3_s_within_the_piece_limits(tmp_path):
    occ = _rooms_with_clutter()
    Image.fromarray(np.where(occ, 0, 254).astype(np.uint8)[::-1]).save(tmp_path / "big.pgm")
    (tmp_path / "big.yaml").write_text(
        "image: big.pgm\nresolution: 0.05\norigin: [-3.0, 4.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
        encoding="utf-8",
    )
    data = {
        "movers": [
            {
                "name": "m",
                "body": {"type": "box", "size": [0.3, 0.2]},
                "poses": [[0, 0, 0], [1, 0, 0]],
            }
        ],
        "obstacles": [{"name": "big", "type": "map", "file": "big.yaml"}],
    }
    t0 = time.perf_counter()
    sc = sm.scenario_from_dict(data, source=str(tmp_path / "s.toml"))
    elapsed = time.perf_counter() - t0
    assert elapsed < 3.0
    # one piece per cell would be far over the limit; the blocks are well within it
    assert occ.sum() > LIMITS["convex_pieces"]
    pieces = sum(piece_count(o.shape) for o in sc.obstacles)
    assert pieces == len(sc.obstacles) <= LIMITS["convex_pieces"]
    # and they are exactly the occupied cells (areas add up: disjoint and complete)
    area = sum(shapely.Polygon(cell_corners(o.shape)).area for o in sc.obstacles)
    assert area == pytest.approx(occ.sum() * 0.05**2, rel=1e-9)

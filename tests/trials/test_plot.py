"""summary.png's clearance ECDFs: a step from 0 up to 1 at the sorted clearances."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from shapemotion.trials.plot import _ecdfs


def test_ecdf_rises_from_0_to_1_at_the_sorted_clearances():
    clearance = np.array([[0.3, -0.1, 0.2, np.nan]])
    ran = np.array([[True, True, True, True]])
    fig, ax = plt.subplots()
    try:
        _ecdfs(ax, {"settings": [{"setting": "e=0.1"}]}, clearance, ran)
        (line,) = ax.get_lines()[:1]
        np.testing.assert_allclose(line.get_xdata(), [-0.1, -0.1, 0.2, 0.3])
        np.testing.assert_allclose(line.get_ydata(), [0.0, 1 / 3, 2 / 3, 1.0])
    finally:
        plt.close(fig)

"""fit.png (shapemotion.fit.plot): a legend entry for every drawn series, and residual
bars numbered by the file rows that fit.md uses."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shapemotion.cli import main
from shapemotion.fit import fit_motion
from shapemotion.fit import plot as fit_plot

ROOT_CSV = "scenarios/fit-plank-keyframes.csv"


@pytest.fixture(scope="module")
def fitted():
    s = np.linspace(0.0, 1.0, 7)
    poses = np.column_stack([6 * s, np.sin(3 * s), 1.5 * s])
    res = fit_motion(poses, a=2.0, b=0.2, kind="bspline", degree=3, controls=5)
    outline = np.array([[-2.0, -0.2], [2, -0.2], [2, 0.2], [-2, 0.2]])
    return res, poses, outline


def test_fitted_path_has_a_legend_entry(fitted):
    res, poses, outline = fitted
    fig = fit_plot.build_figure(res, poses, outline)
    ax = fig.axes[0]
    legend = ax.get_legend()
    labels = [t.get_text() for t in legend.get_texts()]
    assert "fitted centroid path" in labels
    # the entry belongs to the drawn 400-point centroid path, which follows the motion
    (path,) = [ln for ln in ax.get_lines() if ln.get_label() == "fitted centroid path"]
    x, y = path.get_data()
    want = res.poses_at(np.linspace(0.0, 1.0, 400))
    assert np.allclose(x, want[:, 0], atol=1e-12) and np.allclose(y, want[:, 1], atol=1e-12)


def test_residual_bars_are_numbered_by_file_row(fitted):
    res, poses, outline = fitted
    rows = [2, 3, 5, 6, 7, 9, 10]  # a file with a blank line or comment after row 3 and 7
    fig = fit_plot.build_figure(res, poses, outline, rows=rows)
    bars = fig.axes[1]
    labels = [t.get_text() for t in bars.get_xticklabels()]
    assert labels == [str(r) for r in rows]
    assert bars.get_xticks().tolist() == list(range(7))  # one tick per bar, in order
    # default: 1, 2, ... as fit.md numbers poses without a file
    fig = fit_plot.build_figure(res, poses, outline)
    assert [t.get_text() for t in fig.axes[1].get_xticklabels()] == [str(r) for r in range(1, 8)]


def test_fit_command_numbers_bars_as_fit_md(tmp_path, monkeypatch):
    seen = {}
    real = fit_plot.fit_png

    def spy(*args, **kw):
        seen.update(kw)
        return real(*args, **kw)

    monkeypatch.setattr(fit_plot, "fit_png", spy)
    out = tmp_path / "fit"
    assert main(["fit", ROOT_CSV, "--body", "box:4x0.4", "--out", str(out)]) == 0
    rows_md = [r["row"] for r in json.loads((out / "fit.json").read_text())["residuals"]]
    assert list(seen["rows"]) == rows_md
    assert rows_md[0] == 2  # the header is the file's first row

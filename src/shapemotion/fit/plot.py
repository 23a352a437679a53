"""fit.png: the given poses as ghosts, the fitted motion, and the residual per pose.

matplotlib (Agg) is imported inside the function, so the fit itself never loads it.
"""

from __future__ import annotations

import io

import numpy as np

from shapemotion.fit.core import FitResult
from shapemotion.motion.poses import transform_points

__all__ = ["fit_png"]


def fit_png(
    res: FitResult,
    given: np.ndarray,
    outline: np.ndarray,
    *,
    title: str = "",
    samples: int = 41,
    dpi: int = 100,
    rows=None,
) -> bytes:
    """Render the fit as PNG bytes.

    Parameters
    ----------
    res : FitResult
    given : ndarray, shape (N, 3)
        The given principal-frame poses.
    outline : ndarray, shape (M, 2)
        The body's outline in its principal frame.
    rows : sequence of int, optional
        The file row of each given pose, as fit.md numbers them (default 1, 2, ...).
    """
    fig = build_figure(res, given, outline, title=title, samples=samples, dpi=dpi, rows=rows)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def build_figure(res, given, outline, *, title="", samples=41, dpi=100, rows=None):
    """The matplotlib Figure that :func:`fit_png` saves (for checks of its artists)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 5), dpi=dpi)
    FigureCanvasAgg(fig)
    ax, bars = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
    _draw_motion(ax, res, given, outline, samples)
    ax.set_title(title or f"{res.kind} fit, degree {res.degree}, e = {res.e:.3g}")
    ax.legend(loc="best", fontsize=8)
    _draw_residuals(bars, res, rows)
    fig.tight_layout()
    return fig


def _draw_motion(ax, res, given, outline, samples) -> None:
    closed = np.vstack([outline, outline[:1]])
    for k, pts in enumerate(transform_points(given, closed)):
        ax.fill(
            pts[:, 0],
            pts[:, 1],
            color="0.6",
            alpha=0.25,
            lw=0,
            label="given poses" if k == 0 else None,
        )
        ax.plot(pts[:, 0], pts[:, 1], color="0.45", lw=0.8)
    motion = res.poses_at(np.linspace(0.0, 1.0, samples))
    for k, pts in enumerate(transform_points(motion, closed)):
        ax.plot(
            pts[:, 0],
            pts[:, 1],
            color="tab:blue",
            lw=0.6,
            alpha=0.55,
            label=f"fitted motion, the body at {samples} s" if k == 0 else None,
        )
    path = res.poses_at(np.linspace(0.0, 1.0, 400))
    ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=1.5, label="fitted centroid path")
    ax.plot(
        res.control[:, 0],
        res.control[:, 1],
        "o--",
        color="tab:orange",
        ms=4,
        lw=0.8,
        label="control poses (centroids)",
    )
    ax.set_aspect("equal", adjustable="datalim")


def _draw_residuals(bars, res, rows) -> None:
    n = res.residual_norm.shape[0]
    # numbered by file row, as fit.md's table of given poses numbers them
    rows = list(range(1, n + 1)) if rows is None else [int(r) for r in rows]
    idx = np.arange(n)
    width = 0.4 if res.baseline is not None else 0.8
    bars.bar(
        idx - (width / 2 if res.baseline is not None else 0),
        res.residual_norm,
        width,
        color="tab:blue",
        label="object-norm fit",
    )
    if res.baseline is not None:
        bars.bar(
            idx + width / 2,
            res.baseline.residual_norm,
            width,
            color="0.6",
            label="unit-weight x, y, θ fit",
        )
    step = max(1, int(np.ceil(n / 12)))  # at most about 12 labels, so they never overlap
    bars.set_xticks(idx[::step], [str(r) for r in rows[::step]])
    bars.set_xlabel("given pose: row of the file (as in fit.md)")
    bars.set_ylabel("object-norm distance D (Eq. 5)")
    bars.set_title(f"residuals: RMS {res.rms_norm:.3g}, max {res.max_norm:.3g}")
    bars.legend(fontsize=8)

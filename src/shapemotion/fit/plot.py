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
) -> bytes:
    """Render the fit as PNG bytes.

    Parameters
    ----------
    res : FitResult
    given : ndarray, shape (N, 3)
        The given principal-frame poses.
    outline : ndarray, shape (M, 2)
        The body's outline in its principal frame.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 5), dpi=dpi)
    ax, bars = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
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
            label="fitted motion" if k == 0 else None,
        )
    path = res.poses_at(np.linspace(0.0, 1.0, 400))
    ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=1.5)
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
    ax.set_title(title or f"{res.kind} fit, degree {res.degree}, e = {res.e:.3g}")
    ax.legend(loc="best", fontsize=8)
    idx = np.arange(res.residual_norm.shape[0])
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
    bars.set_xlabel("given pose")
    bars.set_ylabel("object-norm distance D (Eq. 5)")
    bars.set_title(f"residuals: RMS {res.rms_norm:.3g}, max {res.max_norm:.3g}")
    bars.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()

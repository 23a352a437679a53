"""``summary.png``: collision rates with their intervals, clearance ECDFs, paired differences
(clearance and swept area on their own axes: their scales differ)."""

from __future__ import annotations

import io

import numpy as np

__all__ = ["summary_png"]

#: Okabe–Ito hues (as in :mod:`shapemotion.render.palette`), one per setting in turn.
_HUES = ("#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#F0E442", "#000000")


def _rates(ax, summary: dict) -> None:
    rows = summary["settings"]
    x = np.arange(len(rows))
    for i, r in enumerate(rows):
        rate, ci = r["collision_rate"], r["collision_rate_ci95"]
        if rate is None:
            continue
        err = [[rate - ci[0]], [ci[1] - rate]]
        ax.bar(i, rate, color=_HUES[i % len(_HUES)], alpha=0.8)
        ax.errorbar(i, rate, yerr=err, color="black", capsize=4)
    ax.set_xticks(x, [r["setting"] for r in rows], rotation=20, ha="right", fontsize=8)
    ax.set_ylim(0, 1)
    ax.set_ylabel("collision rate (95 % Wilson)")
    ax.set_title("collisions", fontsize=10)


def _ecdfs(ax, summary: dict, clearance: np.ndarray, ran: np.ndarray) -> None:
    for j, r in enumerate(summary["settings"]):
        x = np.sort(clearance[j][ran[j] & np.isfinite(clearance[j])])
        if len(x):
            # from 0 at the smallest clearance up to 1: the share at or below each value
            y = np.arange(0, len(x) + 1) / len(x)
            x = np.r_[x[0], x]
            ax.step(x, y, where="post", color=_HUES[j % len(_HUES)], label=r["setting"])
    ax.axvline(0.0, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("clearance (negative: penetration)")
    ax.set_ylabel("share of scenes")
    ax.set_title("clearance ECDF", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")


def _differences(ax, summary: dict, key: str, name: str) -> None:
    """One measure's mean paired difference per setting, with its bootstrap interval."""
    pairs = summary["paired"]
    if not pairs:
        ax.text(0.5, 0.5, "one setting: nothing to pair", ha="center", va="center")
        ax.set_axis_off()
        return
    for i, p in enumerate(pairs):
        mean, ci = p[f"{key}_mean"], p[f"{key}_ci95"]
        if mean is None:
            continue
        err = None if ci is None else [[mean - ci[0]], [ci[1] - mean]]
        ax.errorbar(mean, i, xerr=err, fmt="o", color=_HUES[(i + 1) % len(_HUES)], capsize=4)
    ax.axvline(0.0, color="grey", lw=0.8, ls=":")
    ax.set_yticks(range(len(pairs)), [p["setting"] for p in pairs], fontsize=8)
    ax.set_ylim(len(pairs) - 0.5, -0.5)
    ax.set_xlabel(f"{name}: setting − {pairs[0]['baseline']}")
    ax.set_title(f"paired {name} (mean, 95 % bootstrap)", fontsize=10)


def summary_png(summary: dict, cols: dict) -> bytes:
    """The four panels as PNG bytes (matplotlib's Agg canvas; no display needed)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(15, 4.2), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    a, b, c, d = fig.subplots(1, 4, width_ratios=(1, 1.3, 1, 1))
    _rates(a, summary)
    _ecdfs(b, summary, cols["clearance"], cols["collided"] >= 0)
    _differences(c, summary, "clearance_difference", "Δ clearance")
    _differences(d, summary, "swept_area_difference", "Δ swept area")
    fig.suptitle(
        f"{summary['scenario']}: {summary['scenes']} random scenes × "
        f"{len(summary['settings'])} settings",
        fontsize=11,
    )
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue()

"""The figure of ``shapemotion optimize``: ``optimize.png`` (to be merged into render.py).

(a) the baseline and the best motion of the optimised mover: obstacles, both
swept regions, both centroid paths and their control poses; (b) the objective
against the evaluation index, feasible and infeasible candidates marked, with
the running best feasible value. matplotlib's ``Figure`` and ``FigureCanvasAgg``
only: no pyplot, no display.
"""

from __future__ import annotations

import io
import math

import numpy as np

__all__ = ["optimize_png"]

# Okabe–Ito colours: distinguishable with the common colour-vision deficiencies.
_BASE = "#D55E00"  # vermillion
_BEST = "#0072B2"  # blue
_OBST = "#999999"
_DARK = "#333333"
_BAD = "#CC79A7"  # reddish purple


def _path_of(geom):
    """A matplotlib Path of a shapely (Multi)Polygon with holes, or None."""
    from matplotlib.path import Path

    parts = getattr(geom, "geoms", None)
    polys = list(parts) if parts is not None else [geom]
    verts, codes = [], []
    for poly in polys:
        if getattr(poly, "geoms", None) is not None:  # a nested collection
            sub = _path_of(poly)
            if sub is not None:
                verts.append(sub.vertices)
                codes.append(sub.codes)
            continue
        if poly.is_empty or not hasattr(poly, "exterior"):
            continue
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords, dtype=np.float64)[:, :2]
            if len(xy) < 3:
                continue
            c = np.full(len(xy), Path.LINETO, dtype=np.uint8)
            c[0], c[-1] = Path.MOVETO, Path.CLOSEPOLY
            verts.append(xy)
            codes.append(c)
    if not verts:
        return None
    return Path(np.concatenate(verts), np.concatenate(codes))


def _draw_geom(ax, geom, **kw) -> None:
    from matplotlib.patches import PathPatch

    kind = getattr(geom, "geom_type", "")
    if kind in ("LineString", "LinearRing"):
        xy = np.asarray(geom.coords)
        ax.plot(xy[:, 0], xy[:, 1], color=kw.get("edgecolor", _DARK), lw=2.0, zorder=3)
        return
    if kind == "Point":
        ax.plot([geom.x], [geom.y], "o", color=kw.get("edgecolor", _DARK), ms=3, zorder=3)
        return
    path = _path_of(geom)
    if path is not None:
        ax.add_patch(PathPatch(path, **kw))


def _mover(run, name):
    return next(m for m in run.movers if m.name == name)


def _draw_motion(ax, mr, colour: str, label: str, dashed: bool) -> None:
    from shapemotion.poses import vertices_at

    if mr.swept is not None:
        _draw_geom(ax, mr.swept.geometry, facecolor=colour, edgecolor=colour, alpha=0.22,
                   lw=0.6, zorder=1, label=f"{label} swept region "
                   f"(area {mr.swept.area:.4g})")
    s = np.linspace(0.0, 1.0, 400)
    c = mr.motion.poses_at(s)
    ax.plot(c[:, 0], c[:, 1], ls="--" if dashed else "-", color=colour, lw=1.6, zorder=4,
            label=f"{label} centroid path")
    ctrl = mr.motion.control
    ax.plot(ctrl[:, 0], ctrl[:, 1], ls=":", marker="s", ms=4, color=colour, lw=0.8,
            alpha=0.8, zorder=4, label=f"{label} control poses")
    for q in (c[0], c[-1]):
        v = np.asarray(vertices_at(q[None, :], mr.body.outline)).reshape(-1, 2)
        v = np.vstack([v, v[:1]])
        ax.plot(v[:, 0], v[:, 1], color=colour, lw=0.9, zorder=4)


def _finite(v):
    return v is not None and math.isfinite(v)


def optimize_png(*, baseline, best, mover: str, history, objective: str, clearance: float,
                 size=(1400, 600), dpi: float = 100) -> bytes:
    """Draw ``optimize.png``.

    Parameters
    ----------
    baseline, best : RunResult or None
        Runs (with swept regions) of the scenario as given and of the best
        feasible candidate; ``best`` None when there is none.
    mover : str
        The optimised mover.
    history : sequence of optimize.Evaluation
        Every evaluation, index 0 the baseline.
    objective : str
        Its name, for the labels.
    clearance : float
        The margin, for the caption.

    Returns
    -------
    bytes
        A PNG.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from shapemotion.swept import obstacle_geometry

    fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    ax, bx = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1.0]})

    # (a) the motions
    sc = baseline.scenario
    for k, ob in enumerate(sc.obstacles):
        _draw_geom(ax, obstacle_geometry(ob.shape), facecolor=_OBST, edgecolor=_DARK, lw=0.8,
                   zorder=3, label="obstacles" if k == 0 else None)
    mb = _mover(baseline, mover)
    _draw_motion(ax, mb, _BASE, "baseline", dashed=True)
    if best is not None:
        _draw_motion(ax, _mover(best, mover), _BEST, "best", dashed=False)
    ax.set_aspect("equal", adjustable="box")
    ax.margins(0.04)
    ax.autoscale_view()
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=7, ncols=2,
              frameon=False)
    title = f"(a) {sc.name}: mover {mover!r}, swept regions shaded"
    if best is None:
        title += " (no feasible candidate)"
    ax.set_title(title, fontsize=10)

    # (b) the objective against evaluation
    idx = np.array([h.index for h in history])
    val = np.array([h.objective if _finite(h.objective) else np.nan for h in history])
    ok = np.array([h.feasible for h in history], dtype=bool)
    bad_val = ~ok & np.isfinite(val)
    no_val = ~ok & ~np.isfinite(val)
    bx.scatter(idx[ok], val[ok], s=14, color=_BEST, label="feasible", zorder=3)
    if bad_val.any():
        bx.scatter(idx[bad_val], val[bad_val], s=22, marker="x", color=_BAD,
                   label="infeasible (collides or inside the margin)", zorder=3)
    finite = val[np.isfinite(val)]
    if no_val.any():
        top = finite.max() if finite.size else 1.0
        span = (finite.max() - finite.min()) if finite.size > 1 else abs(top) or 1.0
        bx.scatter(idx[no_val], np.full(no_val.sum(), top + 0.05 * span), s=18, marker="v",
                   color=_DARK, label="not evaluable (vanishing denominator)", zorder=3)
    if ok.any():
        run_best = np.where(ok, val, np.inf)
        run_best = np.minimum.accumulate(run_best)
        shown = np.isfinite(run_best)
        bx.step(idx[shown], run_best[shown], where="post", color=_BEST, lw=1.2, alpha=0.7,
                label="best feasible so far")
    if history and _finite(history[0].objective):
        bx.axhline(history[0].objective, color=_BASE, ls="--", lw=1.0, label="baseline")
    from matplotlib.ticker import MaxNLocator

    bx.xaxis.set_major_locator(MaxNLocator(integer=True))
    bx.set_xlabel("evaluation")
    bx.set_ylabel(objective)
    bx.grid(True, lw=0.3, alpha=0.5)
    bx.legend(loc="best", fontsize=8, framealpha=0.85)
    bx.set_title(f"(b) {objective} per evaluation (clearance margin {clearance:g})",
                 fontsize=10)

    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", facecolor="white", metadata={"Software": None})
    return buf.getvalue()

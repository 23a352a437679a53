"""``optimize.png`` (:func:`optimize_png`): (a) the baseline and the best motion of
the optimised mover over the obstacles, with their swept regions, centroid
paths and control poses; (b) the objective against the evaluation index,
feasible and infeasible candidates marked."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shapemotion.errors import InputError
from shapemotion.render import figure as F
from shapemotion.render.options import check_dpi, check_size
from shapemotion.render.palette import OI
from shapemotion.render.scene import place


@dataclass(frozen=True)
class EvaluationSeries:
    """The optimiser's evaluations, as columns.

    Attributes
    ----------
    index : ndarray of int, shape (N,)
        Evaluation number; 0 is the baseline.
    objective : ndarray of float, shape (N,)
        The objective, NaN where it could not be evaluated (a vanishing
        denominator); None entries given are stored as NaN.
    feasible : ndarray of bool, shape (N,)
        Collision-free and outside the clearance margin.
    """

    index: np.ndarray = field(repr=False)
    objective: np.ndarray = field(repr=False)
    feasible: np.ndarray = field(repr=False)

    def __post_init__(self):
        idx = np.asarray(self.index, dtype=np.int64).reshape(-1)
        obj = np.array([np.nan if v is None else float(v) for v in self.objective])
        ok = np.asarray(self.feasible, dtype=bool).reshape(-1)
        if not idx.size == obj.size == ok.size:
            raise InputError(
                f"evaluations: index, objective and feasible must have one length, "
                f"got {idx.size}, {obj.size}, {ok.size}"
            )
        obj[~np.isfinite(obj)] = np.nan
        for name, value in (("index", idx), ("objective", obj), ("feasible", ok)):
            object.__setattr__(self, name, value)


def optimize_png(
    *,
    baseline,
    best,
    mover: str,
    history: EvaluationSeries,
    objective: str,
    clearance: float,
    size=(1400, 600),
    dpi: float = 100,
) -> bytes:
    """Draw ``optimize.png``.

    Parameters
    ----------
    baseline, best : RunResult or None
        Runs (with swept regions) of the scenario as given and of the best
        feasible candidate; ``best`` None when there is none.
    mover : str
        The optimised mover.
    history : EvaluationSeries
        Every evaluation, index 0 the baseline.
    objective : str
        Its name, for the labels.
    clearance : float
        The margin, for the caption.
    size, dpi : (int, int), float
        Image size in pixels and resolution.

    Returns
    -------
    bytes
        ``optimize.png``'s content.

    Examples
    --------
    >>> optimize_png(baseline=run, best=None, mover="plank",
    ...              history=EvaluationSeries([0], [71.2], [True]),
    ...              objective="swept_area", clearance=0.0)  # doctest: +SKIP
    """
    return F.to_png(
        build_figure(
            baseline=baseline,
            best=best,
            mover=mover,
            history=history,
            objective=objective,
            clearance=clearance,
            size=size,
            dpi=dpi,
        )
    )


def build_figure(
    *, baseline, best, mover, history, objective, clearance, size=(1400, 600), dpi: float = 100
):
    """The matplotlib Figure that :func:`optimize_png` saves (for layout checks)."""
    w, h = check_size(size)
    dpi = check_dpi(dpi)
    fig = F.new_figure((w, h), dpi)
    ax, bx = fig.subplots(1, 2, width_ratios=[1.15, 1.0])
    _panel_motions(ax, baseline, best, mover)
    _panel_history(bx, history, objective, clearance)
    F.fit(fig)
    return fig


def _draw_geom(ax, geom, **kw) -> None:
    kind = geom.geom_type
    if kind in ("LineString", "LinearRing"):
        xy = np.asarray(geom.coords)
        ax.plot(xy[:, 0], xy[:, 1], color=kw.get("edgecolor", OI["dark"]), lw=2.0, zorder=3)
        return
    if kind == "Point":
        ax.plot([geom.x], [geom.y], "o", color=kw.get("edgecolor", OI["dark"]), ms=3, zorder=3)
        return
    patch = F.geom_patch(geom, **kw)
    if patch is not None:
        ax.add_patch(patch)


def _named_mover(run, name):
    return next(m for m in run.movers if m.name == name)


def _draw_motion(ax, mr, colour: str, label: str, dashed: bool) -> None:
    if mr.swept is not None:
        # outline and hatch, no fill: two translucent fills blend to the obstacles' grey
        # where they overlap; crossed hatching in two hues never reads as an obstacle
        _draw_geom(
            ax,
            mr.swept.geometry,
            facecolor="none",
            edgecolor=colour,
            hatch="////" if dashed else "\\\\",
            lw=1.0,
            ls="--" if dashed else "-",
            zorder=1,
            label=f"{label} swept region (area {mr.swept.area:.4g})",
        )
    c = mr.motion.poses_at(np.linspace(0.0, 1.0, 400))
    ax.plot(
        c[:, 0],
        c[:, 1],
        ls="--" if dashed else "-",
        color=colour,
        lw=1.6,
        zorder=4,
        label=f"{label} centroid path",
    )
    ctrl = mr.motion.control
    ax.plot(
        ctrl[:, 0],
        ctrl[:, 1],
        ls=":",
        marker="s",
        ms=4,
        color=colour,
        lw=0.8,
        alpha=0.8,
        zorder=4,
        label=f"{label} {'keyframes' if mr.motion.kind == 'through' else 'control poses'}",
    )
    for v in place(mr.body.outline, c[[0, -1]]):
        v = np.vstack([v, v[:1]])
        ax.plot(v[:, 0], v[:, 1], color=colour, lw=0.9, zorder=4)


def _panel_motions(ax, baseline, best, mover: str) -> None:
    from matplotlib.patches import Patch

    from shapemotion.render.scene import shape_geometry

    sc = baseline.scenario
    F.draw_obstacles(ax, [(o.name, *shape_geometry(o.shape)) for o in sc.obstacles], zorder=3)
    _draw_motion(ax, _named_mover(baseline, mover), OI["vermillion"], "baseline", dashed=True)
    if best is not None:
        _draw_motion(ax, _named_mover(best, mover), OI["blue"], "best", dashed=False)
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.04)
    ax.autoscale_view()
    F.style_axes(ax)
    title = f"(a) {sc.name}: mover {mover!r}, swept regions hatched"
    if best is None:
        title += " (no feasible candidate)"
    F.title(ax, title, width_frac=0.5)
    handles = ax.get_legend_handles_labels()[0]
    if sc.obstacles:
        handles.insert(0, Patch(facecolor=OI["grey"], edgecolor=OI["dark"], label="obstacles"))
    F.legend_below(ax, handles=handles, ncols=2)


def _panel_history(bx, history: EvaluationSeries, objective: str, clearance: float) -> None:
    from matplotlib.ticker import MaxNLocator

    idx, val, ok = history.index, history.objective, history.feasible
    bad_val = ~ok & np.isfinite(val)
    no_val = ~ok & ~np.isfinite(val)
    bx.scatter(idx[ok], val[ok], s=14, color=OI["blue"], label="feasible", zorder=3)
    if bad_val.any():
        bx.scatter(
            idx[bad_val],
            val[bad_val],
            s=22,
            marker="x",
            color=OI["purple"],
            label="infeasible (collides or inside the margin)",
            zorder=3,
        )
    finite = val[np.isfinite(val)]
    if no_val.any():
        top = finite.max() if finite.size else 1.0
        span = (finite.max() - finite.min()) if finite.size > 1 else abs(top) or 1.0
        bx.scatter(
            idx[no_val],
            np.full(no_val.sum(), top + 0.05 * span),
            s=18,
            marker="v",
            color=OI["dark"],
            label="not evaluable (vanishing denominator)",
            zorder=3,
        )
    if ok.any():
        run_best = np.minimum.accumulate(np.where(ok, val, np.inf))
        shown = np.isfinite(run_best)
        bx.step(
            idx[shown],
            run_best[shown],
            where="post",
            color=OI["blue"],
            lw=1.2,
            alpha=0.7,
            label="best feasible so far",
        )
    if idx.size and np.isfinite(val[0]):
        bx.axhline(val[0], color=OI["vermillion"], ls="--", lw=1.0, label="baseline")
    bx.xaxis.set_major_locator(MaxNLocator(integer=True))
    F.style_axes(bx, "evaluation", objective)
    F.title(bx, f"(b) {objective} per evaluation (clearance margin {clearance:g})", width_frac=0.42)
    if bx.get_legend_handles_labels()[0]:
        F.legend_below(bx, ncols=2)

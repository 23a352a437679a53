"""plan.png: the obstacles, OMPL's raw and smoothed paths, the planned motion with its
swept region, and the contacts that repairs removed.

matplotlib (Agg) is imported inside the function, so planning never loads it.
"""

from __future__ import annotations

import io

import numpy as np

from shapemotion import geometry
from shapemotion.motion.poses import transform_points

__all__ = ["plan_png"]


def _fill(ax, geom, **kw) -> None:
    polys = getattr(geom, "geoms", [geom])
    for k, g in enumerate(polys):
        if g.is_empty or not hasattr(g, "exterior"):
            continue
        x, y = g.exterior.xy
        ax.fill(x, y, **(kw if k == 0 else {**kw, "label": None}))


def plan_png(result, *, dpi: int = 100, ghosts: int = 9) -> bytes:
    """Render a :class:`~shapemotion.plan.PlanResult` as PNG bytes.

    The paths are drawn through the body's own-frame origin (the planned poses).
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    p = result.problem
    x0, y0, x1, y1 = p.bounds
    # as tall as the bounds need at 9 inches wide, plus room for the title and legend
    fig = Figure(figsize=(9, min(9.0, max(3.5, 7.5 * (y1 - y0) / (x1 - x0) + 1.6))), dpi=dpi)
    ax = fig.subplots()
    for k, o in enumerate(p.scenario.obstacles):
        g = geometry.shapely_geometry(o.shape)
        if g.geom_type == "LineString":
            x, y = g.xy
            ax.plot(x, y, color="0.25", lw=2, label="obstacles" if k == 0 else None)
        else:
            _fill(ax, g, color="0.35", lw=0, label="obstacles" if k == 0 else None)
    run = result.run.movers[0] if result.run is not None else None
    if run is not None and run.swept is not None:
        _fill(ax, run.swept.geometry, color="tab:blue", alpha=0.18, lw=0, label="swept region")
    if result.raw.size:
        ax.plot(
            *result.raw[:, :2].T,
            color="tab:orange",
            lw=1,
            ls="--",
            marker=".",
            label="OMPL raw path",
        )
    if result.ompl_smoothed.size:
        ax.plot(
            *result.ompl_smoothed[:, :2].T,
            color="tab:green",
            lw=1.2,
            ls=":",
            label="OMPL simplifyMax + smoothBSpline",
        )
    if result.keyframes.size:
        ax.plot(
            *result.keyframes[:, :2].T,
            ls="none",
            marker="o",
            mfc="none",
            color="tab:blue",
            label="keyframes" if p.kind == "through" else "control poses",
        )
    if run is not None:
        ax.plot(*run.poses[:, :2].T, color="tab:blue", lw=1.6, label=f"shapemotion {p.kind} motion")
        outline = geometry.outline(p.mover.body)
        closed = np.vstack([outline, outline[:1]])
        idx = np.linspace(0, run.poses.shape[0] - 1, ghosts).round().astype(int)
        m = run.motion
        for pts in transform_points(m.body_poses_at(run.s[idx]), closed):
            ax.plot(pts[:, 0], pts[:, 1], color="tab:blue", lw=0.7)
    removed = [r for r in result.repairs if r.get("point") or r.get("pose")]
    if removed:
        pts = np.array([r["point"] or r["pose"][:2] for r in removed])
        ax.plot(
            *pts.T,
            ls="none",
            marker="x",
            color="tab:red",
            ms=8,
            label="failures that repairs removed",
        )
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", lw=0.6, ls="-.")
    ax.set_aspect("equal")
    state = "certified" if result.certified else "NOT certified"
    clr = "n/a" if result.clearance is None else f"{result.clearance:.3g}"
    ax.set_title(
        f"{p.scenario.name}: {p.planner}, seed {p.seed}, {state}, clearance {clr}, "
        f"{len(result.repairs)} repairs",
        fontsize=10,
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=3, fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")  # the legend sits below the axes
    return buf.getvalue()

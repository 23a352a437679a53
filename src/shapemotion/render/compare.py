"""``compare.png`` of a comparison study (:func:`compare_png`) and the records it draws."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from shapemotion.render import figure as F
from shapemotion.render.options import check_dpi, check_size
from shapemotion.render.palette import OI
from shapemotion.render.scene import place, shape_geometry


@dataclass(frozen=True)
class StudyPoint:
    """One row of a comparison study, as :func:`compare_png` draws it.

    Attributes
    ----------
    mover : str
    e : float
    weights : str
        The weight set as it is labelled, e.g. ``"1,0.25,1"``.
    frame : str
        ``"start"`` or ``"world"``.
    collided : bool or None
        None when the run failed.
    min_clearance, swept_area : float or None
        None when not measured (a failed run).
    """

    mover: str
    e: float
    weights: str
    frame: str
    collided: bool | None
    min_clearance: float | None
    swept_area: float | None


@dataclass(frozen=True)
class MotionTrace:
    """The centroid path of one motion of a study.

    Attributes
    ----------
    mover, weights : str
        As in :class:`StudyPoint`.
    e : float
    collided : bool
    xy : ndarray, shape (K, 2)
        Centroid positions along the motion.
    """

    mover: str
    e: float
    weights: str
    collided: bool
    xy: np.ndarray = field(repr=False)

    def __post_init__(self):
        xy = np.asarray(self.xy, dtype=np.float64).reshape(-1, 2)
        object.__setattr__(self, "xy", xy)


_GROUP_COLOURS = tuple(
    OI[k] for k in ("blue", "orange", "green", "purple", "sky", "vermillion", "yellow", "dark")
)


def compare_png(
    points: Sequence[StudyPoint],
    traces: Sequence[MotionTrace],
    scenario,
    *,
    size=(1500, 520),
    dpi: float = 100,
) -> bytes:
    """Three panels comparing the motions of a study.

    (a) every centroid path over the obstacles, coloured by e (cividis),
    colliding ones dashed, with the scenario's other movers (those no trace
    belongs to: they move as the scenario says) in grey, since a mover may
    collide with them; (b) swept area against e (× collided), one line per
    weight set (and frame, and mover when there are several); (c) minimum
    clearance against e, with a zero line. Legends sit below their panels.

    Parameters
    ----------
    points : sequence of StudyPoint
        The study's rows.
    traces : sequence of MotionTrace
        Centroid paths of the rows that ran.
    scenario : Scenario
        For the obstacles and the other movers.
    size : (int, int)
        Width and height in pixels; dpi : float, its resolution.

    Returns
    -------
    bytes
        The three panels as one PNG image.

    Examples
    --------
    >>> compare_png([StudyPoint("plank", 0.1, "1,1,1", "start", False, 0.3, 70.0)],
    ...             [MotionTrace("plank", 0.1, "1,1,1", False, xy)], sc)  # doctest: +SKIP
    """
    return F.to_png(build_figure(points, traces, scenario, size=size, dpi=dpi))


def build_figure(points, traces, scenario, *, size=(1500, 520), dpi: float = 100):
    """The matplotlib Figure that :func:`compare_png` saves (for layout checks)."""
    w, h = check_size(size)
    dpi = check_dpi(dpi)
    points, traces = list(points), list(traces)
    fig = F.new_figure((w, h), dpi)
    ax_a, ax_b, ax_c = fig.subplots(1, 3, width_ratios=(1.25, 1, 1))
    _panel_paths(ax_a, traces, points, scenario)
    _panel_lines(ax_b, ax_c, points)
    if scenario.name:
        fig.suptitle(scenario.name + ": comparison study", fontsize=11 * F.text_scale(fig, 11))
    F.fit(fig)
    return fig


def _panel_paths(ax, traces, points, scenario) -> None:
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import ListedColormap, Normalize
    from matplotlib.lines import Line2D

    es = [p.e for p in points] + [t.e for t in traces]
    lo, hi = (min(es), max(es)) if es else (0.0, 1.0)
    if hi - lo < 1e-12:
        lo, hi = lo - 0.05, hi + 0.05
    norm = Normalize(lo, hi)
    # cividis without its palest yellows, which vanish on white.
    cmap = ListedColormap(colormaps["cividis"](np.linspace(0.0, 0.82, 256)), "cividis_dark")
    F.draw_obstacles(ax, [(o.name, *shape_geometry(o.shape)) for o in scenario.obstacles])
    handles = [
        Line2D([], [], color="0.3", ls="-", label="clear"),
        Line2D([], [], color="0.3", ls=(0, (4, 2)), label="collided"),
    ]
    if _draw_other_movers(ax, scenario, {t.mover for t in traces} | {p.mover for p in points}):
        handles.append(
            Line2D(
                [], [], color=OI["dark"], ls=":", lw=1.2, label="other movers (path, start and end)"
            )
        )
    for t in sorted(traces, key=lambda t: t.e):
        if t.xy.size:
            ax.plot(
                t.xy[:, 0],
                t.xy[:, 1],
                color=cmap(norm(t.e)),
                lw=1.4,
                ls=(0, (4, 2)) if t.collided else "-",
            )
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    F.style_axes(ax)
    F.title(ax, "(a) centroid paths, coloured by e", width_frac=0.36)
    fig = ax.figure
    fig.colorbar(ScalarMappable(norm, cmap), ax=ax, label="e", shrink=0.85)
    F.legend_below(ax, handles=handles, ncols=len(handles))


def _draw_other_movers(ax, scenario, varied: set) -> bool:
    """The movers no study row is about, as the scenario moves them; True if any."""
    from matplotlib.collections import PolyCollection

    from shapemotion.pipeline import prepare_mover

    others = [m for m in scenario.movers if m.name not in varied]
    for m in others:
        pm = prepare_mover(m)
        path = pm.motion.poses_at(np.linspace(0.0, 1.0, 201))
        ax.plot(path[:, 0], path[:, 1], color=OI["dark"], ls=":", lw=1.2, zorder=3)
        ends = place(pm.body.outline, path[[0, -1]])
        ax.add_collection(
            PolyCollection(
                ends,
                facecolors=OI["grey"],
                edgecolors=OI["dark"],
                alpha=0.5,
                linewidths=0.8,
                zorder=3,
            )
        )
    return bool(others)


def _groups(points) -> dict[tuple, list]:
    groups: dict[tuple, list] = {}
    for p in points:
        groups.setdefault((p.mover, p.weights, p.frame), []).append(p)
    return groups


def _panel_lines(ax_b, ax_c, points) -> None:
    movers = {p.mover for p in points}
    frames = {p.frame for p in points}
    for g, (key, grp) in enumerate(sorted(_groups(points).items())):
        grp = sorted(grp, key=lambda p: p.e)
        mover, wts, frame = key
        label = f"w = ({wts})"
        if len(frames) > 1:
            label += f", frame {frame}"
        if len(movers) > 1:
            label = f"{mover}: {label}"
        col = _GROUP_COLOURS[g % len(_GROUP_COLOURS)]
        e = np.array([p.e for p in grp])
        bad = np.array([bool(p.collided) for p in grp])
        for ax, values in (
            (ax_b, [p.swept_area for p in grp]),
            (ax_c, [p.min_clearance for p in grp]),
        ):
            y = np.array([np.nan if v is None else float(v) for v in values])
            if np.all(np.isnan(y)):
                continue
            ax.plot(e, y, "-o", color=col, ms=4, lw=1.4, label=label)
            if bad.any():
                ax.plot(e[bad], y[bad], "x", color="black", ms=8, mew=1.8, zorder=5)
    ax_c.axhline(0.0, color="black", lw=0.9)
    for ax, title, ylabel in (
        (ax_b, "(b) swept area against e (× collided)", "swept area"),
        (ax_c, "(c) minimum clearance against e (× collided)", "minimum clearance"),
    ):
        F.style_axes(ax, "e", ylabel)
        F.title(ax, title, width_frac=0.3)
        n = len(ax.get_legend_handles_labels()[0])
        if n:
            F.legend_below(ax, ncols=min(n, 2))

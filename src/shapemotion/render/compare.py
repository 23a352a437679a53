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
    frame : str
        As in :class:`StudyPoint` (a frames study colours its paths by it).
    """

    mover: str
    e: float
    weights: str
    collided: bool
    xy: np.ndarray = field(repr=False)
    frame: str = "start"

    def __post_init__(self):
        xy = np.asarray(self.xy, dtype=np.float64).reshape(-1, 2)
        object.__setattr__(self, "xy", xy)


_GROUP_COLOURS = tuple(
    OI[k] for k in ("blue", "orange", "green", "purple", "sky", "vermillion", "yellow", "dark")
)
_COLLIDED = (0, (4, 2))  # the dash of a colliding path in panel (a)


@dataclass(frozen=True)
class _Series:
    """What a study varies, and so what each panel is drawn against.

    ``by_e`` when the rows take more than one e (then e is the x axis of (b) and (c) and
    the colour of (a)); otherwise the series (weight set, frame, mover) are the x axis
    and the colours. ``keys`` are the series' (mover, weights, frame), in drawing order.
    """

    by_e: bool
    keys: tuple
    labels: dict
    colours: dict
    varied: str  # the varied fields besides e, in words ("frame", "weight set and frame")
    e_values: tuple


def _series(points, traces) -> _Series:
    keys = sorted(
        {(p.mover, p.weights, p.frame) for p in points}
        | {(t.mover, t.weights, t.frame) for t in traces}
    )
    e_values = tuple(sorted({p.e for p in points} | {t.e for t in traces}))
    movers, weights, frames = ({k[i] for k in keys} for i in range(3))
    fields = [
        name
        for name, values in (("weight set", weights), ("frame", frames), ("mover", movers))
        if len(values) > 1
    ]
    labels = {}
    for mover, wts, frame in keys:
        # a motion without weights (keyframes) gets no "w = ()"; each label names only
        # what tells the series apart, or, for a single series, its weights or frame
        parts = [f"w = ({wts})"] if wts and (len(weights) > 1 or len(keys) == 1) else []
        if len(frames) > 1 or not parts:
            parts.append(f"frame {frame}")
        label = ", ".join(parts)
        labels[mover, wts, frame] = f"{mover}: {label}" if len(movers) > 1 else label
    colours = {k: _GROUP_COLOURS[g % len(_GROUP_COLOURS)] for g, k in enumerate(keys)}
    return _Series(
        by_e=len(e_values) > 1,
        keys=tuple(keys),
        labels=labels,
        colours=colours,
        varied=" and ".join(fields) or "series",
        e_values=e_values,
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
    series = _series(points, traces)
    _panel_paths(ax_a, traces, points, scenario, series)
    _panel_values(ax_b, ax_c, points, series)
    if scenario.name:
        fig.suptitle(scenario.name + ": comparison study", fontsize=11 * F.text_scale(fig, 11))
    F.fit(fig)
    return fig


def _panel_paths(ax, traces, points, scenario, series: _Series) -> None:
    from matplotlib.lines import Line2D

    F.draw_obstacles(ax, [(o.name, *shape_geometry(o.shape)) for o in scenario.obstacles])
    handles = [
        Line2D([], [], color="0.3", ls="-", label="clear"),
        Line2D([], [], color="0.3", ls=_COLLIDED, label="collided"),
    ]
    if _draw_other_movers(ax, scenario, {t.mover for t in traces} | {p.mover for p in points}):
        handles.append(
            Line2D(
                [], [], color=OI["dark"], ls=":", lw=1.2, label="other movers (path, start and end)"
            )
        )
    if series.by_e:
        colour_of = _e_colours(ax, series.e_values)
        what = "e"
    else:
        # one e: colour by what the study does vary, the same colours as panels (b), (c)
        def colour_of(t):
            return series.colours[t.mover, t.weights, t.frame]

        handles[:0] = [
            Line2D([], [], color=series.colours[k], lw=2.0, label=series.labels[k])
            for k in series.keys
        ]
        what = f"{series.varied} (e = {series.e_values[0]:g})" if series.e_values else ""
    for t in sorted(traces, key=lambda t: (t.e, t.mover, t.weights, t.frame)):
        if t.xy.size:
            ax.plot(
                t.xy[:, 0],
                t.xy[:, 1],
                color=colour_of(t),
                lw=1.4,
                ls=_COLLIDED if t.collided else "-",
            )
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    F.style_axes(ax)
    F.title(ax, f"(a) centroid paths, coloured by {what}", width_frac=0.36)
    F.legend_below(ax, handles=handles, ncols=min(len(handles), 3))


def _e_colours(ax, e_values):
    """Colour of a trace by its e (cividis), and the colour bar beside ``ax``."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import ListedColormap, Normalize

    norm = Normalize(e_values[0], e_values[-1])
    # cividis without its palest yellows, which vanish on white.
    cmap = ListedColormap(colormaps["cividis"](np.linspace(0.0, 0.82, 256)), "cividis_dark")
    ax.figure.colorbar(ScalarMappable(norm, cmap), ax=ax, label="e", shrink=0.85)
    return lambda t: cmap(norm(t.e))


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


def _panel_values(ax_b, ax_c, points, series: _Series) -> None:
    """(b) swept area and (c) minimum clearance of each row, against e when the study
    varies e, else one column per series; a colliding row is an × in its series' colour."""
    from matplotlib.lines import Line2D

    n = len(series.keys)
    column = {k: float(i) for i, k in enumerate(series.keys)}
    for g, key in enumerate(series.keys):
        grp = sorted((p for p in points if (p.mover, p.weights, p.frame) == key), key=lambda p: p.e)
        x = np.array([p.e if series.by_e else column[key] for p in grp])
        bad = np.array([bool(p.collided) for p in grp], dtype=bool)
        col = series.colours[key]
        # earlier series drawn wider and larger, below later ones: identical series show
        # as a stripe of both colours instead of the last one hiding the others
        under = min(n - 1 - g, 4)
        for ax, values in (
            (ax_b, [p.swept_area for p in grp]),
            (ax_c, [p.min_clearance for p in grp]),
        ):
            y = np.array([np.nan if v is None else float(v) for v in values])
            if np.all(np.isnan(y)):
                continue
            ax.plot(
                x, y, "-", color=col, lw=1.4 + 2.0 * under, zorder=2 + g, label=series.labels[key]
            )
            ok = ~bad & ~np.isnan(y)
            ax.plot(x[ok], y[ok], "o", color=col, ms=4 + 3 * under, zorder=2 + g)
            ax.plot(x[bad], y[bad], "x", color=col, ms=8 + 2 * under, mew=2.0, zorder=12 + g)
    ax_c.axhline(0.0, color="black", lw=0.9)
    against = "e" if series.by_e else series.varied
    for ax, quantity, ylabel in (
        (ax_b, "swept area", "swept area"),
        (ax_c, "minimum clearance", "minimum clearance"),
    ):
        if series.by_e:
            F.style_axes(ax, "e", ylabel)
        else:
            _columns(ax, [series.labels[k] for k in series.keys], against, ylabel)
        F.title(
            ax,
            f"({'b' if ax is ax_b else 'c'}) {quantity} against {against} (× collided)",
            width_frac=0.3,
        )
        handles = ax.get_legend_handles_labels()[0]
        if any(p.collided for p in points):
            handles.append(
                Line2D(
                    [],
                    [],
                    ls="",
                    marker="x",
                    mew=2.0,
                    ms=7,
                    color="0.3",
                    label="collided (in its series' colour)",
                )
            )
        if handles:
            F.legend_below(ax, handles=handles, ncols=min(len(handles), 2))


def _columns(ax, labels, xlabel: str, ylabel: str) -> None:
    """One labelled x position per series, for a study that does not vary e."""
    import textwrap

    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(["\n".join(textwrap.wrap(F.keep_together(t), 18)) for t in labels])
    ax.set_xlim(-0.5, len(labels) - 0.5)
    F.style_axes(ax, xlabel, ylabel)

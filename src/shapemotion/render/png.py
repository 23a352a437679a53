"""Static PNG figure of a run (:func:`render_png`), in the style of the paper's Fig. 4(b)."""

from __future__ import annotations

import numpy as np

from shapemotion.render import figure as F
from shapemotion.render.options import check_dpi, check_size
from shapemotion.render.palette import MOVER_MPL, OI
from shapemotion.render.scene import (
    Scene,
    contacts,
    control_words,
    motion_label,
    place,
    prop_transforms,
    transform_points,
)


def render_png(result, *, size=(900, 700), dpi: float = 100) -> bytes:
    """A static figure of a run (paper Fig. 4b style).

    Shows each mover's centroid path and control polygon (or keyframes), its swept region (when
    the run measured it), the body at 11 evenly spaced s, the obstacles (those
    touched in vermillion, with a thick edge so that thin walls show), contact
    points (×), props at start (dotted) and end, and a legend with each mover's
    e and weights. The title wraps to the width, and the legend sits outside the
    axes (right of them on wide images, below otherwise), so neither is cut off
    nor covers data at any allowed size and dpi.

    Parameters
    ----------
    result : RunResult
        From :func:`shapemotion.pipeline.run_scenario`.
    size : (int, int)
        Width and height in pixels, each in [16, ``LIMITS["pixels"]``].
    dpi : float
        In ``LIMITS["dpi"]``; text has fixed point sizes, so a higher dpi
        makes it larger in pixels (shrunk a little on figures under 5 inches).

    Returns
    -------
    bytes
        A PNG.

    Examples
    --------
    >>> png = render_png(run_scenario(sc), size=(400, 300))  # doctest: +SKIP
    """
    return F.to_png(build_figure(result, size=size, dpi=dpi))


def build_figure(result, *, size=(900, 700), dpi: float = 100):
    """The matplotlib Figure that :func:`render_png` saves (for layout checks)."""
    w, h = check_size(size)
    dpi = check_dpi(dpi)
    scene = Scene(result)
    fig = F.new_figure((w, h), dpi)
    ax = fig.add_subplot()
    touched = scene.touched()
    F.draw_obstacles(ax, scene.obstacles, touched)
    words = []  # "control polygon", "keyframes": each gets one legend entry
    for i, m in enumerate(scene.movers):
        word = control_words(m.motion)
        _draw_mover(ax, m, MOVER_MPL[i % len(MOVER_MPL)], first=word not in words)
        words += [word] if word not in words else []
    pts = [c.point for m in scene.movers for c in contacts(m) if c.point is not None]
    if pts:
        pts = np.asarray(pts, dtype=np.float64)
        ax.plot(
            pts[:, 0],
            pts[:, 1],
            "X",
            mfc="white",
            mec="black",
            ms=9,
            mew=1.2,
            ls="none",
            zorder=6,
            label="contact points",
        )
    _draw_props(ax, scene)
    bounds = scene.bounds()
    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    F.style_axes(ax)
    swept = any(m.swept is not None for m in scene.movers)
    F.title(
        ax,
        f"{scene.name or 'motion'}: path, {' and '.join(words) or 'control polygon'}, "
        f"{'swept region, ' if swept else ''}the body at 11 evenly spaced s",
    )
    handles = ax.get_legend_handles_labels()[0]
    if touched:
        from matplotlib.patches import Patch

        handles.append(
            Patch(facecolor=OI["vermillion"], edgecolor=OI["vermillion"], label="obstacle touched")
        )
    if w >= 1.5 * h:
        F.legend_outside(fig, handles, where="right upper")
    else:
        F.legend_outside(fig, handles, ncols=2 if w >= 1.2 * h else 1)
    F.fit(fig)
    F.equal_scales(fig, ax, bounds)

    def relayout():
        F.fit(fig)
        F.equal_scales(fig, ax, bounds)

    F.keep_titles_inside(fig, relayout)
    if F.keep_ticks_readable(fig):  # the labels' room goes to the data
        fig.set_layout_engine("constrained")
        relayout()
    return fig


def _draw_mover(ax, m, colour: str, first: bool) -> None:
    from matplotlib.collections import PolyCollection

    if m.swept is not None:
        patch = F.geom_patch(
            m.swept.geometry, facecolor=colour, alpha=0.15, edgecolor="none", zorder=1
        )
        if patch is not None:
            ax.add_patch(patch)
    s11 = np.linspace(0.0, 1.0, 11)
    ax.add_collection(
        PolyCollection(
            place(m.body.outline, m.motion.poses_at(s11)),
            facecolors="none",
            edgecolors=colour,
            linewidths=1.0,
            zorder=3,
        )
    )
    path = m.motion.poses_at(np.linspace(0.0, 1.0, 401))
    ctrl = m.motion.control
    ax.plot(
        path[:, 0],
        path[:, 1],
        color=colour,
        lw=1.8,
        zorder=4,
        label=motion_label(m.name, m.motion),
    )
    ax.plot(
        ctrl[:, 0],
        ctrl[:, 1],
        ls="--",
        marker="o",
        ms=4,
        color=OI["dark"],
        lw=0.9,
        zorder=4,
        label=f"{control_words(m.motion)} (principal-frame centroids)" if first else None,
    )


def _draw_props(ax, scene: Scene) -> None:
    from matplotlib.patches import Polygon

    for k, (_, geom, path, final) in enumerate(scene.props):
        start = (
            geom if path is None else transform_points(prop_transforms(path, np.zeros(1)), geom)[0]
        )
        ax.add_patch(
            Polygon(
                start,
                closed=True,
                fill=False,
                edgecolor=OI["green"],
                ls=":",
                lw=1.2,
                zorder=3,
                label="props at the start" if k == 0 else None,
            )
        )
        ax.add_patch(
            Polygon(
                transform_points(final, geom)[0],
                closed=True,
                facecolor=OI["green"],
                alpha=0.6,
                edgecolor=OI["green"],
                zorder=3,
                label="props at the end" if k == 0 else None,
            )
        )

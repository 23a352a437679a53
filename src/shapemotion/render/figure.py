"""Shared matplotlib helpers for the PNG figures: an off-screen figure, layout
that keeps titles and legends inside the canvas and off the data, obstacles
drawn as collections, shapely geometry as patches.

matplotlib is used through ``Figure`` and ``FigureCanvasAgg`` only (pyplot is
never imported), so no display and no ``MPLBACKEND`` are needed.
"""

from __future__ import annotations

import io
import textwrap
import warnings

import numpy as np

from shapemotion.render.palette import OI

#: Font sizes in points of a figure at least :data:`FULL_TEXT_IN` inches on its
#: shorter side; smaller figures scale them down in proportion, but never below
#: :data:`MIN_TEXT_PX` pixels (so a 2-inch figure at 300 dpi keeps room for its
#: data, and a 4-inch one at 100 dpi stays legible).
TITLE_PT, LABEL_PT, LEGEND_PT = 10.0, 9.0, 7.5
FULL_TEXT_IN = 5.0
MIN_TEXT_PX = 9.0


def new_figure(size, dpi):
    """A white off-screen Figure of ``size`` pixels, laid out by constrained layout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(
        figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, facecolor="white", layout="constrained"
    )
    FigureCanvasAgg(fig)
    fig.get_layout_engine().set(w_pad=4 / 72, h_pad=4 / 72)
    return fig


def text_scale(fig, base_pt: float = LEGEND_PT) -> float:
    """How much to shrink text of ``base_pt`` points on a small figure (1 at
    FULL_TEXT_IN inches and up; at least MIN_TEXT_PX pixels high)."""
    scale = min(1.0, float(min(fig.get_size_inches())) / FULL_TEXT_IN)
    floor = MIN_TEXT_PX * 72.0 / fig.dpi / base_pt
    return min(1.0, max(scale, floor))


def to_png(fig) -> bytes:
    """The figure as PNG bytes (the layout runs, quietly, on the way)."""
    buf = io.BytesIO()
    with warnings.catch_warnings():
        # constrained layout warns, and keeps the last layout, when a figure is tiny.
        warnings.simplefilter("ignore", UserWarning)
        fig.savefig(buf, format="png", facecolor="white")
    fig.clf()
    return buf.getvalue()


def layout(fig) -> None:
    """Run the layout now (no pixels are drawn), so that sizes can be measured."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.draw_without_rendering()


def keep_together(text: str) -> str:
    """Non-breaking spaces inside parentheses, so "(w = (1, 1))" never wraps."""
    out, depth = [], 0
    for ch in text:
        depth += (ch == "(") - (ch == ")")
        out.append("\u00a0" if ch == " " and depth > 0 else ch)
    return "".join(out)


def wrap_to(fig, text: str, fontsize: float, width_frac: float = 0.96) -> str:
    """``text`` wrapped into lines no wider than ``width_frac`` of the figure.

    Measured with the figure's renderer (so at its dpi and font), not guessed
    from a character count; parenthesised groups are kept on one line.
    """
    from matplotlib.text import Text

    renderer = fig.canvas.get_renderer()
    avail = width_frac * fig.bbox.width
    probe = Text(0, 0, keep_together(text), fontsize=fontsize, figure=fig)
    wide = probe.get_window_extent(renderer).width
    if wide <= avail:
        return probe.get_text()
    chars = max(8, int(len(text) * avail / wide * 0.97))
    while True:
        lines = textwrap.wrap(keep_together(text), chars, break_on_hyphens=False)
        probe.set_text("\n".join(lines))
        if probe.get_window_extent(renderer).width <= avail or chars <= 8:
            return probe.get_text()
        chars = max(8, int(chars * 0.9))


def title(ax, text: str, fontsize: float | None = None, width_frac: float = 0.96) -> None:
    """An axes title wrapped to ``width_frac`` of the figure's width.

    The text and size are kept on the axes, so :func:`keep_titles_inside` can wrap it
    narrower once the layout is known.
    """
    fig = ax.figure
    size = (fontsize or TITLE_PT) * text_scale(fig, fontsize or TITLE_PT)
    ax.set_title(wrap_to(fig, text, size, width_frac), fontsize=size)
    ax._shapemotion_title = (text, size, width_frac)


def keep_titles_inside(fig, relayout) -> None:
    """Wrap narrower any title that the final layout pushed out of the canvas.

    A title is centred on its axes, which the layout may move off the figure's centre
    (and font metrics differ a little between matplotlib releases). ``relayout()``
    redoes the layout after a title changes.
    """
    for _ in range(4):
        fig.draw_without_rendering()
        renderer = fig.canvas.get_renderer()
        moved = False
        for ax in fig.axes:
            kept = getattr(ax, "_shapemotion_title", None)
            if kept is None:
                continue
            text, size, frac = kept
            bb = ax.title.get_window_extent(renderer)
            over = max(0.0, -bb.x0, bb.x1 - fig.bbox.width)
            if over > 0.0:
                frac -= 2.0 * over / fig.bbox.width + 0.01
                ax.set_title(wrap_to(fig, text, size, frac), fontsize=size)
                ax._shapemotion_title = (text, size, frac)
                moved = True
        if not moved:
            return
        relayout()


def legend_below(ax, *, ncols: int = 1, fontsize: float | None = None, handles=None):
    """A legend centred under the axes, below its tick labels and x label.

    The offset is measured from the laid-out axes, in points, so it stays right
    when the layout later resizes the axes; constrained layout then makes room.
    """
    from matplotlib.transforms import offset_copy

    fig = ax.figure
    layout(fig)
    renderer = fig.canvas.get_renderer()
    drop = ax.get_window_extent(renderer).y0 - ax.get_tightbbox(renderer).y0
    tr = offset_copy(ax.transAxes, fig=fig, y=-(drop * 72.0 / fig.dpi + 3.0), units="points")
    kw = {} if handles is None else {"handles": handles}
    return ax.legend(
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        bbox_transform=tr,
        ncols=ncols,
        fontsize=(fontsize or LEGEND_PT) * text_scale(fig),
        markerscale=text_scale(fig),
        framealpha=0.9,
        **kw,
    )


def legend_outside(fig, handles, *, where: str = "lower center", ncols: int = 1):
    """A figure legend in a band of its own (``where`` is "lower center" or "right
    upper"): constrained layout shrinks the axes to make room, never the other way.

    Preferred for one-axes figures: a legend under an axes that is wider than
    the axes would make the layout narrow the axes to centre it.
    """
    scale = text_scale(fig)
    return fig.legend(
        handles=handles,
        loc=f"outside {where}",
        ncols=ncols,
        fontsize=LEGEND_PT * scale,
        markerscale=scale,
        framealpha=0.9,
    )


def legends(fig) -> list:
    """Every legend of the figure: the axes' and the figure's own."""
    return [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)


def style_axes(ax, xlabel: str = "x", ylabel: str = "y") -> None:
    """Grid below the data and scaled axis labels and ticks."""
    s = text_scale(ax.figure, LABEL_PT)
    ax.grid(True, color="0.92")
    ax.set_axisbelow(True)
    ax.set_xlabel(xlabel, fontsize=LABEL_PT * s)
    ax.set_ylabel(ylabel, fontsize=LABEL_PT * s)
    ax.tick_params(labelsize=LABEL_PT * s)


def geom_patch(geom, **kw):
    """A matplotlib PathPatch for a shapely (Multi)Polygon, holes included; None if empty."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    polys = getattr(geom, "geoms", [geom])
    verts, codes = [], []
    for poly in polys:
        if poly.is_empty or not hasattr(poly, "exterior"):
            continue
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)
            if len(xy) < 3:
                continue
            verts.append(xy)
            codes.append([Path.MOVETO] + [Path.LINETO] * (len(xy) - 2) + [Path.CLOSEPOLY])
    if not verts:
        return None
    return PathPatch(Path(np.concatenate(verts), np.concatenate(codes)), **kw)


def draw_obstacles(ax, obstacles, hit=frozenset(), zorder: float = 2) -> None:
    """Obstacles as two collections (polygons, lines), touched ones in vermillion.

    ``obstacles`` are ``(name, kind, (M, 2) array)`` as in ``Scene.obstacles``.
    One collection draws 20,000 obstacles in one call, where one patch each
    costs a Python-level draw per obstacle (45 s against under a second).
    Touched obstacles get a 2-point vermillion edge, so a wall thinner than a
    pixel still shows that it was hit.
    """
    from matplotlib.collections import LineCollection, PolyCollection

    polys, lines = [], []
    for j, (_, kind, geom) in enumerate(obstacles):
        (lines if kind == "line" else polys).append((geom, j in hit))
    if polys:
        face = [OI["vermillion"] if h else OI["grey"] for _, h in polys]
        edge = [OI["vermillion"] if h else OI["dark"] for _, h in polys]
        width = [2.0 if h else 0.8 for _, h in polys]
        ax.add_collection(
            PolyCollection(
                [g for g, _ in polys],
                facecolors=face,
                edgecolors=edge,
                linewidths=width,
                zorder=zorder,
            ),
            autolim=True,
        )
    if lines:
        ax.add_collection(
            LineCollection(
                [g for g, _ in lines],
                colors=[OI["vermillion"] if h else OI["grey"] for _, h in lines],
                linewidths=2.5,
                zorder=zorder,
            ),
            autolim=True,
        )


def _overflow(bb, canvas, pad: float) -> bool:
    return (
        bb.x0 < canvas.x0 + pad
        or bb.x1 > canvas.x1 - pad
        or bb.y0 < canvas.y0 + pad
        or bb.y1 > canvas.y1 - pad
    )


def _fit_title(fig, t, renderer, pad: float) -> bool:
    """Re-wrap a centred title that sticks out; True if it changed."""
    bb = t.get_window_extent(renderer)
    if not _overflow(bb, fig.bbox, pad) or len(t.get_text()) < 8:  # nothing to wrap
        return False
    cx = 0.5 * (bb.x0 + bb.x1)
    room = 2.0 * min(cx - fig.bbox.x0, fig.bbox.x1 - cx) - 2 * pad
    text = t.get_text().replace("\n", " ")
    t.set_text(wrap_to(fig, text, t.get_fontsize(), max(room, 1.0) / fig.bbox.width))
    return True


def _fit_legend(fig, leg, renderer, pad: float) -> bool:
    """Fewer columns, then wrapped labels, for a legend wider than the canvas."""
    bb = leg.get_window_extent(renderer)
    if bb.width <= fig.bbox.width - 2 * pad:
        return False
    if leg._ncols > 1:  # no public getter; set_ncols is public
        leg.set_ncols(leg._ncols - 1)
        return True
    texts = leg.get_texts()
    widest = max(t.get_window_extent(renderer).width for t in texts)
    spare = bb.width - widest  # handles and padding
    frac = max(fig.bbox.width - 2 * pad - spare, 0.1 * fig.bbox.width) / fig.bbox.width
    changed = False
    for t in texts:
        new = wrap_to(fig, t.get_text().replace("\n", " "), t.get_fontsize(), frac)
        changed |= new != t.get_text()
        t.set_text(new)
    return changed


def fit(fig, rounds: int = 4) -> None:
    """Lay the figure out until no title or legend sticks out of the canvas.

    Constrained layout keeps texts apart but cannot shrink them: a title wider
    than the figure is re-wrapped to the room around its centre, a legend wider
    than the figure loses columns, then has its labels wrapped. On a figure too
    small for them (a thumbnail of a few hundred pixels at high dpi), legends
    and then titles are left out so that the data keeps its room.
    """
    pad = 2.0
    for _ in range(rounds):
        layout(fig)
        renderer = fig.canvas.get_renderer()
        changed = False
        titles = [ax.title for ax in fig.axes if ax.get_title()]
        # matplotlib keeps these Text artists private (get_suptitle gives only the string).
        titles += [t for t in (fig._suptitle, fig._supxlabel) if t is not None]
        for t in titles:
            changed |= _fit_title(fig, t, renderer, pad)
        for leg in legends(fig):
            changed |= _fit_legend(fig, leg, renderer, pad)
        if not changed:
            break
    _drop_legends_if_crowded(fig)


#: Below this share of the figure's width or height, an axes has too little room
#: for its data and loses its legend.
MIN_AXES_SHARE = 0.3


def _drop_legends_if_crowded(fig) -> None:
    """On a figure too small for them, keep the data: drop the legends, then the titles.

    Legends go when an axes has under MIN_AXES_SHARE of the figure or a legend
    sticks out of the canvas; titles go when they still stick out after that.
    """
    canvas = fig.bbox
    renderer = fig.canvas.get_renderer()
    plots = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    found = legends(fig)
    crowded = any(
        ax.get_position().width < MIN_AXES_SHARE / len(plots)
        or ax.get_position().height < MIN_AXES_SHARE
        for ax in plots
    )
    if found and (
        crowded or any(_overflow(leg.get_window_extent(renderer), canvas, 0.0) for leg in found)
    ):
        for leg in found:
            leg.remove()
        fig.legends.clear()
        layout(fig)
    # matplotlib keeps these Text artists private (get_suptitle gives only the string).
    titles = [ax.title for ax in fig.axes] + [fig._suptitle, fig._supxlabel]
    if any(
        t is not None and t.get_text() and _overflow(t.get_window_extent(renderer), canvas, 0.0)
        for t in titles
    ):
        for t in titles:
            if t is not None:
                t.set_text("")
        layout(fig)


def _shown_tick_boxes(axis, ax_box, renderer) -> list:
    """Window boxes of an axis' drawn tick labels (matplotlib also lists labels of ticks
    beyond the limits, which are not drawn)."""
    out = []
    for t in axis.get_ticklabels():
        if not (t.get_visible() and t.get_text()):
            continue
        bb = t.get_window_extent(renderer)
        cx, cy = 0.5 * (bb.x0 + bb.x1), 0.5 * (bb.y0 + bb.y1)
        if ax_box.x0 - 1 <= cx <= ax_box.x1 + 1 or ax_box.y0 - 1 <= cy <= ax_box.y1 + 1:
            out.append(bb)
    return out


def _boxes_meet(a, b, pad: float = 0.5) -> bool:
    return not (
        a.x1 <= b.x0 + pad or b.x1 <= a.x0 + pad or a.y1 <= b.y0 + pad or b.y1 <= a.y0 + pad
    )


def ticks_spill(ax, renderer) -> bool:
    """True when a drawn tick label of ``ax`` sticks out of the canvas, or touches another
    tick label or an axis label."""
    box = ax.get_window_extent(renderer)
    xs = _shown_tick_boxes(ax.xaxis, box, renderer)
    ys = _shown_tick_boxes(ax.yaxis, box, renderer)
    labels = [
        lab.label.get_window_extent(renderer)
        for lab in (ax.xaxis, ax.yaxis)
        if lab.label.get_text()
    ]
    ticks = xs + ys
    if any(_overflow(bb, ax.figure.bbox, -0.5) for bb in ticks):
        return True
    pairs = [(a, b) for i, a in enumerate(ticks) for b in ticks[i + 1 :]]
    pairs += [(a, lab) for a in ticks for lab in labels]
    return any(_boxes_meet(a, b) for a, b in pairs)


def keep_ticks_readable(fig) -> bool:
    """On a figure too small for them, fewer tick labels, then none, never labels that
    spill out of the canvas or run into each other or into the axis labels.

    Each axes tries at most three ticks an axis, then drops its tick labels and axis
    labels. True when labels were dropped (the caller may lay the figure out again, to
    give their room to the data).
    """
    from matplotlib.ticker import MaxNLocator

    plots = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    dropped = False
    layout(fig)  # once; again only after a change (a draw of 20,000 obstacles takes a while)
    for ax in plots:
        for fix in ("fewer", "none"):
            if not ticks_spill(ax, fig.canvas.get_renderer()):
                break
            if fix == "fewer":
                lims = ax.get_xlim(), ax.get_ylim()
                ax.xaxis.set_major_locator(MaxNLocator(nbins=2))
                ax.yaxis.set_major_locator(MaxNLocator(nbins=2))
                ax.set_xlim(*lims[0])  # a new locator must not move the data box
                ax.set_ylim(*lims[1])
            else:
                ax.tick_params(labelbottom=False, labelleft=False)
                ax.set_xlabel("")
                ax.set_ylabel("")
                dropped = True
            layout(fig)
    return dropped


def equal_scales(fig, ax, bounds) -> None:
    """Equal x and y scales, the data box ``bounds`` widened to fill the laid-out axes.

    matplotlib's ``adjustable="datalim"`` leaves up to 0.5 % unequal; this is
    exact. The layout is run, the limits set, run again (tick labels may have
    changed width) and then frozen, so saving does not move the axes.
    """
    for _ in range(2):
        layout(fig)
        pos = ax.get_position()
        aw, ah = pos.width * fig.bbox.width, pos.height * fig.bbox.height
        x0, x1, y0, y1 = bounds
        unit = max((x1 - x0) / aw, (y1 - y0) / ah)
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        ax.set_xlim(cx - 0.5 * unit * aw, cx + 0.5 * unit * aw)
        ax.set_ylim(cy - 0.5 * unit * ah, cy + 0.5 * unit * ah)
    fig.set_layout_engine("none")

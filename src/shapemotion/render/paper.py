"""The paper's Figures 4–7 (:func:`paper_figures`), from the shipped paper scenarios."""

from __future__ import annotations

import numpy as np

from shapemotion.errors import InputError
from shapemotion.render import figure as F
from shapemotion.render.palette import OI
from shapemotion.render.scene import fmt_weights, place

#: Semi-major axis of the object drawn in the paper figures (the paper does not
#: print its size): an ellipse with a = 2 and b = e·a, whose inertia ellipse is itself.
PAPER_A = 2.0
#: Section 5, Eq. (33).
PAPER_E = (0.1, 0.3, 0.5, 0.8)
PAPER_FIGURES = (
    "fig4a.png",
    "fig4b.png",
    "fig4c.png",
    "fig5a.png",
    "fig5b.png",
    "fig6a.png",
    "fig6b.png",
    "fig7a.png",
    "fig7b.png",
    "fig7c.png",
)
#: Size and dpi of every paper figure.
PAPER_SIZE, PAPER_DPI = (720, 560), 110
_NOTE = "object: any shape whose inertia ellipse has b/a = e (the path does not depend on its size)"
_S = np.linspace(0.0, 1.0, 401)
_S11 = np.linspace(0.0, 1.0, 11)


def paper_figures(scenarios_dir) -> dict[str, bytes]:
    """The paper's Figures 4(a–c), 5(a–b), 6(a–b) and 7(a–c) as PNG bytes.

    Built from the control poses of the shipped ``paper-two-poses.toml`` and
    ``paper-three-poses.toml`` (Eqs. 32 and 34) with e from Eq. (33) and the
    weight sets of Section 5. Paths depend on e alone, not on the object's size;
    where an object is drawn (Fig. 4b, 4c) it is an ellipse with a = 2 and
    b = e·a (the paper does not print the size), whose inertia ellipse is itself.

    Parameters
    ----------
    scenarios_dir : str or Path
        The folder holding the shipped paper scenarios.

    Returns
    -------
    dict
        ``{"fig4a.png": bytes, …}`` with the keys of :data:`PAPER_FIGURES`.

    Examples
    --------
    >>> sorted(paper_figures("scenarios"))[:2]  # doctest: +SKIP
    ['fig4a.png', 'fig4b.png']
    """
    return {key: F.to_png(fig) for key, fig in build_figures(scenarios_dir).items()}


def build_figures(scenarios_dir) -> dict:
    """The matplotlib Figures that :func:`paper_figures` saves (for layout checks)."""
    two, three = _paper_controls(scenarios_dir)
    out = {"fig4a.png": _fig4a(two)}
    for key, e, col, tag in (
        ("fig4b.png", 0.1, OI["blue"], "4(b)"),
        ("fig4c.png", 0.5, OI["green"], "4(c)"),
    ):
        out[key] = _fig4bc(two, e, col, tag)
    for key, wts, tag in (("fig5a.png", (1, 0.25), "5(a)"), ("fig5b.png", (1, 5), "5(b)")):
        out[key] = _fig5(two, wts, tag)
    out["fig6a.png"] = _fig6a(three)
    out["fig6b.png"] = _fig6b(three)
    for key, wts, tag in (
        ("fig7a.png", (1, 1, 1), "7(a)"),
        ("fig7b.png", (1, 0.25, 1), "7(b)"),
        ("fig7c.png", (1, 5, 1), "7(c)"),
    ):
        out[key] = _fig7(three, wts, tag)
    return out


def _paper_controls(scenarios_dir) -> tuple[np.ndarray, np.ndarray]:
    """Principal control poses (radians) of the shipped two- and three-pose paper scenarios."""
    from pathlib import Path

    from shapemotion.pipeline import prepare_mover
    from shapemotion.scenario import load_scenario

    out = []
    for name in ("paper-two-poses.toml", "paper-three-poses.toml"):
        sc = load_scenario(Path(scenarios_dir) / name)
        # The paper's poses are those of the principal frame (centroid, major axis).
        out.append(np.asarray(prepare_mover(sc.movers[0]).motion.control, dtype=np.float64))
    two, three = out
    if two.shape != (2, 3) or three.shape != (3, 3):
        raise InputError(
            f"{scenarios_dir}: the paper scenarios must have 2 and 3 control poses, "
            f"got {two.shape[0]} and {three.shape[0]}"
        )
    return two, three


def _ellipse(a: float, b: float, n: int = 72) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([a * np.cos(t), b * np.sin(t)])


def _axes(caption: str):
    """A paper figure and its axes, with the caption as the figure's bottom label."""
    fig = F.new_figure(PAPER_SIZE, PAPER_DPI)
    ax = fig.add_subplot()
    ax.set_aspect("equal", adjustable="datalim")
    F.style_axes(ax)
    size = F.LEGEND_PT * F.text_scale(fig)
    fig.supxlabel(F.wrap_to(fig, caption, size), fontsize=size)
    return fig, ax


def _finish(fig, ax, title: str):
    F.title(ax, title)
    # Under the axes, not a figure legend: constrained layout would stack a
    # figure legend and the caption (a supxlabel) on top of each other.
    F.legend_below(ax, ncols=2)
    F.fit(fig)
    return fig


def _e_colours(n: int):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.05, 0.8, n)]


def _mark_control(ax, ctrl, label="control poses") -> None:
    ax.plot(ctrl[:, 0], ctrl[:, 1], "s", color="black", ms=5, zorder=5, label=label)
    for i, p in enumerate(ctrl):
        ax.annotate(f"P{i}", (p[0], p[1]), xytext=(5, 5), textcoords="offset points", fontsize=8)


def _fig4a(two):
    """Four e and the straight line."""
    from shapemotion.motion.casteljau import casteljau, rational_bezier

    fig, ax = _axes(f"Two-position interpolations, weights (1, 1); {_NOTE}.")
    for e, col in zip(PAPER_E, _e_colours(4), strict=True):
        p = casteljau(two, _S, e=e, weights=(1, 1))
        ax.plot(p[:, 0], p[:, 1], color=col, lw=1.8, label=f"shape-dependent, e = {e}")
    line = rational_bezier(two, _S, (1, 1))
    ax.plot(
        line[:, 0],
        line[:, 1],
        color=OI["vermillion"],
        lw=1.6,
        label="straight line (linear interpolation)",
    )
    _mark_control(ax, two)
    return _finish(fig, ax, "Fig. 4(a)  two positions, various e, w = (1, 1)")


def _fig4bc(two, e: float, col, tag: str):
    """The object at eleven positions."""
    from matplotlib.collections import PolyCollection
    from matplotlib.lines import Line2D

    from shapemotion.motion.casteljau import casteljau

    fig, ax = _axes(
        f"Object: ellipse a = {PAPER_A:g}, b = e·a = {e * PAPER_A:g} "
        f"(the paper does not print the size); weights (1, 1)."
    )
    p = casteljau(two, _S, e=e, weights=(1, 1))
    ax.plot(p[:, 0], p[:, 1], color=col, lw=1.4, label=f"path, e = {e}")
    body = _ellipse(PAPER_A, e * PAPER_A)
    ax.add_collection(
        PolyCollection(
            place(body, casteljau(two, _S11, e=e, weights=(1, 1))),
            facecolors="none",
            edgecolors=col,
            linewidths=1.0,
        )
    )
    ax.add_line(Line2D([], [], color=col, lw=1.0, label="object at s = 0, 0.1, …, 1"))
    _mark_control(ax, two)
    ax.autoscale_view()
    return _finish(fig, ax, f"Fig. {tag}  e = {e} with the object at eleven positions")


def _fig5(two, wts, tag: str):
    """Unequal weights against the rational linear interpolation."""
    from shapemotion.motion.casteljau import casteljau, rational_bezier

    fig, ax = _axes(
        f"e = 0.1, weights ({fmt_weights(wts)}); markers at s = 0, 0.1, …, 1; "
        f"dotted: equal weights for reference; {_NOTE}."
    )
    for wset, ls, lw, alpha in (((1, 1), ":", 1.0, 0.7), (wts, "-", 1.8, 1.0)):
        p = casteljau(two, _S, e=0.1, weights=wset)
        q = rational_bezier(two, _S, wset)
        ax.plot(
            p[:, 0],
            p[:, 1],
            ls=ls,
            lw=lw,
            alpha=alpha,
            color=OI["blue"],
            label=f"shape-dependent, e = 0.1, w = ({fmt_weights(wset)})",
        )
        ax.plot(
            q[:, 0],
            q[:, 1],
            ls=ls,
            lw=lw,
            alpha=alpha,
            color=OI["vermillion"],
            label=f"rational linear, w = ({fmt_weights(wset)})",
        )
        if wset == wts:
            pm = casteljau(two, _S11, e=0.1, weights=wset)
            qm = rational_bezier(two, _S11, wset)
            ax.plot(pm[:, 0], pm[:, 1], "o", ms=3.5, color=OI["blue"])
            ax.plot(qm[:, 0], qm[:, 1], "o", ms=3.5, color=OI["vermillion"])
    _mark_control(ax, two)
    return _finish(
        fig, ax, f"Fig. {tag}  e = 0.1, w = ({fmt_weights(wts)}) vs linear (rational) interpolation"
    )


def _fig6a(three):
    """Three poses, four e and the quadratic Bézier."""
    from shapemotion.motion.casteljau import casteljau, rational_bezier

    fig, ax = _axes(f"Three-position Bézier-like motions, weights (1, 1, 1); {_NOTE}.")
    for e, col in zip(PAPER_E, _e_colours(4), strict=True):
        p = casteljau(three, _S, e=e, weights=(1, 1, 1))
        ax.plot(p[:, 0], p[:, 1], color=col, lw=1.8, label=f"Bézier-like, e = {e}")
    q = rational_bezier(three, _S, (1, 1, 1))
    ax.plot(q[:, 0], q[:, 1], color=OI["vermillion"], lw=1.6, label="quadratic Bézier")
    ax.plot(three[:, 0], three[:, 1], ls="--", color="0.5", lw=0.8)
    _mark_control(ax, three)
    return _finish(fig, ax, "Fig. 6(a)  three positions, various e, w = (1, 1, 1)")


def _fig6b(three):
    """The control triangle and the curved control triangle for e = 0.1."""
    from shapemotion.motion.casteljau import casteljau, rational_bezier

    fig, ax = _axes(
        "e = 0.1, weights (1, 1, 1); curved sides: two-position "
        f"shape-dependent motions P0–P1, P1–P2, P0–P2 (w = (1, 1)); {_NOTE}."
    )
    tri = three[[0, 1, 2, 0]]
    ax.plot(
        tri[:, 0],
        tri[:, 1],
        color=OI["vermillion"],
        lw=1.0,
        ls="--",
        label="Bézier control triangle",
    )
    for k, (i, j) in enumerate(((0, 1), (1, 2), (0, 2))):
        p = casteljau(three[[i, j]], _S, e=0.1, weights=(1, 1))
        ax.plot(
            p[:, 0],
            p[:, 1],
            color=OI["blue"],
            lw=1.0,
            ls="--",
            label="curved control triangle (e = 0.1)" if k == 0 else None,
        )
    p = casteljau(three, _S, e=0.1, weights=(1, 1, 1))
    ax.plot(p[:, 0], p[:, 1], color=OI["blue"], lw=2.0, label="Bézier-like motion, e = 0.1")
    q = rational_bezier(three, _S, (1, 1, 1))
    ax.plot(q[:, 0], q[:, 1], color=OI["vermillion"], lw=2.0, label="quadratic Bézier")
    _mark_control(ax, three)
    return _finish(fig, ax, "Fig. 6(b)  control triangle and curved control triangle, e = 0.1")


def _fig7(three, wts, tag: str):
    """Weights on the Bézier-like motion against the rational quadratic Bézier."""
    from shapemotion.motion.casteljau import casteljau, rational_bezier

    fig, ax = _axes(f"e = 0.1, weights ({fmt_weights(wts)}); {_NOTE}.")
    p = casteljau(three, _S, e=0.1, weights=wts)
    q = rational_bezier(three, _S, wts)
    ax.plot(
        p[:, 0],
        p[:, 1],
        color=OI["blue"],
        lw=1.8,
        label=f"Bézier-like, e = 0.1, w = ({fmt_weights(wts)})",
    )
    ax.plot(
        q[:, 0],
        q[:, 1],
        color=OI["vermillion"],
        lw=1.8,
        label=f"rational quadratic Bézier, w = ({fmt_weights(wts)})",
    )
    ax.plot(three[:, 0], three[:, 1], ls="--", color="0.5", lw=0.8)
    _mark_control(ax, three)
    return _finish(
        fig, ax, f"Fig. {tag}  e = 0.1 vs rational quadratic Bézier, w = ({fmt_weights(wts)})"
    )

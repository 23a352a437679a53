"""Headless rendering: GIF animations, static PNG figures, the paper's figures.

Everything is drawn off-screen. matplotlib is used through ``Figure`` and
``FigureCanvasAgg`` only (pyplot is never imported), so no display and no
``MPLBACKEND`` are needed; matplotlib, Pillow and imageio are imported when a
function here is first called, never when :mod:`shapemotion` is imported.

Modules: :mod:`.palette` (colours), :mod:`.options` (option checks, GIF delays),
:mod:`.scene` (a run's world geometry), :mod:`.raster` and :mod:`.gif_legend`
(the GIF's pixel layer), :mod:`.gif` (:func:`render_gif`), :mod:`.figure`
(shared matplotlib helpers), :mod:`.png` (:func:`render_png`), :mod:`.paper`
(:func:`paper_figures`), :mod:`.compare` (:func:`compare_png`) and
:mod:`.optimize_plot` (:func:`optimize_png`).
"""

from __future__ import annotations

from shapemotion.render.compare import MotionTrace, StudyPoint, compare_png
from shapemotion.render.gif import render_gif
from shapemotion.render.optimize_plot import EvaluationSeries, optimize_png
from shapemotion.render.palette import GIF_COLOURS, GREY_LEVELS, PALETTE
from shapemotion.render.paper import PAPER_A, PAPER_E, PAPER_FIGURES, paper_figures
from shapemotion.render.png import render_png

__all__ = [
    "GIF_COLOURS",
    "GREY_LEVELS",
    "PALETTE",
    "PAPER_A",
    "PAPER_E",
    "PAPER_FIGURES",
    "EvaluationSeries",
    "MotionTrace",
    "StudyPoint",
    "compare_png",
    "optimize_png",
    "paper_figures",
    "render_gif",
    "render_png",
]

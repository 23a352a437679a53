"""Motion design by optimisation: weights, e and control poses that minimise a measure.

A scenario's ``[optimize]`` table (or the ``shapemotion optimize`` options, merged
by :func:`problem_from`, module :mod:`~shapemotion.optimize.problem`) names one
mover and what may change:

- the weights but the first (it is held at 1: only ratios of weights matter),
  each in a range, searched in log space; a range that lets two weights differ
  by more than ``model.LIMITS["weight_ratio"]`` is refused when parsed;
- e = b/a, in a range inside (0, 1];
- the x, y and theta of named control poses, each in a range. Poses that are
  not named, the end poses included, stay where they are.

The objective is one of the mover's measures (``swept_area`` by default,
``object_norm_length``, ``path_length``, ``swept_overlap_area``). A candidate is
**feasible** when its rational denominators never vanish, the mover does not
collide and its clearance to every obstacle is at least the ``clearance``
margin. Infeasible candidates are never reported as best.

The search (:mod:`~shapemotion.optimize.search`) is global then local:
:func:`scipy.optimize.differential_evolution` from a Latin hypercube
(:class:`scipy.stats.qmc.LatinHypercube`) on a penalised objective, over a
map-like callable from :func:`shapemotion.executors.executor_map` (local
processes or a Dask cluster), then Nelder–Mead from the best point with what is
left of the budget. Every evaluation is recorded in the main process, in order,
so that the same seed gives the same history and best whatever the number of
workers.

:func:`optimize` (module :mod:`~shapemotion.optimize.outputs`) writes ``best.toml``
(runnable with ``shapemotion run``), ``optimize.json``, ``optimize.md`` and
``optimize.png`` as one set. When the best point sits on a bound of a varied
parameter, ``optimize.md``, ``optimize.json`` (``best_on_bounds``) and
:func:`summary_line` say so: the bound may be what limits the result. Ctrl-C or
SIGTERM stops the search, keeps the best found so far and still writes them.

Examples
--------
>>> from shapemotion import load_scenario, optimize as opt  # doctest: +SKIP
>>> sc = load_scenario("scenarios/two-posts.toml")  # doctest: +SKIP
>>> res = opt.optimize(sc, out="o", problem=opt.problem_from(sc, budget=60))  # doctest: +SKIP
"""

from __future__ import annotations

from shapemotion.model import OBJECTIVES
from shapemotion.optimize.outputs import OptimizeResult, on_bounds, optimize, summary_line
from shapemotion.optimize.problem import (
    Problem,
    Variable,
    check_weight_range,
    parse_vary,
    problem_from,
)
from shapemotion.optimize.search import Evaluation, Outcome, evaluate

__all__ = [
    "OBJECTIVES",
    "Evaluation",
    "OptimizeResult",
    "Outcome",
    "Problem",
    "Variable",
    "check_weight_range",
    "evaluate",
    "on_bounds",
    "optimize",
    "parse_vary",
    "problem_from",
    "summary_line",
]

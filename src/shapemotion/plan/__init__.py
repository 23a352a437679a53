"""Planning on OMPL: from a start and a goal to a proven collision-free shape-dependent motion.

- :mod:`~shapemotion.plan.problem`: the settings, from the ``[plan]`` table and the caller.
- :mod:`~shapemotion.plan.world`: the body against the obstacles (shapely distances, the
  proof that a straight SE(2) segment keeps a margin).
- :mod:`~shapemotion.plan.search`: OMPL's SE(2) search with those checks and the object
  norm as path cost, then OMPL's own simplification and smoothing.
- :mod:`~shapemotion.plan.core`: :func:`plan_motion`: fit, certify by playback, repair.
- :mod:`~shapemotion.plan.outputs` and :mod:`~shapemotion.plan.plot`: plan.json, plan.png.

docs/plan.md describes the method and what it proves.
"""

from shapemotion.plan.core import PlanResult, plan_motion
from shapemotion.plan.problem import PlanError, PlanProblem, resolve_problem
from shapemotion.plan.search import OMPL_HINT, import_ompl

__all__ = [
    "OMPL_HINT",
    "PlanError",
    "PlanProblem",
    "PlanResult",
    "import_ompl",
    "plan_motion",
    "resolve_problem",
]

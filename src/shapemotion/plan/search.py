"""The search on OMPL: SE(2), shapemotion's validity checks, the object norm as cost.

OMPL is imported here only, and only when a plan runs (``pip install
"shapemotion[plan]"``). States are poses of the body's own frame; OMPL's SE(2)
metric (a weighted sum of |Δp| and the wrapped |Δθ|) still drives nearest-neighbour
queries and steering, while the path cost that optimising planners and the path
simplifier compare is the object norm, Eq. (5) (docs/plan.md, "What OMPL still does").
"""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass, field

import numpy as np

from shapemotion.motion.distance import shape_distance
from shapemotion.motion.poses import compose
from shapemotion.plan.problem import PlanError
from shapemotion.plan.world import World, wrap_angle

__all__ = ["OMPL_HINT", "SearchResult", "import_ompl", "search"]

OMPL_HINT = (
    'shapemotion plan needs OMPL\'s Python bindings (ompl >= 2): pip install "shapemotion[plan]"'
    " (wheels exist for CPython 3.10 to 3.13 on Linux and macOS)"
)

#: Planners that improve a solution until told to stop; the others stop at their first.
ANYTIME = ("rrtstar", "informedrrtstar", "bitstar")


def import_ompl():
    """``(ompl.base, ompl.geometric, ompl.util)``, or PlanError with the install hint."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError as exc:
        raise PlanError(f"{OMPL_HINT}; importing it failed: {exc}") from None
    return ob, og, ou


def _planner(og, name: str, si):
    classes = {
        "rrtconnect": og.RRTConnect,
        "rrt": og.RRT,
        "rrtstar": og.RRTstar,
        "informedrrtstar": og.InformedRRTstar,
        "bitstar": og.BITstar,
        "fmt": og.FMT,
        "kpiece": og.KPIECE1,
        "bkpiece": og.BKPIECE1,
        "lbkpiece": og.LBKPIECE1,
    }
    return classes[name](si)


@dataclass
class SearchResult:
    """What one search found: own-frame waypoints ``(N, 3)``, theta unwrapped."""

    found: bool
    status: str
    raw: np.ndarray
    simplified: np.ndarray
    ompl_smoothed: np.ndarray
    times: dict = field(default_factory=dict)
    checks: int = 0


def unwrap_from(states: np.ndarray, theta0: float) -> np.ndarray:
    """Waypoints with theta made continuous along the path and starting at ``theta0``.

    OMPL keeps yaw in [-π, π) and turns the shorter way between states; the motion
    turns the same way, from the start's own angle (which may be outside that range).

    Examples
    --------
    >>> unwrap_from(np.array([[0, 0, 3.0], [1, 0, -3.0]]), 3.0 + 2 * np.pi)[:, 2].round(4).tolist()
    [9.2832, 9.5664]
    """
    out = np.array(states, dtype=np.float64)
    steps = wrap_angle(np.diff(out[:, 2]))
    out[:, 2] = theta0 + np.r_[0.0, np.cumsum(steps)]
    return out


def _states(path) -> np.ndarray:
    return np.array([(s.getX(), s.getY(), s.getYaw()) for s in path.getStates()], dtype=float)


def search(
    world: World,
    *,
    start,
    goal,
    bounds,
    planner: str,
    seed: int,
    margin: float,
    resolution: float,
    deadline: float,
    offset,
    a: float,
    b: float,
    checks_budget: int,
    ompl_motion_validator: bool = False,
) -> SearchResult:
    """One OMPL search from ``start`` to ``goal``, then OMPL's simplification and smoothing.

    ``margin`` is the distance every state and segment keeps from the obstacles;
    segments are checked by :meth:`World.segment_clear` (``ompl_motion_validator``
    False) or by OMPL's own discrete checker at its default resolution (True: the
    baseline of benchmarks/plan.py). ``offset`` is the principal frame in the own
    frame, so the cost is the object norm of the principal poses with semi-axes a, b.
    """
    ob, og, ou = import_ompl()
    ou.setLogLevel(ou.LOG_NONE)  # OMPL warns on stdout; shapemotion reports instead
    ou.RNG.setSeed(int(seed) or 2**32 - 1)  # OMPL reads seed 0 as "pick one"
    try:
        return _search(
            ob,
            og,
            world,
            start,
            goal,
            bounds,
            planner,
            margin,
            resolution,
            deadline,
            offset,
            a,
            b,
            checks_budget,
            ompl_motion_validator,
        )
    finally:
        gc.collect()  # OMPL's objects hold the Python checkers: free them here


def _search(
    ob,
    og,
    world,
    start,
    goal,
    bounds,
    planner,
    margin,
    resolution,
    deadline,
    offset,
    a,
    b,
    checks_budget,
    ompl_motion_validator,
) -> SearchResult:
    space = ob.SE2StateSpace()
    rb = ob.RealVectorBounds(2)
    rb.setLow(0, bounds[0])
    rb.setLow(1, bounds[1])
    rb.setHigh(0, bounds[2])
    rb.setHigh(1, bounds[3])
    space.setBounds(rb)
    si = ob.SpaceInformation(space)
    off = np.asarray(offset, dtype=np.float64)

    def pose(s):
        return np.array([s.getX(), s.getY(), s.getYaw()])

    class Validity(ob.StateValidityChecker):
        def isValid(self, s):
            return bool(world.distances(pose(s)[None])[0][0] >= margin)

    class Motion(ob.MotionValidator):
        def checkMotion(self, s1, s2):
            return world.segment_clear(pose(s1), pose(s2), margin, resolution)

    class ObjectNorm(ob.OptimizationObjective):
        def stateCost(self, s):
            return ob.Cost(0.0)

        def motionCost(self, s1, s2):
            p0, p1 = pose(s1), pose(s2)
            p1[2] = p0[2] + wrap_angle(p1[2] - p0[2])
            return ob.Cost(shape_distance(compose(p0, off), compose(p1, off), a, b))

    svc = Validity(si)
    si.setStateValidityChecker(svc)
    mv = None
    if not ompl_motion_validator:
        mv = Motion(si)
        si.setMotionValidator(mv)
    si.setup()
    s0, s1 = space.allocState(), space.allocState()
    for st, p in ((s0, start), (s1, goal)):
        st.setXY(float(p[0]), float(p[1]))
        st.setYaw(float(wrap_angle(p[2])))
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(s0, s1)
    obj = ObjectNorm(si)
    pdef.setOptimizationObjective(obj)
    pl = _planner(og, planner, si)
    pl.setProblemDefinition(pdef)
    pl.setup()
    anytime = planner in ANYTIME
    c0 = world.checks

    def stop():
        if time.monotonic() >= deadline:
            return True
        return anytime and world.checks - c0 >= checks_budget and pdef.hasExactSolution()

    t0 = time.perf_counter()
    status = pl.solve(ob.PlannerTerminationCondition(stop))
    times = {"search": time.perf_counter() - t0}
    empty = np.zeros((0, 3))
    if not pdef.hasExactSolution():
        return SearchResult(False, status.asString(), empty, empty, empty, times, world.checks - c0)
    raw = og.PathGeometric(pdef.getSolutionPath())
    simp = og.PathSimplifier(si, pdef.getGoal(), obj)
    t0 = time.perf_counter()
    simplified = og.PathGeometric(raw)
    simp.simplifyMax(simplified)
    times["simplify"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    smoothed = og.PathGeometric(simplified)
    simp.smoothBSpline(smoothed)
    times["ompl_smooth"] = time.perf_counter() - t0
    theta0 = float(start[2])
    out = SearchResult(
        True,
        status.asString(),
        unwrap_from(_states(raw), theta0),
        unwrap_from(_states(simplified), theta0),
        unwrap_from(_states(smoothed), theta0),
        times,
        world.checks - c0,
    )
    return out

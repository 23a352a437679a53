"""A planning problem: the scenario's ``[plan]`` table and the caller's settings, checked.

Settings come from keyword arguments (the CLI's options), else from the scenario's
``[plan]`` table, else from ``model.DEFAULTS``. Every bad value raises
:class:`PlanError` naming where it came from (``--start`` or ``plan.start``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from shapemotion import geometry
from shapemotion.errors import InputError
from shapemotion.model import FRAMES, LIMITS, PLAN_KINDS, PLANNERS, Mover, Plan, Scenario

__all__ = ["PlanError", "PlanProblem", "resolve_problem"]


class PlanError(InputError):
    """A plan that cannot start: bad settings, a start or goal in collision or out of
    bounds, or OMPL missing. The CLI prints it as one ``error:`` line and exits 2."""


@dataclass(frozen=True, eq=False)
class PlanProblem:
    """Everything one plan needs; poses of the body's own frame, radians.

    ``names`` maps each setting to the place it came from (``--goal``,
    ``plan.goal`` or ``default``), for messages.
    """

    scenario: Scenario
    mover: Mover
    start: np.ndarray  # (3,)
    goal: np.ndarray  # (3,)
    bounds: tuple[float, float, float, float]
    planner: str
    time: float
    seed: int
    clearance: float
    kind: str
    e: float | None
    frame: str
    names: dict


_CLI = {
    "mover": "--mover",
    "start": "--start",
    "goal": "--goal",
    "bounds": "--bounds",
    "planner": "--planner",
    "time": "--time",
    "seed": "--seed",
    "clearance": "--clearance",
    "kind": "--kind",
    "e": "--e",
    "frame": "--frame",
}


def _pick(key: str, given: dict, table: Plan | None, origin: dict):
    if given.get(key) is not None:
        origin[key] = _CLI[key]
        return given[key]
    value = getattr(table, key) if table is not None else None
    if value is not None:
        origin[key] = f"plan.{key}"
        return value
    origin[key] = "default"
    return getattr(Plan(), key)


def _pose(value, name: str) -> np.ndarray:
    p = np.asarray(value, dtype=np.float64)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise PlanError(f"{name}: must be x, y, theta (3 finite numbers), got {value!r}")
    if np.abs(p[:2]).max() > LIMITS["abs_value"]:
        raise PlanError(f"{name}: coordinates must be at most {LIMITS['abs_value']:g}")
    return p


def default_bounds(mover: Mover, scenario: Scenario, poses) -> tuple[float, float, float, float]:
    """The obstacles' and poses' bounding box, grown by the body's size on every side."""
    pts = [np.asarray(poses, dtype=np.float64)[:, :2]]
    for o in scenario.obstacles:
        b = geometry.shape_bounds(o.shape)
        pts.append(np.array([[b[0], b[1]], [b[2], b[3]]]))
    allp = np.concatenate(pts)
    outline = geometry.outline(mover.body)
    grow = 2.0 * float(np.max(np.hypot(outline[:, 0], outline[:, 1])))
    lo, hi = allp.min(0) - grow, allp.max(0) + grow
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def _settings(given: dict, table, origin: dict, mover: Mover):
    """planner, kind, frame, time, seed, clearance and e, each checked."""
    planner = _pick("planner", given, table, origin)
    if planner not in PLANNERS:
        raise PlanError(
            f"{origin['planner']}: unknown planner {planner!r}; one of {', '.join(PLANNERS)}"
        )
    kind = _pick("kind", given, table, origin)
    if kind not in PLAN_KINDS:
        raise PlanError(f"{origin['kind']}: must be through or bspline, got {kind!r}")
    frame = _pick("frame", given, table, origin) or mover.frame
    if frame not in FRAMES:
        raise PlanError(f"--frame: must be one of {', '.join(FRAMES)}, got {frame!r}")
    time = float(_pick("time", given, table, origin))
    if not (math.isfinite(time) and 0 < time <= LIMITS["plan_time"]):
        raise PlanError(
            f"{origin['time']}: must be in (0, {LIMITS['plan_time']:g}] s, got {time:g}"
        )
    seed = _pick("seed", given, table, origin)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise PlanError(f"{origin['seed']}: must be an integer in [0, 2**32), got {seed!r}")
    clearance = float(_pick("clearance", given, table, origin))
    if not (math.isfinite(clearance) and 0 <= clearance <= LIMITS["abs_value"]):
        raise PlanError(f"{origin['clearance']}: must be a finite number >= 0, got {clearance:g}")
    e = _pick("e", given, table, origin)
    if e is not None and not (math.isfinite(e) and 0 < e <= 1):
        raise PlanError(f"{origin['e']}: must be in (0, 1], got {e:g}")
    return planner, kind, frame, time, seed, clearance, e


def _ends(given: dict, table, origin: dict, mover: Mover, scenario: Scenario):
    """start, goal and bounds, the ends checked to lie within the bounds."""
    start = _pick("start", given, table, origin)
    goal = _pick("goal", given, table, origin)
    start = _pose(mover.poses[0] if start is None else start, origin["start"])
    goal = _pose(mover.poses[-1] if goal is None else goal, origin["goal"])
    if origin["start"] == "default":
        origin["start"] = f"the start (mover {mover.name!r}'s first pose)"
    if origin["goal"] == "default":
        origin["goal"] = f"the goal (mover {mover.name!r}'s last pose)"
    bounds = _pick("bounds", given, table, origin)
    if bounds is None:
        bounds = default_bounds(mover, scenario, np.stack([start, goal, *mover.poses_array]))
    else:
        bounds = tuple(float(v) for v in bounds)
        if len(bounds) != 4 or not all(map(math.isfinite, bounds)):
            raise PlanError(f"{origin['bounds']}: must be x0,y0,x1,y1 (4 finite numbers)")
        if not (bounds[0] < bounds[2] and bounds[1] < bounds[3]):
            raise PlanError(f"{origin['bounds']}: need x0 < x1 and y0 < y1, got {bounds}")
    if np.array_equal(start, goal):
        raise PlanError(f"{origin['goal']}: the same pose as the start; nothing to plan")
    for what, pose in (("start", start), ("goal", goal)):
        x, y = pose[:2]
        if not (bounds[0] <= x <= bounds[2] and bounds[1] <= y <= bounds[3]):
            raise PlanError(
                f"{origin[what]}: ({x:g}, {y:g}) is outside the bounds "
                f"[{', '.join(f'{b:g}' for b in bounds)}] ({origin['bounds']})"
            )
    return start, goal, bounds


def resolve_problem(scenario: Scenario, **given) -> PlanProblem:
    """The plan's settings: ``given`` (keyword arguments; None means unset) over the
    scenario's ``[plan]`` table over the defaults.

    Parameters
    ----------
    scenario : Scenario
    **given
        Any of mover, start, goal (own-frame poses, radians), bounds
        ``(x0, y0, x1, y1)``, planner, time (s), seed, clearance, kind, e, frame.

    Raises
    ------
    PlanError
        Naming the option or ``plan.`` key and the value.
    """
    unknown = set(given) - set(_CLI)
    if unknown:
        raise TypeError(f"unknown plan settings: {', '.join(sorted(unknown))}")
    table = scenario.plan
    origin: dict = {}
    mover_name = _pick("mover", given, table, origin)
    if mover_name is None:
        if len(scenario.movers) > 1:
            names = ", ".join(m.name for m in scenario.movers)
            raise PlanError(f"--mover: required when there are several movers ({names})")
        mover = scenario.movers[0]
    else:
        try:
            mover = scenario.mover(mover_name)
        except KeyError as exc:
            raise PlanError(f"{origin['mover']}: {exc.args[0]}") from None
    planner, kind, frame, time, seed, clearance, e = _settings(given, table, origin, mover)
    start, goal, bounds = _ends(given, table, origin, mover, scenario)
    return PlanProblem(
        scenario=scenario,
        mover=replace(mover, frame=frame),
        start=start,
        goal=goal,
        bounds=bounds,
        planner=planner,
        time=time,
        seed=int(seed),
        clearance=clearance,
        kind=kind,
        e=None if e is None else float(e),
        frame=frame,
        names=origin,
    )

"""The ``[plan]`` table of a scenario file: the settings of ``shapemotion plan``."""

from __future__ import annotations

from shapemotion.model import FRAMES, LIMITS, PLAN_KINDS, PLANNERS, Mover, Plan
from shapemotion.scenario import keys
from shapemotion.scenario.fields import (
    Bad,
    angle,
    as_table,
    check_keys,
    choice,
    got,
    integer,
    nonneg,
    num,
    positive,
)
from shapemotion.scenario.tables import e_value, which_mover

__all__ = ["plan_table"]


def _pose(value, path: str) -> tuple[float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise Bad(path, f"must be [x, y, theta] (3 numbers, theta in degrees), got {got(value)}")
    return (num(value[0], f"{path}[0]"), num(value[1], f"{path}[1]"), angle(value[2], f"{path}[2]"))


def _bounds(value, path: str) -> tuple[float, float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 4:
        raise Bad(path, f"must be [x0, y0, x1, y1] (4 numbers), got {got(value)}")
    x0, y0, x1, y1 = (num(v, f"{path}[{i}]") for i, v in enumerate(value))
    if not (x0 < x1 and y0 < y1):
        raise Bad(path, f"need x0 < x1 and y0 < y1, got {got(value)}")
    return (x0, y0, x1, y1)


def plan_table(value, movers: list[Mover]) -> Plan:
    """The ``[plan]`` table, checked key by key (the keys of ``keys.PLAN``)."""
    t = as_table(value, "plan")
    check_keys(t, "plan", keys.names(keys.PLAN), what="[plan]")
    which_mover(t, "plan", movers)
    d = Plan()
    time = d.time
    if "time" in t:
        time = positive(t["time"], "plan.time")
        if time > LIMITS["plan_time"]:
            raise Bad("plan.time", f"must be at most {LIMITS['plan_time']:g} s, got {got(time)}")
    return Plan(
        mover=t.get("mover"),
        start=_pose(t["start"], "plan.start") if "start" in t else None,
        goal=_pose(t["goal"], "plan.goal") if "goal" in t else None,
        bounds=_bounds(t["bounds"], "plan.bounds") if "bounds" in t else None,
        planner=choice(t["planner"], "plan.planner", PLANNERS, "planner")
        if "planner" in t
        else d.planner,
        time=time,
        seed=integer(t["seed"], "plan.seed", 0, 2**32 - 1) if "seed" in t else d.seed,
        clearance=nonneg(t["clearance"], "plan.clearance") if "clearance" in t else d.clearance,
        kind=choice(t["kind"], "plan.kind", PLAN_KINDS, "kind") if "kind" in t else d.kind,
        e=e_value(t["e"], "plan.e") if "e" in t else None,
        frame=choice(t["frame"], "plan.frame", FRAMES, "frame") if "frame" in t else None,
    )

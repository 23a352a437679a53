"""``plan_motion``: search on OMPL, fit a shape-dependent motion, certify it, repair it.

The stages (docs/plan.md): OMPL's planner finds waypoints between start and goal,
``simplifyMax`` shortens them, a ``through`` (keyframes = waypoints) or ``bspline``
motion (fitted in the object norm, Eq. 5, interpolating them) is laid through them,
and playback with the proven detection certifies it: no contact and clearance ≥ C.
Where it fails, the waypoint segment nearest the failure is split at its midpoint
(the straight SE(2) segments were proven clear by a margin, so more keyframes along
them pull the motion onto them); a segment split too often, or too many keyframes,
re-plans with a wider margin and the next seed. Every repair is recorded.
"""

from __future__ import annotations

import math
import time
import tomllib
from dataclasses import dataclass, field, replace

import numpy as np

from shapemotion.model import DEFAULTS, LIMITS, Scenario
from shapemotion.pipeline import body_info, prepare_mover, run_scenario
from shapemotion.plan.problem import PlanError, PlanProblem, resolve_problem
from shapemotion.plan.search import ANYTIME, import_ompl, search
from shapemotion.plan.world import World
from shapemotion.scenario import scenario_from_dict, scenario_to_toml

__all__ = ["PlanResult", "plan_motion"]

#: Splits of one waypoint segment before the stretch is re-planned instead.
MAX_SPLITS = 6
#: Extra planning margin over the clearance, relative to the body's size: room for the
#: smooth motion to leave the straight segments without losing the clearance.
MARGIN_REL = 0.02
#: Poses per waypoint segment of the quick sampled check that runs before playback.
SCREEN_SAMPLES = 40


@dataclass(eq=False)
class PlanResult:
    """One plan. Waypoints are own-frame poses ``(N, 3)``, radians, theta unwrapped.

    ``scenario`` is the planned scenario (the planned mover and the obstacles), as
    ``plan.toml`` holds it; ``run`` its playback with all measures (``report.json``).
    ``certified``: no contact and clearance ≥ ``problem.clearance``; ``why`` says
    otherwise what failed. ``repairs`` lists every repair, in order.
    """

    problem: PlanProblem
    certified: bool
    why: str
    scenario: Scenario | None
    run: object | None
    toml: str
    raw: np.ndarray
    simplified: np.ndarray
    ompl_smoothed: np.ndarray
    keyframes: np.ndarray
    repairs: list = field(default_factory=list)
    times: dict = field(default_factory=dict)
    clearance: float | None = None
    margin: float = 0.0
    attempts: int = 0
    checks: int = 0


def _fix_goal(way: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The last waypoint set to the goal exactly, up to the whole turns the path made."""
    keep = np.r_[True, np.any(way[1:] != way[:-1], axis=1)]  # OMPL may repeat a state
    out = way[keep].copy()
    if out.shape[0] < 2:
        out = way[[0, -1]].copy()
    turns = round((out[-1, 2] - goal[2]) / (2.0 * math.pi))
    out[-1] = (goal[0], goal[1], goal[2] + 2.0 * math.pi * turns)
    out[0, 2] = way[0, 2]
    return out


def _split(way: np.ndarray, j: int) -> np.ndarray:
    """Insert the midpoint of segment ``j`` (theta unwrapped, so the mean is the arc's)."""
    return np.insert(way, j + 1, 0.5 * (way[j] + way[j + 1]), axis=0)


def _at_least(way: np.ndarray, n: int) -> np.ndarray:
    while way.shape[0] < n:
        seg = np.hypot(*np.diff(way[:, :2], axis=0).T) + np.abs(np.diff(way[:, 2]))
        way = _split(way, int(np.argmax(seg)))
    return way


def _mover_for(problem: PlanProblem, way: np.ndarray, body):
    """The planned mover: a through motion with ``way`` as keyframes, or a cubic
    B-spline with ``way`` as control poses."""
    m = problem.mover
    # the mover's own samples: detection between them is proven whatever their number
    base = replace(m, e=problem.e if problem.e is not None else m.e)
    # through: ``way`` as keyframes. bspline: ``way`` as the control poses of a clamped
    # cubic on the proven waypoint polyline: its ends are the start and goal exactly, and
    # splitting segments pulls the spline onto the polyline (the fit package is a sibling
    # layer, so plan does not call fit_motion)
    poses = tuple(tuple(map(float, p)) for p in way)
    return replace(
        base,
        poses=poses,
        weights=(1.0,) * len(poses),
        motion=problem.kind,
        degree=3 if problem.kind == "bspline" else None,
        knots=None,
    )


def planned_scenario(problem: PlanProblem, way: np.ndarray, body, source=None):
    """The planned scenario, its TOML text, and the scenario as loaded back from it."""
    sc = problem.scenario
    mover = _mover_for(problem, way, body)
    planned = Scenario(
        name=f"{sc.name}-planned",
        movers=(mover,),
        obstacles=sc.obstacles,
        playback=sc.playback,
        description=f"Mover {mover.name!r} of {sc.name} planned by shapemotion plan "
        f"({problem.planner}, seed {problem.seed}) from start to goal, as a "
        f"{problem.kind} motion.",
    )
    text = scenario_to_toml(planned)
    loaded = scenario_from_dict(tomllib.loads(text), source or "<plan>")
    return loaded, text


def _nearest_segment(way: np.ndarray, pose: np.ndarray) -> int:
    """The waypoint segment whose chord passes nearest ``pose``'s position."""
    a, b = way[:-1, :2], way[1:, :2]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", pose[:2] - a, d) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
    dist = np.hypot(*(a + t[:, None] * d - pose[:2]).T)
    return int(np.argmin(dist))


def _failure(run, problem: PlanProblem):
    """``(certified, clearance, s, with, point)`` of a fast run (no swept measures)."""
    m = run.movers[0]
    coll, clr = m.collision, m.collision.clearance
    value = clr.min
    if not coll.collided and (value is None or value >= problem.clearance):
        return True, value, None, None, None
    if coll.collided:
        c = coll.contacts[0]
        s = coll.first_contact_s
        return False, value, s, getattr(c, "with_", None) or clr.with_, getattr(c, "point", None)
    return False, value, clr.s, clr.with_, None


def _check_end(world: World, problem: PlanProblem, which: str, pose) -> float:
    d, k = world.distances(np.asarray(pose)[None])
    # a polygon that overlaps gives distance 0, which the default clearance 0 would pass
    if d[0] <= 0.0 or d[0] < problem.clearance:
        name = world.names[k[0]] if k[0] >= 0 else "?"
        what = "collides with" if d[0] <= 0 else f"is within the clearance {problem.clearance:g} of"
        x, y, th = pose
        raise PlanError(
            f"{problem.names[which]}: the body at ({x:g}, {y:g}, {math.degrees(th):g} deg) "
            f"{what} obstacle {name!r} (distance {d[0]:.6g})"
        )
    return float(d[0])


def plan_motion(scenario: Scenario, *, source: str | None = None, **settings) -> PlanResult:
    """Plan a proven collision-free shape-dependent motion from a start to a goal.

    Parameters
    ----------
    scenario : Scenario
        The world (its obstacles) and the mover to plan; its ``[plan]`` table gives
        the settings that ``settings`` does not.
    source : str, optional
        What the planned scenario's ``source`` is (the path ``plan.toml`` is written to).
    **settings
        mover, start, goal (own-frame poses, radians), bounds ``(x0, y0, x1, y1)``,
        planner, time (s, for everything), seed, clearance, kind (through, bspline),
        e, frame; see :func:`~shapemotion.plan.problem.resolve_problem`.

    Returns
    -------
    PlanResult
        Certified, or the best attempt with ``why``.

    Raises
    ------
    PlanError
        Bad settings, a start or goal in collision (or nearer than the clearance) or
        outside the bounds, or OMPL missing.
    """
    t_start = time.monotonic()
    problem = resolve_problem(scenario, **settings)
    import_ompl()
    run = _Run(problem, t_start)
    while time.monotonic() < run.deadline:
        sr = run.search()
        if not sr.found:
            run.why = f"OMPL's {problem.planner} found no path within the time ({sr.status})"
            break
        way = _fix_goal(sr.simplified, problem.goal)
        way = _at_least(way, 4 if problem.kind == "bspline" else 2)
        if run.certify_and_repair(way):
            return run.finish(run.certified_way, True, source)
    if run.best is None:
        return run.finish(None, False, source)
    return run.finish(run.best[1], False, source)


class _Run:
    """The state of one plan: the world, the margin, the best attempt, the repairs."""

    def __init__(self, problem: PlanProblem, t_start: float) -> None:
        sc = problem.scenario
        self.problem = problem
        self.t_start = t_start
        self.deadline = t_start + problem.time
        self.body = body = body_info(problem.mover.body)
        self.world = World.from_scenario(problem.mover, sc.obstacles, problem.clearance + body.size)
        d_start = _check_end(self.world, problem, "start", problem.start)
        d_goal = _check_end(self.world, problem, "goal", problem.goal)
        self.room = 0.5 * (min(d_start, d_goal) - problem.clearance)
        self.extra = min(MARGIN_REL * body.size, self.room)
        self.resolution = sc.playback.tolerance * body.size
        self.times = {"search": 0.0, "simplify": 0.0, "ompl_smooth": 0.0, "certify": 0.0}
        self.repairs: list = []
        self.best = None  # (clearance, waypoints, with)
        self.found = None
        self.why = ""
        self.attempts = 0
        self.checks = 0
        self.certified_way = None

    @property
    def margin(self) -> float:
        return self.problem.clearance + self.extra

    def _search_deadline(self) -> float:
        """An anytime planner may use half the time left: certifying needs the rest."""
        if self.problem.planner not in ANYTIME:
            return self.deadline
        now = time.monotonic()
        return now + 0.5 * max(0.0, self.deadline - now)

    def search(self):
        p, body = self.problem, self.body
        sr = search(
            self.world,
            start=p.start,
            goal=p.goal,
            bounds=p.bounds,
            planner=p.planner,
            seed=p.seed + self.attempts,
            margin=self.margin,
            resolution=self.resolution,
            deadline=self._search_deadline(),
            offset=body.offset,
            a=body.a,
            b=body.b,
            checks_budget=DEFAULTS["plan_checks"],
        )
        self.attempts += 1
        self.checks += sr.checks
        for k, v in sr.times.items():
            self.times[k] += v
        if self.found is None or sr.found:
            self.found = sr
        return sr

    def _certify(self, way: np.ndarray):
        t0 = time.perf_counter()
        try:
            sc, _ = planned_scenario(self.problem, way, self.body)
            run = run_scenario(sc, measures=False)
        except PlanError:
            raise
        except ValueError as exc:  # a motion the loader refuses (a vanishing denominator)
            self.why = f"the fitted motion was refused: {exc}"
            return False, None, None, None, None, None
        finally:
            self.times["certify"] += time.perf_counter() - t0
        ok, clr, s, with_, point = _failure(run, self.problem)
        pose = None if s is None else run.movers[0].motion.body_poses_at([s])[0]
        if self.best is None or (clr is not None and (self.best[0] is None or clr > self.best[0])):
            self.best = (clr, way, with_)
        return ok, clr, s, with_, point, pose

    def _screen(self, way: np.ndarray) -> list:
        """Failures a quick sampled check finds: the worst sample per waypoint segment
        nearer than C, as repair entries. It only saves playback runs; playback certifies.
        """
        t0 = time.perf_counter()
        try:
            sc, _ = planned_scenario(self.problem, way, self.body)
            motion = prepare_mover(sc.movers[0]).motion
        except ValueError:
            return []  # the proven run says why
        s = np.linspace(0.0, 1.0, SCREEN_SAMPLES * (way.shape[0] - 1) + 1)
        poses = motion.body_poses_at(s)
        d, k = self.world.distances(poses)
        self.times["screen"] = self.times.get("screen", 0.0) + time.perf_counter() - t0
        worst: dict = {}
        for i in np.flatnonzero(d < self.problem.clearance):
            j = _nearest_segment(way, poses[i])
            if j not in worst or d[i] < d[worst[j]]:
                worst[j] = i
        return [
            self._entry(j, float(s[i]), float(d[i]), self.world.names[k[i]], None, poses[i])
            | {"found_by": "screen"}
            for j, i in sorted(worst.items())
        ]

    def _entry(self, j, s, clr, with_, point, pose) -> dict:
        return {
            "attempt": self.attempts,
            "s": s,
            "clearance": clr,
            "with": with_,
            "point": None if point is None else [float(point[0]), float(point[1])],
            "pose": None
            if pose is None
            else [float(pose[0]), float(pose[1]), math.degrees(float(pose[2]))],
            "segment": int(j),
        }

    def certify_and_repair(self, way: np.ndarray) -> bool:
        """Certify; split segments where it fails; False to re-plan or when time is up."""
        splits = np.zeros(way.shape[0] - 1, dtype=int)
        while time.monotonic() < self.deadline:
            failures = self._screen(way)
            if not failures:
                ok, clr, s, with_, point, pose = self._certify(way)
                if ok:
                    self.certified_way = way
                    return True
                if pose is not None:
                    j = _nearest_segment(way, pose)
                else:
                    j = int(np.argmax(np.hypot(*np.diff(way[:, :2], axis=0).T)))
                failures = [self._entry(j, s, clr, with_, point, pose) | {"found_by": "playback"}]
            for entry in reversed(failures):  # from the last segment: indices stay valid
                j = entry["segment"]
                if splits[j] >= MAX_SPLITS or way.shape[0] >= LIMITS["control_poses"]:
                    self.repairs.append({**entry, "repair": "replan", "margin": self.margin})
                    if self.room > 0:
                        self.extra = min(2.0 * self.extra + MARGIN_REL * self.body.size, self.room)
                    return False
                way = _split(way, j)
                splits = np.insert(splits, j + 1, splits[j] + 1)
                splits[j] += 1
                self.repairs.append({**entry, "repair": "split", "keyframes": int(way.shape[0])})
        self.why = "the time ran out before a motion was certified"
        return False

    def finish(self, way, certified: bool, source) -> PlanResult:
        why = "" if certified else (self.why or "no path was found")
        if not certified and self.best is not None and self.best[0] is not None:
            clr, _, with_ = self.best
            why += f"; best clearance {clr:.6g}" + (f" (with {with_})" if with_ else "")
        return _finish(
            self.problem,
            self.body,
            way,
            certified,
            why,
            self.found,
            self.repairs,
            self.times,
            source,
            self.margin,
            self.attempts,
            self.checks,
            self.t_start,
        )


def _finish(
    problem,
    body,
    way,
    certified,
    why,
    found,
    repairs,
    times,
    source,
    margin,
    attempts,
    checks,
    t_start,
) -> PlanResult:
    empty = np.zeros((0, 3))
    raw = found.raw if found is not None else empty
    simplified = found.simplified if found is not None else empty
    smoothed = found.ompl_smoothed if found is not None else empty
    scenario = run = None
    text = ""
    clearance = None
    if way is not None:
        t0, c0 = time.perf_counter(), time.process_time()
        scenario, text = planned_scenario(problem, way, body, source)
        run = run_scenario(scenario)
        times["report_run"] = time.perf_counter() - t0
        times["report_run_cpu"] = time.process_time() - c0
        clearance = run.movers[0].collision.clearance.min
    times["total"] = time.monotonic() - t_start
    return PlanResult(
        problem=problem,
        certified=certified,
        why=why,
        scenario=scenario,
        run=run,
        toml=text,
        raw=raw,
        simplified=simplified,
        ompl_smoothed=smoothed,
        keyframes=empty if way is None else way,
        repairs=repairs,
        times=times,
        clearance=clearance,
        margin=margin,
        attempts=attempts,
        checks=checks,
    )

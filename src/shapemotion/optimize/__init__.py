"""Motion design by optimisation: weights, e and control poses that minimise a measure.

A scenario's ``[optimize]`` table (or the ``shapemotion optimize`` options, merged
by :func:`problem_from`) names one mover and what may change:

- the weights but the first (it is held at 1: only ratios of weights matter),
  each in a range, searched in log space;
- e = b/a, in a range inside (0, 1];
- the x, y and theta of named control poses, each in a range. Poses that are
  not named, the end poses included, stay where they are.

The objective is one of the mover's measures (``swept_area`` by default,
``object_norm_length``, ``path_length``, ``swept_overlap_area``). A candidate is
**feasible** when its rational denominators never vanish, the mover does not
collide and its clearance to every obstacle is at least the ``clearance``
margin. Infeasible candidates are never reported as best.

The search is global then local: :func:`scipy.optimize.differential_evolution`
on a penalised objective (an infeasible candidate scores a large constant plus
its violation, so the population moves toward feasibility), over a map-like
callable from :func:`shapemotion.study.executor_map` (local processes or a Dask
cluster), then Nelder–Mead from the best point with what is left of the budget.
The scenario as given is evaluation 0, and ``budget`` caps all evaluations.
Every evaluation is recorded in the main process, in order, so that the same
seed gives the same history and best whatever the number of workers.

:func:`optimize` writes ``best.toml`` (runnable with ``shapemotion run``),
``optimize.json``, ``optimize.md`` and ``optimize.png``. Ctrl-C stops the search,
keeps the best found so far and still writes them.
"""

from __future__ import annotations

import contextlib
import math
import re
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from shapemotion._version import __version__
from shapemotion.model import DEFAULTS, Optimize, Scenario, VaryPose
from shapemotion.motion.casteljau import DenominatorError
from shapemotion.report import fmt_number, json_float
from shapemotion.scenario import DEFAULT_WEIGHT_RANGE, MAX_BUDGET, OBJECTIVES

__all__ = [
    "OBJECTIVES",
    "Evaluation",
    "OptimizeResult",
    "Problem",
    "Variable",
    "evaluate",
    "optimize",
    "parse_vary",
    "problem_from",
    "summary_line",
]

#: Objectives that need the swept region (the slowest measure).
SWEPT_OBJECTIVES = ("swept_area", "swept_overlap_area")
#: The denominators are checked on at least this many evenly spaced s, as the
#: scenario loader does, so that ``best.toml`` always loads.
DENOMINATOR_SAMPLES = DEFAULTS["denominator_samples"]
#: Length objectives converge to this relative change (``distance.converged_length``
#: uses 1e-10); a smaller difference between baseline and best is not an improvement.
LENGTH_RTOL = 1e-9
#: Smallest DE population (scipy needs at least 5 members).
MIN_POPULATION = 5

_POSE_KEY = re.compile(r"poses\[(0|[1-9][0-9]{0,5})\]\.(x|y|theta)")
_COMPONENT = {"x": 0, "y": 1, "theta": 2}


# --------------------------------------------------------------------------- the problem


@dataclass(frozen=True)
class Variable:
    """One free number of the problem.

    ``kind`` is ``"weight"`` (``index`` is the weight's index, searched as
    log10 w), ``"e"`` or ``"x"``, ``"y"``, ``"theta"`` (``index`` is the control
    pose; theta in radians). ``lo`` and ``hi`` are in natural units.
    """

    name: str
    kind: str
    index: int
    lo: float
    hi: float

    @property
    def log(self) -> bool:
        return self.kind == "weight"

    @property
    def search_bounds(self) -> tuple[float, float]:
        if self.log:
            return (math.log10(self.lo), math.log10(self.hi))
        return (self.lo, self.hi)

    def to_search(self, value: float) -> float:
        return math.log10(value) if self.log else float(value)

    def from_search(self, u: float) -> float:
        v = 10.0 ** float(u) if self.log else float(u)
        return min(max(v, self.lo), self.hi)

    def display(self, value: float) -> float:
        """The value as files and reports write it (theta in degrees)."""
        return math.degrees(value) if self.kind == "theta" else float(value)


@dataclass(frozen=True)
class Problem:
    """A motion-design problem: what varies, what is measured, the budget.

    ``scenario`` is the base scenario, with ``optimize`` set to the merged
    settings (:attr:`settings`), so ``best.toml`` can be optimised again.
    """

    scenario: Scenario
    mover: str
    variables: tuple[Variable, ...]
    objective: str = "swept_area"
    clearance: float = 0.0
    budget: int = 200
    seed: int = 0

    @property
    def settings(self) -> Optimize:
        return self.scenario.optimize

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    def baseline_x(self) -> np.ndarray:
        """The variables' values in the scenario as given (natural units).

        Weights are divided by the first weight (the motion depends only on
        their ratios); e is the mover's, or its body's when the mover has none.
        """
        from shapemotion.pipeline import prepare_mover

        m = self.scenario.mover(self.mover)
        out = []
        for v in self.variables:
            if v.kind == "weight":
                out.append(m.weights[v.index] / m.weights[0])
            elif v.kind == "e":
                out.append(prepare_mover(m).motion.e)
            else:
                out.append(m.poses[v.index][_COMPONENT[v.kind]])
        return np.asarray(out, dtype=np.float64)

    def search_bounds(self) -> list[tuple[float, float]]:
        return [v.search_bounds for v in self.variables]

    def to_search(self, x) -> np.ndarray:
        """Natural values -> search space, clipped into the bounds."""
        u = [v.to_search(min(max(float(xi), v.lo), v.hi)) for v, xi in
             zip(self.variables, x, strict=True)]
        return np.asarray(u, dtype=np.float64)

    def from_search(self, u) -> np.ndarray:
        return np.asarray([v.from_search(ui) for v, ui in zip(self.variables, u, strict=True)],
                          dtype=np.float64)

    def apply(self, x) -> Scenario:
        """The base scenario with the values ``x`` (natural units) written in."""
        sc = self.scenario
        m = sc.mover(self.mover)
        weights = list(m.weights)
        if any(v.kind == "weight" for v in self.variables):
            weights = [w / m.weights[0] for w in weights]
        poses = [list(p) for p in m.poses]
        e = m.e
        for v, xi in zip(self.variables, x, strict=True):
            xi = float(xi)
            if v.kind == "weight":
                weights[v.index] = xi
            elif v.kind == "e":
                e = xi
            else:
                poses[v.index][_COMPONENT[v.kind]] = xi
        new = replace(m, weights=tuple(float(w) for w in weights), e=e,
                      poses=tuple(tuple(float(c) for c in p) for p in poses))
        movers = tuple(new if mm.name == self.mover else mm for mm in sc.movers)
        return replace(sc, movers=movers)


def _parse_range(text: str, option: str, whole: str) -> tuple[float, float]:
    parts = text.split(":")
    if len(parts) != 2:
        raise ValueError(f"{option}: expected a range LO:HI, got {whole!r}")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{option}: expected numbers in LO:HI, got {whole!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"{option}: the range must be finite, got {whole!r}")
    if not lo < hi:
        raise ValueError(f"{option}: need LO < HI, got {whole!r}")
    return lo, hi


def parse_vary(items, option: str = "--vary") -> Optimize:
    """Parse ``--vary`` strings into the ``vary`` part of an :class:`Optimize`.

    Accepted forms (one per string; repeat the option for more):
    ``weights`` (every weight but the first in [0.1, 10]), ``weights=LO:HI``,
    ``e=LO:HI`` (inside (0, 1]) and ``poses[i].x=LO:HI``, ``poses[i].y=LO:HI``,
    ``poses[i].theta=LO:HI`` (degrees).

    Returns
    -------
    Optimize
        Only ``weights``, ``e`` and ``poses`` are set. Pose indices are not
        checked against a mover here (:func:`problem_from` does).

    Raises
    ------
    ValueError
        One line naming the option and the offending string.
    """
    if isinstance(items, str):
        items = [items]
    weights = e = None
    poses: dict[int, dict[str, tuple[float, float]]] = {}
    seen = set()
    for raw in items:
        if not isinstance(raw, str):
            raise ValueError(f"{option}: expected a string, got {raw!r}")
        text = raw.strip().replace(" ", "")
        key, eq, value = text.partition("=")
        if key in seen:
            raise ValueError(f"{option}: {key!r} is given twice (last: {raw!r})")
        if key == "weights":
            if eq:
                weights = _parse_range(value, option, raw)
                if not weights[0] > 0:
                    raise ValueError(f"{option}: weights must be > 0, got {raw!r}")
            else:
                weights = DEFAULT_WEIGHT_RANGE
        elif key == "e":
            if not eq:
                raise ValueError(f"{option}: e needs a range inside (0, 1], e.g. e=0.05:1, "
                                 f"got {raw!r}")
            e = _parse_range(value, option, raw)
            if not (e[0] > 0 and e[1] <= 1):
                raise ValueError(f"{option}: e must lie in (0, 1] (e > 1 swaps the axes), "
                                 f"got {raw!r}")
        elif m := _POSE_KEY.fullmatch(key):
            if not eq:
                raise ValueError(f"{option}: {key} needs a range, e.g. {key}=LO:HI, "
                                 f"got {raw!r}")
            lo, hi = _parse_range(value, option, raw)
            if m.group(2) == "theta":
                lo, hi = math.radians(lo), math.radians(hi)
            poses.setdefault(int(m.group(1)), {})[m.group(2)] = (lo, hi)
        else:
            raise ValueError(
                f"{option}: unknown variable {raw!r}; use weights, weights=LO:HI, e=LO:HI or "
                f"poses[i].x|y|theta=LO:HI (theta in degrees)"
            )
        seen.add(key)
    if not seen:
        raise ValueError(f"{option}: nothing to vary")
    vps = tuple(VaryPose(i, c.get("x"), c.get("y"), c.get("theta"))
                for i, c in sorted(poses.items()))
    return Optimize(weights=weights, e=e, poses=vps)


def _number(value, option: str, *, integer: bool = False):
    if isinstance(value, bool):
        raise ValueError(f"{option}: expected a number, got {value!r}")
    if isinstance(value, str):
        try:
            value = int(value, 10) if integer else float(value)
        except ValueError:
            what = "an integer" if integer else "a number"
            raise ValueError(f"{option}: expected {what}, got {value!r}") from None
    if integer:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int | np.integer):
            raise ValueError(f"{option}: expected an integer, got {value!r}")
        return int(value)
    if not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{option}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{option}: must be finite, got {value!r}")
    return value


def problem_from(scenario: Scenario, *, vary=None, objective=None, clearance=None,
                 budget=None, seed=None, mover=None) -> Problem:
    """Merge a scenario's ``[optimize]`` table with command-line values into a problem.

    Every keyword is optional and may be a string as given on a command line.
    ``vary`` (one string or a list of ``--vary`` strings, see :func:`parse_vary`)
    **replaces** the table's ``[optimize.vary]`` as a whole; the other values
    replace single keys. A scenario without ``[optimize]`` needs ``vary``.

    Raises
    ------
    ValueError
        One line naming the option (``--vary``, ``--objective``, ``--clearance``,
        ``--budget``, ``--seed``, ``--mover``) and the value.
    """
    base = scenario.optimize
    if base is None:
        if not vary:
            raise ValueError("--vary: nothing to vary: the scenario has no [optimize] table; "
                             "give --vary (e.g. --vary weights)")
        base = Optimize()
    settings = base
    if vary:
        v = parse_vary(vary)
        settings = replace(settings, weights=v.weights, e=v.e, poses=v.poses)
    if objective is not None:
        if objective not in OBJECTIVES:
            raise ValueError(f"--objective: unknown objective {objective!r}; must be one of "
                             f"{', '.join(OBJECTIVES)}")
        settings = replace(settings, objective=objective)
    if clearance is not None:
        c = _number(clearance, "--clearance")
        if c < 0:
            raise ValueError(f"--clearance: must be >= 0, got {clearance!r}")
        settings = replace(settings, clearance=c + 0.0)
    if budget is not None:
        b = _number(budget, "--budget", integer=True)
        if not 1 <= b <= MAX_BUDGET:
            raise ValueError(f"--budget: must be in [1, {MAX_BUDGET}], got {budget!r}")
        settings = replace(settings, budget=b)
    if seed is not None:
        s = _number(seed, "--seed", integer=True)
        if not 0 <= s < 2**63:
            raise ValueError(f"--seed: must be in [0, 2**63), got {seed!r}")
        settings = replace(settings, seed=s)
    names = [m.name for m in scenario.movers]
    if mover is not None:
        if mover not in names:
            raise ValueError(f"--mover: no mover named {mover!r} (movers: {', '.join(names)})")
        settings = replace(settings, mover=mover)
    name = settings.mover
    if name is None:
        if len(names) > 1:
            raise ValueError(f"--mover: required: the scenario has several movers "
                             f"({', '.join(names)})")
        name = names[0]
    elif name not in names:
        raise ValueError(f"--mover: no mover named {name!r} (movers: {', '.join(names)})")
    m = scenario.mover(name)
    n = len(m.poses)

    variables: list[Variable] = []
    if settings.weights is not None:
        lo, hi = settings.weights
        if not (0 < lo < hi and math.isfinite(hi)):
            raise ValueError(f"--vary: weights range must satisfy 0 < lo < hi, "
                             f"got {lo!r}:{hi!r}")
        variables += [Variable(f"weights[{i}]", "weight", i, float(lo), float(hi))
                      for i in range(1, n)]
    if settings.e is not None:
        lo, hi = settings.e
        if not (0 < lo < hi <= 1):
            raise ValueError(f"--vary: e range must lie in (0, 1], got {lo!r}:{hi!r}")
        variables.append(Variable("e", "e", -1, float(lo), float(hi)))
    seen = set()
    for vp in settings.poses:
        if not 0 <= vp.index < n:
            raise ValueError(f"--vary: poses[{vp.index}]: no such control pose; mover "
                             f"{name!r} has poses 0..{n - 1}")
        if vp.index in seen:
            raise ValueError(f"--vary: poses[{vp.index}] is given twice")
        seen.add(vp.index)
        for comp in ("x", "y", "theta"):
            r = getattr(vp, comp)
            if r is None:
                continue
            lo, hi = r
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"--vary: poses[{vp.index}].{comp}: need finite lo < hi, "
                                 f"got {lo!r}:{hi!r}")
            variables.append(Variable(f"poses[{vp.index}].{comp}", comp, vp.index,
                                      float(lo), float(hi)))
    if not variables:
        what = ("the mover has a single weight to vary and it is held at 1"
                if settings.weights is not None else "give weights, e or poses[i]")
        raise ValueError(f"--vary: nothing to vary: {what}")
    return Problem(scenario=replace(scenario, optimize=settings), mover=name,
                   variables=tuple(variables), objective=settings.objective,
                   clearance=float(settings.clearance), budget=int(settings.budget),
                   seed=int(settings.seed))


# --------------------------------------------------------------------------- evaluation


@dataclass(frozen=True)
class Outcome:
    """What one evaluation found (picklable; computed in a worker)."""

    objective: float | None
    feasible: bool
    clearance: float | None  # min clearance of the mover to the obstacles
    collided: bool | None
    violation: float  # 0 when feasible; how far from feasible otherwise
    error: str | None  # why the motion could not be evaluated, if so
    denominator: bool = False  # the error is a vanishing rational denominator


@dataclass(frozen=True)
class Evaluation:
    """One recorded evaluation: its index (0 is the baseline), values and result."""

    index: int
    x: tuple[float, ...]  # natural units, theta in radians
    objective: float | None
    feasible: bool
    clearance: float | None
    collided: bool | None
    error: str | None
    penalised: float  # what the search saw


def _finite(v) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _measure(mr, objective: str) -> float | None:
    if objective == "swept_area":
        return _finite(mr.swept.area) if mr.swept is not None else None
    return _finite(getattr(mr, objective))


def _outcome_of_run(result, mover: str, objective: str, margin: float) -> Outcome:
    mr = next(m for m in result.movers if m.name == mover)
    coll = mr.collision
    clr = _finite(coll.clearance.min) if coll.clearance is not None else None
    value = _measure(mr, objective)
    collided = bool(coll.collided)
    # Clearance is signed (negative: the deepest overlap), so margin - clearance
    # grows with the penetration; the contact fraction adds how long it lasts.
    violation = 0.0
    if clr is not None and clr < margin:
        violation += margin - clr
    if collided:
        depth = _finite(coll.max_depth) or 0.0
        frac = _finite(coll.contact_fraction) or 0.0
        violation += abs(depth) + frac * mr.body.size
    feasible = violation == 0.0 and not collided and value is not None
    if not feasible and violation == 0.0:
        violation = 1e-12  # a touch with no depth, or a measure that is not finite
    return Outcome(objective=value, feasible=feasible, clearance=clr, collided=collided,
                   violation=float(violation), error=None)


def evaluate(problem: Problem, x=None) -> Outcome:
    """Evaluate one candidate (``x`` in natural units; None: the scenario as given).

    The motion's rational denominators are checked on ``max(samples, 1001)``
    evenly spaced s, as the scenario loader does, then the scenario is played
    back with :func:`shapemotion.pipeline.run_scenario`. A vanishing denominator
    or any other failure to evaluate gives an infeasible outcome with the error.
    """
    from shapemotion.pipeline import prepare_mover, run_scenario

    sc = problem.scenario if x is None else problem.apply(x)
    try:
        m = sc.mover(problem.mover)
        prep = prepare_mover(m)
        s = np.linspace(0.0, 1.0, max(m.samples, DENOMINATOR_SAMPLES))
        with np.errstate(all="ignore"):
            q = prep.motion.poses_at(s)
        if not np.all(np.isfinite(q)):
            return Outcome(None, False, None, None, 0.0,
                           "the motion is not finite everywhere", denominator=True)
        result = run_scenario(sc, measures=problem.objective in SWEPT_OBJECTIVES)
    except DenominatorError as exc:
        return Outcome(None, False, None, None, 0.0, exc.message,
                       denominator=True)
    except Exception as exc:  # an optimiser must not lose its history to one bad candidate
        if x is None:
            raise
        return Outcome(None, False, None, None, 0.0, f"{type(exc).__name__}: {exc}")
    return _outcome_of_run(result, problem.mover, problem.objective, problem.clearance)


@dataclass(frozen=True)
class _Evaluator:
    """Picklable: evaluates natural-unit candidates in a worker process."""

    problem: Problem

    def __call__(self, x) -> Outcome:
        return evaluate(self.problem, x)


class _BudgetSpent(Exception):
    """Internal: the evaluation budget is used up; stop the search."""


class _Recorder:
    """Evaluates candidates through a map, records every evaluation, returns penalised floats.

    The history lives in the main process and grows in the order the search
    asks, so it does not depend on the number of workers. A candidate seen
    before (at the same place in the search box to 1e-10 of each range: the
    search's scalings do not round-trip exactly) is answered from the record and
    not counted.
    """

    def __init__(self, problem: Problem, mapper, bar=None):
        self.problem = problem
        self.mapper = mapper
        self.evaluator = _Evaluator(problem)
        self.history: list[Evaluation] = []
        self.seen: dict[tuple[float, ...], float] = {}
        self.penalty = 1e9
        self.bar = bar
        self.best: Evaluation | None = None

    def _key(self, x) -> tuple[float, ...]:
        """Where x sits in the search box, to 1e-10 of each range (the cache key)."""
        out = []
        for v, xi in zip(self.problem.variables, x, strict=True):
            lo, hi = v.search_bounds
            out.append(round((v.to_search(xi) - lo) / (hi - lo), 10) + 0.0)
        return tuple(out)

    def _penalised(self, o: Outcome) -> float:
        if o.feasible:
            return float(o.objective)
        if o.error is not None:
            return 2.0 * self.penalty
        return self.penalty + float(o.violation)

    def record(self, x, o: Outcome) -> Evaluation:
        ev = Evaluation(index=len(self.history), x=tuple(float(v) for v in x),
                        objective=o.objective, feasible=o.feasible, clearance=o.clearance,
                        collided=o.collided, error=o.error, penalised=self._penalised(o))
        self.history.append(ev)
        self.seen.setdefault(self._key(ev.x), ev.penalised)
        if ev.feasible and (self.best is None or ev.objective < self.best.objective):
            self.best = ev
        if self.bar is not None:
            self.bar.update(1)
            if self.best is not None:
                self.bar.set_postfix_str(f"best {self.best.objective:.6g}", refresh=False)
        return ev

    def baseline(self) -> Evaluation:
        o = evaluate(self.problem, None)
        if o.objective is not None:
            self.penalty = max(1e9, 1e6 * abs(o.objective))
        return self.record(self.problem.baseline_x(), o)

    @property
    def left(self) -> int:
        return self.problem.budget - len(self.history)

    def evaluate_search(self, us) -> list[float]:
        """Penalised values of search-space points, evaluating the new ones."""
        xs = [tuple(float(v) for v in self.problem.from_search(u)) for u in us]
        keys = [self._key(x) for x in xs]
        new: dict[tuple, tuple] = {}
        for k, x in zip(keys, xs, strict=True):
            if k not in self.seen and k not in new:
                new[k] = x
        todo = list(new.values())
        stop = len(todo) > self.left
        todo = todo[:max(self.left, 0)]
        if todo and self.mapper is _serial_map:
            for x in todo:  # one by one, so Ctrl-C keeps every finished evaluation
                self.record(x, self.evaluator(x))
        elif todo:
            outcomes = list(self.mapper(self.evaluator, todo))
            for x, o in zip(todo, outcomes, strict=True):
                self.record(x, o)
        if stop:
            raise _BudgetSpent
        return [self.seen[k] for k in keys]

    def de_map(self, func, iterable) -> list[float]:
        return self.evaluate_search(list(iterable))

    def scalar(self, u) -> float:
        return self.evaluate_search([np.asarray(u)])[0]


def _serial_map(func, iterable) -> list:
    return [func(x) for x in iterable]


@contextlib.contextmanager
def _mapper(workers: int, dask):
    if (workers is None or workers == 1) and dask is None:
        yield _serial_map
        return
    from shapemotion.study import executor_map

    if dask is not None and workers == 1:
        workers = None  # the cluster has its own workers
    with executor_map(workers=workers, dask=dask) as m:
        yield m


def _latin_hypercube(rng: np.random.Generator, m: int, bounds) -> np.ndarray:
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    n = len(bounds)
    strata = np.column_stack([rng.permutation(m) for _ in range(n)])
    u = (strata + rng.random((m, n))) / m
    return lo + u * (hi - lo)


def _split_budget(budget_left: int, n: int) -> tuple[int, int]:
    """(DE population size, DE generations after the first) for what is left.

    A third of the budget (at most 100 per variable, plus 50) is kept for the
    local polish, which also receives whatever DE leaves unused.
    """
    polish = min(budget_left // 3, 100 * n + 50) if budget_left >= 4 * (n + 2) else 0
    de = budget_left - polish
    if de < MIN_POPULATION:
        return 0, 0
    pop = max(MIN_POPULATION, min(10 * n, 50, de // 3))
    return pop, de // pop - 1


def _search(rec: _Recorder, problem: Problem) -> None:
    """Differential evolution, then Nelder–Mead from the best point; raises _BudgetSpent."""
    from scipy.optimize import differential_evolution, minimize

    bounds = problem.search_bounds()
    n = len(bounds)
    rng = np.random.default_rng(problem.seed)
    pop, generations = _split_budget(rec.left, n)
    if pop:
        init = _latin_hypercube(rng, pop, bounds)
        init[0] = problem.to_search(rec.history[0].x)  # the baseline (clipped): already known
        differential_evolution(
            lambda u: rec.scalar(u), bounds, maxiter=generations, init=init, tol=0.0,
            atol=0.0, polish=False, updating="deferred", workers=rec.de_map, rng=rng,
        )
    if rec.left <= 0:
        return
    start = min(rec.history, key=lambda ev: (ev.penalised, ev.index))
    u0 = problem.to_search(start.x)
    width = np.array([b[1] - b[0] for b in bounds])
    simplex = [u0]
    for i in range(n):
        u = u0.copy()
        step = 0.05 * width[i]
        u[i] = u0[i] + step if u0[i] + step <= bounds[i][1] else u0[i] - step
        simplex.append(u)
    scale = max(1.0, abs(start.objective)) if start.objective is not None else 1.0
    minimize(rec.scalar, u0, method="Nelder-Mead", bounds=bounds,
             options={"maxfev": 4 * rec.left + n + 1, "initial_simplex": np.array(simplex),
                      "xatol": 1e-6 * float(width.max()), "fatol": 1e-9 * scale})


# --------------------------------------------------------------------------- the run


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """What :func:`optimize` found and wrote.

    ``best`` is None when no feasible candidate was found. ``baseline_run`` and
    ``best_run`` are full :class:`shapemotion.pipeline.RunResult` (with swept
    regions) of the scenario as given and of ``best_scenario``.
    """

    problem: Problem
    baseline: Evaluation
    best: Evaluation | None
    history: tuple[Evaluation, ...]
    interrupted: bool
    report: dict
    baseline_run: object
    best_run: object | None
    best_scenario: Scenario | None
    outputs: tuple[Path, ...] = field(default=())

    @property
    def evaluations(self) -> int:
        return len(self.history)


def _short(v: float) -> float:
    """A bound as written (theta's radians -> degrees is not exact: 29.999999999999996)."""
    return float(f"{v:.12g}")


def _values(problem: Problem, x) -> dict:
    return {v.name: json_float(v.display(xi)) for v, xi in zip(problem.variables, x, strict=True)}


def _eval_dict(problem: Problem, ev: Evaluation) -> dict:
    return {
        "evaluation": ev.index,
        "x": [json_float(v.display(xi)) for v, xi in zip(problem.variables, ev.x, strict=True)],
        "objective": json_float(ev.objective),
        "feasible": bool(ev.feasible),
        "clearance": json_float(ev.clearance),
        "collided": ev.collided,
        "error": ev.error,
    }


def _metrics(run, mover: str) -> dict:
    from shapemotion import report

    mr = next(m for m in run.movers if m.name == mover)
    d = report.mover_to_dict(mr)
    return {
        "swept_area": d["swept_area"],
        "swept_area_error_bound": d["swept_area_error_bound"],
        "swept_overlap_area": d["swept_overlap_area"],
        "path_length": d["path_length"],
        "object_norm_length": d["object_norm_length"],
        "clearance": d["clearance"],
        "collided": d["collision"]["collided"],
        "e": d["motion"]["e"],
        "weights": d["motion"]["weights"],
    }


def _error_bound(problem: Problem, runs, values) -> tuple[float, str]:
    """How far apart baseline and best may be by numerical error alone."""
    if problem.objective in SWEPT_OBJECTIVES:
        total = 0.0
        for run in runs:
            mr = next(m for m in run.movers if m.name == problem.mover)
            total += float(mr.swept.error_bound)
        return total, "the sum of the two swept regions' area error bounds"
    scale = max(abs(v) for v in values)
    return LENGTH_RTOL * scale, f"relative {LENGTH_RTOL:g} of the larger length"


def _improvement(problem: Problem, baseline: Evaluation, best: Evaluation | None,
                 base_run, best_run) -> dict:
    out = {"absolute": None, "relative": None, "difference": None, "error_bound": None,
           "within_error_bound": None, "note": None}
    if best is None:
        out["note"] = "no feasible candidate was found"
        return out
    if baseline.objective is None:
        out["note"] = "the baseline could not be evaluated"
        return out
    diff = baseline.objective - best.objective
    bound, how = _error_bound(problem, (base_run, best_run), (baseline.objective,
                                                              best.objective))
    within = abs(diff) <= bound
    imp = 0.0 if within else diff
    out.update(absolute=json_float(imp), difference=json_float(diff), error_bound=json_float(bound),
               within_error_bound=bool(within),
               relative=json_float(imp / baseline.objective) if baseline.objective else None)
    out["note"] = (f"improvement = baseline - best; reported as 0 when |difference| <= "
                   f"error_bound ({how})")
    if not baseline.feasible:
        out["note"] += "; the baseline is infeasible, so any feasible best is an improvement"
    return out


def _best_scenario(problem: Problem, best: Evaluation) -> Scenario:
    sc = problem.scenario if best.index == 0 else problem.apply(best.x)
    note = (f"Optimised ({problem.objective}, {len(problem.variables)} variable(s)) by "
            f"shapemotion optimize.")
    desc = f"{sc.description} {note}".strip() if sc.description else note
    return replace(sc, description=" ".join(desc.split()), source=None)


def _markdown(rep: dict) -> str:
    b, best = rep["baseline"], rep["best"]
    lines = [f"# Optimisation of `{rep['scenario']}`, mover `{rep['mover']}`", ""]
    lines += [f"Objective **{rep['objective']}**, clearance margin {fmt_number(rep['clearance'])}, "
              f"{rep['evaluations']} of {rep['budget']} evaluations, seed {rep['seed']}"
              + (" (**interrupted**)" if rep["interrupted"] else "") + ".", ""]
    if best is None:
        lines += ["**No feasible candidate was found**: every evaluation collided, missed "
                  "the clearance margin or had a vanishing denominator.", ""]
    lines += ["| | baseline | best |", "|---|---|---|"]

    def row(label, key, sub=None):
        def get(d):
            if d is None:
                return None
            v = d["metrics"].get(key) if key in d["metrics"] else d.get(key)
            return v.get(sub) if isinstance(v, dict) and sub else v
        lines.append(f"| {label} | {fmt_number(get(b))} | {fmt_number(get(best))} |")

    row(rep["objective"] + " (objective)", "objective")
    row("feasible", "feasible")
    for name in rep["variables"]:
        nm = name["name"]
        unit = " (°)" if name["unit"] == "deg" else ""
        lines.append(f"| {nm}{unit} | {fmt_number(b['values'][nm])} | "
                     f"{fmt_number(best['values'][nm] if best else None)} |")
    row("swept area", "swept_area")
    row("swept area error bound", "swept_area_error_bound")
    row("swept overlap area", "swept_overlap_area")
    row("path length", "path_length")
    row("object-norm length", "object_norm_length")
    row("min clearance", "clearance", "min")
    row("collided", "collided")
    imp = rep["improvement"]
    lines += ["", f"Improvement: {fmt_number(imp['absolute'])} "
                  f"(relative {fmt_number(imp['relative'])}); "
                  f"raw difference {fmt_number(imp['difference'])}, "
                  f"error bound {fmt_number(imp['error_bound'])}.", ""]
    if imp["note"]:
        lines += [f"_{imp['note']}_", ""]
    infeasible = sum(1 for h in rep["history"] if not h["feasible"])
    lines += [f"History: {len(rep['history'])} evaluations, {infeasible} infeasible; see "
              "`optimize.json` and `optimize.png`.", ""]
    return "\n".join(lines)


def _progress_bar(progress, budget: int):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=budget, unit="eval", desc="optimize", file=sys.stderr, leave=False)


def optimize(scenario: Scenario, *, out, problem: Problem | None = None, workers: int = 1,
             dask=None, progress: bool | None = None, gif: bool = False) -> OptimizeResult:
    """Search for the best feasible motion and write the outputs.

    Parameters
    ----------
    scenario : Scenario
        The scenario as given (its motion is evaluation 0).
    out : str or Path
        Directory for ``best.toml`` (only when a feasible candidate exists),
        ``optimize.json``, ``optimize.md``, ``optimize.png`` and, with ``gif``,
        ``best.gif``.
    problem : Problem, optional
        From :func:`problem_from`; default ``problem_from(scenario)``.
    workers : int
        Local processes evaluating candidates (1: in this process).
    dask : optional
        A Dask scheduler address (or what :func:`shapemotion.study.executor_map`
        accepts) to evaluate on a cluster instead.
    progress : bool, optional
        Show a tqdm bar on stderr; default: only when stderr is a terminal.
    gif : bool
        Also render the best motion's animation (needs :mod:`shapemotion.render`).

    Returns
    -------
    OptimizeResult
        ``interrupted`` is True after Ctrl-C; the outputs are written anyway.
    """
    from shapemotion import report
    from shapemotion._io import check_out_dir, write_outputs
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import scenario_to_toml

    if problem is None:
        problem = problem_from(scenario)
    if problem.scenario.movers != scenario.movers:
        raise ValueError("problem: was built from a different scenario")
    out = check_out_dir(out)
    if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
        raise ValueError(f"--workers: must be >= 1, got {workers!r}")

    bar = _progress_bar(progress, problem.budget)
    interrupted = False
    rec = None
    try:
        with _mapper(workers, dask) as mapper:
            rec = _Recorder(problem, mapper, bar)
            rec.baseline()
            if rec.left > 0:
                with contextlib.suppress(_BudgetSpent):
                    _search(rec, problem)
    except KeyboardInterrupt:
        if rec is None or not rec.history:
            raise
        interrupted = True
    finally:
        if bar is not None:
            bar.close()

    history = tuple(rec.history)
    baseline = history[0]
    best = rec.best
    base_run = run_scenario(scenario, measures=True)
    best_sc = best_run = None
    if best is not None:
        best_sc = _best_scenario(problem, best)
        best_run = base_run if best.index == 0 else run_scenario(best_sc, measures=True)

    def entry(ev, run):
        d = _eval_dict(problem, ev)
        d["values"] = _values(problem, ev.x)
        d["metrics"] = _metrics(run, problem.mover)
        return d

    files = ["optimize.json", "optimize.md", "optimize.png"]
    if best is not None:
        files.insert(0, "best.toml")
    gif_bytes = None
    if gif and best_run is not None:
        gif_bytes = _render_gif(best_run)
        if gif_bytes is not None:
            files.append("best.gif")
    rep = {
        "scenario": scenario.name,
        "source": scenario.source,
        "version": __version__,
        "mover": problem.mover,
        "objective": problem.objective,
        "clearance": json_float(problem.clearance),
        "budget": problem.budget,
        "seed": problem.seed,
        "interrupted": interrupted,
        "evaluations": len(history),
        "variables": [
            {"name": v.name, "lo": _short(v.display(v.lo)), "hi": _short(v.display(v.hi)),
             "scale": "log" if v.log else "linear", "unit": "deg" if v.kind == "theta" else None}
            for v in problem.variables
        ],
        "baseline": entry(baseline, base_run),
        "best": entry(best, best_run) if best is not None else None,
        "improvement": _improvement(problem, baseline, best, base_run, best_run),
        "clearance_at_best": json_float(best.clearance) if best is not None else None,
        "history": [_eval_dict(problem, ev) for ev in history],
        "outputs": files,
    }
    from shapemotion.render import EvaluationSeries, optimize_png

    png = optimize_png(baseline=base_run, best=best_run, mover=problem.mover,
                       history=EvaluationSeries([h.index for h in history],
                                                [h.objective for h in history],
                                                [h.feasible for h in history]),
                       objective=problem.objective, clearance=problem.clearance)
    outputs = {out / "optimize.json": report.to_json(rep), out / "optimize.md": _markdown(rep),
               out / "optimize.png": png}
    if best_sc is not None:
        outputs = {out / "best.toml": scenario_to_toml(best_sc), **outputs}
    if gif_bytes is not None:
        outputs[out / "best.gif"] = gif_bytes
    written = write_outputs(outputs)
    return OptimizeResult(problem=problem, baseline=baseline, best=best, history=history,
                          interrupted=interrupted, report=rep, baseline_run=base_run,
                          best_run=best_run, best_scenario=best_sc, outputs=tuple(written))


def summary_line(result: OptimizeResult) -> str:
    """One line for the terminal: objective at baseline and best, evaluations, files."""
    rep = result.report
    obj = rep["objective"]
    base = rep["baseline"]["objective"]
    base_txt = "not evaluable" if base is None else f"{base:.6g}"
    if not result.baseline.feasible:
        base_txt += " (infeasible)"
    head = f"{rep['scenario']}: {obj} baseline {base_txt}"
    if result.best is None:
        body = "no feasible candidate found"
    elif result.best.index == 0:
        body = "the motion as given is the best found"
    else:
        imp = rep["improvement"]
        rel = imp["relative"]
        gain = "no improvement beyond the error bound" if imp["within_error_bound"] else (
            f"improvement {imp['absolute']:.6g}" + (f" ({100 * rel:.3g}%)" if rel else ""))
        clr = rep["clearance_at_best"]
        body = (f"best {result.best.objective:.6g} at evaluation {result.best.index}, {gain}, "
                f"min clearance {'—' if clr is None else f'{clr:.4g}'}")
    note = " [interrupted]" if result.interrupted else ""
    files = ", ".join(p.name for p in result.outputs)
    out = result.outputs[0].parent if result.outputs else ""
    return (f"{head}; {body}; {rep['evaluations']}/{rep['budget']} evaluations{note}; "
            f"wrote {files} in {out}")


def _render_gif(run) -> bytes | None:
    """The best motion's animation, if :mod:`shapemotion.render` is available."""
    import importlib.util

    if importlib.util.find_spec("shapemotion.render") is None:
        return None
    from shapemotion import render

    data = render.render_gif(run)
    if isinstance(data, str | Path):
        return Path(data).read_bytes()
    return bytes(data)

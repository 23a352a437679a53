"""Evaluating candidates and searching: differential evolution, then Nelder–Mead.

A candidate is **feasible** when its rational denominators never vanish, the
mover does not collide and its clearance to every obstacle is at least the
margin. The search sees a penalised objective (an infeasible candidate scores a
large constant plus its violation, so the population moves toward feasibility).
Every evaluation is recorded in the main process, in order (:class:`Recorder`),
so the same seed gives the same history and best whatever the executor.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass

import numpy as np

from shapemotion import executors
from shapemotion.errors import DenominatorError
from shapemotion.model import DEFAULTS
from shapemotion.optimize.problem import Problem

__all__ = [
    "SWEPT_OBJECTIVES",
    "BudgetSpent",
    "Evaluation",
    "Outcome",
    "Recorder",
    "evaluate",
    "mapper",
    "search",
]

#: Objectives that need the swept region (the slowest measure).
SWEPT_OBJECTIVES = ("swept_area", "swept_overlap_area")
#: The denominators are checked on at least this many evenly spaced s, as the
#: scenario loader does, so that ``best.toml`` always loads.
DENOMINATOR_SAMPLES = DEFAULTS["denominator_samples"]
#: Smallest DE population (scipy needs at least 5 members).
MIN_POPULATION = 5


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
    return Outcome(
        objective=value,
        feasible=feasible,
        clearance=clr,
        collided=collided,
        violation=float(violation),
        error=None,
    )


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
            return Outcome(
                None,
                False,
                None,
                None,
                0.0,
                "the motion is not finite everywhere",
                denominator=True,
            )
        result = run_scenario(sc, measures=problem.objective in SWEPT_OBJECTIVES)
    except DenominatorError as exc:
        return Outcome(None, False, None, None, 0.0, exc.message, denominator=True)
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


class BudgetSpent(Exception):
    """Internal: the evaluation budget is used up; stop the search."""


class Recorder:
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
        ev = Evaluation(
            index=len(self.history),
            x=tuple(float(v) for v in x),
            objective=o.objective,
            feasible=o.feasible,
            clearance=o.clearance,
            collided=o.collided,
            error=o.error,
            penalised=self._penalised(o),
        )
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
        todo = todo[: max(self.left, 0)]
        if todo and executors.is_serial(self.mapper):
            for x in todo:  # one by one, so Ctrl-C keeps every finished evaluation
                self.record(x, self.evaluator(x))
        elif todo:
            outcomes = list(self.mapper(self.evaluator, todo))
            for x, o in zip(todo, outcomes, strict=True):
                self.record(x, o)
        if stop:
            raise BudgetSpent
        return [self.seen[k] for k in keys]

    def de_map(self, func, iterable) -> list[float]:
        return self.evaluate_search(list(iterable))

    def scalar(self, u) -> float:
        return self.evaluate_search([np.asarray(u)])[0]


@contextlib.contextmanager
def mapper(workers: int | None, dask):
    """The map the search evaluates through: this process, local processes or Dask."""
    if dask is not None and workers == 1:
        workers = None  # the cluster has its own workers
    elif dask is None and workers is None:
        workers = 1
    with executors.executor_map(workers=workers, dask=dask) as m:
        yield m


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


def search(rec: Recorder, problem: Problem) -> str:
    """Differential evolution, then Nelder–Mead from the best point; raises BudgetSpent.

    Returns
    -------
    str
        Why the search stopped with budget left: the criterion Nelder–Mead met.
    """
    from scipy.optimize import differential_evolution, minimize
    from scipy.stats import qmc

    bounds = problem.search_bounds()
    n = len(bounds)
    rng = np.random.default_rng(problem.seed)
    pop, generations = _split_budget(rec.left, n)
    if pop:
        # One stratum per member in every variable; drawn from the search's own rng,
        # so the seed fixes the start population too.
        unit = qmc.LatinHypercube(d=n, rng=rng).random(pop)
        init = qmc.scale(unit, [b[0] for b in bounds], [b[1] for b in bounds])
        init[0] = problem.to_search(rec.history[0].x)  # the baseline (clipped): already known
        differential_evolution(
            lambda u: rec.scalar(u),
            bounds,
            maxiter=generations,
            init=init,
            tol=0.0,
            atol=0.0,
            polish=False,
            updating="deferred",
            workers=rec.de_map,
            rng=rng,
        )
    if rec.left <= 0:
        raise BudgetSpent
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
    xatol, fatol = 1e-6 * float(width.max()), 1e-9 * scale
    res = minimize(
        rec.scalar,
        u0,
        method="Nelder-Mead",
        bounds=bounds,
        options={
            "maxfev": 4 * rec.left + n + 1,
            "initial_simplex": np.array(simplex),
            "xatol": xatol,
            "fatol": fatol,
        },
    )
    if rec.left <= 0:
        raise BudgetSpent
    if res.status == 0:
        return (
            f"Nelder–Mead converged: its simplex spans at most {xatol:.3g} in the search "
            f"space (1e-6 of the widest range) and its values at most {fatol:.3g}"
        )
    # maxfev counts repeated candidates, which the recorder answers without evaluating
    return (
        "Nelder–Mead stopped at its evaluation limit on candidates already evaluated "
        "(the search kept returning to points it had seen)"
    )

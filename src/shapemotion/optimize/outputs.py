"""``shapemotion optimize``: run the search and write best.toml, optimize.json, .md, .png.

The scenario as given is evaluation 0, and ``budget`` caps all evaluations.
Ctrl-C or SIGTERM stops the search, keeps the best found so far and still
writes the outputs (as one set). The numbers of the baseline and the best come
from the pipeline's result records, never from a report dict.
"""

from __future__ import annotations

import contextlib
import signal
from dataclasses import dataclass, field, replace
from pathlib import Path

from shapemotion import executors
from shapemotion._digits import known
from shapemotion._version import __version__
from shapemotion.errors import InputError
from shapemotion.model import Scenario
from shapemotion.optimize.problem import Problem, problem_from
from shapemotion.optimize.search import (
    SWEPT_OBJECTIVES,
    BudgetSpent,
    Evaluation,
    Recorder,
    mapper,
    search,
)
from shapemotion.pipeline import RunResult
from shapemotion.report import fmt_number, json_float

__all__ = ["OptimizeResult", "optimize", "summary_line"]

#: Length objectives converge to this relative change (``distance.converged_length``
#: uses 1e-10); a smaller difference between baseline and best is not an improvement.
LENGTH_RTOL = 1e-9
#: A value within this fraction of its range's width from a bound sits on the bound.
BOUND_RTOL = 1e-9
_SIDE = {"lo": "lower", "hi": "upper"}


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """What :func:`optimize` found and wrote.

    ``best`` is None when no feasible candidate was found. ``on_bounds`` lists
    the varied parameters whose best value sits on a bound of its range. ``baseline_run`` and
    ``best_run`` are full :class:`shapemotion.pipeline.RunResult` (with swept
    regions) of the scenario as given and of ``best_scenario``.
    """

    problem: Problem
    baseline: Evaluation
    best: Evaluation | None
    history: tuple[Evaluation, ...]
    interrupted: bool
    report: dict
    baseline_run: RunResult
    best_run: RunResult | None
    best_scenario: Scenario | None
    outputs: tuple[Path, ...] = field(default=())
    #: The stop signal (``signal.SIGINT`` for Ctrl-C, ``signal.SIGTERM``) that ended the
    #: search early, or that arrived while the outputs were written; None otherwise.
    signal: int | None = None

    @property
    def evaluations(self) -> int:
        return len(self.history)


def _short(v: float) -> float:
    """A bound as written (theta's radians -> degrees is not exact: 29.999999999999996)."""
    return known(v)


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


def _metrics(run: RunResult, mover: str) -> dict:
    """The measures of one mover of a run, from its result record."""
    mr = next(m for m in run.movers if m.name == mover)
    clr = mr.collision.clearance
    swept = mr.swept
    return {
        "swept_area": json_float(swept.area) if swept is not None else None,
        "swept_area_error_bound": json_float(swept.error_bound) if swept is not None else None,
        "swept_overlap_area": json_float(mr.swept_overlap_area),
        "path_length": json_float(mr.path_length),
        "object_norm_length": json_float(mr.object_norm_length),
        "clearance": {"min": json_float(clr.min), "s": json_float(clr.s), "with": clr.with_},
        "collided": bool(mr.collision.collided),
        "e": json_float(mr.motion.e),
        "weights": [json_float(w) for w in mr.motion.weights],
    }


def on_bounds(problem: Problem, best: Evaluation | None) -> list[dict]:
    """The variables whose value at ``best`` sits on a bound of their range.

    Measured in the search space (log10 for weights), to :data:`BOUND_RTOL` of
    the range's width; the search clips to the bounds, so a point there is
    exactly on them.
    """
    if best is None:
        return []
    out = []
    for v, x in zip(problem.variables, best.x, strict=True):
        lo, hi = v.search_bounds
        u = v.to_search(min(max(float(x), v.lo), v.hi))
        tol = BOUND_RTOL * (hi - lo)
        side = "lo" if abs(u - lo) <= tol else "hi" if abs(hi - u) <= tol else None
        if side is not None and v.lo <= float(x) <= v.hi:
            out.append({"name": v.name, "bound": side, "value": json_float(v.display(x))})
    return out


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


def _improvement(
    problem: Problem, baseline: Evaluation, best: Evaluation | None, base_run, best_run
) -> dict:
    out = {
        "absolute": None,
        "relative": None,
        "difference": None,
        "error_bound": None,
        "within_error_bound": None,
        "note": None,
    }
    if best is None:
        out["note"] = "no feasible candidate was found"
        return out
    if baseline.objective is None:
        out["note"] = "the baseline could not be evaluated"
        return out
    diff = baseline.objective - best.objective
    bound, how = _error_bound(problem, (base_run, best_run), (baseline.objective, best.objective))
    within = abs(diff) <= bound
    imp = 0.0 if within else diff
    out.update(
        absolute=json_float(imp),
        difference=json_float(diff),
        error_bound=json_float(bound),
        within_error_bound=bool(within),
        relative=json_float(imp / baseline.objective) if baseline.objective else None,
    )
    out["note"] = (
        f"improvement = baseline - best; reported as 0 when |difference| <= error_bound ({how})"
    )
    if not baseline.feasible:
        out["note"] += (
            "; the baseline is infeasible, so a feasible best is what counts, whatever the "
            "sign of the difference"
        )
    return out


def _best_scenario(problem: Problem, best: Evaluation) -> Scenario:
    sc = problem.scenario if best.index == 0 else problem.apply(best.x)
    # The input's description speaks of the input's motion ("... it hits the upper
    # post"): say whose motion this is instead of repeating it as if it were true here.
    clr = "—" if best.clearance is None else f"{best.clearance:.4g}"
    desc = (
        f"The best motion that shapemotion optimize found for {problem.scenario.name!r} "
        f"({problem.objective} {best.objective:.6g}, clearance {clr}, "
        f"{len(problem.variables)} variable(s) varied)."
    )
    return replace(sc, description=desc, source=None)


def _markdown(rep: dict) -> str:
    b, best = rep["baseline"], rep["best"]
    lines = [f"# Optimisation of `{rep['scenario']}`, mover `{rep['mover']}`", ""]
    lines += [
        f"Objective **{rep['objective']}**, clearance margin {fmt_number(rep['clearance'])}, "
        f"{rep['evaluations']} of {rep['budget']} evaluations, seed {rep['seed']}"
        + (" (**interrupted**)" if rep["interrupted"] else "")
        + ".",
        "",
        f"Stopped: **{rep['stop_reason']['reason']}** ({rep['stop_reason']['detail']}).",
        "",
    ]
    if best is None:
        lines += [
            "**No feasible candidate was found**: every evaluation collided, missed "
            "the clearance margin or had a vanishing denominator.",
            "",
        ]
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
        lines.append(
            f"| {nm}{unit} | {fmt_number(b['values'][nm])} | "
            f"{fmt_number(best['values'][nm] if best else None)} |"
        )
    row("swept area", "swept_area")
    row("swept area error bound", "swept_area_error_bound")
    row("swept overlap area", "swept_overlap_area")
    row("path length", "path_length")
    row("object-norm length", "object_norm_length")
    row("min clearance", "clearance", "min")
    row("collided", "collided")
    imp = rep["improvement"]
    lines += [
        "",
        f"Improvement: {fmt_number(imp['absolute'])} "
        f"(relative {fmt_number(imp['relative'])}); "
        f"raw difference {fmt_number(imp['difference'])}, "
        f"error bound {fmt_number(imp['error_bound'])}.",
        "",
    ]
    if imp["note"]:
        lines += [f"_{imp['note']}_", ""]
    for b_ in rep["best_on_bounds"]:
        lines += [
            f"**On a bound**: the best {b_['name']} = {fmt_number(b_['value'])} sits on "
            f"the {_SIDE[b_['bound']]} bound of its range; "
            "the bound may be what limits the result (widen it to see).",
            "",
        ]
    infeasible = sum(1 for h in rep["history"] if not h["feasible"])
    lines += [
        f"History: {len(rep['history'])} evaluations, {infeasible} infeasible; see "
        "`optimize.json` and `optimize.png`.",
        "",
    ]
    return "\n".join(lines)


def _stop_reason(problem: Problem, stopped, converged: str | None) -> dict:
    """optimize.json's ``stop_reason``: ``reason`` (budget, converged or interrupted) and
    ``detail``, the criterion or signal in words."""
    if stopped is not None:
        name = signal.Signals(stopped).name if stopped in set(signal.Signals) else stopped
        return {"reason": "interrupted", "detail": f"stopped by {name}"}
    if converged is not None:
        return {"reason": "converged", "detail": converged}
    return {"reason": "budget", "detail": f"all {problem.budget} evaluations were used"}


def _run_search(problem: Problem, workers, dask, progress):
    """(recorder, stop signal or None, convergence criterion or None): the search, stopped
    by the budget, by its own criterion or by a signal."""
    bar = rec = None
    converged = None
    try:
        with mapper(workers, dask) as m:
            # After the mapper: a fork pool has forked before tqdm starts its thread.
            bar = executors.progress_bar(
                problem.budget, progress, desc="optimize", unit="eval", leave=False
            )
            rec = Recorder(problem, m, bar)
            rec.baseline()
            if rec.left > 0:
                with contextlib.suppress(BudgetSpent):
                    converged = search(rec, problem)
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM as executors.Terminated
        if rec is None or not rec.history:
            raise
        return rec, executors.signal_of(exc), None
    finally:
        if bar is not None:
            bar.close()
    return rec, None, converged


def _report(scenario, problem, rec, stop: dict, runs, files) -> dict:
    history = tuple(rec.history)
    baseline, best = history[0], rec.best
    base_run, best_run = runs

    def entry(ev, run):
        d = _eval_dict(problem, ev)
        d["values"] = _values(problem, ev.x)
        d["metrics"] = _metrics(run, problem.mover)
        return d

    return {
        "scenario": scenario.name,
        "source": scenario.source,
        "version": __version__,
        "mover": problem.mover,
        "objective": problem.objective,
        "clearance": json_float(problem.clearance),
        "budget": problem.budget,
        "seed": problem.seed,
        "interrupted": stop["reason"] == "interrupted",
        "stop_reason": stop,
        "evaluations": len(history),
        "variables": [
            {
                "name": v.name,
                "lo": _short(v.display(v.lo)),
                "hi": _short(v.display(v.hi)),
                "scale": "log" if v.log else "linear",
                "unit": "deg" if v.kind == "theta" else None,
            }
            for v in problem.variables
        ],
        "baseline": entry(baseline, base_run),
        "best": entry(best, best_run) if best is not None else None,
        "best_on_bounds": on_bounds(problem, best),
        "improvement": _improvement(problem, baseline, best, base_run, best_run),
        "clearance_at_best": json_float(best.clearance) if best is not None else None,
        "history": [_eval_dict(problem, ev) for ev in history],
        "outputs": files,
    }


def optimize(
    scenario: Scenario,
    *,
    out,
    problem: Problem | None = None,
    workers: int = 1,
    dask=None,
    progress: bool | None = None,
    gif: bool = False,
) -> OptimizeResult:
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
        From :func:`~shapemotion.optimize.problem_from`; default ``problem_from(scenario)``.
    workers : int
        Local processes evaluating candidates (1: in this process).
    dask : optional
        A Dask scheduler address (or a ``distributed.Client``) to evaluate on a
        cluster instead.
    progress : bool, optional
        Show a tqdm bar on stderr; default: only when stderr is a terminal.
    gif : bool
        Also render the best motion's animation (needs :mod:`shapemotion.render`).

    Returns
    -------
    OptimizeResult
        ``interrupted`` is True after Ctrl-C or SIGTERM (``signal`` says which);
        the outputs are written anyway.

    Examples
    --------
    >>> p = problem_from(scenario, budget=40)  # doctest: +SKIP
    >>> res = optimize(scenario, out="o", problem=p)  # doctest: +SKIP
    >>> print(summary_line(res))  # doctest: +SKIP
    """
    from shapemotion._io import check_out_dir

    if problem is None:
        problem = problem_from(scenario)
    if problem.scenario.movers != scenario.movers:
        raise InputError("problem: was built from a different scenario")
    out = check_out_dir(out)
    if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
        raise InputError(f"workers: must be >= 1, got {workers!r}")
    with executors.stop_signals() as guard:
        rec, stopped, converged = _run_search(problem, workers, dask, progress)
        with guard.deferred():
            stop = _stop_reason(problem, stopped, converged)
            result = _finish(scenario, problem, rec, stopped, stop, out, gif)
    if result.signal is None and guard.signum is not None:
        result = replace(result, signal=guard.signum)  # arrived while writing: set complete
    return result


def _finish(scenario, problem, rec, stopped, stop, out: Path, gif: bool) -> OptimizeResult:
    """Rerun baseline and best with every measure, and write the output set."""
    from shapemotion._io import write_outputs
    from shapemotion.pipeline import run_scenario
    from shapemotion.report import to_json
    from shapemotion.scenario import scenario_to_toml

    history = tuple(rec.history)
    baseline, best = history[0], rec.best
    base_run = run_scenario(scenario, measures=True)
    best_sc = best_run = None
    if best is not None:
        best_sc = _best_scenario(problem, best)
        best_run = base_run if best.index == 0 else run_scenario(best_sc, measures=True)
    gif_bytes = _render_gif(best_run) if gif and best_run is not None else None
    files = ["optimize.json", "optimize.md", "optimize.png"]
    if best is not None:
        files.insert(0, "best.toml")
    if gif_bytes is not None:
        files.append("best.gif")
    rep = _report(scenario, problem, rec, stop, (base_run, best_run), files)
    outputs = {
        out / "optimize.json": to_json(rep),
        out / "optimize.md": _markdown(rep),
        out / "optimize.png": _optimize_png(problem, base_run, best_run, history),
    }
    # None removes a previous run's file within the same set: with nothing feasible, an old
    # best.toml (or best.gif) would read as this run's answer
    if best_sc is None:
        outputs = {out / "best.toml": None, **outputs, out / "best.gif": None}
    else:
        outputs = {out / "best.toml": scenario_to_toml(best_sc), **outputs}
    if gif_bytes is not None:
        outputs[out / "best.gif"] = gif_bytes
    written = write_outputs(outputs)
    return OptimizeResult(
        problem=problem,
        baseline=baseline,
        best=best,
        history=history,
        interrupted=stopped is not None,
        report=rep,
        baseline_run=base_run,
        best_run=best_run,
        best_scenario=best_sc,
        outputs=tuple(written),
        signal=stopped,
    )


def summary_line(result: OptimizeResult) -> str:
    """One line for the terminal: objective at baseline and best, evaluations, files.

    Names the varied parameters whose best value sits on a bound of its range.
    """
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
        if not result.baseline.feasible:  # not an improvement of a feasible motion
            change = (
                ""
                if base is None or base == 0
                else f", {100 * (result.best.objective - base) / base:+.3g}% against it"
            )
            gain = f"feasible where the baseline is not{change}"
        elif imp["within_error_bound"]:
            gain = "no improvement beyond the error bound"
        else:
            gain = f"improvement {imp['absolute']:.6g}" + (f" ({100 * rel:.3g}%)" if rel else "")
        clr = rep["clearance_at_best"]
        body = (
            f"best {result.best.objective:.6g} at evaluation {result.best.index}, {gain}, "
            f"min clearance {'—' if clr is None else f'{clr:.4g}'}"
        )
    bounds = rep.get("best_on_bounds") or []
    if bounds:
        said = ", ".join(f"{b['name']} = {b['value']:.6g} ({_SIDE[b['bound']]})" for b in bounds)
        body += f"; on a bound (it may limit the result): {said}"
    stop = rep["stop_reason"]
    note = " [interrupted]" if result.interrupted else ""
    if stop["reason"] == "converged":
        note = f" (stopped early: {stop['detail']})"
    files = ", ".join(p.name for p in result.outputs)
    out = result.outputs[0].parent if result.outputs else ""
    return (
        f"{head}; {body}; {rep['evaluations']}/{rep['budget']} evaluations{note}; "
        f"wrote {files} in {out}"
    )


# --------------------------------------------------------------- the figures (render's calls)


def _optimize_png(problem: Problem, base_run, best_run, history) -> bytes:
    from shapemotion.render import EvaluationSeries, optimize_png

    series = EvaluationSeries(
        [h.index for h in history], [h.objective for h in history], [h.feasible for h in history]
    )
    return optimize_png(
        baseline=base_run,
        best=best_run,
        mover=problem.mover,
        history=series,
        objective=problem.objective,
        clearance=problem.clearance,
    )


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

"""One row per scene and setting: the varied mover's numbers, as ``report.json`` has them.

A row's numbers are read from the report dict of the run
(:func:`shapemotion.report.mover_to_dict`), the conversion ``shapemotion run`` writes,
so a row equals ``run``'s report of the scene that ``trials --scene K`` writes, to the
last digit, and no fourth results-to-numbers conversion exists.
"""

from __future__ import annotations

from dataclasses import dataclass

from shapemotion.model import Scenario
from shapemotion.scenario.family import Family
from shapemotion.trials.scenes import scene, setting_scenario

__all__ = ["NUMBERS", "TrialPlan", "evaluate_scene", "row_columns"]

#: The float columns of a row, in order (null where ``report.json`` has null).
NUMBERS = (
    "first_contact_s",
    "clearance",
    "swept_area",
    "swept_area_lower",
    "swept_area_upper",
    "path_length",
    "object_norm_length",
    "peak_speed",
)


@dataclass(frozen=True, eq=False)
class TrialPlan:
    """What every worker needs: the family file's scenario, its family and the run options."""

    base: Scenario
    family: Family
    swept_rtol: float = 1e-3


def row_columns(family: Family) -> tuple[str, ...]:
    """The columns of ``trials.parquet``, in order: the varied keys beside ``e``."""
    varied = tuple(k for k in ("weights", "frame", "motion") if k in family.varied)
    return ("scene", "setting", "e", *varied, "collided", *NUMBERS, "status")


def _one_line(text) -> str:
    return " ".join(str(text).split()) or "failed"


def _numbers(m: dict) -> dict:
    """A row's numbers from one mover's entry of the report dict."""
    bounds = m["swept_area_bounds"] or (None, None)
    peak = m.get("peak_speed") or {}
    return {
        "collided": m["collision"]["collided"],
        "first_contact_s": m["collision"]["first_contact_s"],
        "clearance": m["clearance"]["min"],
        "swept_area": m["swept_area"],
        "swept_area_lower": bounds[0],
        "swept_area_upper": bounds[1],
        "path_length": m["path_length"],
        "object_norm_length": m["object_norm_length"],
        "peak_speed": peak.get("value"),
    }


def _row(plan: TrialPlan, sc: Scenario, k: int, j: int) -> dict:
    from shapemotion.pipeline import prepare_mover, run_scenario
    from shapemotion.report import mover_to_dict
    from shapemotion.scenario.preflight import mover_problem

    fam = plan.family
    setting = fam.settings[j]
    run_sc = setting_scenario(sc, fam, setting)
    mover = run_sc.movers[fam.mover]
    row = {"scene": k, "setting": j, "e": float(prepare_mover(mover).motion.e)}
    for key in ("weights", "frame", "motion"):
        if key in fam.varied:
            value = getattr(mover, key)
            row[key] = [float(w) for w in value] if key == "weights" else value
    failed = {"collided": None, **dict.fromkeys(NUMBERS)}
    # the loader's check of a file: a jittered scene can make a denominator vanish, and
    # `run` would refuse that scene's file, so the row says why instead
    problem = mover_problem(mover)
    if problem:
        return row | failed | {"status": _one_line(f"movers[{fam.mover}]: {problem}")}
    try:
        result = run_scenario(run_sc, swept_rtol=plan.swept_rtol)
    except ValueError as exc:  # DenominatorError and other bad combinations: a row, not a stop
        return row | failed | {"status": _one_line(exc)}
    return row | _numbers(mover_to_dict(result.movers[fam.mover])) | {"status": "ok"}


def evaluate_scene(plan: TrialPlan, k: int) -> list[dict]:
    """The rows of scene ``k``, one per setting in order; never raises for a bad motion.

    A ``ValueError`` from the run (a vanishing denominator, say) gives a row whose
    ``status`` is its one-line message and whose numbers are null; other exceptions
    (bugs) propagate.
    """
    sc = scene(plan.base, plan.family, k)
    return [_row(plan, sc, k, j) for j in range(len(plan.family.settings))]

"""Trials: one comparison over many random scenes, paired, streamed to Parquet.

``shapemotion trials FAMILY --out DIR`` calls :func:`trials`. FAMILY is a scenario file
with a ``[family]`` table (read by :mod:`shapemotion.scenario.family`): scene k adds
random obstacles to the file's own and jitters the mover's inner control poses, drawn
from ``(seed, k)`` alone (:mod:`~shapemotion.trials.scenes`); every scene runs under
every setting of ``[family.settings]`` (a paired design) through the one pipeline
(:mod:`~shapemotion.trials.rows`), in bounded batches on local processes or a Dask
cluster (:mod:`~shapemotion.trials.run`); rows stream to ``trials.parquet``
(:mod:`~shapemotion.trials.store`); and once every scene is done, ``summary.json``,
``summary.md`` and ``summary.png`` give rates, Wilson intervals, exact McNemar tests
and bootstrap intervals (:mod:`~shapemotion.trials.summary`,
:mod:`~shapemotion.trials.plot`). docs/trials.md describes the format and the outputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from shapemotion.scenario.family import Family, Setting, load_family
from shapemotion.trials.rows import NUMBERS, TrialPlan, evaluate_scene, row_columns
from shapemotion.trials.run import TrialsRun, run_trials
from shapemotion.trials.scenes import scene, scene_rng, setting_scenario
from shapemotion.trials.store import fingerprint
from shapemotion.trials.summary import read_columns, summarize, summary_markdown

__all__ = [
    "NUMBERS",
    "Family",
    "Setting",
    "TrialPlan",
    "TrialsResult",
    "TrialsRun",
    "evaluate_scene",
    "fingerprint",
    "load_family",
    "read_columns",
    "row_columns",
    "run_trials",
    "scene",
    "scene_file",
    "scene_rng",
    "setting_scenario",
    "summarize",
    "summary_markdown",
    "trials",
]


@dataclass(frozen=True)
class TrialsResult:
    """The run and, when every scene is done, the summary dict (else None)."""

    run: TrialsRun
    summary: dict | None


def scene_file(plan: TrialPlan, k: int, setting: int | None = None) -> str:
    """Scene ``k`` as the text of a plain scenario file (with setting ``setting`` written in).

    ``shapemotion run`` on it gives the numbers of row (k, setting); without a setting
    the mover is as the family file writes it, and ``run --e …`` gives the other rows.

    Raises
    ------
    UsageError
        ``k`` or ``setting`` out of range.
    """
    from shapemotion.errors import UsageError
    from shapemotion.scenario.write import scenario_to_toml

    fam = plan.family
    if not 0 <= k < fam.scenes:
        raise UsageError(f"--scene: must be in [0, {fam.scenes - 1}], got {k}")
    sc = scene(plan.base, fam, k)
    if setting is not None:
        if not 0 <= setting < len(fam.settings):
            raise UsageError(f"--setting: must be in [0, {len(fam.settings) - 1}], got {setting}")
        sc = setting_scenario(sc, fam, fam.settings[setting])
    return scenario_to_toml(sc.replace(name=f"{sc.name}-scene-{k}"))


def trials(
    plan: TrialPlan,
    out,
    *,
    workers: int | None = None,
    dask=None,
    resume: bool = False,
    progress: bool | None = None,
    batch: int | None = None,
) -> TrialsResult:
    """Run a family into ``out`` and, when complete, write the summary set.

    ``trials.parquet`` is written as the scenes finish (see :func:`run_trials`);
    ``summary.json``, ``summary.md`` and ``summary.png`` are written together, all or
    nothing, only when every scene is in the file.
    """
    from shapemotion._io import write_outputs
    from shapemotion.report import to_json
    from shapemotion.trials.plot import summary_png

    out = Path(out)
    run = run_trials(
        plan, out, workers=workers, dask=dask, resume=resume, progress=progress, batch=batch
    )
    if run.interrupted or run.scenes_done < plan.family.scenes:
        return TrialsResult(run, None)
    cols = read_columns(run.path, plan.family.scenes, len(plan.family.settings))
    summary = summarize(run.path, plan, cols)
    write_outputs(
        {
            out / "summary.json": to_json(summary),
            out / "summary.md": summary_markdown(summary),
            out / "summary.png": summary_png(summary, cols),
        }
    )
    return TrialsResult(run, summary)

"""plan.json and the output set of ``shapemotion plan``."""

from __future__ import annotations

import math

import numpy as np

from shapemotion import report

__all__ = ["plan_outputs", "plan_to_dict"]


def _poses(a: np.ndarray) -> list:
    return [
        [report.json_float(x), report.json_float(y), report.json_float(math.degrees(t))]
        for x, y, t in np.asarray(a).reshape(-1, 3)
    ]


def plan_to_dict(result) -> dict:
    """plan.json: settings, times per stage, waypoints (own frame, degrees), repairs.

    The keys are defined in docs/plan.md ("plan.json").
    """
    p = result.problem
    return {
        "scenario": p.scenario.name,
        "mover": p.mover.name,
        "planner": p.planner,
        "seed": p.seed,
        "time_limit": p.time,
        "kind": p.kind,
        "e": report.json_float(p.e),
        "frame": p.frame,
        "start": _poses(p.start)[0],
        "goal": _poses(p.goal)[0],
        "bounds": [report.json_float(v) for v in p.bounds],
        "required_clearance": report.json_float(p.clearance),
        "planning_margin": report.json_float(result.margin),
        "goal_turns": (
            round((result.keyframes[-1, 2] - p.goal[2]) / (2 * math.pi))
            if result.keyframes.size
            else None
        ),
        "certified": bool(result.certified),
        "why": result.why or None,
        "clearance": report.json_float(result.clearance),
        "times": {k: report.json_float(v) for k, v in result.times.items()},
        "attempts": result.attempts,
        "validity_checks": result.checks,
        "raw": _poses(result.raw),
        "simplified": _poses(result.simplified),
        "ompl_smoothed": _poses(result.ompl_smoothed),
        "final": _poses(result.keyframes),
        "repairs": [
            {k: (report.json_float(v) if isinstance(v, float) else v) for k, v in r.items()}
            for r in result.repairs
        ],
    }


def plan_outputs(result, out, *, gif: bool = False, png: bool = True, render_opts=None) -> dict:
    """``{path: bytes | str}``: plan.toml, report.json/.md, plan.json, plan.png, [plan.gif]."""
    from shapemotion.plan.plot import plan_png

    files = {out / "plan.json": report.to_json(plan_to_dict(result))}
    if result.run is not None:
        rep = report.run_to_dict(result.run)
        files[out / "plan.toml"] = result.toml
        files[out / "report.json"] = report.to_json(rep)
        files[out / "report.md"] = report.to_markdown(rep)
    if png:
        files[out / "plan.png"] = plan_png(result)
    if gif and result.run is not None:
        from shapemotion import render

        files[out / "animation.gif"] = render.render_gif(result.run, **(render_opts or {}))
    return files

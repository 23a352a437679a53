"""fit.json and fit.md: a FitResult as plain data and as Markdown (never read back)."""

from __future__ import annotations

import json

import numpy as np

from shapemotion._digits import known
from shapemotion.fit.core import FitResult
from shapemotion.motion.poses import compose, inverse

__all__ = ["fit_to_dict", "to_json", "to_markdown"]


def _num(x) -> float:
    """A derived float as printed (15 significant digits; residuals near 1e-15 stay)."""
    return known(x)


def _poses(arr, offset) -> list[dict]:
    """Principal-frame poses as poses of the body's own frame, degrees."""
    body = compose(np.asarray(arr), inverse(np.asarray(offset)))
    return [{"x": _num(x), "y": _num(y), "theta_deg": _num(np.rad2deg(t))} for x, y, t in body]


def _summary(res: FitResult) -> dict:
    return {
        "object_norm": {"max": _num(res.max_norm), "rms": _num(res.rms_norm)},
        "position": {"max": _num(res.max_position), "rms": _num(res.rms_position)},
        "degrees": {"max": _num(res.max_deg), "rms": _num(res.rms_deg)},
        "objective": _num(res.objective),
    }


def fit_to_dict(res: FitResult, *, offset, source: str, rows=None, settings=None) -> dict:
    """Everything fit.json holds.

    Parameters
    ----------
    res : FitResult
    offset : (3,)
        The principal frame in the body's own frame (``pipeline.BodyInfo.offset``):
        poses are reported in the body's frame, as scenario files give them.
    source : str
        Where the given poses came from.
    rows : sequence of int, optional
        The file row of each given pose (default 1, 2, ...).
    settings : dict, optional
        The options used, copied in as they are.
    """
    n = res.params.shape[0]
    rows = list(range(1, n + 1)) if rows is None else [int(r) for r in rows]
    per_pose = []
    base = res.baseline
    for i in range(n):
        entry = {
            "row": rows[i],
            "s": _num(res.params[i]),
            "object_norm": _num(res.residual_norm[i]),
            "position": _num(res.residual_position[i]),
            "degrees": _num(res.residual_deg[i]),
        }
        if base is not None:
            entry["xytheta_fit_object_norm"] = _num(base.residual_norm[i])
        per_pose.append(entry)
    out = {
        "source": source,
        "settings": dict(settings or {}),
        "kind": res.kind,
        "degree": res.degree,
        "e": _num(res.e),
        "frame": res.frame,
        "a": _num(res.a),
        "b": _num(res.b),
        "offset": {
            "x": _num(offset[0]),
            "y": _num(offset[1]),
            "theta_deg": _num(np.rad2deg(offset[2])),
        },
        "control_poses": _poses(res.control, offset),
        "control_poses_principal": [
            {"x": _num(x), "y": _num(y), "theta_deg": _num(np.rad2deg(t))}
            for x, y, t in res.control
        ],
        "weights": [_num(w) for w in res.weights],
        "knots": [_num(t) for t in res.knots],
        "parameters": [_num(s) for s in res.params],
        "fitted_poses": _poses(res.fitted, offset),
        "residuals": per_pose,
        "summary": _summary(res),
        "evaluations": res.evaluations,
        "notes": list(res.notes),
    }
    if base is not None:
        out["xytheta_fit"] = {"metric": "unit-weight x, y, theta (radians)", **_summary(base)}
    return out


def to_json(d: dict) -> str:
    return json.dumps(d, indent=2, allow_nan=False) + "\n"


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def to_markdown(d: dict) -> str:
    """fit.md: the settings, the residual summary against the x, y, θ fit, the tables."""
    s = d["summary"]
    lines = [
        f"# Fit of {d['source']}",
        "",
        f"{d['kind']} motion, degree {d['degree']}, {len(d['control_poses'])} control "
        f"poses, e = {d['e']:g}, frame {d['frame']}; object norm of a body with "
        f"a = {d['a']:.6g}, b = {d['b']:.6g} (Eq. 5).",
        "",
        *[f"Note: {n}." for n in d.get("notes", [])],
        *([""] if d.get("notes") else []),
        "## Residuals",
        "",
        _row(
            [
                "fit",
                "object norm max",
                "object norm RMS",
                "position max",
                "position RMS",
                "degrees max",
                "degrees RMS",
            ]
        ),
        _row(["---"] * 7),
    ]

    def summary_row(name, t):
        return _row(
            [
                name,
                f"{t['object_norm']['max']:.6g}",
                f"{t['object_norm']['rms']:.6g}",
                f"{t['position']['max']:.6g}",
                f"{t['position']['rms']:.6g}",
                f"{t['degrees']['max']:.6g}",
                f"{t['degrees']['rms']:.6g}",
            ]
        )

    lines.append(summary_row("object norm (this fit)", s))
    if "xytheta_fit" in d:
        lines.append(summary_row("unit-weight x, y, θ", d["xytheta_fit"]))
    lines += [
        "",
        "## Control poses (the body's own frame)",
        "",
        _row(["#", "x", "y", "θ (°)", "weight"]),
        _row(["---"] * 5),
    ]
    for i, (p, w) in enumerate(zip(d["control_poses"], d["weights"], strict=True)):
        lines.append(
            _row([i, f"{p['x']:.6g}", f"{p['y']:.6g}", f"{p['theta_deg']:.6g}", f"{w:.6g}"])
        )
    lines += [
        "",
        "## Given poses",
        "",
        _row(["row", "s", "object norm", "position", "degrees", "x, y, θ fit"]),
        _row(["---"] * 6),
    ]
    for r in d["residuals"]:
        lines.append(
            _row(
                [
                    r["row"],
                    f"{r['s']:.6g}",
                    f"{r['object_norm']:.3g}",
                    f"{r['position']:.3g}",
                    f"{r['degrees']:.3g}",
                    f"{r.get('xytheta_fit_object_norm', float('nan')):.3g}",
                ]
            )
        )
    return "\n".join(lines) + "\n"

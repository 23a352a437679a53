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


#: A fitted control pose this many times the data's extent outside the data's range means
#: the motion wiggles between the poses (docs/fit.md, "When the degree is too high"); angle
#: extents are taken as at least 10°, so nearly constant angles do not warn on noise.
OVERSHOOT = 1.0
_MIN_ANGLE_EXTENT = np.deg2rad(10.0)


def overshoot_warning(control, poses) -> str | None:
    """A warning when the control poses leave the given poses' range by far, else None.

    Parameters
    ----------
    control : (n+1, 3)
        Fitted control poses (principal frame, radians).
    poses : (N, 3)
        The given poses, same frame.

    Returns
    -------
    str or None
        Names how far the positions and angles reach past the data, and suggests a
        B-spline: a high-degree Bézier fit of noisy poses swings between them.

    Examples
    --------
    >>> data = np.array([[0, 0, 0.8], [5, 1, 1.6], [10, 0, 2.6]])
    >>> overshoot_warning(data, data) is None
    True
    >>> wild = data + [[0, 0, 0], [0, 30, 0], [0, 0, 0]]
    >>> overshoot_warning(wild, data).startswith("the fitted control poses reach 30 past")
    True
    """
    c, p = np.asarray(control, float), np.asarray(poses, float)
    lo, hi = p.min(axis=0), p.max(axis=0)
    past = np.maximum(c.max(axis=0) - hi, lo - c.min(axis=0)).clip(min=0.0)
    length = float(max(hi[0] - lo[0], hi[1] - lo[1]))
    angle = float(max(hi[2] - lo[2], _MIN_ANGLE_EXTENT))
    reach, turn = float(max(past[0], past[1])), float(past[2])
    if reach <= OVERSHOOT * length and turn <= OVERSHOOT * angle:
        return None
    th_lo, th_hi = np.rad2deg([c[:, 2].min(), c[:, 2].max()])
    return (
        f"the fitted control poses reach {reach:.3g} past the given positions (which span "
        f"{length:.3g}) and their angles run from {th_lo:.4g}° to {th_hi:.4g}° for poses "
        f"between {np.rad2deg(lo[2]):.4g}° and {np.rad2deg(hi[2]):.4g}°: the degree is too "
        "high for the data, so the motion swings between the poses; fit a B-spline "
        "(--kind bspline) or use fewer control poses"
    )


def _weighted(res: FitResult, omega) -> dict:
    """The minimised objective Σ ω_i D_i² (Eq. 5) of this fit and, in the same object
    norm and weights, of the unit-weight x, y, θ fit."""
    w = np.ones(res.params.shape[0]) if omega is None else np.asarray(omega, float)
    out = {"this_fit": _num(res.objective)}
    if res.baseline is not None:
        out["xytheta_fit"] = _num(np.sum(w * res.baseline.residual_norm**2))
    return out


def fit_to_dict(
    res: FitResult,
    *,
    offset,
    source: str,
    rows=None,
    settings=None,
    poses=None,
    pose_weights=None,
) -> dict:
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
    poses : (N, 3), optional
        The given principal-frame poses: with them, ``warnings`` says when the control
        poses leave the data's range by far (:func:`overshoot_warning`).
    pose_weights : (N,), optional
        The weights ω_i the fit used (default 1), for ``weighted_objective``.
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
        "weighted_objective": _weighted(res, pose_weights),
        "summary": _summary(res),
        "evaluations": res.evaluations,
        "notes": list(res.notes),
        "warnings": [],
    }
    if poses is not None:
        warning = overshoot_warning(res.control, poses)
        out["warnings"] = [] if warning is None else [warning]
    if base is not None:
        out["xytheta_fit"] = {"metric": "unit-weight x, y, theta (radians)", **_summary(base)}
    return out


def to_json(d: dict) -> str:
    return json.dumps(d, indent=2, allow_nan=False) + "\n"


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _objective_line(d: dict) -> str:
    """The minimised objective first: with pose weights, the RMS values below are unweighted
    and can rank the two fits the other way."""
    w = d["weighted_objective"]
    line = f"Minimised objective Σ ω_i D_i² (Eq. 5): **{w['this_fit']:.6g}**"
    if "xytheta_fit" in w:
        line += (
            f" (the unit-weight x, y, θ fit, in the same norm and weights: {w['xytheta_fit']:.6g})"
        )
    return line + ". The residuals below are unweighted."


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
        *[f"**Warning**: {w}." for w in d.get("warnings", [])],
        *([""] if d.get("warnings") else []),
        *[f"Note: {n}." for n in d.get("notes", [])],
        *([""] if d.get("notes") else []),
        "## Residuals",
        "",
        _objective_line(d),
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

"""RunResult as plain dicts, then JSON, Markdown and text. Formats; never computes.

The dict is built first (:func:`run_to_dict`) and every writer reads only it, so
JSON, Markdown and the terminal summary cannot disagree.
"""

from __future__ import annotations

import json
import math

import numpy as np

__all__ = ["fmt_number", "json_float", "run_to_dict", "to_json", "to_markdown", "to_text"]


def json_float(x):
    """A plain float (or None) for JSON; never NaN or inf."""
    if x is None:
        return None
    v = float(x)
    return v if math.isfinite(v) else None


def _pt(p):
    return None if p is None else [json_float(p[0]), json_float(p[1])]


def _contact(c) -> dict:
    return {
        "with": c.with_,
        "kind": c.kind,
        "s_start": json_float(c.s_start),
        "s_end": json_float(c.s_end),
        "max_depth": json_float(c.max_depth),
        "s_max_depth": json_float(c.s_max_depth),
        "point": _pt(c.point),
        "mover_point": _pt(c.mover_point),
        "normal": _pt(c.normal),
    }


def _knots(motion) -> dict:
    """A B-spline's knots (the clamped uniform ones when the scenario gave none)."""
    knots = motion.knot_vector
    return {} if knots is None else {"knots": [json_float(k) for k in knots]}


def _peaks(peaks) -> dict:
    if peaks is None:
        return {}
    return {
        "peak_speed": {"value": json_float(peaks.speed), "s": json_float(peaks.speed_s)},
        "peak_angular_speed": {
            "value_deg": json_float(peaks.angular_speed_deg),
            "s": json_float(peaks.angular_speed_s),
        },
    }


def mover_to_dict(m) -> dict:
    body, motion, coll = m.body, m.motion, m.collision
    clr = coll.clearance
    out = {
        "name": m.name,
        "body": {
            "area": json_float(body.area),
            "a": json_float(body.a),
            "b": json_float(body.b),
            "e": json_float(body.e),
            "convex_pieces": body.convex_pieces,
            "size": json_float(body.size),
            "offset": {
                "x": json_float(body.offset[0]),
                "y": json_float(body.offset[1]),
                "angle_deg": json_float(np.rad2deg(body.offset[2])),
            },
        },
        "motion": {
            "kind": motion.kind,
            "e": json_float(motion.e),
            "e_source": motion.e_source,
            "weights": [json_float(w) for w in motion.weights],
            "frame": motion.frame,
            "degree": motion.degree,
            **_knots(motion),
            "samples": motion.samples,
        },
        "collision": {
            "collided": bool(coll.collided),
            "first_contact_s": json_float(coll.first_contact_s),
            "contact_fraction": json_float(coll.contact_fraction),
            "max_depth": json_float(coll.max_depth),
            "contacts": [_contact(c) for c in coll.contacts],
        },
        "swept_area": json_float(m.swept.area) if m.swept is not None else None,
        "swept_area_error_bound": json_float(m.swept.error_bound) if m.swept is not None else None,
        "swept_area_bounds": (
            None
            if m.swept is None or m.swept.area_bounds is None
            else [json_float(v) for v in m.swept.area_bounds]
        ),
        "swept_area_bounds_met": None if m.swept is None else m.swept.area_bounds_met,
        "swept_overlap_area": json_float(m.swept_overlap_area),
        "clearance": {"min": json_float(clr.min), "s": json_float(clr.s), "with": clr.with_},
        "path_length": json_float(m.path_length),
        "object_norm_length": json_float(m.object_norm_length),
        "deviation_from_bezier": json_float(m.deviation_from_bezier),
        **_peaks(m.peaks),
        "poses": [
            [json_float(s), json_float(p[0]), json_float(p[1]), json_float(np.rad2deg(p[2]))]
            for s, p in zip(m.s, m.poses, strict=True)
        ],
    }
    return out


def run_to_dict(result) -> dict:
    """The report of one run as a plain, JSON-ready dict (keys fixed by the issues)."""
    sc = result.scenario
    o = result.overrides
    return {
        "scenario": sc.name,
        "description": sc.description,
        "source": sc.source,
        "version": result.version,
        "collided": bool(result.collided),
        "overrides": {
            "e": json_float(o.e),
            "weights": None if o.weights is None else [json_float(w) for w in o.weights],
            "frame": o.frame,
            "mover": o.mover,
            "samples": o.samples,
            "tolerance": json_float(o.tolerance),
        },
        "playback": {
            "duration": json_float(sc.playback.duration),
            "steps": result.steps,
            "tolerance": json_float(sc.playback.tolerance),
            "gravity": [json_float(g) for g in sc.playback.gravity],
        },
        "movers": [mover_to_dict(m) for m in result.movers],
        "obstacles": [o.name for o in sc.obstacles],
        "props": [
            {
                "name": p.name,
                "touched_by_mover": bool(p.touched_by_mover),
                "moved": bool(p.moved),
                "displacement": json_float(p.displacement),
                "rotation_deg": json_float(p.rotation_deg),
            }
            for p in result.props
        ],
    }


def to_json(report: dict) -> str:
    """Deterministic JSON: the same report gives the same bytes."""
    return json.dumps(report, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


#: Below this fraction of its scale a computed value is rounding noise, and prints as 0.
NOISE = 1e-12


def fmt_number(x, digits=6, *, scale=None) -> str:
    """A number for Markdown and text: 6 significant digits, — for None, yes/no.

    With ``scale`` (the size of the quantities it was computed from, such as the body's
    size), a magnitude below ``NOISE × scale`` is rounding noise and prints as ``0``:
    a centroid at -7.5e-17 or a deviation of 9.9e-16 is known only to be zero.

    >>> fmt_number(9.93014e-16, scale=4.0), fmt_number(1.65941234), fmt_number(None)
    ('0', '1.65941', '—')
    """
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if scale is not None and abs(x) < NOISE * abs(scale):
        return "0"
    return f"{x:.{digits}g}"


def _mover_rows(m: dict) -> list[tuple[str, str]]:
    c = m["collision"]
    clr = m["clearance"]
    w = ", ".join(fmt_number(v) for v in m["motion"]["weights"])
    size = m["body"]["size"]
    return [
        (
            "body",
            f"area {fmt_number(m['body']['area'])}, a {fmt_number(m['body']['a'])}, "
            f"b {fmt_number(m['body']['b'])}, {m['body']['convex_pieces']} convex piece(s)",
        ),
        ("e", f"{fmt_number(m['motion']['e'])} ({m['motion']['e_source']})"),
        ("weights", w),
        ("motion", _motion_text(m["motion"])),
        ("collided", fmt_number(c["collided"])),
        ("first contact s", fmt_number(c["first_contact_s"])),
        ("contact fraction", fmt_number(c["contact_fraction"])),
        ("max depth", fmt_number(c["max_depth"], scale=size)),
        (
            "clearance",
            "—"
            if clr["min"] is None
            else f"{fmt_number(clr['min'], scale=size)} at s = {fmt_number(clr['s'])} "
            f"({clr['with']})",
        ),
        (
            "swept area",
            "—"
            if m["swept_area"] is None
            else f"{fmt_number(m['swept_area'], 8)} ± {fmt_number(m['swept_area_error_bound'], 2)}"
            " (estimate)",
        ),
        (
            "swept area bounds (proven)",
            "—"
            if m["swept_area_bounds"] is None
            else " to ".join(fmt_number(v, 8) for v in m["swept_area_bounds"]) + _bounds_note(m),
        ),
        ("swept overlap area", fmt_number(m["swept_overlap_area"])),
        ("path length", fmt_number(m["path_length"], 8)),
        ("object-norm length", fmt_number(m["object_norm_length"], 8)),
        ("deviation from Bézier", fmt_number(m["deviation_from_bezier"], scale=size)),
        *_peak_rows(m),
    ]


def _bounds_note(m: dict) -> str:
    """What the bracket row adds when the sample cap stopped it short of --swept-rtol."""
    if m.get("swept_area_bounds_met") is False:
        return " (width target not met: the sample cap stopped the refinement)"
    return ""


def _motion_text(motion: dict) -> str:
    """``bezier, frame start, degree 2``; a B-spline also names its knots."""
    text = f"{motion['kind']}, frame {motion['frame']}, degree {motion['degree']}"
    if "knots" in motion:
        text += ", knots " + ", ".join(fmt_number(k) for k in motion["knots"])
    return text


def _peak_rows(m: dict) -> list[tuple[str, str]]:
    if "peak_speed" not in m:
        return []
    v, w = m["peak_speed"], m["peak_angular_speed"]
    return [
        ("peak speed", f"{fmt_number(v['value'])} length units/s at s = {fmt_number(v['s'])}"),
        ("peak angular speed", f"{fmt_number(w['value_deg'])} °/s at s = {fmt_number(w['s'])}"),
    ]


def to_markdown(report: dict) -> str:
    """A short human summary: a table per mover and a list of contacts."""
    lines = [f"# {report['scenario']}", ""]
    if report["description"]:
        lines += [report["description"], ""]
    verdict = "**collision**" if report["collided"] else "no collision"
    lines += [f"Source `{report['source']}`, shapemotion {report['version']}: {verdict}.", ""]
    for m in report["movers"]:
        lines += [f"## Mover `{m['name']}`", "", "| quantity | value |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in _mover_rows(m)]
        lines.append("")
        contacts = m["collision"]["contacts"]
        if contacts:
            lines += ["Contacts:", ""]
            for c in contacts:
                lines.append(
                    f"- with `{c['with']}` ({c['kind']}): s {fmt_number(c['s_start'])} – "
                    f"{fmt_number(c['s_end'])}, max depth {fmt_number(c['max_depth'])} at s "
                    f"{fmt_number(c['s_max_depth'])}, point ({fmt_number(c['point'][0])}, "
                    f"{fmt_number(c['point'][1])})"
                )
            lines.append("")
    if report["props"]:
        lines += [
            "## Props",
            "",
            "| prop | touched by a mover | moved | displacement | rotation (°) |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {p['name']} | {fmt_number(p['touched_by_mover'])} | {fmt_number(p['moved'])} | "
            f"{fmt_number(p['displacement'])} | "
            f"{fmt_number(p['rotation_deg'])} |"
            for p in report["props"]
        ]
        lines.append("")
    return "\n".join(lines)


def to_text(report: dict) -> str:
    """A terminal summary, one block per mover."""
    verdict = "COLLISION" if report["collided"] else "clear"
    lines = [f"{report['scenario']}: {verdict}"]
    for m in report["movers"]:
        lines.append(f"  mover {m['name']}")
        width = max(len(k) for k, _ in _mover_rows(m))
        lines += [f"    {k:<{width}}  {v}" for k, v in _mover_rows(m)]
        for c in m["collision"]["contacts"]:
            lines.append(
                f"    contact with {c['with']}: s {fmt_number(c['s_start'])}–"
                f"{fmt_number(c['s_end'])}, depth {fmt_number(c['max_depth'])}"
            )
    for p in report["props"]:
        touched = "touched by a mover" if p["touched_by_mover"] else "not touched by a mover"
        moved = (
            f"moved {fmt_number(p['displacement'])} and turned {fmt_number(p['rotation_deg'])}°"
            if p["moved"]
            else "did not move"
        )
        lines.append(f"  prop {p['name']}: {touched}, {moved}")
    return "\n".join(lines) + "\n"

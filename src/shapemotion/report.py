"""RunResult as plain dicts, then JSON, Markdown and text. Formats; never computes.

The dict is built first (:func:`run_to_dict`) and every writer reads only it, so
JSON, Markdown and the terminal summary cannot disagree.
"""

from __future__ import annotations

import json
import math

import numpy as np

__all__ = ["run_to_dict", "to_json", "to_markdown", "to_text"]


def _f(x):
    """A plain float (or None) for JSON; never NaN or inf."""
    if x is None:
        return None
    v = float(x)
    return v if math.isfinite(v) else None


def _pt(p):
    return None if p is None else [_f(p[0]), _f(p[1])]


def _contact(c) -> dict:
    return {
        "with": c.with_, "kind": c.kind, "s_start": _f(c.s_start), "s_end": _f(c.s_end),
        "max_depth": _f(c.max_depth), "s_max_depth": _f(c.s_max_depth),
        "point": _pt(c.point), "normal": _pt(c.normal),
    }


def mover_to_dict(m) -> dict:
    body, motion, coll = m.body, m.motion, m.collision
    clr = coll.clearance
    out = {
        "name": m.name,
        "body": {
            "area": _f(body.area), "a": _f(body.a), "b": _f(body.b), "e": _f(body.e),
            "convex_pieces": body.convex_pieces, "size": _f(body.size),
            "offset": {"x": _f(body.offset[0]), "y": _f(body.offset[1]),
                       "angle_deg": _f(np.rad2deg(body.offset[2]))},
        },
        "motion": {
            "e": _f(motion.e), "e_source": motion.e_source,
            "weights": [_f(w) for w in motion.weights], "frame": motion.frame,
            "degree": motion.degree, "samples": motion.samples,
        },
        "collision": {
            "collided": bool(coll.collided), "first_contact_s": _f(coll.first_contact_s),
            "contact_fraction": _f(coll.contact_fraction), "max_depth": _f(coll.max_depth),
            "contacts": [_contact(c) for c in coll.contacts],
        },
        "swept_area": _f(m.swept.area) if m.swept is not None else None,
        "swept_area_error_bound": _f(m.swept.error_bound) if m.swept is not None else None,
        "swept_overlap_area": _f(m.swept_overlap_area),
        "clearance": {"min": _f(clr.min), "s": _f(clr.s), "with": clr.with_},
        "path_length": _f(m.path_length),
        "object_norm_length": _f(m.object_norm_length),
        "deviation_from_bezier": _f(m.deviation_from_bezier),
        "poses": [[_f(s), _f(p[0]), _f(p[1]), _f(np.rad2deg(p[2]))]
                  for s, p in zip(m.s, m.poses, strict=True)],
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
            "e": _f(o.e), "weights": None if o.weights is None else [_f(w) for w in o.weights],
            "frame": o.frame, "mover": o.mover, "samples": o.samples,
            "tolerance": _f(o.tolerance),
        },
        "playback": {
            "duration": _f(sc.playback.duration), "steps": result.steps,
            "tolerance": _f(sc.playback.tolerance),
            "gravity": [_f(g) for g in sc.playback.gravity],
        },
        "movers": [mover_to_dict(m) for m in result.movers],
        "obstacles": [o.name for o in sc.obstacles],
        "props": [
            {"name": p.name, "touched": bool(p.touched), "displacement": _f(p.displacement),
             "rotation_deg": _f(p.rotation_deg)}
            for p in result.props
        ],
    }


def to_json(report: dict) -> str:
    """Deterministic JSON: the same report gives the same bytes."""
    return json.dumps(report, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def _num(x, digits=6) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    return f"{x:.{digits}g}"


def _mover_rows(m: dict) -> list[tuple[str, str]]:
    c = m["collision"]
    clr = m["clearance"]
    w = ", ".join(_num(v, 4) for v in m["motion"]["weights"])
    return [
        ("body", f"area {_num(m['body']['area'])}, a {_num(m['body']['a'])}, "
                 f"b {_num(m['body']['b'])}, {m['body']['convex_pieces']} convex piece(s)"),
        ("e", f"{_num(m['motion']['e'])} ({m['motion']['e_source']})"),
        ("weights", w),
        ("frame, degree", f"{m['motion']['frame']}, {m['motion']['degree']}"),
        ("collided", _num(c["collided"])),
        ("first contact s", _num(c["first_contact_s"])),
        ("contact fraction", _num(c["contact_fraction"])),
        ("max depth", _num(c["max_depth"])),
        ("clearance", "—" if clr["min"] is None else
         f"{_num(clr['min'])} at s = {_num(clr['s'])} ({clr['with']})"),
        ("swept area", "—" if m["swept_area"] is None else
         f"{_num(m['swept_area'], 8)} ± {_num(m['swept_area_error_bound'], 2)}"),
        ("swept overlap area", _num(m["swept_overlap_area"])),
        ("path length", _num(m["path_length"], 8)),
        ("object-norm length", _num(m["object_norm_length"], 8)),
        ("deviation from Bézier", _num(m["deviation_from_bezier"])),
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
                    f"- with `{c['with']}` ({c['kind']}): s {_num(c['s_start'])} – "
                    f"{_num(c['s_end'])}, max depth {_num(c['max_depth'])} at s "
                    f"{_num(c['s_max_depth'])}, point ({_num(c['point'][0])}, "
                    f"{_num(c['point'][1])})"
                )
            lines.append("")
    if report["props"]:
        lines += ["## Props", "", "| prop | touched | displacement | rotation (°) |",
                  "|---|---|---|---|"]
        lines += [f"| {p['name']} | {_num(p['touched'])} | {_num(p['displacement'])} | "
                  f"{_num(p['rotation_deg'])} |" for p in report["props"]]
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
            lines.append(f"    contact with {c['with']}: s {_num(c['s_start'])}–"
                         f"{_num(c['s_end'])}, depth {_num(c['max_depth'])}")
    for p in report["props"]:
        lines.append(f"  prop {p['name']}: touched {_num(p['touched'])}, moved "
                     f"{_num(p['displacement'])}, turned {_num(p['rotation_deg'])}°")
    return "\n".join(lines) + "\n"

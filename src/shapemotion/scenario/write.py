"""Writing scenario files: :func:`scenario_to_toml`, which loads back to an equal scenario.

The mapping from the model to the file's keys is :func:`scenario_to_dict` (shape defaults
left out, angles in degrees, with :func:`_degrees` picking the degrees that convert back to
exactly the same radians). The text is written as a person writes a scenario file: a short
array on one line, each pose (or vertex, or weight set) of a long one on its own line, a
body as an inline table. tomli-w writes one number a line (80 lines for a 3-pose
scenario), so the few TOML forms this needs are written here: strings escaped as TOML basic
strings, floats with ``repr`` (which ``tomllib`` reads back exactly). The tests load every
written file back to an equal scenario.
"""

from __future__ import annotations

import math
import re

from shapemotion.errors import InputError
from shapemotion.geometry.shapes import type_name
from shapemotion.model import Scenario
from shapemotion.scenario import keys

__all__ = ["scenario_to_toml"]


def _degrees(rad: float) -> float:
    """Degrees that convert back to exactly ``rad``, as short as possible.

    ``math.radians(math.degrees(x))`` can be one unit in the last place off, so
    look for a nearby (preferably short) decimal that maps back exactly. Not
    every float is the image of one; then the nearest degrees value is returned.
    """
    rad = float(rad)
    d = math.degrees(rad)
    for digits in range(0, 16):
        c = round(d, digits)
        if math.radians(c) == rad:
            return c
    up = down = d
    for _ in range(8):
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        for c in (up, down):
            if math.radians(c) == rad:
                return c
    return d


def _floats(value):
    """Model numbers as file numbers: tuples become lists, numbers finite floats."""
    if isinstance(value, tuple | list):
        return [_floats(v) for v in value]
    x = float(value)
    if not math.isfinite(x):
        raise InputError(f"cannot write a non-finite number {x}")
    return x


def _shape_dict(shape) -> dict:
    """A shape's ``type`` and keys (:data:`keys.SHAPES`); keys at their default are left out."""
    typ = type_name(shape)
    if typ not in keys.SHAPES:  # a polygon with holes or map cells, made without a file
        raise InputError(f"a {typ} shape has no inline form; read it from a world file")
    d: dict = {"type": typ}
    for key in keys.SHAPES[typ]:
        value = getattr(shape, key.name)
        if not key.required and value == key.default:
            continue
        if key.name == "angle":
            d["angle"] = _degrees(value)
        elif key.name == "segments":
            d["segments"] = int(value)
        else:
            d[key.name] = _floats(value)
    return d


def _obstacle_dicts(obstacles) -> list[dict]:
    """Obstacle tables; the obstacles of one world file as that file's table, once."""
    out, seen = [], set()
    for o in obstacles:
        w = o.world
        if w is None:
            out.append({"name": o.name, **_shape_dict(o.shape)})
        elif w not in seen:
            seen.add(w)
            file = {} if w.file is None else {"file": w.file}
            out.append({"name": w.name, "type": w.type, **file, **dict(w.options)})
    return out


def _mover_dict(m) -> dict:
    d = {
        "name": m.name,
        "body": _shape_dict(m.body),
        "poses": [[float(x), float(y), _degrees(th)] for x, y, th in m.poses],
        "weights": _floats(m.weights),
    }
    if m.e is not None:
        d["e"] = float(m.e)
    d["frame"] = m.frame
    d["samples"] = int(m.samples)
    # written only when not the default, so a Bézier mover's file is what it was
    if m.motion != "bezier":
        d["motion"] = m.motion
        if m.motion == "through":
            del d["weights"]  # all 1: through has no weights
    if m.degree is not None:
        d["degree"] = int(m.degree)
    if m.knots is not None:
        d["knots"] = _floats(m.knots)
    return d


def _study_dict(st) -> dict:
    d: dict = {}
    if st.mover is not None:
        d["mover"] = st.mover
    if st.e:
        d["e"] = _floats(st.e)
    if st.weights:
        d["weights"] = _floats(st.weights)
    if st.frames:
        d["frames"] = list(st.frames)
    return d


def _optimize_dict(op) -> dict:
    d: dict = {} if op.mover is None else {"mover": op.mover}
    d.update(
        objective=op.objective,
        clearance=float(op.clearance),
        budget=int(op.budget),
        seed=int(op.seed),
    )
    vary: dict = {}
    if op.weights is not None:
        vary["weights"] = _floats(op.weights)
    if op.e is not None:
        vary["e"] = _floats(op.e)
    for vp in op.poses:
        entry = {}
        if vp.x is not None:
            entry["x"] = _floats(vp.x)
        if vp.y is not None:
            entry["y"] = _floats(vp.y)
        if vp.theta is not None:
            entry["theta"] = [_degrees(vp.theta[0]), _degrees(vp.theta[1])]
        vary[f"poses[{vp.index}]"] = entry
    d["vary"] = vary
    return d


def _plan_dict(pl) -> dict:
    d: dict = {} if pl.mover is None else {"mover": pl.mover}
    for key in ("start", "goal"):
        pose = getattr(pl, key)
        if pose is not None:
            d[key] = [float(pose[0]), float(pose[1]), _degrees(pose[2])]
    if pl.bounds is not None:
        d["bounds"] = _floats(pl.bounds)
    d.update(
        planner=pl.planner,
        time=float(pl.time),
        seed=int(pl.seed),
        clearance=float(pl.clearance),
        kind=pl.kind,
    )
    if pl.e is not None:
        d["e"] = float(pl.e)
    if pl.frame is not None:
        d["frame"] = pl.frame
    return d


def scenario_to_dict(scenario: Scenario) -> dict:
    """The scenario as the dict a scenario file parses to (angles in degrees).

    ``scenario_from_dict(scenario_to_dict(sc))`` equals ``sc`` but for ``source``.
    """
    sc = scenario
    out: dict = {"name": sc.name}
    if sc.description:
        out["description"] = sc.description
    out["movers"] = [_mover_dict(m) for m in sc.movers]
    if sc.obstacles:
        out["obstacles"] = _obstacle_dicts(sc.obstacles)
    if sc.props:
        out["props"] = [
            {
                "name": p.name,
                **_shape_dict(p.shape),
                "mass": float(p.mass),
                "friction": float(p.friction),
                "elasticity": float(p.elasticity),
            }
            for p in sc.props
        ]
    pb = sc.playback
    playback: dict = {"duration": float(pb.duration)}
    if pb.steps is not None:
        playback["steps"] = int(pb.steps)
    playback["tolerance"] = float(pb.tolerance)
    playback["gravity"] = _floats(pb.gravity)
    out["playback"] = playback
    if sc.study is not None:
        out["study"] = _study_dict(sc.study)
    if sc.optimize is not None:
        out["optimize"] = _optimize_dict(sc.optimize)
    if sc.plan is not None:
        out["plan"] = _plan_dict(sc.plan)
    return out


def scenario_to_toml(scenario: Scenario) -> str:
    """Write a scenario as a TOML scenario file (angles in degrees).

    Floats are written with ``repr`` and angles as the degrees that convert
    back to the same radians, so loading the text gives an equal scenario
    (``source`` aside). An angle that no float number of degrees reproduces
    exactly (rare; only for radians not read from a file) comes back within
    one unit in the last place.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    str
        The file's text, ending with a newline.

    Raises
    ------
    ValueError
        For a non-finite number (no scenario file can hold one).

    Examples
    --------
    >>> import tomllib
    >>> from shapemotion.scenario import scenario_from_dict
    >>> sc = scenario_from_dict({"movers": [{"name": "p", "body": {"type": "box",
    ...     "size": [4, 0.4]}, "poses": [[0, 0, 0], [10, 0, -60]]}]})
    >>> scenario_from_dict(tomllib.loads(scenario_to_toml(sc))) == sc
    True
    """
    return _document(scenario_to_dict(scenario))


# -- the TOML text ------------------------------------------------------------------------

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_ESCAPES = {"\\": "\\\\", '"': '\\"', "\b": "\\b", "\f": "\\f", "\n": "\\n", "\r": "\\r"}
_INDENT = "    "


def _toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped (a tab may
    stay as it is; TOML allows it)."""
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif (ord(ch) < 0x20 and ch != "\t") or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else _toml_string(key)


def _is_scalar(value) -> bool:
    return not isinstance(value, dict | list | tuple)


def _toml_value(value) -> str:
    """One value on one line: a scalar, an array or an inline table."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"cannot write a non-finite number {value}")
        return repr(value)  # shortest digits that read back to the same double
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, dict):
        items = ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    return "[" + ", ".join(_toml_value(v) for v in value) + "]"


def _array_lines(value) -> list[str]:
    """An array: on one line when its items are scalars, else one item a line."""
    if all(_is_scalar(v) for v in value):
        return [_toml_value(value)]
    return ["[", *(f"{_INDENT}{_toml_value(v)}," for v in value), "]"]


def _is_table_array(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _inline(value: dict) -> bool:
    """A table written inline (TOML 1.0 keeps an inline table on one line): only scalars
    and arrays of scalars inside."""
    return all(
        _is_scalar(v) or (isinstance(v, list) and all(_is_scalar(x) for x in v))
        for v in value.values()
    )


def _table(lines: list[str], table: dict, path: tuple[str, ...]) -> None:
    """The keys of one table, then its sub-tables and arrays of tables under headers.

    At the top level every table gets a header (``[playback]``, ``[[movers]]``); below it, a
    table of scalars is written inline (``body = { type = "box", size = [4.0, 0.4] }``).
    """
    later = []  # tables under headers, in the order of the keys (movers before playback)
    for key, value in table.items():
        if (isinstance(value, dict) and (not path or not _inline(value))) or _is_table_array(value):
            later.append((key, value))
        else:
            head, *rest = _array_lines(value) if isinstance(value, list) else [_toml_value(value)]
            lines.append(f"{_toml_key(key)} = {head}")
            lines.extend(rest)
    for key, value in later:
        header = ".".join(_toml_key(k) for k in (*path, key))
        if isinstance(value, dict):
            lines += ["", f"[{header}]"]
            _table(lines, value, (*path, key))
            continue
        for entry in value:
            lines += ["", f"[[{header}]]"]
            _table(lines, entry, (*path, key))


def _document(data: dict) -> str:
    lines: list[str] = []
    _table(lines, data, ())
    return "\n".join(lines).lstrip("\n") + "\n"

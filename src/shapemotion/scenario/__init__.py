"""Scenario files: strict TOML loading into :class:`shapemotion.model.Scenario`, and back.

A scenario file describes one or more movers (a body and its control poses),
static obstacles, dynamic props and optional ``[playback]``, ``[study]`` and
``[optimize]`` tables; ``docs/scenarios.md`` documents every key. Files use
**degrees** for angles, the model uses radians.

Loading is strict: an unknown key, a value of the wrong type (a boolean is not a
number), NaN or infinity, a value out of range or over a resource limit, a bad
polygon, a duplicate name or a motion whose rational denominator vanishes each
raise :class:`ScenarioError`, naming the file and the exact field, for example
``scenarios/x.toml: movers[0].weights[1]: must be > 0, got -1``. Nothing else is
ever raised for bad content.

:func:`scenario_to_toml` writes a file that loads back to an equal scenario.
"""

from __future__ import annotations

import datetime as _dt
import difflib
import math
import os
import re
import tomllib
import unicodedata
from pathlib import Path

import numpy as np

from shapemotion import geometry
from shapemotion.errors import DenominatorError, ScenarioError
from shapemotion.model import (
    BODY_TYPES,
    DEFAULTS,
    FRAMES,
    LIMITS,
    MIN_TOLERANCE,
    OBJECTIVES,
    OBSTACLE_TYPES,
    PROP_TYPES,
    Box,
    Circle,
    Ellipse,
    Mover,
    Obstacle,
    Optimize,
    Playback,
    PolygonShape,
    Prop,
    Scenario,
    Segment,
    Study,
    VaryPose,
)
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.interpolants import check_e
from shapemotion.motion.poses import compose

__all__ = [
    "BODY_TYPES",
    "DEFAULT_WEIGHT_RANGE",
    "MAX_BUDGET",
    "OBJECTIVES",
    "OBSTACLE_TYPES",
    "PROP_TYPES",
    "ScenarioError",
    "load_scenario",
    "scenario_from_dict",
    "scenario_to_toml",
]

#: ``[optimize.vary] weights = true`` means this range for every weight but the first.
DEFAULT_WEIGHT_RANGE = DEFAULTS["weight_range"]
MAX_ABS = LIMITS["abs_value"]
MAX_FILE_BYTES = LIMITS["file_bytes"]
MAX_NAME = LIMITS["name_chars"]
DENOMINATOR_SAMPLES = DEFAULTS["denominator_samples"]
MAX_STUDY = LIMITS["study_points"]
MAX_BUDGET = LIMITS["budget"]

_SHAPE_KEYS = {
    "box": ("size", "center", "angle"),
    "polygon": ("vertices",),
    "ellipse": ("a", "b", "segments", "center", "angle"),
    "circle": ("center", "radius"),
    "segment": ("a", "b", "radius"),
}
_SHAPE_REQUIRED = {
    "box": ("size",),
    "polygon": ("vertices",),
    "ellipse": ("a", "b"),
    "circle": ("center", "radius"),
    "segment": ("a", "b"),
}
_TOP_KEYS = ("name", "description", "movers", "obstacles", "props", "playback", "study",
             "optimize")
_MOVER_KEYS = ("name", "body", "poses", "weights", "e", "frame", "samples")
_PLAYBACK_KEYS = ("duration", "steps", "tolerance", "gravity")
_STUDY_KEYS = ("e", "weights", "frame", "frames", "mover")
_OPTIMIZE_KEYS = ("mover", "objective", "clearance", "budget", "seed", "vary")
_VARY_POSE_KEYS = ("x", "y", "theta")
_VARY_POSE_RE = re.compile(r"poses\[(0|[1-9][0-9]{0,5})\]")
_BARE_KEY_RE = re.compile(r"[A-Za-z0-9_-]+")


class _Bad(Exception):
    """Internal: a problem at one field; becomes a ScenarioError with the file."""

    def __init__(self, field: str | None, message: str):
        super().__init__(field, message)
        self.field = field
        self.message = message


# --------------------------------------------------------------------------- loading files


def load_scenario(path) -> Scenario:
    """Load and validate a scenario file.

    Parameters
    ----------
    path : str or os.PathLike
        A UTF-8 TOML file. Its stem is the scenario's name unless the file
        gives ``name``.

    Returns
    -------
    Scenario
        Angles in radians; ``source`` is ``str(path)``.

    Raises
    ------
    ScenarioError
        For a missing or unreadable file, a directory, a file over 64 MiB,
        text that is not UTF-8, a TOML syntax error (with line and column) and
        every problem that :func:`scenario_from_dict` finds.
    """
    try:
        p = Path(os.fspath(path))
    except TypeError:
        raise ScenarioError(repr(path), None, "expected a file path") from None
    file = str(p)
    try:
        if p.is_dir():
            raise ScenarioError(file, None, "is a directory, not a scenario file")
        with p.open("rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError(file, None, "no such file") from None
    except IsADirectoryError:
        raise ScenarioError(file, None, "is a directory, not a scenario file") from None
    except OSError as exc:
        raise ScenarioError(file, None, f"cannot read: {exc.strerror or exc}") from None
    except ValueError as exc:  # e.g. an embedded NUL character in the path
        raise ScenarioError(repr(file), None, f"cannot read: {exc}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(file, None, f"larger than the limit of {MAX_FILE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ScenarioError(
            file, None,
            f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line}, column {col} "
            f"({exc.reason}); save the file as UTF-8",
        ) from None
    text = text.removeprefix("\ufeff")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(file, None, f"invalid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(file, None, "invalid TOML: nested too deeply") from None
    return _from_dict(data, file, default_name=p.stem, source=file)


def scenario_from_dict(data, source: str = "<dict>") -> Scenario:
    """Validate an already parsed scenario (what ``tomllib`` returns) and build it.

    Parameters
    ----------
    data : dict
        Keys and values as in a scenario file (angles in degrees).
    source : str
        Names the origin in error messages. A path-like source also gives the
        default scenario name (its stem) and ``Scenario.source``; the default
        ``"<dict>"`` gives the name ``"scenario"`` and no source.

    Raises
    ------
    ScenarioError
        For anything that is not a valid scenario.

    Examples
    --------
    >>> plank = {"name": "plank", "body": {"type": "box", "size": [4, 0.4]},
    ...          "poses": [[2, 4, 0], [20, 10, -60]]}
    >>> scenario_from_dict({"movers": [plank]}).movers[0].poses[1]
    (20.0, 10.0, -1.0471975511965976)
    >>> scenario_from_dict({"movers": [{**plank, "weights": [1, -1]}]}, source="x.toml")
    Traceback (most recent call last):
    ...
    shapemotion.errors.ScenarioError: x.toml: movers[0].weights[1]: must be > 0, got -1
    """
    src = str(source)
    synthetic = src.startswith("<") and src.endswith(">")
    default = "scenario" if synthetic else (Path(src).stem or "scenario")
    return _from_dict(data, src, default_name=default, source=None if synthetic else src)


def _from_dict(data, file: str, *, default_name: str, source: str | None) -> Scenario:
    try:
        with np.errstate(all="ignore"):
            return _scenario(data, default_name, source)
    except _Bad as bad:
        raise ScenarioError(file, bad.field, bad.message) from None
    except RecursionError:
        raise ScenarioError(file, None, "nested too deeply") from None


# --------------------------------------------------------------------------- value checks


def _key(path: str, key: str) -> str:
    if not _BARE_KEY_RE.fullmatch(key) and not _VARY_POSE_RE.fullmatch(key):
        key = _toml_string(key)
    return f"{path}.{key}" if path else key


def _got(value) -> str:
    """A short description of a value for messages: ``-1``, ``'abc' (a string)``."""
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, int | float):
        text = repr(value)
        return text if len(text) <= 40 else f"{text[:20]}…({len(text)} digits)"
    if isinstance(value, str):
        text = repr(value)
        return f"{text if len(text) <= 40 else text[:37] + '…'} (a string)"
    if isinstance(value, list | tuple):
        n = len(value)
        return f"an array of {n} item{'' if n == 1 else 's'}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, _dt.datetime | _dt.date | _dt.time):
        return f"{value.isoformat()} (a date/time)"
    return f"a {type(value).__name__}"


def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _table(value, path: str) -> dict:
    if not isinstance(value, dict):
        raise _Bad(path or None, f"must be a table, got {_got(value)}")
    for k in value:
        if not isinstance(k, str):
            raise _Bad(path or None, f"keys must be strings, got {k!r}")
    return value


def _keys(table: dict, path: str, allowed, required=(), what: str = "") -> None:
    for k in table:
        if k not in allowed:
            close = difflib.get_close_matches(k, list(allowed), n=1, cutoff=0.6)
            where = f" for {what}" if what else ""
            if close:
                msg = f"unknown key{where}; did you mean {close[0]!r}?"
            else:
                msg = f"unknown key{where}; allowed keys: {', '.join(allowed)}"
            raise _Bad(_key(path, k), msg)
    for k in required:
        if k not in table:
            raise _Bad(_key(path, k), "missing (required)")


def _num(value, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _Bad(path, f"must be a number, got {_got(value)}")
    if isinstance(value, float) and not math.isfinite(value):
        raise _Bad(path, f"must be finite, got {value}")
    if abs(value) > MAX_ABS:
        raise _Bad(path, f"must be at most {MAX_ABS:g} in magnitude, got {_got(value)}")
    return float(value)


def _positive(value, path: str) -> float:
    x = _num(value, path)
    if not x > 0:
        raise _Bad(path, f"must be > 0, got {_got(value)}")
    return x


def _nonneg(value, path: str) -> float:
    x = _num(value, path)
    if x < 0:
        raise _Bad(path, f"must be >= 0, got {_got(value)}")
    return x + 0.0  # -0.0 -> 0.0


def _int(value, path: str, lo: int, hi: int | None = None, limit: str = "") -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        hint = ""
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            hint = "; write it without a decimal point"
        raise _Bad(path, f"must be an integer, got {_got(value)}{hint}")
    if value < lo:
        raise _Bad(path, f"must be >= {lo}, got {_got(value)}")
    if hi is not None and value > hi:
        what = f" ({limit})" if limit else ""
        raise _Bad(path, f"must be at most {hi}{what}, got {_got(value)}")
    return int(value)


def _array(value, path: str, lo: int = 0, hi: int | None = None, *, item: str = "items",
           limit: str = "") -> list:
    if not isinstance(value, list | tuple):
        hint = ""
        if isinstance(value, dict) and path in ("movers", "obstacles", "props"):
            hint = f"; write each entry as a [[{path}]] table"
        raise _Bad(path, f"must be an array, got {_got(value)}{hint}")
    if len(value) < lo:
        raise _Bad(path, f"need at least {lo} {item}, got {len(value)}")
    if hi is not None and len(value) > hi:
        what = f" ({limit})" if limit else ""
        raise _Bad(path, f"at most {hi} {item} allowed{what}, got {len(value)}")
    return list(value)


def _point(value, path: str) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise _Bad(path, f"must be [x, y] (2 numbers), got {_got(value)}")
    return (_num(value[0], f"{path}[0]"), _num(value[1], f"{path}[1]"))


def _range(value, path: str, *, lo_min: float | None = None, hi_max: float | None = None,
           open_lo: bool = False) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise _Bad(path, f"must be a range [lo, hi] (2 numbers), got {_got(value)}")
    lo, hi = _num(value[0], f"{path}[0]"), _num(value[1], f"{path}[1]")
    if lo_min is not None and (lo <= lo_min if open_lo else lo < lo_min):
        rel = ">" if open_lo else ">="
        raise _Bad(f"{path}[0]", f"must be {rel} {lo_min:g}, got {_got(value[0])}")
    if hi_max is not None and hi > hi_max:
        raise _Bad(f"{path}[1]", f"must be <= {hi_max:g}, got {_got(value[1])}")
    if not lo < hi:
        raise _Bad(path, f"need lo < hi, got [{_got(value[0])}, {_got(value[1])}]")
    return (lo, hi)


def _str(value, path: str) -> str:
    if not isinstance(value, str):
        raise _Bad(path, f"must be a string, got {_got(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise _Bad(path, "must be valid Unicode text (it contains a lone surrogate)") from None
    return value


def _name(value, path: str) -> str:
    s = _str(value, path)
    if not s.strip():
        raise _Bad(path, f"must be a non-empty string, got {_got(value)}")
    if len(s) > MAX_NAME:
        raise _Bad(path, f"must be at most {MAX_NAME} characters, got {len(s)}")
    if any(unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp") for ch in s):
        raise _Bad(path, f"must not contain control characters, got {s!r}")
    return s


def _choice(value, path: str, allowed, what: str = "value") -> str:
    s = _str(value, path)
    if s not in allowed:
        options = ", ".join(repr(a) for a in allowed)
        raise _Bad(path, f"unknown {what} {s!r}; must be one of {options}{_suggest(s, allowed)}")
    return s


def _check_finite_tree(value, path: str) -> None:
    """Report the first NaN or infinity anywhere, before anything else is read."""
    stack = [(path, value)]
    while stack:
        p, v = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            raise _Bad(p or None, f"must be finite, got {v}")
        if isinstance(v, dict):
            items = [(_key(p, k) if isinstance(k, str) else f"{p}[{k!r}]", x)
                     for k, x in v.items()]
            stack.extend(reversed(items))
        elif isinstance(v, list | tuple):
            stack.extend(reversed([(f"{p}[{i}]", x) for i, x in enumerate(v)]))


# --------------------------------------------------------------------------- shapes


def _shape(table: dict, path: str, types, extra=(), what: str = "shape"):
    """Build a model shape from a table with ``type`` and the shape's keys."""
    if "type" not in table:
        raise _Bad(_key(path, "type"), f"missing (required); one of {', '.join(types)}")
    tpath = _key(path, "type")
    typ = _str(table["type"], tpath)
    if typ not in types:
        hint = _suggest(typ, types)
        if what == "body" and typ in ("circle", "segment"):
            hint = (" (a circle's motion does not depend on its shape; use an ellipse with "
                    "a = b)" if typ == "circle" else " (a segment has no area)")
        raise _Bad(tpath, f"unknown {what} type {typ!r}; allowed: {', '.join(types)}{hint}")
    allowed = ("type", *_SHAPE_KEYS[typ], *extra)
    _keys(table, path, allowed, _SHAPE_REQUIRED[typ], what=f"a {typ} {what}")

    def at(k):
        return _key(path, k)

    def center():
        return _point(table["center"], at("center")) if "center" in table else (0.0, 0.0)

    def angle():
        return math.radians(_num(table["angle"], at("angle"))) if "angle" in table else 0.0

    if typ == "box":
        size = _point(table["size"], at("size"))
        for i, v in enumerate(size):
            if not v > 0:
                raise _Bad(f"{at('size')}[{i}]", f"must be > 0, got {_got(table['size'][i])}")
        shape = Box(size, center(), angle())
    elif typ == "polygon":
        vpath = at("vertices")
        raw = _array(table["vertices"], vpath, 3, LIMITS["vertices"], item="vertices",
                     limit="the vertices limit per polygon")
        verts = tuple(_point(v, f"{vpath}[{i}]") for i, v in enumerate(raw))
        _validate_polygon(verts, vpath)
        shape = PolygonShape(verts)
    elif typ == "ellipse":
        a = _positive(table["a"], at("a"))
        b = _positive(table["b"], at("b"))
        segs = 64
        if "segments" in table:
            segs = _int(table["segments"], at("segments"), 3, LIMITS["segments"],
                        "the segments limit")
        shape = Ellipse(a, b, segs, center(), angle())
    elif typ == "circle":
        shape = Circle(center(), _positive(table["radius"], at("radius")))
    else:  # segment
        a = _point(table["a"], at("a"))
        b = _point(table["b"], at("b"))
        r = _nonneg(table["radius"], at("radius")) if "radius" in table else 0.0
        if a == b and r == 0:
            raise _Bad(path, "a segment needs a != b or a radius > 0 (it has no extent)")
        shape = Segment(a, b, r)
    if typ in ("box", "ellipse", "circle"):
        _outline(shape, path)
    return shape


def _validate_polygon(verts, vpath: str) -> np.ndarray:
    try:
        return geometry.validate_polygon(verts, vpath)
    except ValueError as exc:
        raise _split(exc, vpath) from None


def _split(exc: Exception, path: str) -> _Bad:
    """Turn a ``"name: message"`` ValueError into a _Bad at that name (if it is ours)."""
    text = str(exc)
    head, sep, tail = text.partition(": ")
    if sep and head.startswith(path):
        return _Bad(head, tail)
    return _Bad(path, text)


def _outline(shape, path: str) -> np.ndarray:
    try:
        return geometry.outline(shape)
    except ValueError as exc:
        raise _Bad(path, f"degenerate shape: {exc}") from None


# --------------------------------------------------------------------------- scenario parts


def _scenario(data, default_name: str, source: str | None) -> Scenario:
    top = _table(data, "")
    _check_finite_tree(top, "")
    _keys(top, "", _TOP_KEYS)
    name = _name(top["name"], "name") if "name" in top else default_name
    description = _str(top["description"], "description") if "description" in top else ""

    if "movers" not in top:
        raise _Bad("movers", "missing: a scenario needs at least one [[movers]] table")
    raw_movers = _array(top["movers"], "movers", 0, LIMITS["movers"], item="movers",
                        limit="the movers limit")
    if not raw_movers:
        raise _Bad("movers", "a scenario needs at least one mover, got none")
    names: dict[str, str] = {}

    def claim(nm: str, path: str) -> None:
        if nm in names:
            raise _Bad(path, f"duplicate name {nm!r} (already used by {names[nm]})")
        names[nm] = path.removesuffix(".name")

    movers = []
    for i, m in enumerate(raw_movers):
        mover = _mover(m, f"movers[{i}]")
        claim(mover.name, f"movers[{i}].name")
        movers.append(mover)

    obstacles = []
    if "obstacles" in top:
        raw = _array(top["obstacles"], "obstacles", 0, LIMITS["obstacles"], item="obstacles",
                     limit="the obstacles limit")
        for i, o in enumerate(raw):
            path = f"obstacles[{i}]"
            t = _table(o, path)
            if "name" not in t:
                raise _Bad(f"{path}.name", "missing (required)")
            nm = _name(t["name"], f"{path}.name")
            shape = _shape(t, path, OBSTACLE_TYPES, ("name",), "obstacle")
            claim(nm, f"{path}.name")
            obstacles.append(Obstacle(nm, shape))
        _check_pieces(obstacles)

    props = []
    if "props" in top:
        raw = _array(top["props"], "props", 0, LIMITS["props"], item="props",
                     limit="the props limit")
        for i, p in enumerate(raw):
            prop = _prop(p, f"props[{i}]")
            claim(prop.name, f"props[{i}].name")
            props.append(prop)

    playback = _playback(top["playback"]) if "playback" in top else Playback()
    study = _study(top["study"], movers) if "study" in top else None
    optimize = _optimize(top["optimize"], movers) if "optimize" in top else None
    return Scenario(
        name=name,
        movers=tuple(movers),
        obstacles=tuple(obstacles),
        props=tuple(props),
        playback=playback,
        description=description,
        study=study,
        optimize=optimize,
        source=source,
    )


def _mover(value, path: str) -> Mover:
    t = _table(value, path)
    _keys(t, path, _MOVER_KEYS, ("name", "body", "poses"), what="a mover")
    name = _name(t["name"], f"{path}.name")
    bpath = f"{path}.body"
    body = _shape(_table(t["body"], bpath), bpath, BODY_TYPES, (), "body")

    ppath = f"{path}.poses"
    raw = _array(t["poses"], ppath, 2, LIMITS["control_poses"], item="control poses",
                 limit="the control-poses limit per mover")
    poses = []
    for j, p in enumerate(raw):
        pj = f"{ppath}[{j}]"
        if not isinstance(p, list | tuple) or len(p) != 3:
            raise _Bad(pj, f"must be [x, y, theta] (3 numbers, theta in degrees), got {_got(p)}")
        x, y, th = (_num(v, f"{pj}[{k}]") for k, v in enumerate(p))
        poses.append((x, y, math.radians(th)))
    n = len(poses)

    if "weights" in t:
        wpath = f"{path}.weights"
        w = t["weights"]
        if not isinstance(w, list | tuple):
            raise _Bad(wpath, f"must be an array of {n} numbers, got {_got(w)}")
        if len(w) != n:
            raise _Bad(wpath, f"expected {n} weights (one per control pose), got {len(w)}")
        weights = tuple(_positive(v, f"{wpath}[{k}]") for k, v in enumerate(w))
    else:
        weights = (1.0,) * n

    e = _e(t["e"], f"{path}.e") if "e" in t else None
    frame = _choice(t["frame"], f"{path}.frame", FRAMES, "frame") if "frame" in t else "start"
    samples = 101
    if "samples" in t:
        samples = _int(t["samples"], f"{path}.samples", 2, LIMITS["samples"],
                       "the samples limit per mover")
    mover = Mover(name, body, tuple(poses), weights, e, frame, samples)
    _check_motion(mover, path)
    return mover


def _e(value, path: str) -> float:
    x = _num(value, path)
    if x > 1:
        raise _Bad(path, f"must be in (0, 1], got {_got(value)}; e = b/a > 1 means the axes "
                         f"are swapped (use e = {1 / x:.6g} with the major axis as U)")
    if not x > 0:
        raise _Bad(path, f"must be in (0, 1], got {_got(value)}")
    return check_e(x)


def _body_ellipse(mover: Mover, path: str) -> geometry.InertiaEllipse:
    verts = _outline(mover.body, f"{path}.body")
    try:
        return geometry.inertia_ellipse(verts)
    except ValueError as exc:
        raise _Bad(f"{path}.body", f"degenerate body: {exc}") from None


def _principal(mover: Mover, path: str) -> tuple[np.ndarray, float]:
    """The mover's control poses in its principal frame, and its default e."""
    ell = _body_ellipse(mover, path)
    return compose(mover.poses_array, ell.offset), ell.e


def _motion_problem(principal, e, weights, frame, samples) -> str | None:
    """None if the motion can be evaluated everywhere, else what goes wrong."""
    s = np.linspace(0.0, 1.0, max(samples, DENOMINATOR_SAMPLES))
    try:
        out = casteljau(principal, s, e=e, weights=weights, frame=frame)
    except DenominatorError as exc:
        return exc.message
    except ValueError as exc:
        return f"cannot evaluate the motion: {exc}"
    if not np.all(np.isfinite(out)):
        return "the motion is not finite everywhere (numbers too large or too small)"
    return None


def _check_motion(mover: Mover, path: str) -> None:
    principal, e_body = _principal(mover, path)
    e = e_body if mover.e is None else mover.e
    if not 0 < e <= 1:  # pragma: no cover - geometry guarantees it
        raise _Bad(f"{path}.body", f"its inertia ellipse gives e = {e!r}, outside (0, 1]")
    problem = _motion_problem(principal, e, mover.weights, mover.frame, mover.samples)
    if problem:
        raise _Bad(f"{path}.weights", problem)


def _prop(value, path: str) -> Prop:
    t = _table(value, path)
    if "name" not in t:
        raise _Bad(f"{path}.name", "missing (required)")
    name = _name(t["name"], f"{path}.name")
    shape = _shape(t, path, PROP_TYPES, ("name", "mass", "friction", "elasticity"), "prop")
    mass = _positive(t["mass"], f"{path}.mass") if "mass" in t else 1.0
    friction = _nonneg(t["friction"], f"{path}.friction") if "friction" in t else 0.6
    elasticity = 0.0
    if "elasticity" in t:
        elasticity = _nonneg(t["elasticity"], f"{path}.elasticity")
        if elasticity > 1:
            raise _Bad(f"{path}.elasticity", f"must be in [0, 1], got {_got(t['elasticity'])}")
    return Prop(name, shape, mass, friction, elasticity)


def _pieces(shape) -> int:
    if isinstance(shape, PolygonShape):
        if geometry.is_convex(shape.vertices):
            return 1
        return len(geometry.convex_pieces(shape.vertices))
    return 1


def _check_pieces(obstacles) -> None:
    limit = LIMITS["convex_pieces"]
    # A simple polygon with M vertices has at most M - 2 convex pieces.
    bound = sum(max(1, len(o.shape.vertices) - 2) if isinstance(o.shape, PolygonShape) else 1
                for o in obstacles)
    if bound <= limit:
        return
    total = 0
    for i, o in enumerate(obstacles):
        total += _pieces(o.shape)
        if total > limit:
            raise _Bad(
                f"obstacles[{i}]",
                f"the obstacles split into more than {limit} convex pieces (the convex-pieces "
                f"limit for one space); simplify the polygons",
            )


def _playback(value) -> Playback:
    t = _table(value, "playback")
    _keys(t, "playback", _PLAYBACK_KEYS, what="[playback]")
    pb = Playback()
    duration = _positive(t["duration"], "playback.duration") if "duration" in t else pb.duration
    steps = None
    if "steps" in t:
        steps = _int(t["steps"], "playback.steps", 1, LIMITS["steps"], "the steps limit")
    tolerance = pb.tolerance
    if "tolerance" in t:
        tolerance = _num(t["tolerance"], "playback.tolerance")
        if not 0 < tolerance < 1:
            raise _Bad("playback.tolerance",
                       f"must be > 0 and < 1 (relative to the mover's size), "
                       f"got {_got(t['tolerance'])}")
        if tolerance < MIN_TOLERANCE:
            raise _Bad("playback.tolerance",
                       f"must be at least {MIN_TOLERANCE:g} (relative to the mover's size), "
                       f"got {_got(t['tolerance'])}")
    gravity = _point(t["gravity"], "playback.gravity") if "gravity" in t else pb.gravity
    return Playback(duration, steps, tolerance, gravity)


def _which_mover(t: dict, path: str, movers) -> Mover:
    names = [m.name for m in movers]
    if "mover" in t:
        nm = _str(t["mover"], f"{path}.mover")
        if nm not in names:
            raise _Bad(f"{path}.mover",
                       f"no mover named {nm!r}; movers: {', '.join(names)}{_suggest(nm, names)}")
        return movers[names.index(nm)]
    if len(movers) > 1:
        raise _Bad(f"{path}.mover",
                   f"missing: required when there are several movers ({', '.join(names)})")
    return movers[0]


def _study(value, movers) -> Study:
    t = _table(value, "study")
    _keys(t, "study", _STUDY_KEYS, what="[study]")
    mover = _which_mover(t, "study", movers)
    mi = movers.index(mover)
    n = len(mover.poses)
    es: tuple[float, ...] = ()
    if "e" in t:
        raw = _array(t["e"], "study.e", 1, 64, item="values")
        es = tuple(_e(v, f"study.e[{k}]") for k, v in enumerate(raw))
    weights: tuple[tuple[float, ...], ...] = ()
    if "weights" in t:
        raw = _array(t["weights"], "study.weights", 1, 64, item="weight lists")
        rows = []
        for j, row in enumerate(raw):
            rp = f"study.weights[{j}]"
            if not isinstance(row, list | tuple):
                raise _Bad(rp, f"must be an array of {n} weights, got {_got(row)}")
            if len(row) != n:
                raise _Bad(rp, f"expected {n} weights (mover {mover.name!r} has {n} control "
                               f"poses), got {len(row)}")
            rows.append(tuple(_positive(v, f"{rp}[{k}]") for k, v in enumerate(row)))
        weights = tuple(rows)
    if "frame" in t and "frames" in t:
        raise _Bad("study.frames", "give either frame or frames, not both")
    frames: tuple[str, ...] = ()
    if "frame" in t:
        frames = (_choice(t["frame"], "study.frame", FRAMES, "frame"),)
    elif "frames" in t:
        raw = _array(t["frames"], "study.frames", 1, len(FRAMES), item="frames")
        frames = tuple(_choice(v, f"study.frames[{k}]", FRAMES, "frame")
                       for k, v in enumerate(raw))
        if len(set(frames)) != len(frames):
            raise _Bad("study.frames", f"lists a frame twice: {list(frames)}")
    if not (es or weights or frames):
        raise _Bad("study", "nothing to study: give e, weights or frame(s)")
    count = max(len(es), 1) * max(len(weights), 1) * max(len(frames), 1)
    if count > MAX_STUDY:
        raise _Bad("study", f"describes {count} motions, more than the limit of {MAX_STUDY}")

    # Every motion of the grid must be evaluable.
    principal, e_body = _principal(mover, f"movers[{mi}]")
    e_default = e_body if mover.e is None else mover.e
    for k, e in enumerate(es or (e_default,)):
        for j, w in enumerate(weights or (mover.weights,)):
            for f in frames or (mover.frame,):
                problem = _motion_problem(principal, e, w, f, mover.samples)
                if problem:
                    field = (f"study.weights[{j}]" if weights else
                             f"study.e[{k}]" if es else "study.frames")
                    raise _Bad(field, f"with e = {e!r}, weights = {list(w)}, frame = {f!r}: "
                                      f"{problem}")
    return Study(es, weights, frames, t.get("mover"))


def _optimize(value, movers) -> Optimize:
    t = _table(value, "optimize")
    _keys(t, "optimize", _OPTIMIZE_KEYS, ("vary",), what="[optimize]")
    mover = _which_mover(t, "optimize", movers)
    opt = Optimize()
    objective = opt.objective
    if "objective" in t:
        objective = _choice(t["objective"], "optimize.objective", OBJECTIVES, "objective")
    clearance = _nonneg(t["clearance"], "optimize.clearance") if "clearance" in t else 0.0
    budget = opt.budget
    if "budget" in t:
        budget = _int(t["budget"], "optimize.budget", 1, MAX_BUDGET, "the budget limit")
    seed = _int(t["seed"], "optimize.seed", 0, 2**63 - 1) if "seed" in t else opt.seed

    vpath = "optimize.vary"
    vary = _table(t["vary"], vpath)
    n = len(mover.poses)
    weights = e = None
    poses = []
    for k, v in vary.items():
        kp = _key(vpath, k)
        if k == "weights":
            if isinstance(v, bool):
                weights = DEFAULT_WEIGHT_RANGE if v else None
            else:
                weights = _range(v, kp, lo_min=0.0, open_lo=True, hi_max=MAX_ABS)
        elif k == "e":
            e = _range(v, kp, lo_min=0.0, open_lo=True, hi_max=1.0)
        elif m := _VARY_POSE_RE.fullmatch(k):
            idx = int(m.group(1))
            if idx >= n:
                raise _Bad(kp, f"no control pose {idx}: mover {mover.name!r} has poses "
                               f"0..{n - 1}")
            pt = _table(v, kp)
            _keys(pt, kp, _VARY_POSE_KEYS, what="a varied pose")
            if not pt:
                raise _Bad(kp, "give at least one of x, y, theta")
            x = _range(pt["x"], f"{kp}.x") if "x" in pt else None
            y = _range(pt["y"], f"{kp}.y") if "y" in pt else None
            th = None
            if "theta" in pt:
                lo, hi = _range(pt["theta"], f"{kp}.theta")
                th = (math.radians(lo), math.radians(hi))
            poses.append(VaryPose(idx, x, y, th))
        else:
            msg = "unknown key; allowed: weights, e, \"poses[i]\" (quoted, i a control index)"
            if k.startswith(("pose", "Pose")) or _suggest(k, ("poses[0]",)):
                msg += "; write it as \"poses[1]\" = { x = [lo, hi] }"
            else:
                msg += _suggest(k, ("weights", "e"))
            raise _Bad(kp, msg)
    if weights is None and e is None and not poses:
        raise _Bad(vpath, 'nothing to vary: give weights, e or "poses[i]"')
    poses.sort(key=lambda vp: vp.index)
    return Optimize(
        mover=t.get("mover"),
        weights=weights,
        e=e,
        poses=tuple(poses),
        objective=objective,
        clearance=clearance,
        budget=budget,
        seed=seed,
    )


# --------------------------------------------------------------------------- writing


def _toml_string(s: str) -> str:
    out = ['"']
    for ch in s:
        code = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch in "\b\t\n\f\r":
            out.append({"\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}[ch])
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04x}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _toml_key(k: str) -> str:
    return k if _BARE_KEY_RE.fullmatch(k) else _toml_string(k)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write a non-finite number {v}")
        return repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        if not v:
            return "{}"
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} as TOML")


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


def _placed(d: dict, shape) -> dict:
    """Add a box's or ellipse's center and angle to ``d`` where they are not the default."""
    if tuple(shape.center) != (0.0, 0.0):
        d["center"] = [float(c) for c in shape.center]
    if shape.angle != 0.0:
        d["angle"] = _degrees(shape.angle)
    return d


def _shape_dict(shape) -> dict:
    if isinstance(shape, Box):
        return _placed({"type": "box", "size": [float(shape.size[0]), float(shape.size[1])]},
                       shape)
    if isinstance(shape, PolygonShape):
        return {"type": "polygon", "vertices": [[float(x), float(y)] for x, y in shape.vertices]}
    if isinstance(shape, Ellipse):
        d = {"type": "ellipse", "a": float(shape.a), "b": float(shape.b)}
        if shape.segments != 64:
            d["segments"] = int(shape.segments)
        return _placed(d, shape)
    if isinstance(shape, Circle):
        return {"type": "circle", "center": [float(c) for c in shape.center],
                "radius": float(shape.radius)}
    if isinstance(shape, Segment):
        d = {"type": "segment", "a": [float(c) for c in shape.a],
             "b": [float(c) for c in shape.b]}
        if shape.radius != 0.0:
            d["radius"] = float(shape.radius)
        return d
    raise TypeError(f"not a model shape: {shape!r}")


def _lines(table: dict) -> list[str]:
    return [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items()]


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
    """
    sc = scenario
    out = _lines({"name": sc.name})
    if sc.description:
        out += _lines({"description": sc.description})
    for m in sc.movers:
        d = {
            "name": m.name,
            "body": _shape_dict(m.body),
            "poses": [[float(x), float(y), _degrees(th)] for x, y, th in m.poses],
            "weights": [float(w) for w in m.weights],
        }
        if m.e is not None:
            d["e"] = float(m.e)
        d["frame"] = m.frame
        d["samples"] = int(m.samples)
        out += ["", "[[movers]]", *_lines(d)]
    for o in sc.obstacles:
        out += ["", "[[obstacles]]", *_lines({"name": o.name, **_shape_dict(o.shape)})]
    for p in sc.props:
        d = {"name": p.name, **_shape_dict(p.shape), "mass": float(p.mass),
             "friction": float(p.friction), "elasticity": float(p.elasticity)}
        out += ["", "[[props]]", *_lines(d)]
    pb = sc.playback
    d = {"duration": float(pb.duration)}
    if pb.steps is not None:
        d["steps"] = int(pb.steps)
    d["tolerance"] = float(pb.tolerance)
    d["gravity"] = [float(g) for g in pb.gravity]
    out += ["", "[playback]", *_lines(d)]
    if sc.study is not None:
        st = sc.study
        d = {}
        if st.mover is not None:
            d["mover"] = st.mover
        if st.e:
            d["e"] = [float(e) for e in st.e]
        if st.weights:
            d["weights"] = [[float(w) for w in row] for row in st.weights]
        if st.frames:
            d["frames"] = list(st.frames)
        out += ["", "[study]", *_lines(d)]
    if sc.optimize is not None:
        op = sc.optimize
        d = {}
        if op.mover is not None:
            d["mover"] = op.mover
        d.update(objective=op.objective, clearance=float(op.clearance), budget=int(op.budget),
                 seed=int(op.seed))
        out += ["", "[optimize]", *_lines(d)]
        vary: dict = {}
        if op.weights is not None:
            vary["weights"] = [float(op.weights[0]), float(op.weights[1])]
        if op.e is not None:
            vary["e"] = [float(op.e[0]), float(op.e[1])]
        for vp in op.poses:
            entry = {}
            if vp.x is not None:
                entry["x"] = [float(vp.x[0]), float(vp.x[1])]
            if vp.y is not None:
                entry["y"] = [float(vp.y[0]), float(vp.y[1])]
            if vp.theta is not None:
                entry["theta"] = [_degrees(vp.theta[0]), _degrees(vp.theta[1])]
            vary[f"poses[{vp.index}]"] = entry
        out += ["", "[optimize.vary]", *_lines(vary)]
    return "\n".join(out) + "\n"

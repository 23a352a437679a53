"""Loading scenario files: strict TOML into :class:`shapemotion.model.Scenario`.

Loading is strict: an unknown key, a value of the wrong type (a boolean is not a
number), NaN or infinity, a value out of range or over a resource limit, a bad
polygon, a duplicate name or a motion whose rational denominator vanishes each
raise :class:`~shapemotion.errors.ScenarioError`, naming the file and the exact
field, for example ``scenarios/x.toml: movers[0].weights[1]: must be > 0, got -1``.
Nothing else is ever raised for bad content.

This is the boundary: every shape is validated here, once, and every body's
principal frame and convex pieces are computed here, once
(:func:`shapemotion.geometry.body_frame` caches them for the run). The keys of each
table come from :mod:`shapemotion.scenario.keys`; the ``[playback]``, ``[study]`` and
``[optimize]`` tables are read by :mod:`shapemotion.scenario.tables`, and ``[family]``
by :mod:`shapemotion.scenario.family`.
"""

from __future__ import annotations

import functools
import os
import re
import tomllib
from pathlib import Path

import numpy as np

from shapemotion import geometry
from shapemotion.errors import ScenarioError
from shapemotion.model import (
    LIMITS,
    WORLD_TYPES,
    Box,
    Circle,
    Ellipse,
    Mover,
    Obstacle,
    Playback,
    PolygonShape,
    Prop,
    Scenario,
    Segment,
)
from shapemotion.motion.bspline import check_knots
from shapemotion.scenario import keys
from shapemotion.scenario.family import family_table
from shapemotion.scenario.fields import (
    Bad,
    angle,
    array,
    as_table,
    check_finite,
    check_keys,
    choice,
    got,
    integer,
    name_text,
    nonneg,
    num,
    point,
    positive,
    scoped,
    string,
    suggest,
)
from shapemotion.scenario.plan_table import plan_table
from shapemotion.scenario.preflight import mover_problem
from shapemotion.scenario.tables import e_value, optimize_table, playback_table, study_table
from shapemotion.scenario.worlds import world_obstacles

__all__ = ["load_scenario", "scenario_from_dict"]

_TOP_KEYS = keys.names(keys.TOP)
_MOVER_KEYS = keys.names(keys.MOVER)
_PROP_KEYS = keys.names(keys.PROP_EXTRA)
_OBSTACLE_KEYS = keys.names(keys.OBSTACLE_EXTRA)


# --------------------------------------------------------------------------- files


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
    text = _read_text(p, file)
    _prescan(text, file)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(file, None, f"invalid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(file, None, "invalid TOML: nested too deeply") from None
    return _from_dict(data, file, default_name=p.stem, source=file)


def _read_text(p: Path, file: str) -> str:
    """The file's text: at most the file-size limit, UTF-8, without a byte order mark."""
    limit = LIMITS["file_bytes"]
    try:
        if p.is_dir():
            raise ScenarioError(file, None, "is a directory, not a scenario file")
        with p.open("rb") as fh:
            raw = fh.read(limit + 1)
    except ScenarioError:  # a ValueError too: not to be caught as a bad path below
        raise
    except FileNotFoundError:
        raise ScenarioError(file, None, "no such file") from None
    except IsADirectoryError:
        raise ScenarioError(file, None, "is a directory, not a scenario file") from None
    except OSError as exc:
        raise ScenarioError(file, None, f"cannot read: {exc.strerror or exc}") from None
    except ValueError as exc:  # e.g. an embedded NUL character in the path
        raise ScenarioError(repr(file), None, f"cannot read: {exc}") from None
    if len(raw) > limit:
        raise ScenarioError(file, None, f"larger than the limit of {limit} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ScenarioError(
            file,
            None,
            f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line}, column {col} "
            f"({exc.reason}); save the file as UTF-8",
        ) from None
    return text.removeprefix("\ufeff")


def _next_header(text: str, start: int) -> int:
    """Where the next table header line (``[name]``, ``[[name]]``) starts, or the text's end.

    A line starting with ``[`` and then a digit or sign is an array element, not a header.
    """
    pos = text.find("\n[", start)
    while pos >= 0:
        after = text[pos + 2 : pos + 3]
        if after == "[" or after.isalpha() or after in "\"'_-":
            return pos
        pos = text.find("\n[", pos + 2)
    return len(text)


@functools.cache
def _spaced_header(kind: str) -> re.Pattern:
    """``[[kind]]`` written with inner spaces or a quoted key, as TOML allows; the plain form
    is excluded, since str.count finds it faster (a 58 MB file: 0.2 s against 1.4 s)."""
    return re.compile(rf"""\[\[(?!{kind}\]\])[ \t]*(?:{kind}|"{kind}"|'{kind}')[ \t]*\]\]""")


def _prescan(text: str, file: str) -> None:
    """Refuse too many movers, obstacles or props before parsing (issue 13, item 7).

    Parsing a 58 MB file of 10^6 obstacles takes tomllib half a minute and a gigabyte
    before the obstacles limit could refuse them. Counting is cheap (plain substring
    counts, no regular expression over the whole text): each entry is either an
    ``[[obstacles]]`` header or an inline table ``{`` inside an ``obstacles = [...]``
    array, which ends before the next header. Braces or headers inside strings could
    only make a count too high, so only a file with more such strings than the limit
    itself could be refused wrongly. Headers with inner spaces or a quoted key
    (``[[ obstacles ]]``, ``[["obstacles"]]``) count too.
    """
    for kind in ("movers", "obstacles", "props"):
        limit = LIMITS[kind]
        # a header may hold spaces and quotes inside its brackets: [[ obstacles ]], [["props"]]
        count = text.count(f"[[{kind}]]") + len(_spaced_header(kind).findall(text))
        how = f"[[{kind}]] tables"
        if count <= limit and (f"{kind} =" in text or f"{kind}=" in text):
            m = re.search(rf"^[ \t]*{kind}[ \t]*=[ \t]*\[", text, re.MULTILINE)
            if m:
                count = text.count("{", m.end(), _next_header(text, m.end()))
                how = "inline tables"
        if count > limit:
            raise ScenarioError(
                file,
                kind,
                f"at most {limit} {kind} allowed (the {kind} limit), the file has {count} {how}",
            )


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
    except Bad as bad:
        raise ScenarioError(file, bad.field, bad.message) from None
    except RecursionError:
        raise ScenarioError(file, None, "nested too deeply") from None


def _shape(table: dict, path: str, role: str, extra=()):
    """Build a model shape from a table with ``type`` and the shape's keys.

    ``role`` is ``"body"``, ``"obstacle"`` or ``"prop"`` (:data:`keys.ROLES` says which
    types each allows); ``extra`` are the other keys the table may hold.
    """
    types = keys.ROLES[role]
    tpath = scoped(path, "type")
    if "type" not in table:
        raise Bad(tpath, f"missing (required); one of {', '.join(types)}")
    typ = string(table["type"], tpath)
    if typ not in types:
        hint = suggest(typ, types)
        if role == "body" and typ in ("circle", "segment"):
            hint = (
                " (a circle's motion does not depend on its shape; use an ellipse with a = b)"
                if typ == "circle"
                else " (a segment has no area)"
            )
        raise Bad(tpath, f"unknown {role} type {typ!r}; allowed: {', '.join(types)}{hint}")
    spec = keys.SHAPES[typ]
    check_keys(
        table,
        path,
        ("type", *keys.names(spec), *extra),
        keys.required(spec),
        what=f"{'an' if typ[0] in 'aeiou' else 'a'} {typ} {role}",
    )
    shape = _SHAPE_READERS[typ](table, path)
    if typ in ("box", "ellipse", "circle"):
        _outline(shape, path)
    return shape


def _center(t: dict, path: str) -> tuple[float, float]:
    return point(t["center"], scoped(path, "center")) if "center" in t else (0.0, 0.0)


def _angle(t: dict, path: str) -> float:
    return angle(t["angle"], scoped(path, "angle")) if "angle" in t else 0.0


def _box(t: dict, path: str) -> Box:
    size = point(t["size"], scoped(path, "size"))
    for i, v in enumerate(size):
        if not v > 0:
            raise Bad(f"{scoped(path, 'size')}[{i}]", f"must be > 0, got {got(t['size'][i])}")
    return Box(size, _center(t, path), _angle(t, path))


def _polygon(t: dict, path: str) -> PolygonShape:
    vpath = scoped(path, "vertices")
    raw = array(
        t["vertices"],
        vpath,
        3,
        LIMITS["vertices"],
        item="vertices",
        limit="the vertices limit per polygon",
    )
    verts = tuple(point(v, f"{vpath}[{i}]") for i, v in enumerate(raw))
    shape = PolygonShape(verts)
    try:
        geometry.outline(shape)  # validates it (once: the outline is cached for the run)
    except ValueError as exc:
        raise _split(exc, vpath, "PolygonShape.vertices") from None
    return shape


def _ellipse(t: dict, path: str) -> Ellipse:
    a = positive(t["a"], scoped(path, "a"))
    b = positive(t["b"], scoped(path, "b"))
    segs = Ellipse.__dataclass_fields__["segments"].default
    if "segments" in t:
        segs = integer(
            t["segments"], scoped(path, "segments"), 3, LIMITS["segments"], "the segments limit"
        )
    return Ellipse(a, b, segs, _center(t, path), _angle(t, path))


def _circle(t: dict, path: str) -> Circle:
    return Circle(_center(t, path), positive(t["radius"], scoped(path, "radius")))


def _segment(t: dict, path: str) -> Segment:
    a = point(t["a"], scoped(path, "a"))
    b = point(t["b"], scoped(path, "b"))
    r = nonneg(t["radius"], scoped(path, "radius")) if "radius" in t else 0.0
    if a == b and r == 0:
        raise Bad(path, "a segment needs a != b or a radius > 0 (it has no extent)")
    return Segment(a, b, r)


_SHAPE_READERS = {
    "box": _box,
    "polygon": _polygon,
    "ellipse": _ellipse,
    "circle": _circle,
    "segment": _segment,
}


def _split(exc: Exception, path: str, name: str) -> Bad:
    """Turn a ``"name: message"`` ValueError from geometry into a Bad at ``path``."""
    text = str(exc)
    head, sep, tail = text.partition(": ")
    if sep and head.startswith(name):
        return Bad(path + head.removeprefix(name), tail)
    return Bad(path, text)


def _outline(shape, path: str) -> np.ndarray:
    try:
        return geometry.outline(shape)
    except ValueError as exc:
        raise Bad(path, f"degenerate shape: {exc}") from None


# --------------------------------------------------------------------------- scenario parts


class _Names:
    """Names must be unique across movers, obstacles and props together."""

    def __init__(self):
        self.seen: dict[str, str] = {}

    def claim(self, nm: str, path: str) -> None:
        if nm in self.seen:
            raise Bad(path, f"duplicate name {nm!r} (already used by {self.seen[nm]})")
        self.seen[nm] = path.removesuffix(".name")


def _scenario(data, default_name: str, source: str | None) -> Scenario:
    top = as_table(data, "")
    check_finite(top, "")
    check_keys(top, "", _TOP_KEYS)
    name = name_text(top["name"], "name") if "name" in top else default_name
    description = string(top["description"], "description") if "description" in top else ""
    if "movers" not in top:
        raise Bad("movers", "missing: a scenario needs at least one [[movers]] table")
    names = _Names()
    movers = _entries(top, "movers", _mover, names)
    if not movers:
        raise Bad("movers", "a scenario needs at least one mover, got none")
    base = Path(source).parent if source else Path.cwd()  # world files are found from here
    obstacles = _entries(top, "obstacles", functools.partial(_obstacle, base=base), names)
    if len(obstacles) > LIMITS["obstacles"]:
        raise Bad(
            "obstacles",
            f"the obstacles and world files give {len(obstacles)} obstacles; the limit is "
            f"{LIMITS['obstacles']}",
        )
    _check_pieces(obstacles)
    props = _entries(top, "props", _prop, names)
    playback = playback_table(top["playback"]) if "playback" in top else Playback()
    study = study_table(top["study"], movers) if "study" in top else None
    optimize = optimize_table(top["optimize"], movers) if "optimize" in top else None
    plan = plan_table(top["plan"], movers) if "plan" in top else None
    scenario = Scenario(
        name=name,
        movers=tuple(movers),
        obstacles=tuple(obstacles),
        props=tuple(props),
        playback=playback,
        description=description,
        study=study,
        optimize=optimize,
        source=source,
        plan=plan,
    )
    if "family" in top:  # checked here too, so that `check` and `run` refuse a bad one
        family_table(top["family"], scenario)
    return scenario


def _entries(top: dict, kind: str, read, names: _Names) -> list:
    """The entries of ``[[kind]]``: the count is checked before any entry is read."""
    if kind not in top:
        return []
    raw = array(top[kind], kind, 0, LIMITS[kind], item=kind, limit=f"the {kind} limit")
    out = []
    for i, entry in enumerate(raw):
        item = read(entry, f"{kind}[{i}]")
        for it in item if isinstance(item, list) else [item]:  # a world file gives many
            names.claim(it.name, f"{kind}[{i}].name")
            out.append(it)
    return out


def _mover(value, path: str) -> Mover:
    t = as_table(value, path)
    check_keys(t, path, _MOVER_KEYS, keys.required(keys.MOVER), what="a mover")
    name = name_text(t["name"], f"{path}.name")
    bpath = f"{path}.body"
    body = _shape(as_table(t["body"], bpath), bpath, "body")
    poses = _poses(t["poses"], f"{path}.poses")
    n = len(poses)
    if "weights" in t:
        wpath = f"{path}.weights"
        w = t["weights"]
        if not isinstance(w, list | tuple):
            raise Bad(wpath, f"must be an array of {n} numbers, got {got(w)}")
        if len(w) != n:
            raise Bad(wpath, f"expected {n} weights (one per control pose), got {len(w)}")
        weights = tuple(positive(v, f"{wpath}[{k}]") for k, v in enumerate(w))
    else:
        weights = (1.0,) * n
    e = e_value(t["e"], f"{path}.e") if "e" in t else None
    frame = Mover.__dataclass_fields__["frame"].default
    if "frame" in t:
        frame = choice(t["frame"], f"{path}.frame", keys.FRAME["enum"], "frame")
    samples = Mover.__dataclass_fields__["samples"].default
    if "samples" in t:
        samples = integer(
            t["samples"], f"{path}.samples", 2, LIMITS["samples"], "the samples limit per mover"
        )
    kind, degree, knots = _motion_kind(t, path, n)
    mover = Mover(name, body, poses, weights, e, frame, samples, kind, degree, knots)
    _check_motion(mover, path)
    return mover


def _motion_kind(t: dict, path: str, n: int):
    """``motion``, ``degree`` and ``knots`` of a mover with ``n`` poses, checked together."""
    kind = Mover.__dataclass_fields__["motion"].default
    if "motion" in t:
        kind = choice(t["motion"], f"{path}.motion", keys.MOTION_KINDS, "motion")
    for key in ("degree", "knots"):
        if key in t and kind != "bspline":
            raise Bad(
                f"{path}.{key}",
                f'only a "bspline" motion has {key}; this mover\'s motion is {kind!r}',
            )
    if kind == "through" and "weights" in t and any(float(w) != 1.0 for w in t["weights"]):
        raise Bad(
            f"{path}.weights",
            'motion "through" has no weights (its poses are '
            "keyframes the body passes through); leave them out",
        )
    if kind != "bspline":
        return kind, None, None
    degree = None
    if "degree" in t:
        degree = integer(t["degree"], f"{path}.degree", 1, LIMITS["control_poses"] - 1)
    p = 3 if degree is None else degree
    if n < p + 1:
        raise Bad(
            f"{path}.poses",
            f"a degree-{p} B-spline needs at least {p + 1} control "
            f"poses, got {n}" + ("" if degree is not None else " (degree defaults to 3)"),
        )
    knots = None
    if "knots" in t:
        kpath = f"{path}.knots"
        raw = array(t["knots"], kpath, item="knots")
        values = tuple(num(v, f"{kpath}[{i}]") for i, v in enumerate(raw))
        try:
            check_knots(values, n, p, kpath)
        except ValueError as exc:
            raise _split(exc, kpath, kpath) from None
        knots = values
    return kind, degree, knots


def _poses(value, ppath: str) -> tuple[tuple[float, float, float], ...]:
    raw = array(
        value,
        ppath,
        2,
        LIMITS["control_poses"],
        item="control poses",
        limit="the control-poses limit per mover",
    )
    poses = []
    for j, p in enumerate(raw):
        pj = f"{ppath}[{j}]"
        if not isinstance(p, list | tuple) or len(p) != 3:
            raise Bad(pj, f"must be [x, y, theta] (3 numbers, theta in degrees), got {got(p)}")
        poses.append((num(p[0], f"{pj}[0]"), num(p[1], f"{pj}[1]"), angle(p[2], f"{pj}[2]")))
    return tuple(poses)


def _check_motion(mover: Mover, path: str) -> None:
    """The body's principal frame (computed once, cached) and the denominator preflight."""
    try:
        geometry.body_frame(mover.body)
    except ValueError as exc:
        raise Bad(f"{path}.body", f"degenerate body: {exc}") from None
    problem = mover_problem(mover)
    if problem:
        # through has no weights: its keyframes (and their tangents) are what fails
        raise Bad(f"{path}.{'poses' if mover.motion == 'through' else 'weights'}", problem)


def _obstacle(value, path: str, base: Path) -> Obstacle | list[Obstacle]:
    t = as_table(value, path)
    if "name" not in t:
        raise Bad(f"{path}.name", "missing (required)")
    nm = name_text(t["name"], f"{path}.name")
    if t.get("type") in WORLD_TYPES:
        return world_obstacles(t, path, nm, base)
    return Obstacle(nm, _shape(t, path, "obstacle", _OBSTACLE_KEYS))


def _prop(value, path: str) -> Prop:
    t = as_table(value, path)
    if "name" not in t:
        raise Bad(f"{path}.name", "missing (required)")
    name = name_text(t["name"], f"{path}.name")
    shape = _shape(t, path, "prop", _PROP_KEYS)
    d = {k.name: k.default for k in keys.PROP_EXTRA}
    mass = positive(t["mass"], f"{path}.mass") if "mass" in t else d["mass"]
    friction = nonneg(t["friction"], f"{path}.friction") if "friction" in t else d["friction"]
    elasticity = d["elasticity"]
    if "elasticity" in t:
        elasticity = nonneg(t["elasticity"], f"{path}.elasticity")
        if elasticity > 1:
            raise Bad(f"{path}.elasticity", f"must be in [0, 1], got {got(t['elasticity'])}")
    return Prop(name, shape, mass, friction, elasticity)


def _check_pieces(obstacles) -> None:
    limit = LIMITS["convex_pieces"]
    # A simple polygon with M vertices has at most M - 2 convex pieces.
    bound = sum(geometry.piece_bound(o.shape) for o in obstacles)
    if bound <= limit:
        return
    total = 0
    for i, o in enumerate(obstacles):
        total += geometry.piece_count(o.shape)
        if total > limit:
            raise Bad(
                f"obstacles[{i}]",
                f"the obstacles split into more than {limit} convex pieces (the convex-pieces "
                f"limit for one space); simplify the polygons",
            )

"""Writing scenario files: :func:`scenario_to_toml`, which loads back to an equal scenario.

The TOML text is written by ``tomli-w`` (a kept library, not our own serializer);
it writes every float with ``repr``, so numbers come back exactly. What is ours is
the mapping from the model to the file's keys (shape defaults left out, angles in
degrees) and :func:`_degrees`, which picks the degrees that convert back to exactly
the same radians.
"""

from __future__ import annotations

import math

import tomli_w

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
    return tomli_w.dumps(scenario_to_dict(scenario))

"""The ``[family]`` table: random scenes around a scenario, for ``shapemotion trials``.

A family is read here, strictly, like every other table (keys from
:mod:`shapemotion.scenario.keys`, messages scoped as
``family.obstacles[0].radius[1]: …``); :mod:`shapemotion.trials` draws the scenes and
runs them. The frozen values below hold ranges as ``(lo, hi)`` pairs, angles in
**degrees** (as written; the scene generator converts them), and the settings in
the order of the paired design: e outermost, then weights, frame and motion.
"""

from __future__ import annotations

import itertools
import re
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

from shapemotion.errors import ScenarioError
from shapemotion.model import FRAMES, LIMITS, MOTIONS, Mover, Scenario
from shapemotion.scenario import keys
from shapemotion.scenario.fields import (
    Bad,
    array,
    as_table,
    check_keys,
    choice,
    got,
    integer,
    nonneg,
    num,
    positive,
    scoped,
)
from shapemotion.scenario.preflight import mover_problem
from shapemotion.scenario.tables import e_value, which_mover

__all__ = [
    "GENERATED_NAME",
    "Family",
    "ObstacleGenerator",
    "Setting",
    "family_table",
    "load_family",
    "setting_mover",
]

#: Names of generated obstacles: ``family-<generator>-<index>``; the file may not use them.
GENERATED_NAME = re.compile(r"family-[0-9]+-[0-9]+")


@dataclass(frozen=True)
class ObstacleGenerator:
    """One ``[[family.obstacles]]`` entry: ranges are ``(lo, hi)``, angles in degrees."""

    type: str
    count: tuple[int, int]
    region: tuple[float, float, float, float]
    radius: tuple[float, float] | None = None
    width: tuple[float, float] | None = None
    height: tuple[float, float] | None = None
    angle: tuple[float, float] = (0.0, 360.0)
    shape: str = "convex"
    vertices: tuple[int, int] = (5, 8)
    inner: tuple[float, float] = (0.4, 0.6)


@dataclass(frozen=True)
class Setting:
    """One combination of ``[family.settings]``; None: the mover's own value.

    ``e`` is a number, ``"body"`` (the body's inertia-ellipse ratio) or None.
    """

    e: float | str | None = None
    weights: tuple[float, ...] | None = None
    frame: str | None = None
    motion: str | None = None

    @property
    def label(self) -> str:
        """``e=body, frame=pair``: the varied values; ``as written`` when none is."""
        parts = []
        if self.e is not None:
            parts.append(f"e={self.e if isinstance(self.e, str) else f'{self.e:g}'}")
        if self.weights is not None:
            parts.append("weights=[" + ", ".join(f"{w:g}" for w in self.weights) + "]")
        if self.frame is not None:
            parts.append(f"frame={self.frame}")
        if self.motion is not None:
            parts.append(f"motion={self.motion}")
        return ", ".join(parts) or "as written"


@dataclass(frozen=True)
class Family:
    """The ``[family]`` table, checked: ``mover`` is the index of the varied mover."""

    scenes: int
    seed: int
    mover: int
    obstacles: tuple[ObstacleGenerator, ...]
    jitter: tuple[float, float, float]
    settings: tuple[Setting, ...]
    varied: tuple[str, ...]  # the settings keys given, in the order e, weights, frame, motion

    @property
    def rows(self) -> int:
        return self.scenes * len(self.settings)


def setting_mover(mover: Mover, setting: Setting) -> Mover:
    """``mover`` with one setting written in (as ``run`` would read it from a file).

    A motion kind other than ``"bspline"`` drops ``degree`` and ``knots``; ``"through"``
    has weights all 1 (the family table refuses other weights for it).
    """
    changes: dict = {}
    if setting.motion is not None and setting.motion != mover.motion:
        changes["motion"] = setting.motion
        if setting.motion != "bspline":
            changes.update(degree=None, knots=None)
        if setting.motion == "through":
            changes["weights"] = (1.0,) * len(mover.poses)
    if setting.e is not None:
        changes["e"] = None if setting.e == "body" else float(setting.e)
    if setting.weights is not None:
        changes["weights"] = tuple(setting.weights)
    if setting.frame is not None:
        changes["frame"] = setting.frame
    return replace(mover, **changes) if changes else mover


# --------------------------------------------------------------------------- reading


def _span(value, path: str, read) -> tuple:
    """A number (lo = hi) or ``[lo, hi]`` with lo <= hi, each read by ``read``."""
    if isinstance(value, list | tuple):
        if len(value) != 2:
            raise Bad(path, f"must be a number or a range [lo, hi], got {got(value)}")
        lo, hi = read(value[0], f"{path}[0]"), read(value[1], f"{path}[1]")
        if lo > hi:
            raise Bad(path, f"need lo <= hi, got [{got(value[0])}, {got(value[1])}]")
        return (lo, hi)
    x = read(value, path)
    return (x, x)


def _int_reader(lo: int, hi: int, limit: str = ""):
    return lambda v, p: integer(v, p, lo, hi, limit)


def _fraction(value, path: str) -> float:
    x = num(value, path)
    if not 0 < x < 1:
        raise Bad(path, f"must be in (0, 1), got {got(value)}")
    return x


def _degrees(value, path: str) -> float:
    x = num(value, path)
    if abs(x) > LIMITS["abs_angle_deg"]:
        raise Bad(path, f"must be at most {LIMITS['abs_angle_deg']:g} degrees, got {got(value)}")
    return x


#: Keys each generated type needs, and the keys it may have.
_NEEDS = {"circle": ("radius",), "box": ("width", "height"), "polygon": ("radius",)}
_ALLOWS = {
    "circle": ("type", "count", "region", "radius"),
    "box": ("type", "count", "region", "width", "height", "angle"),
    "polygon": ("type", "count", "region", "radius", "angle", "shape", "vertices", "inner"),
}


def _region(value, path: str) -> tuple[float, float, float, float]:
    raw = array(value, path, 4, 4, item="numbers (x0, y0, x1, y1)")
    x0, y0, x1, y1 = (num(v, f"{path}[{i}]") for i, v in enumerate(raw))
    if x0 > x1 or y0 > y1:
        raise Bad(path, f"need x0 <= x1 and y0 <= y1, got {got(value)}")
    return (x0, y0, x1, y1)


def _check_type_keys(t: dict, path: str, typ: str) -> None:
    for k in t:
        if k not in _ALLOWS[typ]:
            raise Bad(
                scoped(path, k),
                f"not used by a {typ} generator; its keys: {', '.join(_ALLOWS[typ])}",
            )
    for k in _NEEDS[typ]:
        if k not in t:
            raise Bad(scoped(path, k), f"missing (required for a {typ} generator)")


def _generator(value, path: str) -> ObstacleGenerator:
    t = as_table(value, path)
    check_keys(t, path, keys.names(keys.FAMILY_OBSTACLE), ("type", "region"), "a generator")
    typ = choice(t["type"], scoped(path, "type"), keys.FAMILY_OBSTACLE_TYPES, "type")
    _check_type_keys(t, path, typ)
    d = ObstacleGenerator(typ, (1, 1), _region(t["region"], scoped(path, "region")))
    found: dict = {}
    if "count" in t:
        found["count"] = _span(
            t["count"],
            scoped(path, "count"),
            _int_reader(0, LIMITS["obstacles"], "the obstacles limit"),
        )
    for k in ("radius", "width", "height"):
        if k in t:
            found[k] = _span(t[k], scoped(path, k), positive)
    if "angle" in t:
        found["angle"] = _span(t["angle"], scoped(path, "angle"), _degrees)
    if "shape" in t:
        found["shape"] = choice(
            t["shape"], scoped(path, "shape"), keys.FAMILY_POLYGON_SHAPES, "shape"
        )
    if "vertices" in t:
        found["vertices"] = _span(t["vertices"], scoped(path, "vertices"), _int_reader(3, 64))
    if "inner" in t:
        if found.get("shape", d.shape) != "star":
            raise Bad(scoped(path, "inner"), 'only a shape = "star" polygon has inner vertices')
        found["inner"] = _span(t["inner"], scoped(path, "inner"), _fraction)
    return replace(d, **found)


def _jitter(value) -> tuple[float, float, float]:
    t = as_table(value, "family.jitter")
    check_keys(t, "family.jitter", keys.names(keys.FAMILY_JITTER), what="[family.jitter]")
    if "poses" not in t:
        return (0.0, 0.0, 0.0)
    raw = array(t["poses"], "family.jitter.poses", 3, 3, item="numbers (dx, dy, dtheta)")
    dx, dy, dth = (nonneg(v, f"family.jitter.poses[{i}]") for i, v in enumerate(raw))
    if dth > LIMITS["abs_angle_deg"]:
        raise Bad("family.jitter.poses[2]", f"must be at most {LIMITS['abs_angle_deg']:g} degrees")
    return (dx, dy, dth)


def _unique(values, path: str) -> None:
    seen = set()
    for i, v in enumerate(values):
        if v in seen:
            raise Bad(f"{path}[{i}]", f"lists {v!r} twice")
        seen.add(v)


def _settings_values(t: dict, mover: Mover) -> dict:
    """The lists of ``[family.settings]``, each value checked on its own."""
    out: dict = {}
    limit = LIMITS["study_values"]
    if "e" in t:
        raw = array(t["e"], "family.settings.e", 1, limit, item="values")
        out["e"] = tuple(
            "body" if v == "body" else e_value(v, f"family.settings.e[{i}]")
            for i, v in enumerate(raw)
        )
    if "weights" in t:
        n = len(mover.poses)
        raw = array(t["weights"], "family.settings.weights", 1, limit, item="weight lists")
        rows = []
        for j, row in enumerate(raw):
            rp = f"family.settings.weights[{j}]"
            row = array(row, rp, n, n, item=f"weights (mover {mover.name!r} has {n} poses)")
            rows.append(tuple(positive(v, f"{rp}[{k}]") for k, v in enumerate(row)))
        out["weights"] = tuple(rows)
    if "frame" in t:
        raw = array(t["frame"], "family.settings.frame", 1, len(FRAMES), item="frames")
        out["frame"] = tuple(
            choice(v, f"family.settings.frame[{i}]", FRAMES, "frame") for i, v in enumerate(raw)
        )
    if "motion" in t:
        raw = array(t["motion"], "family.settings.motion", 1, len(MOTIONS), item="motions")
        out["motion"] = tuple(
            choice(v, f"family.settings.motion[{i}]", MOTIONS, "motion") for i, v in enumerate(raw)
        )
    for k, values in out.items():
        _unique(values, f"family.settings.{k}")
    return out


def _settings(value, mover: Mover, scenes: int) -> tuple[tuple[Setting, ...], tuple[str, ...]]:
    t = as_table(value, "family.settings")
    check_keys(t, "family.settings", keys.names(keys.FAMILY_SETTINGS), what="[family.settings]")
    values = _settings_values(t, mover)
    varied = tuple(k for k in ("e", "weights", "frame", "motion") if k in values)
    count = 1
    for k in varied:
        count *= len(values[k])
    if count > LIMITS["study_points"]:
        raise Bad(
            "family.settings",
            f"describes {count} settings, more than the limit of {LIMITS['study_points']} "
            f"(the study-points limit)",
        )
    if scenes * count > LIMITS["trial_rows"]:
        raise Bad(
            "family.scenes",
            f"{scenes} scenes × {count} settings = {scenes * count} rows, more than the "
            f"limit of {LIMITS['trial_rows']} (the trial-rows limit)",
        )
    combos = itertools.product(*(values[k] for k in varied))
    settings = tuple(Setting(**dict(zip(varied, c, strict=True))) for c in combos)
    for s in settings:
        _check_setting(mover, s)
    return settings, varied


def _check_setting(mover: Mover, s: Setting) -> None:
    """Every setting must make a valid motion of the mover as written (scenes may not)."""
    kind = s.motion or mover.motion
    weights = s.weights if s.weights is not None else mover.weights
    if kind == "through" and any(w != 1.0 for w in weights):
        field = "family.settings.weights" if s.weights is not None else "family.settings.motion"
        raise Bad(
            field,
            f'setting {s.label}: motion "through" has no weights (its poses are keyframes); '
            f"mover {mover.name!r} would have weights {list(weights)}",
        )
    if kind == "bspline" and mover.motion != "bspline" and len(mover.poses) < 4:
        raise Bad(
            "family.settings.motion",
            f"setting {s.label}: a degree-3 B-spline needs at least 4 control poses, mover "
            f"{mover.name!r} has {len(mover.poses)}",
        )
    problem = mover_problem(setting_mover(mover, s))
    if problem:
        raise Bad("family.settings", f"setting {s.label}: {problem}")


def family_table(value, scenario: Scenario) -> Family:
    """The ``[family]`` table of a scenario (whose movers and obstacles are already read)."""
    t = as_table(value, "family")
    check_keys(t, "family", keys.names(keys.FAMILY), keys.required(keys.FAMILY), what="[family]")
    scenes = integer(t["scenes"], "family.scenes", 1, LIMITS["trial_rows"], "the trial-rows limit")
    seed = integer(t["seed"], "family.seed", 0, 2**63 - 1) if "seed" in t else 0
    mover = which_mover(t, "family", scenario.movers)
    gens = ()
    if "obstacles" in t:
        raw = array(t["obstacles"], "family.obstacles", 0, 64, item="generators")
        gens = tuple(_generator(g, f"family.obstacles[{i}]") for i, g in enumerate(raw))
    most = len(scenario.obstacles) + sum(g.count[1] for g in gens)
    if most > LIMITS["obstacles"]:
        raise Bad(
            "family.obstacles",
            f"a scene could have {most} obstacles, more than the limit of "
            f"{LIMITS['obstacles']} (the obstacles limit)",
        )
    for i, o in enumerate(scenario.obstacles):
        if GENERATED_NAME.fullmatch(o.name):
            raise Bad(f"obstacles[{i}].name", "names family-I-J are kept for generated obstacles")
    jitter = _jitter(t["jitter"]) if "jitter" in t else (0.0, 0.0, 0.0)
    settings, varied = (
        _settings(t["settings"], mover, scenes) if "settings" in t else ((Setting(),), ())
    )
    index = [m.name for m in scenario.movers].index(mover.name)
    return Family(scenes, seed, index, gens, jitter, settings, varied)


def load_family(path) -> tuple[Scenario, Family]:
    """A scenario file with a ``[family]`` table: the scenario as written, and its family.

    Raises
    ------
    ScenarioError
        Whatever :func:`~shapemotion.scenario.load_scenario` raises, and a missing
        ``[family]`` table.
    """
    from shapemotion.scenario.load import _read_text, load_scenario

    scenario = load_scenario(path)  # checks the [family] table too
    file = str(path)
    data = tomllib.loads(_read_text(Path(file), file))
    if "family" not in data:
        raise ScenarioError(
            file, "family", "missing: trials need a [family] table (docs/trials.md)"
        )
    try:
        return scenario, family_table(data["family"], scenario)
    except Bad as bad:
        raise ScenarioError(file, bad.field, bad.message) from None

"""Every key of a scenario file, once: the loader, the JSON Schema and the docs read this.

Each table of the file format is a tuple of :class:`Key`. A key carries the JSON
Schema of its value (with the bounds of :data:`shapemotion.model.LIMITS` and the
defaults of :data:`shapemotion.model.DEFAULTS`), and the words of its row in the key
tables of ``docs/scenarios.md``. The loader takes its allowed and required keys from
here; :func:`shapemotion.scenario.schema.scenario_schema` builds the schema from
here; a test checks that the docs' tables are the ones generated from here.

The loader still checks more than the schema says (polygon simplicity, weight
counts, unique names, convex pieces, denominators): those are in the descriptions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from types import MappingProxyType

from shapemotion.model import (
    BODY_TYPES,
    DEFAULTS,
    FRAMES,
    LIMITS,
    MOTIONS,
    OBJECTIVES,
    OBSTACLE_TYPES,
    PLAN_KINDS,
    PLANNERS,
    PROP_TYPES,
)

__all__ = [
    "FAMILY",
    "FAMILY_JITTER",
    "FAMILY_OBSTACLE",
    "FAMILY_OBSTACLE_TYPES",
    "FAMILY_POLYGON_SHAPES",
    "FAMILY_SETTINGS",
    "MAP_UNKNOWN_DEFAULT",
    "MOVER",
    "OBSTACLE_EXTRA",
    "OPTIMIZE",
    "PLAN",
    "PLAYBACK",
    "PROP_EXTRA",
    "SHAPES",
    "STUDY",
    "STUDY_VALUES",
    "TABLES",
    "TOP",
    "VARY",
    "VARY_POSE",
    "WORLD_SHAPES",
    "Key",
    "names",
    "required",
]

#: Most values one ``[study]`` key may list (e, weight lists).
STUDY_VALUES = LIMITS["study_values"]
_ABS = LIMITS["abs_value"]
_ANGLE = LIMITS["abs_angle_deg"]


@dataclass(frozen=True)
class Key:
    """One key of a table: its value's schema and its row in the docs.

    ``default`` is the model default (written to the schema and the docs);
    ``default_text`` replaces it in the docs where the default is not one value.
    """

    name: str
    schema: dict = field(compare=False)
    kind: str = ""
    doc: str = ""
    unit: str = ""
    required: bool = False
    default: object = None
    default_text: str = ""

    def docs_default(self) -> str:
        if self.default_text:
            return self.default_text
        if self.required:
            return "required"
        if self.default is None:
            return "none"
        return f"`{json.dumps(_plain(self.default))}`"

    def value_schema(self) -> dict:
        s = dict(self.schema)
        if self.default is not None:
            s["default"] = _plain(self.default)
        return s


def _short(x: float) -> str:
    """``1e-9`` rather than Python's ``1e-09``."""
    return f"{x:g}".replace("e-0", "e-").replace("e+0", "e+")


def _plain(value):
    return list(value) if isinstance(value, tuple) else value


# --------------------------------------------------------------------------- value schemas


def number(lo: float | None = None, hi: float | None = None, *, open_lo: bool = False) -> dict:
    """A number within the magnitude limit, and within [lo, hi] (lo open if asked)."""
    s: dict = {"type": "number", "minimum": -_ABS, "maximum": _ABS}
    if lo is not None:
        del s["minimum"]
        s["exclusiveMinimum" if open_lo else "minimum"] = lo
    if hi is not None:
        s["maximum"] = hi
    return s


def integer(lo: int, hi: int) -> dict:
    return {"type": "integer", "minimum": lo, "maximum": hi}


def array(items: dict, lo: int = 0, hi: int | None = None, **more) -> dict:
    s = {"type": "array", "items": items, "minItems": lo}
    if hi is not None:
        s["maxItems"] = hi
    return s | more


ANGLE = {"type": "number", "minimum": -_ANGLE, "maximum": _ANGLE, "description": "degrees"}
POINT = {"$ref": "#/$defs/point"}
RANGE = {"$ref": "#/$defs/range"}
NAME = {"$ref": "#/$defs/name"}
FRAME = {"enum": list(FRAMES)}
MOTION_KINDS = MOTIONS
POSITIVE = number(0, open_lo=True)
NONNEG = number(0)
E = number(0, 1, open_lo=True)
WEIGHTS = array(POSITIVE, 2, LIMITS["control_poses"])

# --------------------------------------------------------------------------- tables

TOP = (
    Key(
        "name",
        NAME,
        "string",
        "the scenario's name",
        default_text='the file\'s stem (`"scenario"` for a dict)',
    ),
    Key(
        "description",
        {"type": "string"},
        "string",
        "one line saying what the scenario shows",
        default="",
    ),
    Key(
        "movers",
        array({"$ref": "#/$defs/mover"}, 1, LIMITS["movers"]),
        "array of tables `[[movers]]`",
        "the moving bodies",
        required=True,
        default_text=f"required, 1 to {LIMITS['movers']}",
    ),
    Key(
        "obstacles",
        array({"$ref": "#/$defs/obstacle"}, 0, LIMITS["obstacles"]),
        "array of tables `[[obstacles]]`",
        f"static shapes, at most {LIMITS['obstacles']} (and {LIMITS['convex_pieces']} convex "
        f"pieces among them)",
    ),
    Key(
        "props",
        array({"$ref": "#/$defs/prop"}, 0, LIMITS["props"]),
        "array of tables `[[props]]`",
        f"dynamic bodies the movers can push, at most {LIMITS['props']}",
    ),
    Key(
        "playback",
        {"$ref": "#/$defs/playback"},
        "table",
        "simulated-time settings",
        default_text="see below",
    ),
    Key("study", {"$ref": "#/$defs/study"}, "table", "a grid of motion settings to compare"),
    Key("optimize", {"$ref": "#/$defs/optimize"}, "table", "an optimisation problem"),
    Key(
        "family",
        {"$ref": "#/$defs/family"},
        "table",
        "random scenes around this one, for `shapemotion trials` (docs/trials.md)",
    ),
    Key("plan", {"$ref": "#/$defs/plan"}, "table", "settings of `shapemotion plan`"),
)

MOVER = (
    Key("name", NAME, "string", "unique name", required=True),
    Key(
        "body",
        {"$ref": "#/$defs/body"},
        "inline table",
        "a `box`, `polygon` or `ellipse` shape (below) in the body's own frame; a body box "
        "or ellipse is centred on that frame's origin unless `center` is given",
        required=True,
    ),
    Key(
        "poses",
        array({"$ref": "#/$defs/pose"}, 2, LIMITS["control_poses"]),
        "array of `[x, y, theta]`",
        "control poses of the body's own frame",
        "length, length, degrees",
        required=True,
        default_text=f"required, 2 to {LIMITS['control_poses']}",
    ),
    Key(
        "weights",
        WEIGHTS | {"description": "one per control pose"},
        "array of numbers",
        f"one per control pose, each > 0; the largest at most {LIMITS['weight_ratio']:g} times "
        f"the smallest",
        default_text="all 1",
    ),
    Key(
        "e",
        E | {"description": "shape ratio b/a; default: from the body's inertia ellipse"},
        "number",
        "shape ratio b/a in (0, 1]; an override (also for an ellipse body). "
        "e > 1 is rejected: the axes would be swapped",
        default_text="from the body's inertia ellipse",
    ),
    Key(
        "frame",
        FRAME,
        "string",
        '`"start"` (Eq. 25 in the frame of the first control pose; invariant), `"world"` '
        '(literal) or `"pair"` (each blend in the frame of its own first pose; invariant)',
        default=DEFAULTS["frame"],
    ),
    Key(
        "samples",
        integer(2, LIMITS["samples"]),
        "integer",
        f"evenly spaced values of s in [0, 1] for reports and frames, 2 to {LIMITS['samples']}",
        default=DEFAULTS["samples"],
    ),
    Key(
        "motion",
        {"enum": list(MOTIONS)},
        "string",
        '`"bezier"` (one motion of degree = number of poses − 1), `"bspline"` (poses are '
        'B-spline control poses; `degree`, `knots`) or `"through"` (poses are keyframes the '
        "body passes through, C¹; no weights other than 1)",
        default="bezier",
    ),
    Key(
        "degree",
        integer(1, LIMITS["control_poses"] - 1),
        "integer",
        '`"bspline"` only: the spline degree p ≥ 1; needs at least p + 1 poses',
        default_text='3 for `"bspline"`',
    ),
    Key(
        "knots",
        array(number(0, 1), 4, LIMITS["control_poses"] * 2),
        "array of numbers",
        '`"bspline"` only: number of poses + degree + 1 clamped knots: degree + 1 zeros, '
        "non-decreasing interior values strictly inside (0, 1), each repeated at most degree "
        "times, degree + 1 ones",
        default_text="clamped uniform",
    ),
)

_SIZE = array(POSITIVE, 2, 2, description="[w, h], both > 0")
_VERTICES = array(
    POINT, 3, LIMITS["vertices"], description="a simple polygon, either winding, concave allowed"
)
_SEGMENTS = integer(3, LIMITS["segments"])
_CENTER = Key("center", POINT, default=(0.0, 0.0))

#: The keys of each shape type (obstacles and props write them next to ``name``).
SHAPES = MappingProxyType(
    {
        "box": (Key("size", _SIZE, required=True), _CENTER, Key("angle", ANGLE, default=0.0)),
        "polygon": (Key("vertices", _VERTICES, required=True),),
        "ellipse": (
            Key("a", POSITIVE, required=True),
            Key("b", POSITIVE, required=True),
            Key("segments", _SEGMENTS, default=DEFAULTS["segments"]),
            _CENTER,
            Key("angle", ANGLE | {"description": "degrees, direction of the a axis"}, default=0.0),
        ),
        "circle": (Key("center", POINT, required=True), Key("radius", POSITIVE, required=True)),
        "segment": (
            Key("a", POINT, required=True),
            Key("b", POINT, required=True),
            Key("radius", NONNEG, default=0.0),
        ),
    }
)

#: What a map's unknown cells are unless the table says (docs/scenarios.md argues it).
MAP_UNKNOWN_DEFAULT = "obstacle"
_FILE = {"type": "string", "minLength": 1, "description": "a path, relative to the scenario file"}
_LINE_RADIUS = Key("radius", NONNEG | {"description": "of the segments of lines"}, default=0.0)

#: World files: each such obstacle table becomes many obstacles (scenario/worlds.py).
WORLD_SHAPES = MappingProxyType(
    {
        "map": (
            Key("file", _FILE | {"description": "a ROS map_server YAML"}, required=True),
            Key("unknown", {"enum": ["obstacle", "free"]}, default=MAP_UNKNOWN_DEFAULT),
        ),
        "geojson": (Key("file", _FILE, required=True), _LINE_RADIUS),
        "wkt": (
            Key("file", _FILE | {"description": "give file or wkt"}),
            Key("wkt", {"type": "string", "description": "inline WKT; give file or wkt"}),
            _LINE_RADIUS,
        ),
    }
)
SHAPES = MappingProxyType({**SHAPES, **WORLD_SHAPES})

OBSTACLE_EXTRA = (Key("name", NAME, required=True),)

PROP_EXTRA = (
    Key("name", NAME, "string", "unique name", required=True),
    Key("mass", POSITIVE, "number", "> 0", default=DEFAULTS["prop_mass"]),
    Key("friction", NONNEG, "number", "≥ 0", default=DEFAULTS["prop_friction"]),
    Key("elasticity", number(0, 1), "number", "in [0, 1]", default=DEFAULTS["prop_elasticity"]),
)

PLAYBACK = (
    Key(
        "duration",
        POSITIVE | {"description": "seconds of simulated time"},
        "number",
        "simulated time of the whole motion (s from 0 to 1), > 0",
        "seconds",
        default=DEFAULTS["duration"],
    ),
    Key(
        "steps",
        integer(1, LIMITS["steps"]),
        "integer",
        f"physics steps, 1 to {LIMITS['steps']}",
        default_text="max(samples − 1, 200)",
    ),
    Key(
        "tolerance",
        number(LIMITS["min_tolerance"], 1)
        | {"exclusiveMaximum": 1, "description": "relative to the mover's size"},
        "number",
        f"no contact deeper than tolerance × size is missed (proven: docs/math.md); "
        f"at least "
        f"{_short(LIMITS['min_tolerance'])} and < 1 (size = twice the largest vertex distance "
        f"from the centroid)",
        "relative to the mover's size",
        default=DEFAULTS["tolerance"],
    ),
    Key(
        "gravity",
        POINT,
        "`[gx, gy]`",
        "gravity on the props (0: seen from above)",
        "length / s²",
        default=DEFAULTS["gravity"],
    ),
)

STUDY = (
    Key(
        "mover",
        NAME,
        "string",
        "required when there are several movers",
        default_text="the only mover",
    ),
    Key(
        "e",
        array(E, 1, STUDY_VALUES),
        "array of numbers in (0, 1]",
        f"up to {STUDY_VALUES}",
        default_text="the mover's e",
    ),
    Key(
        "weights",
        array(WEIGHTS, 1, STUDY_VALUES),
        "array of weight arrays",
        f"each with one weight > 0 per control pose; up to {STUDY_VALUES}",
        default_text="the mover's weights",
    ),
    Key(
        "frame",
        FRAME,
        "string",
        '`"start"`, `"world"` or `"pair"`; give `frame` or `frames`, not both',
        default_text="the mover's frame",
    ),
    Key(
        "frames",
        array(FRAME, 1, len(FRAMES), uniqueItems=True),
        "array of strings",
        "several frames, each once",
        default_text="the mover's frame",
    ),
)

VARY_POSE = (
    Key("x", RANGE, "`[lo, hi]`", "range of x", "length"),
    Key("y", RANGE, "`[lo, hi]`", "range of y", "length"),
    Key("theta", {"$ref": "#/$defs/angle_range"}, "`[lo, hi]`", "range of theta", "degrees"),
)

VARY = (
    Key(
        "weights",
        {
            "oneOf": [{"type": "boolean"}, array(POSITIVE, 2, 2)],
            "description": "true: [0.1, 10]; a range for every weight but the first",
        },
        "`[lo, hi]` with 0 < lo < hi, or `true` (= "
        f"`{json.dumps(list(DEFAULTS['weight_range']))}`), or `false`",
        "range for every weight but the first, which is held at 1",
    ),
    Key("e", array(E, 2, 2), "`[lo, hi]` with 0 < lo < hi ≤ 1", "range for e"),
    Key(
        '"poses[i]"',
        {"$ref": "#/$defs/vary_pose"},
        "inline table with any of `x`, `y`, `theta`",
        "ranges for control pose i (quoted key), which must exist (0 ≤ i < number of poses)",
    ),
)

OPTIMIZE = (
    Key(
        "mover",
        NAME,
        "string",
        "required when there are several movers",
        default_text="the only mover",
    ),
    Key(
        "objective",
        {"enum": list(OBJECTIVES)},
        "string",
        ", ".join(f"`{o}`" for o in OBJECTIVES),
        default=DEFAULTS["objective"],
    ),
    Key(
        "clearance",
        NONNEG,
        "number",
        "required distance from obstacles, ≥ 0",
        "length",
        default=DEFAULTS["clearance"],
    ),
    Key(
        "budget",
        integer(1, LIMITS["budget"]),
        "integer",
        f"evaluations, 1 to {LIMITS['budget']}",
        default=DEFAULTS["budget"],
    ),
    Key("seed", integer(0, 2**63 - 1), "integer", "random seed, ≥ 0", default=DEFAULTS["seed"]),
    Key(
        "vary",
        {"$ref": "#/$defs/vary"},
        "table",
        "what the optimiser may change; at least one entry",
        required=True,
    ),
)

PLAN = (
    Key(
        "mover",
        NAME,
        "string",
        "the mover to plan; required when there are several movers",
        default_text="the only mover",
    ),
    Key(
        "start",
        {"$ref": "#/$defs/pose"},
        "`[x, y, theta]`",
        "start pose of the body's own frame",
        "length, length, degrees",
        default_text="the mover's first pose",
    ),
    Key(
        "goal",
        {"$ref": "#/$defs/pose"},
        "`[x, y, theta]`",
        "goal pose of the body's own frame (reached up to whole turns)",
        "length, length, degrees",
        default_text="the mover's last pose",
    ),
    Key(
        "bounds",
        array(number(), 4, 4),
        "`[x0, y0, x1, y1]`",
        "where the body's reference point may go, x0 < x1 and y0 < y1",
        "length",
        default_text="the obstacles' and poses' box grown by the body's size",
    ),
    Key(
        "planner",
        {"enum": list(PLANNERS)},
        "string",
        ", ".join(f"`{p}`" for p in PLANNERS) + " (OMPL's geometric planners)",
        default=DEFAULTS["plan_planner"],
    ),
    Key(
        "time",
        number(0, LIMITS["plan_time"], open_lo=True),
        "number",
        f"seconds for the whole plan (search, smoothing, repairs), at most "
        f"{_short(LIMITS['plan_time'])}",
        "seconds",
        default=DEFAULTS["plan_time"],
    ),
    Key("seed", integer(0, 2**32 - 1), "integer", "seed of OMPL's RNG", default=DEFAULTS["seed"]),
    Key(
        "clearance",
        NONNEG,
        "number",
        "distance from obstacles the planned motion must keep to be certified",
        "length",
        default=DEFAULTS["clearance"],
    ),
    Key(
        "kind",
        {"enum": list(PLAN_KINDS)},
        "string",
        "motion fitted to the waypoints: `through` or `bspline`",
        default=DEFAULTS["plan_kind"],
    ),
    Key("e", E, "number", "shape ratio of the planned motion", default_text="the mover's e"),
    Key("frame", FRAME, "string", "frame of the planned motion", default_text="the mover's frame"),
)

# The [family] tables (shapemotion trials) live in their own module, which reads the value
# schemas above: imported here, after them.
from shapemotion.scenario.family_keys import (  # noqa: E402
    FAMILY,
    FAMILY_JITTER,
    FAMILY_OBSTACLE,
    FAMILY_OBSTACLE_TYPES,
    FAMILY_POLYGON_SHAPES,
    FAMILY_SETTINGS,
)

#: The tables that docs/scenarios.md shows as generated key tables, by name.
TABLES = MappingProxyType(
    {
        "top": TOP,
        "movers": MOVER,
        "props": PROP_EXTRA,
        "playback": PLAYBACK,
        "study": STUDY,
        "optimize": OPTIMIZE,
        "optimize.vary": VARY,
        "family": FAMILY,
        "family.obstacles": FAMILY_OBSTACLE,
        "family.jitter": FAMILY_JITTER,
        "family.settings": FAMILY_SETTINGS,
        "plan": PLAN,
    }
)

#: Kinds of shape allowed per role, as in the model.
ROLES = MappingProxyType({"body": BODY_TYPES, "obstacle": OBSTACLE_TYPES, "prop": PROP_TYPES})


def names(keys) -> tuple[str, ...]:
    """The key names of a table, in order."""
    return tuple(k.name for k in keys)


def required(keys) -> tuple[str, ...]:
    """The required key names of a table."""
    return tuple(k.name for k in keys if k.required)

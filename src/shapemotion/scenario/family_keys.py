"""The keys of the ``[family]`` table and its sub-tables (``shapemotion trials``).

Part of :mod:`shapemotion.scenario.keys` (which re-exports them and lists them in its
``TABLES``), kept apart so that neither module passes 600 lines.
"""

from __future__ import annotations

from shapemotion.model import DEFAULTS, FRAMES, LIMITS, MOTIONS
from shapemotion.scenario.keys import (
    ANGLE,
    FRAME,
    NAME,
    NONNEG,
    POSITIVE,
    STUDY_VALUES,
    WEIGHTS,
    E,
    Key,
    array,
    integer,
    number,
)

__all__ = [
    "FAMILY",
    "FAMILY_JITTER",
    "FAMILY_OBSTACLE",
    "FAMILY_OBSTACLE_TYPES",
    "FAMILY_POLYGON_SHAPES",
    "FAMILY_SETTINGS",
]

#: Kinds of generated obstacle in ``[[family.obstacles]]``.
FAMILY_OBSTACLE_TYPES = ("circle", "box", "polygon")
#: Outlines of a generated polygon.
FAMILY_POLYGON_SHAPES = ("convex", "star")
_COUNT_HI = LIMITS["obstacles"]
_INT_RANGE = {
    "oneOf": [
        integer(0, _COUNT_HI),
        array(integer(0, _COUNT_HI), 2, 2, description="[lo, hi], lo <= hi"),
    ]
}
_RANGE_OR_NUMBER = {
    "oneOf": [POSITIVE, array(POSITIVE, 2, 2, description="[lo, hi], 0 < lo <= hi")]
}
_ANGLES = {"oneOf": [ANGLE, array(ANGLE, 2, 2, description="[lo, hi] in degrees, lo <= hi")]}

FAMILY = (
    Key(
        "scenes",
        integer(1, LIMITS["trial_rows"]),
        "integer",
        f"random scenes; scenes × settings at most {LIMITS['trial_rows']:,} rows",
        required=True,
    ),
    Key(
        "seed",
        integer(0, 2**63 - 1),
        "integer",
        "scene k is drawn from `(seed, k)` alone (numpy `SeedSequence`)",
        default=DEFAULTS["seed"],
    ),
    Key(
        "mover",
        NAME,
        "string",
        "the mover that is jittered and varied; required when there are several movers",
        default_text="the only mover",
    ),
    Key(
        "obstacles",
        array({"$ref": "#/$defs/family_obstacle"}, 0, 64),
        "array of tables `[[family.obstacles]]`",
        "obstacle generators, drawn in order and added to the file's own obstacles",
    ),
    Key(
        "jitter",
        {"$ref": "#/$defs/family_jitter"},
        "table",
        "random moves of the mover's inner control poses",
    ),
    Key(
        "settings",
        {"$ref": "#/$defs/family_settings"},
        "table",
        "motion settings; every scene runs under every combination (a paired design)",
        default_text="the mover as written",
    ),
)

FAMILY_OBSTACLE = (
    Key(
        "type",
        {"enum": list(FAMILY_OBSTACLE_TYPES)},
        "string",
        ", ".join(f"`{t}`" for t in FAMILY_OBSTACLE_TYPES),
        required=True,
    ),
    Key(
        "count",
        _INT_RANGE,
        "integer or `[lo, hi]`",
        "obstacles per scene, uniform in [lo, hi] (inclusive)",
        default=1,
    ),
    Key(
        "region",
        array(number(), 4, 4, description="[x0, y0, x1, y1], x0 <= x1, y0 <= y1"),
        "`[x0, y0, x1, y1]`",
        "centres uniform in this rectangle",
        "length",
        required=True,
    ),
    Key(
        "radius",
        _RANGE_OR_NUMBER,
        "number or `[lo, hi]`",
        "`circle`: radius; `polygon`: distance of the outer vertices from the centre "
        "(required for both)",
        "length",
    ),
    Key("width", _RANGE_OR_NUMBER, "number or `[lo, hi]`", "`box` (required)", "length"),
    Key("height", _RANGE_OR_NUMBER, "number or `[lo, hi]`", "`box` (required)", "length"),
    Key(
        "angle",
        _ANGLES,
        "number or `[lo, hi]`",
        "`box`, `polygon`: rotation",
        "degrees",
        default=(0.0, 360.0),
    ),
    Key(
        "shape",
        {"enum": list(FAMILY_POLYGON_SHAPES)},
        "string",
        "`polygon`: `convex` (vertices on a circle at jittered even angles) or `star` "
        "(outer and inner vertices alternating)",
        default="convex",
    ),
    Key(
        "vertices",
        {"oneOf": [integer(3, 64), array(integer(3, 64), 2, 2)]},
        "integer or `[lo, hi]`",
        "`polygon`: vertices of a convex polygon, or points of a star, 3 to 64",
        default=(5, 8),
    ),
    Key(
        "inner",
        {"oneOf": [number(0, 1, open_lo=True), array(number(0, 1, open_lo=True), 2, 2)]},
        "number or `[lo, hi]` in (0, 1)",
        "`polygon` `star`: inner vertices' distance as a fraction of the outer one",
        default=(0.4, 0.6),
    ),
)

FAMILY_JITTER = (
    Key(
        "poses",
        array(NONNEG, 3, 3, description="[dx, dy, dtheta_deg]"),
        "`[dx, dy, dθ]`",
        "each inner control pose (not the first or last) moves by uniform ±dx, ±dy, ±dθ",
        "length, length, degrees",
        default=(0.0, 0.0, 0.0),
    ),
)

FAMILY_SETTINGS = (
    Key(
        "e",
        array({"oneOf": [E, {"const": "body"}]}, 1, STUDY_VALUES),
        'array of numbers in (0, 1] or `"body"`',
        f'shape ratios; `"body"` is the body\'s own; up to {STUDY_VALUES}',
        default_text="the mover's e",
    ),
    Key(
        "weights",
        array(WEIGHTS, 1, STUDY_VALUES),
        "array of weight arrays",
        f"each one weight > 0 per control pose; up to {STUDY_VALUES}",
        default_text="the mover's weights",
    ),
    Key(
        "frame",
        array(FRAME, 1, len(FRAMES), uniqueItems=True),
        "array of strings",
        '`"start"`, `"world"`, `"pair"`, each once',
        default_text="the mover's frame",
    ),
    Key(
        "motion",
        array({"enum": list(MOTIONS)}, 1, len(MOTIONS), uniqueItems=True),
        "array of strings",
        '`"bezier"`, `"bspline"`, `"through"`, each once (a B-spline takes the default '
        "degree and knots unless the mover is one)",
        default_text="the mover's motion",
    ),
)

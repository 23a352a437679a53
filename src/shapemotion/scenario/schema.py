"""The JSON Schema of scenario files and the key tables of docs/scenarios.md, generated.

Both come from :mod:`shapemotion.scenario.keys`, the table the loader reads its keys
from, with bounds from :data:`shapemotion.model.LIMITS` and defaults from
:data:`shapemotion.model.DEFAULTS`. ``docs/scenario.schema.json`` is
``schema_json()``; a test fails when the checked-in file differs (regenerate with
``SHAPEMOTION_REGEN_DOCS=1 pytest tests/scenario/test_schema.py``).
"""

from __future__ import annotations

import json
import re

from shapemotion.model import BODY_TYPES, LIMITS, OBSTACLE_TYPES, PROP_TYPES
from shapemotion.scenario import keys
from shapemotion.scenario.fields import VARY_POSE_RE

__all__ = ["keys_table", "render_docs", "scenario_schema", "schema_json"]

_ID = "https://shapemotion.invalid/scenario.schema.json"


def _object(spec, *, extra=(), const_type: str | None = None, **more) -> dict:
    """A closed object schema with the keys of ``spec`` (and ``extra``)."""
    props: dict = {} if const_type is None else {"type": {"const": const_type}}
    for k in (*spec, *extra):
        props[k.name] = k.value_schema()
    req = [k.name for k in (*spec, *extra) if k.required]
    if const_type is not None:
        req.insert(0, "type")
    out = {"type": "object", "properties": props, "additionalProperties": False}
    if req:
        out["required"] = req
    return out | more


def _shapes(types, extra=()) -> dict:
    return {"oneOf": [_object(keys.SHAPES[t], extra=extra, const_type=t) for t in types]}


def _defs() -> dict:
    n = keys.number()
    pair = keys.array(n, 2, 2)
    vary = _object((), minProperties=1)
    vary["properties"] = {k.name: k.value_schema() for k in keys.VARY if k.name[0] != '"'}
    vary["patternProperties"] = {f"^{VARY_POSE_RE.pattern}$": {"$ref": "#/$defs/vary_pose"}}
    return {
        "point": pair | {"description": "[x, y]"},
        "range": pair | {"description": "[lo, hi], lo < hi"},
        "angle_range": keys.array(keys.ANGLE, 2, 2, description="[lo, hi] in degrees, lo < hi"),
        "name": {
            "type": "string",
            "minLength": 1,
            "maxLength": LIMITS["name_chars"],
            "pattern": r"\S",
            "description": "not blank, no control characters",
        },
        "pose": {
            "type": "array",
            "prefixItems": [n, n, keys.ANGLE],
            "items": False,
            "minItems": 3,
            "maxItems": 3,
            "description": "[x, y, theta]: the body frame's origin and angle (degrees)",
        },
        "body": _shapes(BODY_TYPES),
        "obstacle": _shapes(OBSTACLE_TYPES, keys.OBSTACLE_EXTRA),
        "prop": _shapes(PROP_TYPES, keys.PROP_EXTRA),
        "mover": _object(keys.MOVER),
        "playback": _object(keys.PLAYBACK),
        "study": _object(keys.STUDY, minProperties=1, **{"not": {"required": ["frame", "frames"]}}),
        "optimize": _object(keys.OPTIMIZE),
        "plan": _object(keys.PLAN),
        "vary": vary,
        "vary_pose": _object(keys.VARY_POSE, minProperties=1),
        "family": _object(keys.FAMILY),
        "family_obstacle": _object(keys.FAMILY_OBSTACLE),
        "family_jitter": _object(keys.FAMILY_JITTER),
        "family_settings": _object(keys.FAMILY_SETTINGS, minProperties=1),
    }


def scenario_schema() -> dict:
    """The JSON Schema (draft 2020-12) of the raw TOML document of a scenario file.

    Every number is bounded by ``LIMITS["abs_value"]`` in magnitude and every angle by
    ``LIMITS["abs_angle_deg"]``; counts, sample and step ranges are the model's
    limits. What a schema cannot say (polygon simplicity, weight counts and ratio,
    unique names, convex pieces, grid size, file size, denominators) is in the
    description; the loader checks it.

    Examples
    --------
    >>> s = scenario_schema()
    >>> s["properties"]["movers"]["maxItems"] == LIMITS["movers"]
    True
    """
    desc = (
        "The raw TOML document of a scenario (angles in degrees). The loader checks more "
        "than this schema can: polygon simplicity, weight counts (one per control pose) and "
        f"a largest-to-smallest weight ratio of at most {LIMITS['weight_ratio']:g}, names "
        "unique across movers, obstacles and props, at most "
        f"{LIMITS['convex_pieces']} convex pieces among the obstacles, at most "
        f"{LIMITS['study_points']} motions in a [study] grid, files of at most "
        f"{LIMITS['file_bytes']} bytes, and vanishing rational denominators. "
        "See docs/scenarios.md."
    )
    top = _object(keys.TOP)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": _ID,
        "title": "shapemotion scenario file",
        "description": desc,
        **top,
        "$defs": _defs(),
    }


def schema_json() -> str:
    """:func:`scenario_schema` as the text of ``docs/scenario.schema.json``."""
    return json.dumps(scenario_schema(), indent=2, ensure_ascii=False) + "\n"


def keys_table(name: str) -> str:
    """The Markdown key table of one table of the file format (``keys.TABLES[name]``)."""
    rows = ["| key | type | default | unit | meaning |", "|---|---|---|---|---|"]
    for k in keys.TABLES[name]:
        cells = (f"`{k.name}`", k.kind, k.docs_default(), k.unit, k.doc)
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


_BLOCK_RE = re.compile(r"(<!-- keys: ([a-z.]+) -->\n)(.*?)(<!-- /keys -->)", re.DOTALL)


def render_docs(text: str) -> str:
    """``text`` with every ``<!-- keys: NAME -->`` … ``<!-- /keys -->`` block regenerated."""
    return _BLOCK_RE.sub(lambda m: m.group(1) + keys_table(m.group(2)) + m.group(4), text)

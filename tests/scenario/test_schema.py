"""The JSON Schema and the docs' key tables: generated from scenario.keys, checked in."""

from __future__ import annotations

import os
import re
import tomllib

import jsonschema
import pytest

from scenario.common import (
    PLANK,
    ROOT,
    SCENARIOS,
    SCHEMA,
    VALIDATOR,
    load_text,
    one_mover,
)
from shapemotion.model import (
    BODY_TYPES,
    DEFAULTS,
    LIMITS,
    OBJECTIVES,
    OBSTACLE_TYPES,
    PROP_TYPES,
)
from shapemotion.scenario import ScenarioError, keys, scenario_from_dict
from shapemotion.scenario.schema import render_docs, scenario_schema, schema_json


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_matches_the_schema(path):
    with path.open("rb") as fh:
        data = tomllib.load(fh)
    VALIDATOR.validate(data)


def test_the_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"


# --------------------------------------------------------------------------- documentation

DOCS = (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")


def test_the_documented_example_loads(tmp_path):
    block = DOCS.split("## Example", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    sc = load_text(tmp_path, block, "narrow-gap.toml")
    assert sc.name == "narrow-gap" and sc.optimize.poses[0].index == 1
    VALIDATOR.validate(tomllib.loads(block))


def test_every_shape_key_is_in_its_row_of_the_shapes_table():
    # The shapes table is written by hand; each type's row must name all its keys
    # (from scenario.keys, which the loader reads) and the roles that allow it.
    table = DOCS.split("## Shapes", 1)[1].split("\n## ", 1)[0]
    rows = {
        line.split("|")[1].strip().strip("`"): line
        for line in table.splitlines()
        if line.startswith("| `") and not line.startswith("| `type`")
    }
    assert set(rows) == set(keys.SHAPES)
    for typ, spec in keys.SHAPES.items():
        assert all(f"`{k.name}" in rows[typ] for k in spec), typ
        roles = {"bodies": BODY_TYPES, "obstacles": OBSTACLE_TYPES, "props": PROP_TYPES}
        assert {r for r, types in roles.items() if typ in types} == {
            r for r in roles if r in rows[typ].split("|")[-2]
        }, typ
    assert all(f"`{o}`" in DOCS for o in OBJECTIVES)


# --------------------------------------------------------------------------- generated files

REGEN = bool(os.environ.get("SHAPEMOTION_REGEN_DOCS"))


def test_the_checked_in_schema_is_the_generated_one():
    path = ROOT / "docs" / "scenario.schema.json"
    if REGEN:
        path.write_text(schema_json(), encoding="utf-8")
    assert path.read_text(encoding="utf-8") == schema_json(), (
        "docs/scenario.schema.json is out of date: run "
        "SHAPEMOTION_REGEN_DOCS=1 pytest tests/scenario/test_schema.py"
    )


def test_the_docs_key_tables_are_the_generated_ones():
    path = ROOT / "docs" / "scenarios.md"
    text = path.read_text(encoding="utf-8")
    if REGEN:
        path.write_text(render_docs(text), encoding="utf-8")
        text = render_docs(text)
    assert text == render_docs(text), (
        "a key table in docs/scenarios.md is out of date: run "
        "SHAPEMOTION_REGEN_DOCS=1 pytest tests/scenario/test_schema.py"
    )
    # every generated table is shown once
    assert sorted(re.findall(r"<!-- keys: ([a-z.]+) -->", text)) == sorted(keys.TABLES)


def test_the_loader_allows_exactly_the_keys_of_the_spec():
    # A key the spec lists loads; a near miss of one is refused with a suggestion.
    for name in keys.names(keys.PLAYBACK):
        value = {"duration": 2.0, "steps": 10, "tolerance": 0.01, "gravity": [0, -1]}[name]
        scenario_from_dict(one_mover() | {"playback": {name: value}})
    with pytest.raises(ScenarioError, match="did you mean 'duration'"):
        scenario_from_dict(one_mover() | {"playback": {"duraton": 2.0}})


def _numbers(node):
    """Every number schema in the schema (by structure: type number)."""
    if isinstance(node, dict):
        if node.get("type") == "number":
            yield node
        for v in node.values():
            yield from _numbers(v)
    elif isinstance(node, list):
        for v in node:
            yield from _numbers(v)


def test_the_schema_bounds_every_number_and_states_the_limits():
    s = scenario_schema()
    nums = list(_numbers(s))
    assert len(nums) > 20
    for n in nums:  # each bounded above and below, by the value or the angle limit
        hi = n.get("maximum", n.get("exclusiveMaximum"))
        lo = n.get("minimum", n.get("exclusiveMinimum"))
        assert hi is not None and lo is not None, n
        assert abs(hi) <= LIMITS["abs_value"] and abs(lo) <= LIMITS["abs_value"], n
    d, p = s["$defs"], s["properties"]
    assert d["pose"]["prefixItems"][2]["maximum"] == LIMITS["abs_angle_deg"]
    assert d["point"]["items"]["maximum"] == LIMITS["abs_value"] == 1e9
    assert p["movers"]["maxItems"] == LIMITS["movers"]
    assert p["obstacles"]["maxItems"] == LIMITS["obstacles"]
    assert p["props"]["maxItems"] == LIMITS["props"]
    mover = d["mover"]["properties"]
    assert mover["samples"]["maximum"] == LIMITS["samples"]
    assert mover["samples"]["default"] == DEFAULTS["samples"]
    assert mover["poses"]["maxItems"] == LIMITS["control_poses"]
    polygon = next(o for o in d["body"]["oneOf"] if o["properties"]["type"]["const"] == "polygon")
    assert polygon["properties"]["vertices"]["maxItems"] == LIMITS["vertices"]
    ellipse = next(o for o in d["body"]["oneOf"] if o["properties"]["type"]["const"] == "ellipse")
    assert ellipse["properties"]["segments"]["maximum"] == LIMITS["segments"]
    assert d["playback"]["properties"]["steps"]["maximum"] == LIMITS["steps"]
    assert d["playback"]["properties"]["tolerance"]["minimum"] == LIMITS["min_tolerance"]
    assert d["optimize"]["properties"]["budget"]["maximum"] == LIMITS["budget"]
    assert d["name"]["maxLength"] == LIMITS["name_chars"]
    for key in ("weight_ratio", "convex_pieces", "study_points", "file_bytes"):
        assert f"{LIMITS[key]:g}" in s["description"] or str(LIMITS[key]) in s["description"]


def test_the_schema_follows_a_lowered_limit(set_limit):
    # The schema is built from the spec at import; the loader reads LIMITS at call time.
    # Both must agree on the shipped limits, which is what the checked-in file records.
    set_limit("movers", 1)
    with pytest.raises(ScenarioError, match="the movers limit"):
        scenario_from_dict({"movers": [PLANK, {**PLANK, "name": "b"}]})


@pytest.mark.parametrize(("value", "ok"), [(1e6, True), (-1e6, True), (1.5e6, False)])
def test_angles_are_held_to_the_angle_limit_by_loader_and_schema(value, ok):
    data = one_mover(poses=[[0, 0, 0], [10, 0, value]])
    assert VALIDATOR.is_valid(data) is ok
    if ok:
        scenario_from_dict(data)
    else:
        with pytest.raises(
            ScenarioError,
            match=r"movers\[0\]\.poses\[1\]\[2\]: must be at most "
            r"1e\+06 degrees in magnitude \(the angle limit\)",
        ):
            scenario_from_dict(data)

"""Scenario files: the shipped scenarios, the invalid corpus, round trips and fuzzing."""

from __future__ import annotations

import copy
import json
import math
import tomllib
from dataclasses import replace
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shapemotion import geometry
from shapemotion.model import (
    Box,
    Circle,
    Ellipse,
    Mover,
    Optimize,
    Playback,
    PolygonShape,
    Scenario,
    Segment,
    Study,
    VaryPose,
)
from shapemotion.motion.casteljau import casteljau
from shapemotion.motion.poses import compose, inverse, transform_points
from shapemotion.scenario.write import _degrees
from shapemotion.scenario import (
    DEFAULT_WEIGHT_RANGE,
    ScenarioError,

    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
INVALID = sorted((ROOT / "tests" / "data" / "invalid").glob("*.toml"))
SCHEMA = json.loads((ROOT / "docs" / "scenario.schema.json").read_text(encoding="utf-8"))
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)

PLANK = {
    "name": "plank",
    "body": {"type": "box", "size": [4.0, 0.4]},
    "poses": [[2, 4, 0], [8, 15, -30], [20, 10, -60]],
}


def one_mover(**changes) -> dict:
    return {"movers": [{**copy.deepcopy(PLANK), **changes}]}


def load_text(tmp_path, text: str, name: str = "s.toml") -> Scenario:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_scenario(path)


def expected_fragment(path: Path) -> str:
    first = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    assert first.startswith("# expect: "), f"{path.name}: first line must be '# expect: ...'"
    return first.removeprefix("# expect: ")


# --------------------------------------------------------------------------- shipped files


def test_the_shipped_scenarios_are_there():
    names = {p.stem for p in SCENARIOS}
    assert names >= {
        "paper-two-poses", "paper-three-poses", "three-pose-post", "narrow-gap", "l-notch",
        "thin-wall", "crates", "corridor-bend",
    }


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_loads(path):
    sc = load_scenario(path)
    assert sc.name == path.stem
    assert sc.source == str(path)
    assert sc.description and "\n" not in sc.description
    assert sc.movers


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_matches_the_schema(path):
    with path.open("rb") as fh:
        data = tomllib.load(fh)
    VALIDATOR.validate(data)


def test_the_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_round_trips(path, tmp_path):
    sc = load_scenario(path)
    text = scenario_to_toml(sc)
    again = load_text(tmp_path, text, path.name)
    assert again == replace(sc, source=again.source)
    assert scenario_to_toml(again) == text
    VALIDATOR.validate(tomllib.loads(text))


# --------------------------------------------------------------------------- the corpus


def test_the_invalid_corpus_is_there():
    assert len(INVALID) >= 40


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_corpus_file_is_rejected(path):
    fragment = expected_fragment(path)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    exc = info.value
    assert fragment in str(exc)
    assert exc.file == str(path)
    assert str(exc).startswith(f"{path}: ")


# --------------------------------------------------------------------------- the error type


def test_error_string_has_file_field_and_message():
    exc = ScenarioError("scenarios/x.toml", "movers[0].weights[1]", "must be > 0, got -1")
    assert str(exc) == "scenarios/x.toml: movers[0].weights[1]: must be > 0, got -1"
    assert (exc.file, exc.field, exc.message) == (
        "scenarios/x.toml", "movers[0].weights[1]", "must be > 0, got -1"
    )
    assert str(ScenarioError("x.toml", None, "no such file")) == "x.toml: no such file"


def test_the_brief_example(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text(
        '[[movers]]\nname = "p"\nbody = { type = "box", size = [1, 0.5] }\n'
        "poses = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]\nweights = [1, -1, 1]\n"
    )
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == f"{path}: movers[0].weights[1]: must be > 0, got -1"
    assert info.value.field == "movers[0].weights[1]"


def test_missing_file(tmp_path):
    path = tmp_path / "nope.toml"
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == f"{path}: no such file"
    assert info.value.field is None


def test_directory_given_as_file(tmp_path):
    with pytest.raises(ScenarioError, match="is a directory, not a scenario file"):
        load_scenario(tmp_path)


def test_not_a_path():
    with pytest.raises(ScenarioError, match="expected a file path"):
        load_scenario(3.5)
    with pytest.raises(ScenarioError, match="cannot read: embedded null"):
        load_scenario("a\0b.toml")


def test_unreadable_file(tmp_path):
    import os

    path = tmp_path / "locked.toml"
    path.write_text("x = 1\n")
    path.chmod(0)
    try:
        if os.access(path, os.R_OK):
            pytest.skip("running with privileges that ignore file modes")
        with pytest.raises(ScenarioError, match="cannot read: Permission denied"):
            load_scenario(path)
    finally:
        path.chmod(0o600)


def test_a_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + scenario_to_toml(scenario_from_dict(one_mover())).encode())
    assert load_scenario(path).movers[0].name == "plank"


def test_dict_errors_name_the_source():
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict({"movers": []})
    assert info.value.file == "<dict>"
    with pytest.raises(ScenarioError, match=r"^a\.toml: movers: a scenario needs"):
        scenario_from_dict({"movers": []}, source="a.toml")
    with pytest.raises(ScenarioError, match="must be a table, got an array"):
        scenario_from_dict([1, 2])


# --------------------------------------------------------------------------- model mapping


def test_mapping_to_the_model():
    data = one_mover(weights=[1, 2, 1], frame="world", samples=11)
    data |= {
        "name": "demo",
        "description": "d",
        "obstacles": [
            {"name": "c", "type": "circle", "center": [1, 2], "radius": 0.5},
            {"name": "b", "type": "box", "size": [1, 2], "center": [3, 4], "angle": 90},
            {"name": "p", "type": "polygon", "vertices": [[0, 0], [0, 1], [1, 0]]},
            {"name": "s", "type": "segment", "a": [0, 0], "b": [1, 1], "radius": 0.1},
            {"name": "e", "type": "ellipse", "a": 2, "b": 1, "segments": 16, "angle": 45},
        ],
        "props": [{"name": "crate", "type": "box", "size": [1, 1], "center": [12, 6],
                   "mass": 2, "friction": 0.5, "elasticity": 0.25}],
        "playback": {"duration": 2, "steps": 50, "tolerance": 0.01, "gravity": [0, -9.81]},
        "study": {"e": [0.1, 1], "weights": [[1, 1, 1], [1, 5, 1]], "frame": "start"},
        "optimize": {"objective": "path_length", "clearance": 0.1, "budget": 20, "seed": 3,
                     "vary": {"weights": True, "e": [0.05, 1.0],
                              "poses[1]": {"x": [4, 12], "theta": [-60, 0]}}},
    }
    sc = scenario_from_dict(data)
    m = sc.movers[0]
    assert isinstance(m, Mover) and m.body == Box((4.0, 0.4))
    assert m.poses[1] == (8.0, 15.0, math.radians(-30))
    assert all(isinstance(v, float) for p in m.poses for v in p)
    assert (m.weights, m.e, m.frame, m.samples) == ((1.0, 2.0, 1.0), None, "world", 11)
    shapes = [o.shape for o in sc.obstacles]
    assert shapes[0] == Circle((1.0, 2.0), 0.5)
    assert shapes[1] == Box((1.0, 2.0), (3.0, 4.0), math.pi / 2)
    assert shapes[2] == PolygonShape(((0.0, 0.0), (0.0, 1.0), (1.0, 0.0)))  # as written
    assert shapes[3] == Segment((0.0, 0.0), (1.0, 1.0), 0.1)
    assert shapes[4] == Ellipse(2.0, 1.0, 16, (0.0, 0.0), math.radians(45))
    prop = sc.props[0]
    assert (prop.mass, prop.friction, prop.elasticity) == (2.0, 0.5, 0.25)
    assert sc.playback == Playback(2.0, 50, 0.01, (0.0, -9.81))
    assert sc.study == Study((0.1, 1.0), ((1.0, 1.0, 1.0), (1.0, 5.0, 1.0)), ("start",), None)
    assert sc.optimize == Optimize(
        mover=None, weights=DEFAULT_WEIGHT_RANGE, e=(0.05, 1.0),
        poses=(VaryPose(1, x=(4.0, 12.0), theta=(math.radians(-60), 0.0)),),
        objective="path_length", clearance=0.1, budget=20, seed=3,
    )
    assert (sc.name, sc.description, sc.source) == ("demo", "d", None)


def test_defaults():
    sc = scenario_from_dict(one_mover())
    m = sc.movers[0]
    assert (m.weights, m.e, m.frame, m.samples) == ((1.0, 1.0, 1.0), None, "start", 101)
    assert sc.playback == Playback()
    assert (sc.obstacles, sc.props, sc.study, sc.optimize) == ((), (), None, None)
    assert sc.name == "scenario"
    assert scenario_from_dict(one_mover(), source="dir/my-file.toml").name == "my-file"
    prop = scenario_from_dict(
        one_mover() | {"props": [{"name": "c", "type": "circle", "center": [9, 9], "radius": 1}]}
    ).props[0]
    assert (prop.mass, prop.friction, prop.elasticity) == (1.0, 0.6, 0.0)


def test_name_in_the_file_wins_over_the_stem(tmp_path):
    text = 'name = "given"\n' + scenario_to_toml(scenario_from_dict(one_mover())).split("\n", 1)[1]
    assert load_text(tmp_path, text, "stem.toml").name == "given"


def test_e_may_be_given_for_an_ellipse_body():
    sc = scenario_from_dict(one_mover(body={"type": "ellipse", "a": 2, "b": 1}, e=0.3))
    assert sc.movers[0].e == 0.3


def test_the_paper_plank_has_e_one_tenth():
    m = load_scenario(ROOT / "scenarios" / "paper-two-poses.toml").movers[0]
    ell = geometry.inertia_ellipse(geometry.outline(m.body))
    assert ell.e == pytest.approx(0.1, rel=1e-12)
    assert m.e == 0.1


def test_study_weights_true_and_false():
    base = one_mover() | {"optimize": {"vary": {"weights": False, "e": [0.1, 0.9]}}}
    assert scenario_from_dict(base).optimize.weights is None
    base["optimize"]["vary"] = {"weights": False}
    with pytest.raises(ScenarioError, match="nothing to vary"):
        scenario_from_dict(base)


def test_loading_does_not_modify_the_input():
    data = one_mover(weights=[1, 1, 1]) | {"study": {"e": [0.1]}}
    before = copy.deepcopy(data)
    scenario_from_dict(data)
    assert data == before


def test_study_and_optimize_mover_by_name():
    rod = {**copy.deepcopy(PLANK), "name": "rod", "poses": [[0, 0, 0], [5, 0, 10]]}
    data = {"movers": [copy.deepcopy(PLANK), rod],
            "study": {"mover": "rod", "weights": [[1, 2]]},
            "optimize": {"mover": "rod", "vary": {"poses[1]": {"y": [-1, 1]}}}}
    sc = scenario_from_dict(data)
    assert sc.study.mover == "rod" and sc.optimize.mover == "rod"
    data["optimize"]["vary"] = {"poses[2]": {"y": [-1, 1]}}
    with pytest.raises(ScenarioError, match=r"optimize\.vary\.poses\[2\]: no control pose 2"):
        scenario_from_dict(data)
    del data["study"]["mover"]
    with pytest.raises(ScenarioError, match=r"study\.mover: missing: required when"):
        scenario_from_dict(data)


# --------------------------------------------------------------------------- specific checks


@pytest.mark.parametrize(
    ("changes", "field", "fragment"),
    [
        ({"weights": [1, True, 1]}, "movers[0].weights[1]", "got true (a boolean)"),
        ({"e": False}, "movers[0].e", "must be a number, got false"),
        ({"samples": True}, "movers[0].samples", "must be an integer, got true"),
        ({"poses": [[0, 0, 0], [1, True, 0]]}, "movers[0].poses[1][1]", "a boolean"),
        ({"frame": 1}, "movers[0].frame", "must be a string, got 1"),
        ({"name": ""}, "movers[0].name", "non-empty"),
        ({"name": "a\nb"}, "movers[0].name", "control characters"),
        ({"name": "x" * 101}, "movers[0].name", "at most 100 characters"),
        ({"e": -0.5}, "movers[0].e", "must be in (0, 1]"),
        ({"e": 1.0000001}, "movers[0].e", "axes are swapped"),
        ({"weights": [1, float("nan"), 1]}, "movers[0].weights[1]", "must be finite, got nan"),
        ({"weights": "1, 1, 1"}, "movers[0].weights", "must be an array of 3 numbers"),
        ({"body": {"type": "box", "size": [4, -1]}}, "movers[0].body.size[1]", "must be > 0"),
        ({"body": {"type": "box", "size": [4]}}, "movers[0].body.size", "[x, y] (2 numbers)"),
        ({"body": {"type": "ellipse", "a": 0, "b": 1}}, "movers[0].body.a", "must be > 0"),
        ({"body": {"type": "ellipse", "a": 1, "b": 1, "segments": 2}},
         "movers[0].body.segments", "must be >= 3"),
        ({"body": {"type": "bx", "size": [1, 1]}}, "movers[0].body.type", "(did you mean 'box'?)"),
        ({"body": {"type": "segment", "a": [0, 0], "b": [1, 0]}}, "movers[0].body.type",
         "a segment has no area"),
        ({"body": "box"}, "movers[0].body", "must be a table, got 'box' (a string)"),
        ({"body": {"type": "box", "size": [1e-300, 1]}}, "movers[0].body", "degenerate"),
        ({"poses": [[0, 0, 0], [1, 0, 1e10]]}, "movers[0].poses[1][2]", "at most 1e+09"),
        ({"poses": [[0, 0, 0], [1, 0, 10**400]]}, "movers[0].poses[1][2]", "digits"),
    ],
)
def test_bad_mover_values(changes, field, fragment):
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(one_mover(**changes))
    assert info.value.field == field
    assert fragment in info.value.message


def test_unknown_key_far_from_any_lists_the_allowed_keys():
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(one_mover(zzz=1))
    assert info.value.field == "movers[0].zzz"
    assert "allowed keys: name, body, poses, weights, e, frame, samples" in info.value.message


def test_odd_keys_are_quoted_in_the_field():
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(one_mover(**{"a b": 1}))
    assert info.value.field == 'movers[0]."a b"'


def test_nan_is_reported_before_anything_else():
    data = one_mover(wieghts=[float("inf")])
    with pytest.raises(ScenarioError, match=r"movers\[0\]\.wieghts\[0\]: must be finite, got inf"):
        scenario_from_dict(data)


def test_nan_and_inf_literals_in_a_file(tmp_path):
    text = scenario_to_toml(scenario_from_dict(one_mover()))
    for literal in ("nan", "+inf", "-nan"):
        bad = text.replace("samples = 101", f"samples = {literal}")
        with pytest.raises(ScenarioError, match=r"movers\[0\]\.samples: must be finite"):
            load_text(tmp_path, bad)


def test_denominator_error_names_the_pair():
    data = one_mover(poses=[[0, 0, 0], [10, 0, 150]], weights=[1, 0.25], e=0.1)
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == "movers[0].weights"
    assert "control poses 0 and 1" in info.value.message
    # Equal weights never make the denominator vanish; neither do nearby ones here.
    scenario_from_dict(one_mover(poses=[[0, 0, 0], [10, 0, 150]], e=0.1))
    scenario_from_dict(one_mover(poses=[[0, 0, 0], [10, 0, 150]], weights=[1, 0.8], e=0.1))


def test_denominator_check_takes_e_from_the_body():
    # f_y exceeds 1 only for e < 1: the plank (e = 0.1) fails, a square (e = 1) never does,
    # and a square body told e = 0.1 fails again (e is an override).
    poses, weights = [[0, 0, 0], [10, 0, 150]], [1, 0.25]
    square = {"type": "box", "size": [1, 1], "center": [0.3, -0.2], "angle": 10}
    assert not _loads(one_mover(poses=poses, weights=weights))
    assert _loads(one_mover(body=square, poses=poses, weights=weights))
    assert not _loads(one_mover(body=square, poses=poses, weights=weights, e=0.1))


def _loads(data) -> bool:
    try:
        scenario_from_dict(data)
    except ScenarioError:
        return False
    return True


def test_duplicate_names_across_kinds():
    data = one_mover() | {"props": [{"name": "plank", "type": "box", "size": [1, 1]}]}
    with pytest.raises(ScenarioError, match=r"props\[0\]\.name: duplicate name 'plank' "
                                            r"\(already used by movers\[0\]\)"):
        scenario_from_dict(data)
    data = {"movers": [copy.deepcopy(PLANK), copy.deepcopy(PLANK)]}
    with pytest.raises(ScenarioError, match=r"movers\[1\]\.name: duplicate name"):
        scenario_from_dict(data)


def test_a_closing_vertex_is_not_a_repeat():
    sq = [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]
    scenario_from_dict(one_mover(body={"type": "polygon", "vertices": sq}))


def test_either_winding_is_accepted():
    ccw = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]
    a = scenario_from_dict(one_mover(body={"type": "polygon", "vertices": ccw}))
    b = scenario_from_dict(one_mover(body={"type": "polygon", "vertices": ccw[::-1]}))
    assert a.movers[0].body.vertices == tuple(tuple(map(float, v)) for v in ccw)
    assert b.movers[0].body.vertices[0] == (0.0, 2.0)


@pytest.mark.parametrize(
    ("limit", "value", "data", "field"),
    [
        ("movers", 1, {"movers": [PLANK, {**PLANK, "name": "b"}]}, "movers"),
        ("obstacles", 1, one_mover() | {"obstacles": [
            {"name": f"o{i}", "type": "circle", "center": [0, 0], "radius": 1} for i in range(2)
        ]}, "obstacles"),
        ("props", 1, one_mover() | {"props": [
            {"name": f"p{i}", "type": "circle", "center": [0, 0], "radius": 1} for i in range(2)
        ]}, "props"),
        ("vertices", 4, one_mover(body={"type": "polygon", "vertices": [
            [0, 0], [1, 0], [2, 1], [1, 2], [0, 1]]}), "movers[0].body.vertices"),
        ("samples", 50, one_mover(samples=51), "movers[0].samples"),
        ("steps", 10, one_mover() | {"playback": {"steps": 11}}, "playback.steps"),
        ("convex_pieces", 3, one_mover() | {"obstacles": [
            {"name": f"l{i}", "type": "polygon",
             "vertices": [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]} for i in range(2)
        ]}, "obstacles[1]"),
    ],
)
def test_resource_limits(set_limit, limit, value, data, field):
    set_limit(limit, value)
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == field
    assert str(value) in info.value.message and "limit" in info.value.message


def test_study_grid_limit():
    data = one_mover() | {"study": {"e": [0.1 * k for k in range(1, 11)],
                                    "weights": [[1, 1 + k, 1] for k in range(26)]}}
    with pytest.raises(ScenarioError, match="study: describes 260 motions, more than the limit"):
        scenario_from_dict(data)


def test_huge_file_is_refused(tmp_path, set_limit):
    set_limit("file_bytes", 100)
    path = tmp_path / "big.toml"
    path.write_text("# " + "x" * 200 + "\n")
    with pytest.raises(ScenarioError, match="larger than the limit of 100 bytes"):
        load_scenario(path)


# --------------------------------------------------------------------------- writing


def test_written_text_is_readable_toml():
    sc = scenario_from_dict(one_mover(e=0.1) | {"description": 'say "hi"\\\n\tbye\x01'})
    text = scenario_to_toml(sc)
    # tomli-w escapes quotes, backslashes, newlines and control characters (a tab may stay)
    assert 'description = "say \\"hi\\"\\\\\\n\tbye\\u0001"' in text
    assert tomllib.loads(text)["movers"][0]["poses"] == [[2.0, 4.0, 0.0], [8.0, 15.0, -30.0],
                                                          [20.0, 10.0, -60.0]]
    assert scenario_from_dict(tomllib.loads(text)) == sc


def test_degrees_round_trip_exactly_for_file_values():
    for d in (-60, -30, 0.1, 1 / 3, 12.345, 359.9, -1e-7, 123456.789, 2.5e8):
        rad = math.radians(d)
        back = _degrees(rad)
        assert math.radians(back) == rad
        assert back == d or len(repr(back)) <= len(repr(float(d)))


@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_degrees_never_off_by_more_than_an_ulp(rad):
    back = math.radians(_degrees(rad))
    assert back == rad or abs(back - rad) <= 2 * math.ulp(rad)


names = st.text(alphabet="abcdefghijklmnopqrstuvwxyzé-_ 0123456789", min_size=1, max_size=12)
coord = st.floats(-50, 50, allow_nan=False).map(lambda v: round(v, 3))
positive = st.floats(0.1, 5, allow_nan=False)
degrees = st.one_of(st.integers(-45, 45), st.floats(-45, 45, allow_nan=False))


@st.composite
def star_polygon(draw):
    k = draw(st.integers(3, 9))
    radii = draw(st.lists(st.floats(0.5, 2.0), min_size=k, max_size=k))
    verts = [[r * math.cos(2 * math.pi * i / k), r * math.sin(2 * math.pi * i / k)]
             for i, r in enumerate(radii)]
    return verts[::-1] if draw(st.booleans()) else verts


@st.composite
def shape_table(draw, types):
    t = draw(st.sampled_from(types))
    d = {"type": t}
    if t == "box":
        d["size"] = [draw(positive), draw(positive)]
    elif t == "polygon":
        d["vertices"] = draw(star_polygon())
    elif t == "ellipse":
        d |= {"a": draw(positive), "b": draw(positive)}
        if draw(st.booleans()):
            d["segments"] = draw(st.integers(3, 100))
    elif t == "circle":
        d |= {"center": [draw(coord), draw(coord)], "radius": draw(positive)}
    else:
        d |= {"a": [draw(coord), draw(coord)], "b": [draw(coord), draw(coord)]}
        if d["a"] == d["b"] or draw(st.booleans()):
            d["radius"] = draw(positive)
    if t in ("box", "ellipse") and draw(st.booleans()):
        d |= {"center": [draw(coord), draw(coord)], "angle": draw(degrees)}
    return d


@st.composite
def scenario_dict(draw):
    n_movers = draw(st.integers(1, 2))
    taken = set()

    def fresh(prefix):
        base = draw(names).strip() or prefix
        nm = base
        while nm in taken:
            nm = f"{base}{len(taken)}"
        taken.add(nm)
        return nm

    movers = []
    for _ in range(n_movers):
        n = draw(st.integers(2, 4))
        m = {"name": fresh("m"), "body": draw(shape_table(("box", "polygon", "ellipse"))),
             "poses": [[draw(coord), draw(coord), draw(degrees)] for _ in range(n)]}
        if draw(st.booleans()):
            m["weights"] = [draw(st.floats(0.5, 2.0)) for _ in range(n)]
        if draw(st.booleans()):
            m["e"] = draw(st.floats(0.05, 1.0))
        if draw(st.booleans()):
            m["frame"] = draw(st.sampled_from(["start", "world"]))
        if draw(st.booleans()):
            m["samples"] = draw(st.integers(2, 300))
        movers.append(m)
    data = {"movers": movers}
    if draw(st.booleans()):
        data["name"] = draw(names)
    if draw(st.booleans()):
        data["description"] = draw(st.text(max_size=30))
    obstacles = []
    for _ in range(draw(st.integers(0, 3))):
        obstacles.append({"name": fresh("o"), **draw(shape_table(
            ("circle", "box", "polygon", "segment", "ellipse")))})
    if obstacles or draw(st.booleans()):
        data["obstacles"] = obstacles
    props = []
    for _ in range(draw(st.integers(0, 2))):
        p = {"name": fresh("p"), **draw(shape_table(("box", "polygon", "ellipse", "circle")))}
        if draw(st.booleans()):
            p |= {"mass": draw(positive), "friction": draw(st.floats(0, 1)),
                  "elasticity": draw(st.floats(0, 1))}
        props.append(p)
    if props:
        data["props"] = props
    if draw(st.booleans()):
        pb = {"duration": draw(positive), "tolerance": draw(st.floats(1e-6, 0.5)),
              "gravity": [draw(coord), draw(coord)]}
        if draw(st.booleans()):
            pb["steps"] = draw(st.integers(1, 1000))
        data["playback"] = pb
    target = draw(st.sampled_from(movers))
    n = len(target["poses"])
    if draw(st.booleans()):
        study = {"e": draw(st.lists(st.floats(0.05, 1.0), min_size=1, max_size=3)),
                 "weights": [[draw(st.floats(0.5, 2.0)) for _ in range(n)]],
                 "frames": draw(st.sampled_from([["start"], ["world"], ["start", "world"]]))}
        if n_movers > 1 or draw(st.booleans()):
            study["mover"] = target["name"]
        data["study"] = study
    if draw(st.booleans()):
        vary = {"weights": draw(st.one_of(st.just(True), st.just([0.2, 5.0]))),
                "e": [0.05, draw(st.floats(0.1, 1.0))],
                f"poses[{n - 1}]": {"x": [-1.0, 1.0], "theta": [draw(degrees), 90]}}
        opt = {"vary": vary, "objective": draw(st.sampled_from(
            ["swept_area", "object_norm_length", "path_length", "swept_overlap_area"])),
            "clearance": draw(st.floats(0, 1)), "budget": draw(st.integers(1, 500)),
            "seed": draw(st.integers(0, 2**32))}
        if n_movers > 1 or draw(st.booleans()):
            opt["mover"] = target["name"]
        data["optimize"] = opt
    return data


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario_dict())
def test_generated_scenarios_round_trip(data):
    VALIDATOR.validate(data)
    sc = scenario_from_dict(data, source="gen.toml")
    text = scenario_to_toml(sc)
    again = scenario_from_dict(tomllib.loads(text), source="gen.toml")
    assert again == sc
    assert scenario_to_toml(again) == text


# --------------------------------------------------------------------------- fuzzing

KEYS = ["name", "description", "movers", "obstacles", "props", "playback", "study", "optimize",
        "body", "poses", "weights", "e", "frame", "frames", "samples", "type", "size", "center",
        "angle", "vertices", "a", "b", "radius", "segments", "mass", "friction", "elasticity",
        "duration", "steps", "tolerance", "gravity", "mover", "objective", "clearance",
        "budget", "seed", "vary", "poses[0]", "poses[1]", "x", "y", "theta"]
WORDS = ["box", "polygon", "ellipse", "circle", "segment", "start", "world", "plank", "post",
         "swept_area", "", " ", "poses[1]"]

toml_scalars = st.one_of(
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.sampled_from([0, 1, -1, 2, 3, 64, 65, 10**6, 2**63, -(2**63), 10**400]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, -1.0, 0.5, 1.5, 1e-320, 1e308, math.nan, math.inf]),
    st.text(max_size=8),
    st.sampled_from(WORDS),
    st.datetimes(),
    st.dates(),
    st.times(),
)
toml_values = st.recursive(
    toml_scalars,
    lambda inner: st.lists(inner, max_size=5)
    | st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=6), inner, max_size=4),
    max_leaves=12,
)


def _locations(obj, path=()):
    yield path, obj
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _locations(v, (*path, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _locations(v, (*path, i))


def _get(obj, path):
    for p in path:
        obj = obj[p]
    return obj


def _bases() -> list[dict]:
    out = []
    for p in SCENARIOS:
        with p.open("rb") as fh:
            out.append(tomllib.load(fh))
    out.append(one_mover(weights=[1, 2, 1], e=0.5) | {
        "obstacles": [{"name": "s", "type": "segment", "a": [0, 0], "b": [1, 1]},
                      {"name": "e", "type": "ellipse", "a": 1, "b": 0.5, "segments": 8}],
        "props": [{"name": "c", "type": "circle", "center": [9, 9], "radius": 1, "mass": 2}],
        "playback": {"steps": 10, "tolerance": 0.01, "gravity": [0, -1]},
        "optimize": {"vary": {"weights": True, "e": [0.1, 1],
                              "poses[1]": {"x": [0, 1], "theta": [-10, 10]}}},
    })
    return out


BASES = _bases()


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mutated_scenarios_only_raise_scenario_error(data):
    doc = copy.deepcopy(data.draw(st.sampled_from(BASES)))
    for _ in range(data.draw(st.integers(1, 3))):
        locs = list(_locations(doc))
        path, node = data.draw(st.sampled_from(locs))
        action = data.draw(st.sampled_from(["delete", "replace", "insert"]))
        if action == "delete" and path:
            del _get(doc, path[:-1])[path[-1]]
        elif action == "insert" and isinstance(node, dict):
            node[data.draw(st.sampled_from(KEYS) | st.text(max_size=6))] = data.draw(toml_values)
        elif action == "insert" and isinstance(node, list):
            node.append(data.draw(toml_values))
        elif path:
            _get(doc, path[:-1])[path[-1]] = data.draw(toml_values)
        else:
            doc = data.draw(toml_values)
    try:
        sc = scenario_from_dict(doc, source="fuzz.toml")
    except ScenarioError as exc:
        assert exc.file == "fuzz.toml" and exc.message
        return
    # Whatever loads must also write and load back unchanged.
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(sc)), source="fuzz.toml") == sc


# --------------------------------------------------------------------------- physical claims


def _poses(mover, n=2001, **kw):
    verts = geometry.outline(mover.body)
    ell = geometry.inertia_ellipse(verts)
    principal = compose(mover.poses_array, ell.offset)
    e = kw.get("e", mover.e if mover.e is not None else ell.e)
    out = casteljau(principal, np.linspace(0, 1, n), e=e,
                    weights=kw.get("weights", mover.weights), frame=mover.frame)
    return transform_points(compose(out, inverse(ell.offset)), verts)


def _obstacle(o):
    if isinstance(o.shape, Segment) and o.shape.radius == 0:
        return shapely.LineString([o.shape.a, o.shape.b])
    return shapely.Polygon(geometry.outline(o.shape, 256))


def _clearance(placed, geom) -> float:
    polys = shapely.polygons(placed)
    return float(shapely.distance(polys, geom).min())


def _scenario(stem):
    return load_scenario(ROOT / "scenarios" / f"{stem}.toml")


def test_three_pose_post_e_one_tenth_clears_and_e_one_hits():
    sc = _scenario("three-pose-post")
    post = _obstacle(sc.obstacles[0])
    m = sc.movers[0]
    assert _clearance(_poses(m, e=0.1), post) >= 0.2
    assert _clearance(_poses(m, e=1.0), post) == 0.0


def test_narrow_gap_and_corridor_are_clear():
    for stem, margin in (("narrow-gap", 0.2), ("corridor-bend", 0.3)):
        sc = _scenario(stem)
        placed = _poses(sc.movers[0])
        for o in sc.obstacles:
            assert _clearance(placed, _obstacle(o)) >= margin, (stem, o.name)


def test_l_notch_the_l_clears_the_post_but_its_hull_does_not():
    sc = _scenario("l-notch")
    post = _obstacle(sc.obstacles[0])
    placed = _poses(sc.movers[0])
    assert _clearance(placed, post) >= 0.3
    hulls = shapely.convex_hull(shapely.polygons(placed))
    assert float(shapely.distance(hulls, post).min()) == 0.0


def test_thin_wall_is_stepped_over_by_the_samples_but_crossed():
    sc = _scenario("thin-wall")
    m = sc.movers[0]
    wall = _obstacle(sc.obstacles[0])
    assert m.samples == 5
    assert _clearance(_poses(m, n=m.samples), wall) >= 0.5
    assert _clearance(_poses(m), wall) == 0.0


def test_crates_are_in_the_pushers_way():
    sc = _scenario("crates")
    placed = _poses(sc.movers[0])
    start = shapely.Polygon(placed[0])
    for p in sc.props:
        crate = shapely.Polygon(geometry.outline(p.shape))
        assert start.distance(crate) > 0.5  # not touching at the start
        assert _clearance(placed, crate) == 0.0  # but pushed later


# --------------------------------------------------------------------------- documentation

DOCS = (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")


def test_the_documented_example_loads(tmp_path):
    block = DOCS.split("## Example", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    sc = load_text(tmp_path, block, "narrow-gap.toml")
    assert sc.name == "narrow-gap" and sc.optimize.poses[0].index == 1
    VALIDATOR.validate(tomllib.loads(block))


def test_every_key_is_documented():
    import shapemotion.scenario as mod

    keys = {*mod._TOP_KEYS, *mod._MOVER_KEYS, *mod._PLAYBACK_KEYS, *mod._STUDY_KEYS,
            *mod._OPTIMIZE_KEYS, *mod._VARY_POSE_KEYS, "type", "mass", "friction",
            "elasticity", "weights", "e", "poses[i]"}
    keys |= {k for ks in mod._SHAPE_KEYS.values() for k in ks}
    missing = sorted(k for k in keys if f"`{k}" not in DOCS and f'"{k}"' not in DOCS)
    assert not missing
    for kinds in (mod.BODY_TYPES, mod.OBSTACLE_TYPES, mod.PROP_TYPES, mod.OBJECTIVES):
        assert all(f"`{k}`" in DOCS for k in kinds)

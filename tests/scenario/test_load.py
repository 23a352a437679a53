"""Loading scenario files: the shipped files, the invalid corpus, every check, fuzzing."""

from __future__ import annotations

import copy
import math
import time
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scenario.common import (
    INVALID,
    PLANK,
    ROOT,
    SCENARIOS,
    expected_fragment,
    load_text,
    one_mover,
)
from shapemotion import geometry
from shapemotion.model import (
    LIMITS,
    Box,
    Circle,
    Ellipse,
    Mover,
    Optimize,
    Playback,
    PolygonShape,
    Segment,
    Study,
    VaryPose,
)
from shapemotion.scenario import (
    DEFAULT_WEIGHT_RANGE,
    ScenarioError,
    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)


def test_the_shipped_scenarios_are_there():
    names = {p.stem for p in SCENARIOS}
    assert names >= {
        "paper-two-poses",
        "paper-three-poses",
        "three-pose-post",
        "narrow-gap",
        "l-notch",
        "thin-wall",
        "crates",
        "corridor-bend",
    }


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenarioloads(path):
    sc = load_scenario(path)
    assert sc.name == path.stem
    assert sc.source == str(path)
    assert sc.description and "\n" not in sc.description
    assert sc.movers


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
        "scenarios/x.toml",
        "movers[0].weights[1]",
        "must be > 0, got -1",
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
        "props": [
            {
                "name": "crate",
                "type": "box",
                "size": [1, 1],
                "center": [12, 6],
                "mass": 2,
                "friction": 0.5,
                "elasticity": 0.25,
            }
        ],
        "playback": {"duration": 2, "steps": 50, "tolerance": 0.01, "gravity": [0, -9.81]},
        "study": {"e": [0.1, 1], "weights": [[1, 1, 1], [1, 5, 1]], "frame": "start"},
        "optimize": {
            "objective": "path_length",
            "clearance": 0.1,
            "budget": 20,
            "seed": 3,
            "vary": {
                "weights": True,
                "e": [0.05, 1.0],
                "poses[1]": {"x": [4, 12], "theta": [-60, 0]},
            },
        },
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
        mover=None,
        weights=DEFAULT_WEIGHT_RANGE,
        e=(0.05, 1.0),
        poses=(VaryPose(1, x=(4.0, 12.0), theta=(math.radians(-60), 0.0)),),
        objective="path_length",
        clearance=0.1,
        budget=20,
        seed=3,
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
    data = {
        "movers": [copy.deepcopy(PLANK), rod],
        "study": {"mover": "rod", "weights": [[1, 2]]},
        "optimize": {"mover": "rod", "vary": {"poses[1]": {"y": [-1, 1]}}},
    }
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
        (
            {"body": {"type": "ellipse", "a": 1, "b": 1, "segments": 2}},
            "movers[0].body.segments",
            "must be >= 3",
        ),
        ({"body": {"type": "bx", "size": [1, 1]}}, "movers[0].body.type", "(did you mean 'box'?)"),
        (
            {"body": {"type": "segment", "a": [0, 0], "b": [1, 0]}},
            "movers[0].body.type",
            "a segment has no area",
        ),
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


def test_duplicate_names_across_kinds():
    data = one_mover() | {"props": [{"name": "plank", "type": "box", "size": [1, 1]}]}
    with pytest.raises(
        ScenarioError,
        match=r"props\[0\]\.name: duplicate name 'plank' "
        r"\(already used by movers\[0\]\)",
    ):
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
        (
            "obstacles",
            1,
            one_mover()
            | {
                "obstacles": [
                    {"name": f"o{i}", "type": "circle", "center": [0, 0], "radius": 1}
                    for i in range(2)
                ]
            },
            "obstacles",
        ),
        (
            "props",
            1,
            one_mover()
            | {
                "props": [
                    {"name": f"p{i}", "type": "circle", "center": [0, 0], "radius": 1}
                    for i in range(2)
                ]
            },
            "props",
        ),
        (
            "vertices",
            4,
            one_mover(
                body={"type": "polygon", "vertices": [[0, 0], [1, 0], [2, 1], [1, 2], [0, 1]]}
            ),
            "movers[0].body.vertices",
        ),
        ("samples", 50, one_mover(samples=51), "movers[0].samples"),
        ("steps", 10, one_mover() | {"playback": {"steps": 11}}, "playback.steps"),
        (
            "convex_pieces",
            3,
            one_mover()
            | {
                "obstacles": [
                    {
                        "name": f"l{i}",
                        "type": "polygon",
                        "vertices": [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]],
                    }
                    for i in range(2)
                ]
            },
            "obstacles[1]",
        ),
    ],
)
def test_resource_limits(set_limit, limit, value, data, field):
    set_limit(limit, value)
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.field == field
    assert str(value) in info.value.message and "limit" in info.value.message


def test_huge_file_is_refused(tmp_path, set_limit):
    set_limit("file_bytes", 100)
    path = tmp_path / "big.toml"
    path.write_text("# " + "x" * 200 + "\n")
    with pytest.raises(ScenarioError, match="larger than the limit of 100 bytes"):
        load_scenario(path)


# --------------------------------------------------------------------------- fuzzing

KEYS = [
    "name",
    "description",
    "movers",
    "obstacles",
    "props",
    "playback",
    "study",
    "optimize",
    "body",
    "poses",
    "weights",
    "e",
    "frame",
    "frames",
    "samples",
    "type",
    "size",
    "center",
    "angle",
    "vertices",
    "a",
    "b",
    "radius",
    "segments",
    "mass",
    "friction",
    "elasticity",
    "duration",
    "steps",
    "tolerance",
    "gravity",
    "mover",
    "objective",
    "clearance",
    "budget",
    "seed",
    "vary",
    "poses[0]",
    "poses[1]",
    "x",
    "y",
    "theta",
]
WORDS = [
    "box",
    "polygon",
    "ellipse",
    "circle",
    "segment",
    "start",
    "world",
    "plank",
    "post",
    "swept_area",
    "",
    " ",
    "poses[1]",
]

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
    lambda inner: (
        st.lists(inner, max_size=5)
        | st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=6), inner, max_size=4)
    ),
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
    out.append(
        one_mover(weights=[1, 2, 1], e=0.5)
        | {
            "obstacles": [
                {"name": "s", "type": "segment", "a": [0, 0], "b": [1, 1]},
                {"name": "e", "type": "ellipse", "a": 1, "b": 0.5, "segments": 8},
            ],
            "props": [{"name": "c", "type": "circle", "center": [9, 9], "radius": 1, "mass": 2}],
            "playback": {"steps": 10, "tolerance": 0.01, "gravity": [0, -1]},
            "optimize": {
                "vary": {
                    "weights": True,
                    "e": [0.1, 1],
                    "poses[1]": {"x": [0, 1], "theta": [-10, 10]},
                }
            },
        }
    )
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


# --------------------------------------------------------------------------- cheap refusals

MOVER_TOML = """[[movers]]
name = "plank"
body = { type = "box", size = [4, 0.4] }
poses = [[0, 0, 0], [10, 0, 30]]
"""


@pytest.mark.parametrize("inline", [True, False], ids=["inline", "tables"])
def test_a_million_obstacles_are_refused_before_parsing(tmp_path, inline):
    # Issue 13, item 7: 10^6 obstacles (~58 MB) took 35 s and 1 GB in tomllib before the
    # obstacles limit refused them. The pre-scan counts them first.
    n = 10**6
    if inline:
        entry = '{name="o%d",type="circle",center=[1,2],radius=1},\n'
        body = "obstacles = [\n" + "".join(entry % i for i in range(n)) + "]\n"
        how = "inline tables"
    else:
        entry = '[[obstacles]]\nname="o%d"\ntype="circle"\ncenter=[1,2]\nradius=1\n'
        body = "".join(entry % i for i in range(n))
        how = "[[obstacles]] tables"
    path = tmp_path / "many.toml"
    path.write_text(body + MOVER_TOML if inline else MOVER_TOML + body, encoding="utf-8")
    assert 50e6 < path.stat().st_size < LIMITS["file_bytes"]
    start = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    elapsed = time.perf_counter() - start
    assert elapsed < 5.0
    assert info.value.field == "obstacles"
    assert info.value.message == (
        f"at most {LIMITS['obstacles']} obstacles allowed (the "
        f"obstacles limit), the file has {n} {how}"
    )


def test_the_prescan_does_not_count_braces_of_other_tables(tmp_path, set_limit):
    # Two obstacles, each beside props with inline shapes and a mover body: the count of
    # the obstacles array stops at the next table header.
    set_limit("obstacles", 2)
    text = (
        'obstacles = [{ name = "a", type = "circle", center = [5, 5], radius = 1 },\n'
        '             { name = "b", type = "circle", center = [9, 9], radius = 1 }]\n\n'
        + MOVER_TOML
        + '\n[[props]]\nname = "c"\ntype = "box"\nsize = [1, 1]\ncenter = [20, 20]\n\n'
        '[optimize]\n[optimize.vary]\n"poses[1]" = { x = [8, 12] }\n'
    )
    sc = load_text(tmp_path, text)
    assert [o.name for o in sc.obstacles] == ["a", "b"]
    set_limit("obstacles", 1)
    with pytest.raises(ScenarioError, match="the file has 2 inline tables"):
        load_text(tmp_path, text)


@pytest.mark.parametrize(
    "header", ["[[ obstacles ]]", "[[\tobstacles]]", '[["obstacles"]]', "[[ 'obstacles' ]]"]
)
def test_the_prescan_counts_headers_written_with_spaces_or_quotes(tmp_path, set_limit, header):
    """TOML allows spaces and quotes inside a header's brackets; each form still counts."""
    set_limit("obstacles", 1)
    entry = f'{header}\nname = "o%d"\ntype = "circle"\ncenter = [5, %d]\nradius = 1\n'
    text = MOVER_TOML + "".join(entry % (i, 5 + 3 * i) for i in range(2))
    assert len(tomllib.loads(text)["obstacles"]) == 2  # the forms are valid TOML
    with pytest.raises(ScenarioError, match="the file has 2 \\[\\[obstacles\\]\\] tables"):
        load_text(tmp_path, text)


def test_loading_computes_each_body_frame_once(monkeypatch):
    # The mover check, the denominator preflight and every [study] grid point all need
    # the body's principal frame; it is computed once (and cached for the run).
    from shapemotion.geometry import shapes

    calls = []
    real = shapes.inertia_ellipse
    monkeypatch.setattr(shapes, "inertia_ellipse", lambda v: calls.append(1) or real(v))
    body = {"type": "box", "size": [4.0, 0.4125]}  # a size no other test uses: not cached
    scenario_from_dict(
        one_mover(body=body) | {"study": {"e": [0.2, 0.5, 1.0], "weights": [[1, 2, 1], [1, 1, 1]]}}
    )
    assert len(calls) == 1


def test_model_kinds_and_frames_are_the_motion_packages():
    # The scenario model and the motion package name the same kinds and frames: a
    # scenario can ask for exactly what motion_poses evaluates.
    from shapemotion import model, motion

    assert model.MOTIONS == motion.KINDS
    assert model.FRAMES == motion.FRAMES

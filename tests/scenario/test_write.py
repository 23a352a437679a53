"""Writing scenario files: exact round trips, angles in degrees, generated scenarios."""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scenario.common import (
    SCENARIOS,
    VALIDATOR,
    load_text,
    one_mover,
)
from shapemotion.scenario import (
    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)
from shapemotion.scenario.write import _degrees


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_round_trips(path, tmp_path):
    sc = load_scenario(path)
    text = scenario_to_toml(sc)
    again = load_text(tmp_path, text, path.name)
    assert again == replace(sc, source=again.source)
    assert scenario_to_toml(again) == text
    VALIDATOR.validate(tomllib.loads(text))


# --------------------------------------------------------------------------- writing


def test_written_text_is_readable_toml():
    sc = scenario_from_dict(one_mover(e=0.1) | {"description": 'say "hi"\\\n\tbye\x01'})
    text = scenario_to_toml(sc)
    # quotes, backslashes, newlines and control characters are escaped (a tab may stay)
    assert 'description = "say \\"hi\\"\\\\\\n\tbye\\u0001"' in text
    assert tomllib.loads(text)["movers"][0]["poses"] == [
        [2.0, 4.0, 0.0],
        [8.0, 15.0, -30.0],
        [20.0, 10.0, -60.0],
    ]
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


# a name must hold a non-space character (the loader and the schema both refuse "  ")
names = st.text(
    alphabet="abcdefghijklmnopqrstuvwxyzé-_ 0123456789", min_size=1, max_size=12
).filter(str.strip)
coord = st.floats(-50, 50, allow_nan=False).map(lambda v: round(v, 3))
positive = st.floats(0.1, 5, allow_nan=False)
degrees = st.one_of(st.integers(-45, 45), st.floats(-45, 45, allow_nan=False))


@st.composite
def star_polygon(draw):
    k = draw(st.integers(3, 9))
    radii = draw(st.lists(st.floats(0.5, 2.0), min_size=k, max_size=k))
    verts = [
        [r * math.cos(2 * math.pi * i / k), r * math.sin(2 * math.pi * i / k)]
        for i, r in enumerate(radii)
    ]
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
        m = {
            "name": fresh("m"),
            "body": draw(shape_table(("box", "polygon", "ellipse"))),
            "poses": [[draw(coord), draw(coord), draw(degrees)] for _ in range(n)],
        }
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
        obstacles.append(
            {
                "name": fresh("o"),
                **draw(shape_table(("circle", "box", "polygon", "segment", "ellipse"))),
            }
        )
    if obstacles or draw(st.booleans()):
        data["obstacles"] = obstacles
    props = []
    for _ in range(draw(st.integers(0, 2))):
        p = {"name": fresh("p"), **draw(shape_table(("box", "polygon", "ellipse", "circle")))}
        if draw(st.booleans()):
            p |= {
                "mass": draw(positive),
                "friction": draw(st.floats(0, 1)),
                "elasticity": draw(st.floats(0, 1)),
            }
        props.append(p)
    if props:
        data["props"] = props
    if draw(st.booleans()):
        pb = {
            "duration": draw(positive),
            "tolerance": draw(st.floats(1e-6, 0.5)),
            "gravity": [draw(coord), draw(coord)],
        }
        if draw(st.booleans()):
            pb["steps"] = draw(st.integers(1, 1000))
        data["playback"] = pb
    target = draw(st.sampled_from(movers))
    n = len(target["poses"])
    if draw(st.booleans()):
        study = {
            "e": draw(st.lists(st.floats(0.05, 1.0), min_size=1, max_size=3)),
            "weights": [[draw(st.floats(0.5, 2.0)) for _ in range(n)]],
            "frames": draw(st.sampled_from([["start"], ["world"], ["start", "world"]])),
        }
        if n_movers > 1 or draw(st.booleans()):
            study["mover"] = target["name"]
        data["study"] = study
    if draw(st.booleans()):
        vary = {
            "weights": draw(st.one_of(st.just(True), st.just([0.2, 5.0]))),
            "e": [0.05, draw(st.floats(0.1, 1.0))],
            f"poses[{n - 1}]": {"x": [-1.0, 1.0], "theta": [draw(degrees), 90]},
        }
        opt = {
            "vary": vary,
            "objective": draw(
                st.sampled_from(
                    ["swept_area", "object_norm_length", "path_length", "swept_overlap_area"]
                )
            ),
            "clearance": draw(st.floats(0, 1)),
            "budget": draw(st.integers(1, 500)),
            "seed": draw(st.integers(0, 2**32)),
        }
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


@pytest.mark.parametrize(
    "extra",
    [
        {"motion": "bspline"},
        {"motion": "bspline", "degree": 2, "knots": [0, 0, 0, 0.25, 0.5, 1, 1, 1]},
        {"motion": "bspline", "degree": 1, "weights": [1, 2, 0.5, 1, 3]},
        {"motion": "through", "frame": "pair"},
    ],
)
def test_motion_kind_round_trips_and_is_written_only_when_set(extra):
    data = one_mover(poses=[[0, 0, 0], [4, 2, 20], [8, 0, 40], [12, 2, 60], [16, 0, 80]], **extra)
    VALIDATOR.validate(data)  # the schema accepts what the loader accepts
    sc = scenario_from_dict(data)
    text = scenario_to_toml(sc)
    assert scenario_from_dict(tomllib.loads(text)) == sc
    written = tomllib.loads(text)["movers"][0]
    assert written["motion"] == extra["motion"]
    assert ("degree" in written) == ("degree" in extra)
    assert ("knots" in written) == ("knots" in extra)
    assert ("weights" in written) == (extra["motion"] != "through")


def test_bezier_mover_writes_no_kind_keys():
    written = tomllib.loads(scenario_to_toml(scenario_from_dict(one_mover())))["movers"][0]
    assert not {"motion", "degree", "knots"} & set(written)


# --------------------------------------------------------------------------- layout


def test_poses_are_written_one_inline_array_a_line(tmp_path):
    """As a person writes them: the 3-pose scenario reads in a screenful, not ~80 lines."""
    text = scenario_to_toml(load_scenario(SCENARIOS[0].parent / "three-pose-post.toml"))
    assert (
        "poses = [\n    [2.0, 4.0, 0.0],\n    [8.0, 15.0, -30.0],\n    [20.0, 10.0, -60.0],\n]\n"
        in text
    )
    assert 'body = { type = "box", size = [4.0, 0.4] }\n' in text
    assert "weights = [1.0, 1.0, 1.0]\n" in text
    assert "center = [6.75, 8.3]\n" in text
    assert len(text.splitlines()) <= 40, text


def test_a_polygon_body_and_optimize_vary_are_tables_that_load_back(tmp_path):
    data = one_mover(body={"type": "polygon", "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}) | {
        "optimize": {
            "vary": {"weights": [0.5, 2], "poses[1]": {"y": [10, 20], "theta": [-40, -20]}}
        }
    }
    sc = scenario_from_dict(data)
    text = scenario_to_toml(sc)
    assert "[movers.body]\n" in text and "    [2.0, 1.0],\n" in text
    assert "[optimize.vary]\n" in text and '"poses[1]" = { y = [10.0, 20.0], theta = [' in text
    assert scenario_from_dict(tomllib.loads(text)) == sc


@given(st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=30))
def test_any_string_is_written_as_a_toml_string_that_reads_back(text):
    from shapemotion.scenario.write import _toml_string

    assert tomllib.loads(f"k = {_toml_string(text)}\n")["k"] == text


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_any_finite_float_is_written_as_its_repr_and_reads_back_exactly(x):
    from shapemotion.scenario.write import _toml_value

    back = tomllib.loads(f"k = {_toml_value(x)}\n")["k"]
    assert isinstance(back, float) and back == x and math.copysign(1, back) == math.copysign(1, x)

"""The [family] table: strict reading with scoped messages, and scenes from (seed, k) alone."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

from shapemotion import geometry, trials
from shapemotion.errors import ScenarioError
from shapemotion.model import Circle, PolygonShape
from shapemotion.scenario import load_scenario

HERE = Path(__file__).resolve().parent
SMALL = HERE / "small-family.toml"
ROOT = HERE.parents[1]
SHIPPED = ROOT / "scenarios" / "families" / "plank-posts.toml"


def _write(tmp_path, old: str, new: str) -> Path:
    text = SMALL.read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / "f.toml"
    p.write_text(text.replace(old, new, 1), encoding="utf-8")
    return p


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "radius = [0.2, 0.5]",
            "radius = [0.2, -0.5]",
            "family.obstacles[0].radius[1]: must be > 0, got -0.5",
        ),
        ("radius = [0.2, 0.5]", "radius = [0.5, 0.2]", "family.obstacles[0].radius: need lo <= hi"),
        (
            "scenes = 300",
            "scenes = 300\nsede = 3",
            "family.sede: unknown key for [family]; did you mean 'seed'?",
        ),
        ("poses = [0.5, 0.5, 5]", "pose = [0.5, 0.5, 5]", "family.jitter.pose: unknown key"),
        ('e = ["body", 1.0]', 'e = ["bdy", 1.0]', "family.settings.e[0]: must be a number"),
        ('e = ["body", 1.0]', 'e = ["body", 1.5]', "family.settings.e[1]: must be in (0, 1]"),
        ('e = ["body", 1.0]', "weights = [[1, 1]]", "family.settings.weights[0]: need at least 3"),
        (
            'shape = "star"',
            'shape = "stra"',
            "family.obstacles[1].shape: unknown shape 'stra'; must be one of 'convex', "
            "'star' (did you mean 'star'?)",
        ),
        ('type = "circle"', 'type = "circel"', "family.obstacles[0].type: unknown type 'circel'"),
        (
            "count = [1, 3]",
            "count = [1, 3]\nwidth = 2",
            "family.obstacles[0].width: not used by a circle",
        ),
        ("scenes = 300", "scenes = 10000000", "family.scenes: 10000000 scenes × 2 settings"),
        (
            'e = ["body", 1.0]',
            'motion = ["bezier", "bspline"]',
            "family.settings.motion: setting motion=bspline: a degree-3 B-spline needs at least 4",
        ),
    ],
)
def test_bad_family_values_name_their_field(tmp_path, old, new, message):
    path = _write(tmp_path, old, new)
    with pytest.raises(ScenarioError) as err:
        trials.load_family(path)
    assert f"{path}: {message}" in str(err.value)
    # the loader checks [family] too, so `check` and `run` refuse it the same way
    with pytest.raises(ScenarioError):
        load_scenario(path)


def test_the_cli_refuses_a_bad_family_in_one_line_and_writes_nothing(tmp_path):
    path = _write(tmp_path, "region = [1, 0.5, 5, 3.5]", "region = [1, 0.5, 5]")
    out = tmp_path / "out"
    res = subprocess.run(
        [sys.executable, "-m", "shapemotion", "trials", str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert "family.obstacles[0].region: need at least 4" in lines[0]
    assert not out.exists()


def test_a_file_without_family_is_refused_by_trials_only():
    with pytest.raises(ScenarioError, match="family: missing"):
        trials.load_family(ROOT / "scenarios" / "three-pose-post.toml")


def test_scene_k_depends_on_seed_and_k_alone():
    base, fam = trials.load_family(SMALL)
    forward = [trials.scene(base, fam, k) for k in range(8)]
    backward = [trials.scene(base, fam, k) for k in reversed(range(8))][::-1]
    assert forward == backward
    assert len({tuple(s.obstacles) for s in forward}) == 8  # scenes differ
    again = trials.load_family(SMALL)[1]
    assert trials.scene(base, again, 5) == forward[5]


def test_generated_obstacles_stay_in_their_ranges():
    base, fam = trials.load_family(SMALL)
    counts = []
    for k in range(200):
        sc = trials.scene(base, fam, k)
        gen = [o for o in sc.obstacles if o.name.startswith("family-")]
        circles = [o.shape for o in gen if o.name.startswith("family-0-")]
        polys = [o.shape for o in gen if o.name.startswith("family-1-")]
        counts.append(len(circles))
        assert 1 <= len(circles) <= 3 and len(polys) <= 1
        for c in circles:
            assert isinstance(c, Circle) and 0.2 <= c.radius <= 0.5
            assert 1 <= c.center[0] <= 5 and 0.5 <= c.center[1] <= 3.5
        for p in polys:
            assert isinstance(p, PolygonShape) and len(p.vertices) in (8, 10, 12)
            poly = shapely.Polygon(p.vertices)
            assert poly.is_valid  # a star is simple
            r = np.hypot(*(np.asarray(p.vertices) - np.mean(p.vertices, axis=0)).T)
            assert r.max() <= 0.4 + 1e-12
            geometry.outline(p)  # the model accepts it
        m = sc.movers[0]
        mid = np.asarray(m.poses[1]) - np.asarray(base.movers[0].poses[1])
        assert abs(mid[0]) <= 0.5 and abs(mid[1]) <= 0.5 and abs(np.rad2deg(mid[2])) <= 5 + 1e-9
        assert m.poses[0] == base.movers[0].poses[0] and m.poses[2] == base.movers[0].poses[2]
    assert set(counts) == {1, 2, 3}  # inclusive bounds, each reached


def test_convex_generated_polygons_are_convex(tmp_path):
    path = _write(tmp_path, 'shape = "star"', 'shape = "convex"')
    base, fam = trials.load_family(path)
    seen = 0
    for k in range(100):
        for o in trials.scene(base, fam, k).obstacles:
            if o.name.startswith("family-1-"):
                poly = shapely.Polygon(o.shape.vertices)
                assert abs(poly.convex_hull.area - poly.area) < 1e-12 * poly.area
                seen += 1
    assert seen > 10


def test_the_shipped_family_loads_and_pairs_body_e_against_1():
    _, fam = trials.load_family(SHIPPED)
    assert [s.label for s in fam.settings] == ["e=body", "e=1"]
    assert fam.rows == 600


def test_family_files_match_the_scenario_schema():
    import json
    import tomllib

    import jsonschema

    schema = json.loads((ROOT / "docs" / "scenario.schema.json").read_text(encoding="utf-8"))
    for path in (SMALL, SHIPPED):
        jsonschema.validate(tomllib.loads(path.read_text(encoding="utf-8")), schema)
    bad = tomllib.loads(SMALL.read_text(encoding="utf-8"))
    bad["family"]["obstacles"][0]["radius"] = [0.2, -1]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scene", "0"], "--scene: needs -o FILE"),
        (["--scene", "300", "-o", "{tmp}/s.toml"], "--scene: must be in [0, 299], got 300"),
        (["--scene", "0", "--setting", "2", "-o", "{tmp}/s.toml"], "--setting: must be in [0, 1]"),
        (["--out", "{tmp}/o", "--setting", "1"], "--setting: only used with --scene"),
        (["--out", "{tmp}/o", "--workers", "0"], "--workers: must be >= 1, got 0"),
        (["--out", "{tmp}/o", "--batch", "0"], "--batch: must be >= 1, got 0"),
        (["--out", "{tmp}/o", "--swept-rtol", "2"], "--swept-rtol: must be in [1e-6, 1)"),
        ([], "--out: required (or --scene K -o FILE)"),
        (["--out", "{tmp}/o", "--dask", "nonsense:///"], "dask: not a usable scheduler address"),
    ],
)
def test_bad_options_exit_2_in_one_line_writing_nothing(tmp_path, capsys, args, message):
    from shapemotion.cli import main

    argv = ["trials", str(SMALL), *(a.format(tmp=tmp_path) for a in args)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_scene_writes_a_plain_scenario_that_loads_back_to_the_scene(tmp_path):
    from shapemotion.cli import main

    base, fam = trials.load_family(SMALL)
    for k, j in ((4, None), (4, 1)):
        out = tmp_path / f"s{k}{j}.toml"
        extra = [] if j is None else ["--setting", str(j)]
        assert main(["trials", str(SMALL), "--scene", str(k), *extra, "-o", str(out)]) == 0
        sc = load_scenario(out)
        want = trials.scene(base, fam, k)
        if j is not None:
            want = trials.setting_scenario(want, fam, fam.settings[j])
        assert sc.movers == want.movers and sc.obstacles == want.obstacles
        assert sc.movers[0].e == (None if j is None else 1.0)

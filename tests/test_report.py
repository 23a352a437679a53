"""The run report: fixed keys, determinism, and the CLI's run/check behaviour."""

import json
from pathlib import Path

import pytest

from conftest import SCENARIOS
from shapemotion.cli import main
from shapemotion.model import Overrides
from shapemotion.pipeline import run_scenario
from shapemotion.report import run_to_dict, to_json, to_markdown, to_text
from shapemotion.scenario import load_scenario

MOVER_KEYS = {
    "name",
    "body",
    "motion",
    "collision",
    "swept_area",
    "swept_area_error_bound",
    "swept_overlap_area",
    "clearance",
    "path_length",
    "object_norm_length",
    "deviation_from_bezier",
}


@pytest.fixture(scope="module")
def post_reports():
    sc = load_scenario(SCENARIOS / "three-pose-post.toml")
    return {e: run_to_dict(run_scenario(sc, Overrides(e=e))) for e in (0.1, 1.0)}


def test_fixed_keys(post_reports):
    rep = post_reports[0.1]
    assert {"scenario", "source", "version", "movers", "props"} <= rep.keys()
    m = rep["movers"][0]
    assert m.keys() >= MOVER_KEYS
    assert {"area", "a", "b", "e", "convex_pieces"} <= m["body"].keys()
    assert {"e", "e_source", "weights", "frame", "degree"} <= m["motion"].keys()
    assert {"collided", "first_contact_s", "contact_fraction", "max_depth", "contacts"} <= m[
        "collision"
    ].keys()
    assert {"min", "s", "with"} <= m["clearance"].keys()
    assert m["motion"]["e_source"] == "override"


def test_post_scenario_one_e_hits_the_other_clears(post_reports):
    clear, hit = post_reports[0.1]["movers"][0], post_reports[1.0]["movers"][0]
    assert not clear["collision"]["collided"] and clear["clearance"]["min"] > 0
    assert hit["collision"]["collided"]
    (contact,) = hit["collision"]["contacts"]
    assert contact["with"] == "post" and contact["kind"] == "obstacle"
    assert 0 < contact["s_start"] < contact["s_end"] < 1
    assert hit["collision"]["first_contact_s"] == contact["s_start"]
    # The 0.4-thick plank passes over the whole 0.3-radius post: the deepest escape is
    # half the thickness plus the radius, 0.2 + 0.3 = 0.5, and clearance is minus that.
    assert contact["max_depth"] == pytest.approx(0.5, abs=1e-3)
    assert hit["clearance"]["min"] == pytest.approx(-contact["max_depth"], abs=1e-9)
    assert hit["swept_overlap_area"] > 0 and clear["swept_overlap_area"] == 0


def test_same_input_gives_byte_identical_json():
    sc = load_scenario(SCENARIOS / "thin-wall.toml")
    a = to_json(run_to_dict(run_scenario(sc)))
    b = to_json(run_to_dict(run_scenario(load_scenario(SCENARIOS / "thin-wall.toml"))))
    assert a == b
    assert json.loads(a)["movers"][0]["collision"]["collided"]


def test_markdown_and_text_carry_the_numbers(post_reports):
    rep = post_reports[1.0]
    md, txt = to_markdown(rep), to_text(rep)
    assert "| collided | yes |" in md and "with `post`" in md
    assert "COLLISION" in txt and "contact with post" in txt


def test_run_writes_reports_and_exit_codes(tmp_path, capsys):
    out = tmp_path / "out"
    scen = str(SCENARIOS / "three-pose-post.toml")
    assert main(["run", scen, "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["report.json", "report.md"]
    assert main(["run", scen, "--out", str(out), "--e", "1", "--fail-on-collision"]) == 1
    assert json.loads((out / "report.json").read_text())["collided"] is True
    assert main(["run", scen, "--out", str(out), "--e", "0.1", "--fail-on-collision"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--e", "1.5"], "--e: must be in (0, 1]"),
        (["--weights", "1,1"], "--weights: mover 'plank' has 3 control poses, got 2"),
        (["--mover", "nobody", "--e", "0.5"], "--mover: no mover named 'nobody'"),
        (["--mover", "plank"], "--mover: selects the mover that --e, --weights or --frame change"),
        (["--samples", "1"], "--samples: must be in [2,"),
        (["--tolerance", "-1"], "--tolerance"),
    ],
)
def test_run_bad_overrides_write_nothing(tmp_path, capsys, args, fragment):
    out = tmp_path / "out"
    assert main(["run", str(SCENARIOS / "three-pose-post.toml"), "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_invalid_scenarios_exit_2_with_one_line(tmp_path, capsys):
    for path in sorted(Path(__file__).parent.joinpath("data", "invalid").glob("*.toml")):
        out = tmp_path / path.stem
        assert main(["run", str(path), "--out", str(out)]) == 2, path.name
        err = capsys.readouterr().err
        assert err.startswith("error: ") and err.count("\n") == 1, (path.name, err)
        assert not out.exists()
        assert main(["check", str(path)]) == 2
        assert capsys.readouterr().err.count("\n") == 1


def test_check_summarises_every_shipped_scenario(capsys):
    files = sorted(str(p) for p in SCENARIOS.glob("*.toml"))
    assert main(["check", *files]) == 0
    out = capsys.readouterr().out
    assert out.count(": ok") == len(files)
    assert "convex piece" in out and "area 1.6" in out


def test_hundred_thousand_obstacles_are_refused_not_crashed(tmp_path, capsys):
    # pymunk has been reported to crash with ~40k static shapes (pymunk issue #168): the
    # loader refuses the scenario with the limit stated, and nothing is written.
    rows = ",\n".join(
        f'{{name = "o{k}", type = "circle", center = [{k}, 5], radius = 0.1}}'
        for k in range(100_000)
    )
    path = tmp_path / "crowd.toml"
    path.write_text(
        f'obstacles = [\n{rows}\n]\n\n[[movers]]\nname = "m"\n'
        'body = { type = "box", size = [1, 1] }\nposes = [[0, 0, 0], [1, 0, 0]]\n'
    )
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "obstacles" in err and "20000" in err and "100000" in err
    assert not out.exists()


def test_run_format_json_without_out_prints_only_json(capsys):
    assert main(["run", str(SCENARIOS / "thin-wall.toml"), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"] == "thin-wall"


def test_check_reports_every_file_and_fails_if_any_is_bad(capsys):
    good = str(SCENARIOS / "thin-wall.toml")
    bad = str(Path(__file__).parent / "data" / "invalid" / "nan.toml")
    assert main(["check", good, bad, str(SCENARIOS / "crates.toml")]) == 2
    cap = capsys.readouterr()
    assert cap.out.count(": ok") == 2 and cap.err.count("error: ") == 1


def test_unwritable_outputs_are_refused_before_running(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("")
    scen = str(SCENARIOS / "three-pose-post.toml")
    assert main(["render", scen, "-o", str(afile / "x.png")]) == 2
    assert "-o: " in capsys.readouterr().err
    (tmp_path / "dir.png").mkdir()
    assert main(["render", scen, "-o", str(tmp_path / "dir.png")]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert main(["run", scen, "--out", str(afile / "sub")]) == 2
    assert "--out: " in capsys.readouterr().err


def test_a_pole_met_during_refinement_names_the_file_and_mover(tmp_path, capsys):
    # W_y vanishes only in a window about 1e-5 wide that the loader's 1001-point check
    # steps over (weights found by bisection on the pole's edge); refinement finds it.
    path = tmp_path / "pole.toml"
    path.write_text(
        '[[movers]]\nname = "m"\nbody = { type = "box", size = [1, 0.1] }\n'
        "poses = [[0, 0, 0], [0, 10, 150]]\nweights = [1, 0.4689893005907897]\n"
        'e = 0.1\nsamples = 11\n\n[[obstacles]]\nname = "o"\ntype = "circle"\n'
        "center = [30, 30]\nradius = 1\n"
    )
    assert main(["check", str(path)]) == 0
    capsys.readouterr()
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: movers[0].weights: " in err and "vanishes" in err

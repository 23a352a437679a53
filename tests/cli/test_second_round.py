"""What a new user met on a second try of the CLI: inputs, words and help (docs/fit.md,
docs/scenarios.md). Each test runs the real command on real files."""

from __future__ import annotations

import csv
import json
import re

from conftest import ROOT, SCENARIOS
from shapemotion.cli import main

POST = str(SCENARIOS / "three-pose-post.toml")
SLALOM = str(SCENARIOS / "slalom-keyframes.toml")
POSES = "x,y,theta_deg\n0,0,0\n5,2,30\n10,0,60\n15,3,90\n"


def _error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, err
    return lines[0]


def _fit(tmp_path, csv_bytes: bytes, *extra):
    f = tmp_path / "poses.csv"
    f.write_bytes(csv_bytes)
    return main(["fit", str(f), "--body", "box:4x0.4", "--out", str(tmp_path / "o"), *extra])


# -- inputs ----------------------------------------------------------------------------------


def test_a_csv_with_a_utf8_bom_reads_as_without(tmp_path, capsys):
    """A spreadsheet's BOM is not part of the first column's name."""
    assert _fit(tmp_path, b"\xef\xbb\xbf" + POSES.encode()) == 0, capsys.readouterr().err
    d = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert [r["row"] for r in d["residuals"]] == [2, 3, 4, 5]


def test_a_semicolon_csv_is_read_and_the_delimiter_named(tmp_path, capsys):
    """The same poses separated by ';' give the same fit as with ','."""
    assert _fit(tmp_path, POSES.replace(",", ";").encode()) == 0, capsys.readouterr().err
    semi = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert _fit(tmp_path, POSES.encode()) == 0
    comma = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert semi["control_poses"] == comma["control_poses"]
    assert semi["settings"]["delimiter"] == ";" and comma["settings"]["delimiter"] == ","


def test_a_csv_with_mixed_delimiters_is_refused_by_name(tmp_path, capsys):
    assert _fit(tmp_path, b"x;y,theta_deg\n0,0,0\n1,1,1\n") == 2
    line = _error(capsys)
    assert "comma-separated" in line and "'x;y,theta_deg'" in line
    assert not (tmp_path / "o").exists()


def test_a_non_utf8_csv_names_the_row_and_the_column(tmp_path, capsys):
    assert _fit(tmp_path, b"x,y,theta_deg\n0,0,0\n5,2,30\n\xe9,0,60\n") == 2
    line = _error(capsys)
    assert "poses.csv: row 4, x: not UTF-8" in line, line
    assert not (tmp_path / "o").exists()


def test_a_directory_given_as_poses_is_named_as_one(tmp_path, monkeypatch, capsys):
    (tmp_path / "adir.csv").mkdir()
    monkeypatch.chdir(tmp_path)
    assert main(["fit", "adir.csv", "--body", "box:4x0.4", "--out", "o"]) == 2
    assert "adir.csv: is a directory" in _error(capsys)


def test_a_bezier_fit_of_three_poses_defaults_to_three_controls(tmp_path, capsys):
    """Three poses fit by default with a quadratic Bezier motion, which interpolates them."""
    three = "x,y,theta_deg\n0,0,0\n5,2,30\n10,0,60\n"
    assert _fit(tmp_path, three.encode(), "--kind", "bezier") == 0, capsys.readouterr().err
    d = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert d["degree"] == 2 and len(d["control_poses"]) == 3
    assert d["summary"]["object_norm"]["max"] < 1e-6  # 3 controls through 3 poses


def test_a_bspline_fit_of_three_poses_defaults_to_degree_two(tmp_path, capsys):
    three = "x,y,theta_deg\n0,0,0\n5,2,30\n10,0,60\n"
    assert _fit(tmp_path, three.encode()) == 0, capsys.readouterr().err
    d = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert d["kind"] == "bspline" and d["degree"] == 2 and len(d["control_poses"]) == 3
    assert _fit(tmp_path, three.encode(), "--degree", "3") == 2  # asked for: still refused
    assert "degree 3 needs at least 4" in _error(capsys)


def test_bezier_controls_one_blames_controls_not_degree(tmp_path, capsys):
    assert _fit(tmp_path, POSES.encode(), "--kind", "bezier", "--controls", "1") == 2
    line = _error(capsys)
    assert line.startswith("error: --controls:") and "--degree" not in line, line


def test_compare_weights_on_keyframes_is_refused_up_front(tmp_path, capsys):
    out = tmp_path / "c"
    argv = ["compare", SLALOM, "--weights", "1,1,1,1,1,1,1,1", "--out", str(out)]
    assert main(argv) == 2
    line = _error(capsys)
    assert "--weights" in line and "through" in line, line
    assert not out.exists()


def _two_movers(tmp_path):
    f = tmp_path / "two.toml"
    f.write_text(
        '[[movers]]\nname = "a"\nbody = { type = "box", size = [1, 0.2] }\n'
        "poses = [[0, 0, 0], [5, 0, 0]]\n"
        '[[movers]]\nname = "b"\nbody = { type = "box", size = [1, 0.2] }\n'
        "poses = [[0, 5, 0], [3, 6, 0], [5, 5, 0]]\n"
    )
    return str(f)


def test_run_weights_for_one_of_two_movers_suggests_mover(tmp_path, capsys):
    assert main(["run", _two_movers(tmp_path), "--weights", "1,2"]) == 2
    line = _error(capsys)
    assert "--mover" in line and "'b'" in line, line
    assert main(["run", _two_movers(tmp_path), "--weights", "1,2", "--mover", "a"]) == 0


def test_a_negative_size_is_refused_by_its_rule(tmp_path, capsys):
    argv = ["render", POST, "-o", str(tmp_path / "a.png"), "--size", "-5x500"]
    assert main(argv) == 2
    line = _error(capsys)
    assert "--size: each side must be in [16," in line and "'-5x500'" in line, line


def test_a_negative_weight_list_reaches_the_weight_rule(capsys):
    assert main(["motion", "--poses", "0,0,0;5,0,0", "--e", "0.5", "--weights", "-1,2"]) == 2
    assert "must be > 0" in _error(capsys)


# -- words -----------------------------------------------------------------------------------


def test_compare_prints_the_bodys_e_without_float_noise(tmp_path, capsys):
    """The slalom plank's e is 0.4 / 2, which the division makes 0.20000000000000004."""
    out = tmp_path / "c"
    assert main(["compare", SLALOM, "--frame", "start", "--out", str(out)]) == 0, (
        capsys.readouterr().err
    )
    rows = list(csv.DictReader((out / "compare.csv").read_text().splitlines()))
    assert [r["e"] for r in rows] == ["0.2"]
    d = json.loads((out / "compare.json").read_text())
    assert [r["e"] for r in d["rows"]] == [0.2]
    assert "0.20000000000000004" not in (out / "compare.md").read_text()
    # and a resume finds the row it wrote
    assert main(["compare", SLALOM, "--frame", "start", "--out", str(out), "--resume"]) == 0
    assert "1 rows" in capsys.readouterr().err


def test_fit_json_settings_keep_the_e_the_user_gave(tmp_path, capsys):
    assert _fit(tmp_path, POSES.encode(), "--e", "0.1") == 0
    d = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert d["settings"]["e"] == 0.1 and d["e"] == 0.1
    assert _fit(tmp_path, POSES.encode()) == 0  # e from the body: 0.4 / 4
    d = json.loads((tmp_path / "o" / "fit.json").read_text())
    assert d["settings"]["e"] is None and d["e"] == 0.1


def test_a_study_error_names_e_as_written(tmp_path, capsys):
    """A [study] row whose denominator vanishes names its e as 0.1, not 0.10000000000000002."""
    f = tmp_path / "s.toml"
    f.write_text(
        '[[movers]]\nname = "p"\nbody = { type = "box", size = [4, 0.4] }\n'
        "poses = [[0, 0, 0], [5, 5, 170], [10, 0, 340]]\n"
        "[study]\nweights = [[1, 1, 1], [1, 10000, 1]]\n"
    )
    assert main(["check", str(f)]) == 2
    line = _error(capsys)
    assert "with e = 0.1," in line, line


def test_check_calls_keyframes_keyframes_and_lists_no_weights(capsys):
    assert main(["check", SLALOM]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("keyframes"))
    assert "weights" not in line and "control" not in out.lower()
    assert main(["check", POST]) == 0
    out = capsys.readouterr().out
    assert "poses (2, 4, 0°)" in out and "weights 1, 1, 1" in out


def _help(argv, capsys) -> str:
    assert main([*argv, "--help"]) == 0
    return " ".join(capsys.readouterr().out.split())


def test_optimize_help_says_the_weight_range_and_the_angle_unit(capsys):
    text = _help(["optimize"], capsys)
    assert "first weight at 1" in text and "in 0.1 to 10" in text
    assert "degrees" in text


def test_compare_help_names_frames_and_the_grid_limit(capsys):
    from shapemotion.model import LIMITS

    text = _help(["compare"], capsys)
    assert "frame" in text.split("options:")[0]  # in the description, not just --frame
    assert f"at most {LIMITS['study_points']}" in text


def test_fit_help_explains_each_parametrization(capsys):
    text = _help(["fit"], capsys)
    for choice in ("objectnorm", "chord", "uniform", "given"):
        assert re.search(rf"{choice}[: ]", text.split("--parametrize", 1)[1]), choice
    assert "distance" in text.split("--parametrize", 1)[1]


def test_the_readme_examples_write_under_out():
    """Every output path in the README's commands is inside out/, which .gitignore lists."""
    text = (ROOT / "README.md").read_text()
    assert "out/" in (ROOT / ".gitignore").read_text().splitlines()
    cmds = re.findall(r"`(shapemotion [^`]*)`", text)
    paths = [
        m.group(2)
        for c in cmds
        for m in re.finditer(r"(--out|-o)\s+(\S+)", c)
        if not m.group(2).isupper() and "FILE" not in m.group(2)
    ]
    assert paths, "the README shows commands with outputs"
    assert all(p.startswith("out/") for p in paths), paths

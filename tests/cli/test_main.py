"""The CLI's contract: exit codes, one-line errors, refusals instead of silence."""

from __future__ import annotations

import json

import pytest

from conftest import SCENARIOS
from shapemotion.cli import main

POST = str(SCENARIOS / "three-pose-post.toml")


def _one_error_line(err: str) -> str:
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    return err


def test_a_bug_inside_run_is_an_internal_error_exit_3(monkeypatch, capsys):
    # A numpy broadcast error is a ValueError, but not bad input: our bug, not the user's.
    from shapemotion import pipeline

    def broken(*args, **kw):
        raise ValueError("operands could not be broadcast together with shapes (3,) (4,)")

    # pipeline._run is private: it is where run_scenario does its work, so a bug injected
    # there is a bug inside a run, past every input check.
    monkeypatch.setattr(pipeline, "_run", broken)
    assert main(["run", POST]) == 3
    err = _one_error_line(capsys.readouterr().err)
    assert "internal error" in err and "--debug" in err and "broadcast" in err


def test_debug_shows_the_traceback_of_an_internal_error(monkeypatch, capsys):
    from shapemotion import pipeline

    def broken(*args, **kw):
        raise RuntimeError("boom")

    monkeypatch.setattr(pipeline, "_run", broken)
    assert main(["run", POST, "--debug"]) == 3
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "RuntimeError: boom" in err


def test_bad_input_with_debug_shows_its_traceback_and_still_exits_2(capsys):
    assert main(["run", POST, "--e", "7", "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "error: --e: must be in (0, 1]" in err


def test_no_command_prints_usage_and_exits_2(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: shapemotion") and "a command is required" in err


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["run", "a.toml", "b.toml"], "shapemotion run: unrecognized arguments: b.toml"),
        (["run", POST, "--sample", "3"], "shapemotion run: unrecognized arguments: --sample"),
        (["run", POST, "--frames", "60"], "--frames: only used with --gif or --png"),
        (["run", POST, "--out", "x", "--png", "--fps", "10"], "--fps: only used with --gif"),
        (["run", POST, "--mover", "plank"], "--mover: selects the mover that --e"),
        (["render", POST, "-o", "x.png", "--frames", "9"], "--frames/--fps: only used for a GIF"),
        (["render", POST, "-o", "x.gif", "--fps", "60"], "--fps: must be in [1, 50]"),
        (["compare", POST, "--out", "x", "--e", ""], "--e: expected comma-separated numbers"),
        (["compare", POST, "--out", "x", "--weights", ""], "--weights: expected weight sets"),
        (["motion", "--poses", "1e308,4,0;-1e308,10,-60", "--e", "0.1"], "at most 1e+09"),
        (["motion", "--poses", "1,4,0;2,10,2e6", "--e", "0.1"], "at most 1e+06 degrees"),
    ],
)
def test_refusals_name_the_option(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert fragment in _one_error_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_format_none_is_silent_and_text_is_the_default_without_out(capsys, tmp_path):
    assert main(["run", POST, "--format", "none"]) == 0
    assert capsys.readouterr().out == ""
    assert main(["run", POST, "--out", str(tmp_path / "o")]) == 0
    assert capsys.readouterr().out == ""
    assert main(["run", POST]) == 0
    assert capsys.readouterr().out.startswith("three-pose-post: clear")


def test_check_names_shape_types_as_the_file_does(capsys, tmp_path):
    f = tmp_path / "p.toml"
    f.write_text(
        '[[movers]]\nname = "m"\nbody = { type = "box", size = [1, 1] }\n'
        "poses = [[0, 0, 0], [5, 0, 0]]\n"
        '[[obstacles]]\nname = "tri"\ntype = "polygon"\n'
        "vertices = [[2, 2], [3, 2], [2, 3]]\n"
    )
    assert main(["check", str(f)]) == 0
    out = capsys.readouterr().out
    assert "obstacle tri: polygon\n" in out and "polygonshape" not in out


@pytest.mark.parametrize("blocked", ["report.md", "figure.png", "animation.gif"])
def test_run_writes_its_outputs_all_or_nothing(blocked, tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / blocked).mkdir()  # a directory where one output must go
    assert main(["run", POST, "--out", str(out), "--gif", "--png", "--frames", "4"]) == 2
    assert blocked in _one_error_line(capsys.readouterr().err)
    assert sorted(p.name for p in out.iterdir()) == [blocked]


def test_an_old_report_set_stays_whole_when_the_new_one_cannot_be_written(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", POST, "--out", str(out)]) == 0
    old = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "figure.png").mkdir()
    assert main(["run", POST, "--out", str(out), "--e", "1", "--png"]) == 2
    capsys.readouterr()
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == old
    assert json.loads(old["report.json"])["overrides"]["e"] is None


def test_a_directory_given_as_scenario_is_named_once(tmp_path, monkeypatch, capsys):
    (tmp_path / "adir.toml").mkdir()
    monkeypatch.chdir(tmp_path)
    assert main(["run", "adir.toml"]) == 2
    err = _one_error_line(capsys.readouterr().err)
    assert err == "error: adir.toml: is a directory, not a scenario file\n"


def test_schema_command_prints_the_checked_in_schema(capsys, tmp_path):
    from conftest import ROOT

    assert main(["schema"]) == 0
    printed = capsys.readouterr().out
    assert printed == (ROOT / "docs" / "scenario.schema.json").read_text(encoding="utf-8")
    assert json.loads(printed)["title"] == "shapemotion scenario file"
    out = tmp_path / "s.json"
    assert main(["schema", "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == printed


def test_a_tight_swept_rtol_narrows_the_bracket_around_the_estimate(tmp_path, capsys):
    # At 1e-5 the bracket is tighter than the estimate's default 1e-4 refinement: the
    # estimate must be refined too (this was an internal error, exit 3).
    out = tmp_path / "o"
    assert main(["run", POST, "--out", str(out), "--swept-rtol", "1e-5"]) == 0
    m = json.loads((out / "report.json").read_text())["movers"][0]
    lower, upper = m["swept_area_bounds"]
    assert lower <= m["swept_area"] <= upper and (upper - lower) / lower <= 1e-5
    capsys.readouterr()
    assert main(["run", POST, "--swept-rtol", "1e-7"]) == 2
    assert "--swept-rtol: must be in [1e-06, 1)" in _one_error_line(capsys.readouterr().err)

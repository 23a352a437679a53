import json

import numpy as np
import pytest

from shapemotion import casteljau
from shapemotion.cli import main


def test_motion_csv_matches_the_library(capsys):
    assert (
        main(
            [
                "motion",
                "--poses",
                "2,4,0;8,15,-30;20,10,-60",
                "--e",
                "0.1",
                "--weights",
                "1,5,1",
                "--samples",
                "7",
            ]
        )
        == 0
    )
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "s,x,y,theta_deg"
    got = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    ctrl = np.array([[2, 4, 0], [8, 15, -np.pi / 6], [20, 10, -np.pi / 3]])
    want = casteljau(ctrl, np.linspace(0, 1, 7), e=0.1, weights=[1, 5, 1])
    np.testing.assert_allclose(got[:, 1:3], want[:, :2], rtol=1e-9)
    np.testing.assert_allclose(got[:, 3], np.rad2deg(want[:, 2]), rtol=1e-9, atol=1e-9)


def test_motion_json(capsys):
    assert (
        main(
            ["motion", "--poses", "0,0,0;10,0,90", "--e", "1", "--samples", "3", "--format", "json"]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    # e = 1 is the straight line: the middle sample sits at x = 5 with theta = 45°.
    mid = data["poses"][1]
    assert (mid["s"], mid["x"], mid["y"], mid["theta_deg"]) == pytest.approx((0.5, 5, 0, 45))


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["motion", "--poses", "0,0,0;1,1,1", "--e", "1.5"], "--e: must be in (0, 1]"),
        (["motion", "--poses", "0,0,0;1,1", "--e", "0.5"], "--poses[1]: expected x,y,theta_deg"),
        (["motion", "--poses", "0,0,0", "--e", "0.5"], "need at least 2 poses"),
        (
            ["motion", "--poses", "0,0,0;1,1,1", "--e", "0.5", "--weights", "1,0"],
            "--weights[1]: must be > 0, got 0",
        ),
        (["motion", "--poses", "0,0,0;1,1,nan", "--e", "0.5"], "must be finite"),
        (["motion", "--poses", "0,0,0;1,1,1", "--e", "zz"], "invalid float value: 'zz'"),
        (
            [
                "motion",
                "--poses",
                "0,0,0;10,10,150",
                "--e",
                "0.1",
                "--weights",
                "1,0.25",
                "--samples",
                "101",
            ],
            "control poses 0 and 1 at level 1",
        ),
        (["nope"], "invalid choice"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and fragment in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_help_and_version(capsys):
    assert main(["--version"]) == 0
    assert "shapemotion" in capsys.readouterr().out
    assert main(["motion", "--help"]) == 0
    assert "--poses" in capsys.readouterr().out


def test_motion_finds_a_pole_between_printed_samples(capsys):
    # θ12 = 150°, e = 0.1, weights (1, 0.468): W_y < 0 only for s in about [0.713, 0.758],
    # between the 11 printed samples; the dense check still refuses the motion.
    assert (
        main(
            [
                "motion",
                "--poses",
                "0,0,0;0,10,150",
                "--e",
                "0.1",
                "--weights",
                "1,0.468",
                "--samples",
                "11",
            ]
        )
        == 2
    )
    assert "vanishes" in capsys.readouterr().err


@pytest.mark.parametrize("weights", ["1,,1", "", "1,2,3"])
def test_motion_weight_lists_are_checked(weights, capsys):
    assert main(["motion", "--poses", "0,0,0;1,1,1", "--e", "0.5", "--weights", weights]) == 2
    assert capsys.readouterr().err.startswith("error: --weights")


def test_motion_json_prints_numbers_at_their_precision(capsys):
    # 11 samples: s = 0.3 exactly (linspace gives 0.30000000000000004), and the end
    # angle -60° (not -59.99999999999999 from the radian round trip).
    assert main(["motion", "--poses", "2,4,0;20,10,-60", "--e", "0.1", "--format", "json"]) == 0
    poses = json.loads(capsys.readouterr().out)["poses"]
    assert [p["s"] for p in poses] == [i / 10 for i in range(11)]
    assert poses[3]["s"] == 0.3 and poses[-1]["theta_deg"] == -60.0
    assert poses[-1]["x"] == 20.0 and poses[-1]["y"] == 10.0


# --- motion kinds (issue 14) --------------------------------------------------------

_FOUR = "0,0,0;4,2,20;8,0,40;12,2,60"
_FOUR_RAD = np.array([[0, 0, 0], [4, 2, np.pi / 9], [8, 0, 2 * np.pi / 9], [12, 2, np.pi / 3]])


def _csv(capsys):
    lines = capsys.readouterr().out.strip().splitlines()
    return np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


def test_motion_kind_bspline_with_bezier_knots_is_the_bezier(capsys):
    # Four control poses, degree 3, knots 0000 1111: the B-spline is the cubic Bézier
    # motion (docs/math.md), so the two commands print the same poses.
    args = ["motion", "--poses", _FOUR, "--e", "0.3", "--samples", "9", "--frame", "pair"]
    assert main(args) == 0
    bezier = _csv(capsys)
    assert main([*args, "--kind", "bspline", "--degree", "3", "--knots", "0,0,0,0,1,1,1,1"]) == 0
    np.testing.assert_allclose(_csv(capsys), bezier, rtol=1e-9, atol=1e-9)


def test_motion_kind_through_passes_the_keyframes(capsys):
    # Four keyframes at s = 0, 1/3, 2/3, 1: samples 0, 3, 6, 9 of 10 are the keyframes.
    assert (
        main(["motion", "--poses", _FOUR, "--e", "0.2", "--samples", "10", "--kind", "through"])
        == 0
    )
    got = _csv(capsys)[[0, 3, 6, 9]]
    np.testing.assert_allclose(got[:, 1:3], _FOUR_RAD[:, :2], atol=1e-9)
    np.testing.assert_allclose(got[:, 3], [0, 20, 40, 60], atol=1e-9)


def test_motion_json_names_the_kind_degree_and_knots(capsys):
    assert (
        main(
            [
                "motion",
                "--poses",
                _FOUR,
                "--e",
                "0.5",
                "--samples",
                "2",
                "--kind",
                "bspline",
                "--degree",
                "2",
                "--knots",
                "0,0,0,0.25,1,1,1",
                "--format",
                "json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert (data["kind"], data["degree"], data["knots"]) == ("bspline", 2, [0, 0, 0, 0.25, 1, 1, 1])


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--kind", "through", "--weights", "1,1,1,1"], "--weights: --kind through has no"),
        (["--kind", "bezier", "--degree", "2"], "--degree: only used with --kind bspline"),
        (["--kind", "through", "--knots", "0,1"], "--knots: only used with --kind bspline"),
        (["--kind", "bspline", "--degree", "4"], "--poses: degree 4 needs at least 5"),
        (["--kind", "bspline", "--knots", "0,0,0,0,0.5,1,1,1"], "--knots[4]: the first and"),
        (["--kind", "bspline", "--knots", "0,0,0,0,1,1,1"], "--knots: expected 8 knots"),
        (["--kind", "bspline", "--degree", "0"], "--degree: must be an integer >= 1"),
        (["--kind", "spline"], "invalid choice: 'spline'"),
    ],
)
def test_motion_kind_bad_input(extra, fragment, capsys):
    assert main(["motion", "--poses", _FOUR, "--e", "0.5", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and fragment in err and err.count("\n") == 1


def test_motion_bspline_pole_between_printed_samples(capsys):
    # The pole of test_motion_finds_a_pole_between_printed_samples's two-pose motion
    # (W crosses zero near s = 0.4) is found for a degree-1 B-spline too, with 3 samples.
    assert (
        main(
            [
                "motion",
                "--poses",
                "0,0,0;10,10,150",
                "--e",
                "0.1",
                "--weights",
                "1,0.25",
                "--samples",
                "3",
                "--kind",
                "bspline",
                "--degree",
                "1",
            ]
        )
        == 2
    )
    assert "vanishes" in capsys.readouterr().err


def test_check_prints_the_kind(tmp_path, capsys):
    path = tmp_path / "k.toml"
    body = 'body = { type = "box", size = [4.0, 0.4] }\n'
    path.write_text(
        f'[[movers]]\nname = "a"\n{body}poses = [[0, 0, 0], [4, 2, 20], [8, 0, 40], '
        '[12, 2, 60], [16, 0, 80]]\nmotion = "bspline"\ndegree = 2\n'
        f'[[movers]]\nname = "b"\n{body}poses = [[0, 9, 0], [4, 9, 20], [8, 9, 40]]\n'
        'motion = "through"\n',
        encoding="utf-8",
    )
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "motion bspline degree 2, knots clamped uniform" in out
    assert "motion through 3 keyframes" in out


def test_run_and_render_a_keyframe_scenario(tmp_path, capsys):
    from conftest import SCENARIOS

    assert main(["run", str(SCENARIOS / "slalom-keyframes.toml"), "--format", "json"]) == 0
    mover = json.loads(capsys.readouterr().out)["movers"][0]
    assert mover["motion"]["kind"] == "through" and mover["motion"]["degree"] == 3
    assert mover["peak_speed"]["value"] > 0 and 0 <= mover["peak_angular_speed"]["s"] <= 1
    out = tmp_path / "u.png"
    assert (
        main(["render", str(SCENARIOS / "u-turn-frames.toml"), "-o", str(out), "--frame", "start"])
        == 0
    )
    assert out.read_bytes()[:4] == b"\x89PNG"

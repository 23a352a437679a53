import json

import numpy as np
import pytest

from shapemotion import casteljau
from shapemotion.cli import main


def test_motion_csv_matches_the_library(capsys):
    assert main(["motion", "--poses", "2,4,0;8,15,-30;20,10,-60", "--e", "0.1",
                 "--weights", "1,5,1", "--samples", "7"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "s,x,y,theta_deg"
    got = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    ctrl = np.array([[2, 4, 0], [8, 15, -np.pi / 6], [20, 10, -np.pi / 3]])
    want = casteljau(ctrl, np.linspace(0, 1, 7), e=0.1, weights=[1, 5, 1])
    np.testing.assert_allclose(got[:, 1:3], want[:, :2], rtol=1e-9)
    np.testing.assert_allclose(got[:, 3], np.rad2deg(want[:, 2]), rtol=1e-9, atol=1e-9)


def test_motion_json(capsys):
    assert main(["motion", "--poses", "0,0,0;10,0,90", "--e", "1", "--samples", "3",
                 "--format", "json"]) == 0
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
        (["motion", "--poses", "0,0,0;1,1,1", "--e", "0.5", "--weights", "1,0"],
         "--weights[1]: must be > 0, got 0"),
        (["motion", "--poses", "0,0,0;1,1,nan", "--e", "0.5"], "must be finite"),
        (["motion", "--poses", "0,0,0;1,1,1", "--e", "zz"], "invalid float value: 'zz'"),
        (["motion", "--poses", "0,0,0;10,10,150", "--e", "0.1", "--weights", "1,0.25",
          "--samples", "101"], "control poses 0 and 1 at level 1"),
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
    assert main(["motion", "--poses", "0,0,0;0,10,150", "--e", "0.1", "--weights", "1,0.468",
                 "--samples", "11"]) == 2
    assert "vanishes" in capsys.readouterr().err


@pytest.mark.parametrize("weights", ["1,,1", "", "1,2,3"])
def test_motion_weight_lists_are_checked(weights, capsys):
    assert main(["motion", "--poses", "0,0,0;1,1,1", "--e", "0.5", "--weights", weights]) == 2
    assert capsys.readouterr().err.startswith("error: --weights")


def test_motion_json_prints_numbers_at_their_precision(capsys):
    # 11 samples: s = 0.3 exactly (linspace gives 0.30000000000000004), and the end
    # angle -60° (not -59.99999999999999 from the radian round trip).
    assert main(["motion", "--poses", "2,4,0;20,10,-60", "--e", "0.1", "--format",
                 "json"]) == 0
    poses = json.loads(capsys.readouterr().out)["poses"]
    assert [p["s"] for p in poses] == [i / 10 for i in range(11)]
    assert poses[3]["s"] == 0.3 and poses[-1]["theta_deg"] == -60.0
    assert poses[-1]["x"] == 20.0 and poses[-1]["y"] == 10.0

"""``shapemotion fit`` through ``shapemotion.cli.main``: outputs, frames, bad input."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from conftest import SCENARIOS
from shapemotion.cli import main
from shapemotion.fit import fit_motion

PLANK_CSV = SCENARIOS / "fit-plank-keyframes.csv"
OUTPUTS = {"fit.toml", "fit.json", "fit.md", "fit.png"}


def _run(argv, capsys):
    code = main(argv)
    return code, capsys.readouterr().err


def test_fit_writes_four_files_and_the_numbers_of_the_library(tmp_path, capsys):
    out = tmp_path / "out"
    code, err = _run(
        ["fit", str(PLANK_CSV), "--body", "box:4x0.4", "--out", str(out), "--controls", "6"], capsys
    )
    assert code == 0, err
    assert {p.name for p in out.iterdir()} == OUTPUTS
    d = json.loads((out / "fit.json").read_text())
    # the box is centred with its long side along x: body frame = principal frame
    raw = np.loadtxt(PLANK_CSV, delimiter=",", skiprows=1)
    poses = np.column_stack([raw[:, :2], np.deg2rad(raw[:, 2])])
    a = 4 / np.sqrt(3)  # mean u² = a²/4 = 4²/12
    lib = fit_motion(poses, a=a, b=a / 10, controls=6)
    assert d["a"] == pytest.approx(a, rel=1e-12) and d["e"] == pytest.approx(0.1, rel=1e-12)
    assert d["summary"]["object_norm"]["rms"] == pytest.approx(lib.rms_norm, rel=1e-9)
    assert d["xytheta_fit"]["object_norm"]["rms"] == pytest.approx(lib.baseline.rms_norm, rel=1e-9)
    assert d["summary"]["object_norm"]["rms"] < d["xytheta_fit"]["object_norm"]["rms"]
    assert [r["row"] for r in d["residuals"]] == list(range(2, 2 + len(poses)))
    assert len(d["control_poses"]) == 6 and len(d["knots"]) == 6 + 3 + 1
    md = (out / "fit.md").read_text()
    assert "unit-weight x, y, θ" in md
    assert (out / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_poses_in_the_bodys_own_frame_round_trip_through_the_offset(tmp_path, capsys):
    """The L bracket's principal frame is neither at its vertex origin nor along x.
    Interpolation (one control pose per pose, the default) must give back the given
    poses of the body's own frame, which only holds if the offset is applied both ways."""
    rng = np.random.default_rng(0)
    n = 7
    body = np.column_stack(
        [np.cumsum(rng.uniform(1, 2, n)), rng.uniform(-1, 1, n), np.cumsum(rng.uniform(-30, 30, n))]
    )
    csv = tmp_path / "poses.csv"
    rows = "".join(f"{x!r},{y!r},{t!r}\n" for x, y, t in body.tolist())
    csv.write_text("x,y,theta_deg\n" + rows)
    out = tmp_path / "out"
    code, err = _run(
        ["fit", str(csv), "--body", f"{SCENARIOS / 'l-notch.toml'}:bracket", "--out", str(out)],
        capsys,
    )
    assert code == 0, err
    d = json.loads((out / "fit.json").read_text())
    assert (d["offset"]["x"], d["offset"]["y"]) != (0.0, 0.0)
    got = np.array([[p["x"], p["y"], p["theta_deg"]] for p in d["fitted_poses"]])
    np.testing.assert_allclose(got, body, atol=1e-8)


def test_scenario_poses_keep_the_obstacles(tmp_path, capsys):
    out = tmp_path / "out"
    code, err = _run(
        ["fit", str(SCENARIOS / "narrow-gap.toml"), "--degree", "2", "--out", str(out)], capsys
    )
    assert code == 0, err
    doc = tomllib.loads((out / "fit.toml").read_text())
    assert [o["name"] for o in doc["obstacles"]] == ["upper-pillar", "lower-pillar"]
    assert doc["movers"][0]["name"] == "plank"
    assert doc["movers"][0]["body"] == {"type": "box", "size": [4.0, 0.4]}


def test_ellipse_shorthand_gives_semi_axes_half_the_width_and_height(tmp_path, capsys):
    out = tmp_path / "out"
    code, err = _run(
        ["fit", str(PLANK_CSV), "--body", "ellipse:6x2", "--out", str(out), "--controls", "5"],
        capsys,
    )
    assert code == 0, err
    d = json.loads((out / "fit.json").read_text())
    # a 64-gon of the ellipse, scaled to the ellipse's area: a, b within 0.2 %
    assert d["a"] == pytest.approx(3.0, rel=2e-3) and d["b"] == pytest.approx(1.0, rel=2e-3)


def test_fit_toml_runs_and_its_motion_is_the_fitted_one(tmp_path, capsys):
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    out = tmp_path / "out"
    assert (
        main(["fit", str(PLANK_CSV), "--body", "box:4x0.4", "--out", str(out), "--controls", "6"])
        == 0
    )
    sc = load_scenario(out / "fit.toml")
    mover = sc.movers[0]
    assert mover.motion == "bspline" and mover.degree == 3 and mover.knots is not None
    result = run_scenario(sc)
    d = json.loads((out / "fit.json").read_text())
    s = np.array(d["parameters"])
    got = result.movers[0].motion.poses_at(s)
    want = np.array([[p["x"], p["y"], np.deg2rad(p["theta_deg"])] for p in d["fitted_poses"]])
    np.testing.assert_allclose(got, want, atol=1e-9)


def _csv(tmp_path, text):
    path = tmp_path / "poses.csv"
    path.write_text(text)
    return str(path)


GOOD = "x,y,theta_deg\n0,0,0\n1,0.5,20\n2,1.5,60\n3,1.8,90\n4,2.5,140\n5,3,170\n"


@pytest.mark.parametrize(
    ("text", "extra", "fragment"),
    [
        ("x,y\n0,0\n1,1\n", [], "row 1: missing column 'theta_deg'"),
        (
            "x,y,theta_deg\n0,0,0\n1,1,10\nabc,1,2\n2,2,abc\n",
            [],
            "row 4, x: not a number, got 'abc'",
        ),
        (
            "x,y,theta_deg\n0,0,0\n1,1,10\n2,2,20\n2,3,zz\n",
            [],
            "row 5, theta_deg: not a number, got 'zz'",
        ),
        (
            "x,y,theta_deg\n0,0,0\n1,1,10\n2,1,20\n",
            ["--degree", "3"],  # unasked, 3 poses get degree 2
            "3 poses, but degree 3 needs at least 4",
        ),
        (GOOD, ["--controls", "9"], "--controls: 9 control poses need at least as many"),
        (
            GOOD.replace("2,1.5,60\n", "2,1.5,60\n2,1.5,60\n"),
            ["--controls", "4"],
            "row 5: equal to row 4 (object-norm distance 0)",
        ),
        (GOOD, ["--body", "box:4"], "--body: expected box:WxH"),
        (GOOD, ["--body", "box:0x1"], "--body: width and height must be finite and > 0"),
        (GOOD, ["--body", "blob"], "--body: expected box:WxH, ellipse:WxH or a scenario file"),
        (GOOD, ["--body", "missing.toml"], "missing.toml"),
        (GOOD, ["--parametrize", "given"], "has no s column"),
        (
            "x,y,theta_deg,s\n0,0,0,0\n1,1,10,0.5\n2,2,20,0.4\n3,2,30,1\n",
            [],
            "row 4, s: must increase",
        ),
        (
            "x,y,theta_deg,s\n0,0,0,0\n1,1,10,0.5\n2,2,20,0.7\n3,2,30,0.9\n",
            [],
            "row 5, s: must be 1 when the end poses are matched exactly",
        ),
        (
            "x,y,theta_deg,weight\n0,0,0,1\n1,1,10,1\n2,2,20,-1\n3,2,30,1\n",
            [],
            "row 4, weight: must be > 0",
        ),
        ("x,y,theta_deg,z\n0,0,0,1\n", [], "row 1, z: unknown or repeated column"),
        ("x,y,theta_deg\n0,0,0\n1,1\n", [], "row 3: expected 3 values"),
    ],
)
def test_bad_input_is_one_error_line_exit_2_and_nothing_written(
    tmp_path, capsys, text, extra, fragment
):
    path = _csv(tmp_path, text)
    out = tmp_path / "out"
    argv = ["fit", path, "--out", str(out)]
    if "--body" not in extra:
        argv += ["--body", "box:4x0.4"]
    code, err = _run(argv + extra, capsys)
    assert code == 2
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert fragment in err, err
    if fragment.startswith("row") or "poses" in fragment:
        assert "poses.csv" in err  # the file is named
    assert not out.exists() or not any(out.iterdir())


def test_csv_without_body_is_refused(tmp_path, capsys):
    code, err = _run(["fit", _csv(tmp_path, GOOD), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--body: required when POSES is a CSV file" in err


def test_interpolating_more_poses_than_the_control_limit_asks_for_controls(
    tmp_path, capsys, set_limit
):
    set_limit("control_poses", 5)
    code, err = _run(
        ["fit", _csv(tmp_path, GOOD), "--body", "box:4x0.4", "--out", str(tmp_path / "o")], capsys
    )
    assert code == 2 and "--controls: at most 5 control poses, got 6" in err
    assert "give --controls" in err


@pytest.mark.parametrize("controls", ["5", "7"])
def test_fit_weights_never_leave_a_pole_in_fit_toml(tmp_path, capsys, controls):
    # On the shipped spinning plank the fitted weights put a vanishing denominator
    # between the given poses (the command used to fail with "--weights: ..."). The fit
    # must still succeed, say what it gave up, and write a fit.toml that loads and runs.
    from shapemotion.pipeline import run_scenario
    from shapemotion.scenario import load_scenario

    out = tmp_path / "o"
    args = ["fit", str(PLANK_CSV), "--body", "box:4x0.4", "--out", str(out)]
    assert main([*args, "--controls", controls, "--fit-weights"]) == 0
    d = json.loads((out / "fit.json").read_text())
    if d["notes"]:
        assert "weights were held" in capsys.readouterr().err
        assert d["weights"] == [1.0] * int(controls)
    result = run_scenario(load_scenario(out / "fit.toml"), measures=False)
    assert np.all(np.isfinite(result.movers[0].poses))


# -- the minimised objective first; controls far outside the data ---------------------------


def test_with_a_weight_column_the_minimised_objective_comes_first(tmp_path, capsys):
    """The summary leads with Σ ω D² of both fits in the object norm, computed here again
    from fit.json's per-pose residuals and the CSV's weights."""
    rng = np.random.default_rng(5)
    xs = np.linspace(0, 14, 8)
    w = rng.uniform(0.2, 5, 8)
    rows = "".join(
        f"{x!r},{3 * float(np.sin(x / 3))!r},{t!r},{wi!r}\n"
        for x, t, wi in zip(xs.tolist(), np.linspace(0, 200, 8).tolist(), w.tolist(), strict=True)
    )
    f = tmp_path / "w.csv"
    f.write_text("x,y,theta_deg,weight\n" + rows)
    out = tmp_path / "o"
    code, err = _run(
        ["fit", str(f), "--body", "box:4x0.4", "--out", str(out), "--controls", "5"], capsys
    )
    assert code == 0, err
    d = json.loads((out / "fit.json").read_text())
    mine = sum(wi * r["object_norm"] ** 2 for wi, r in zip(w, d["residuals"], strict=True))
    base = sum(
        wi * r["xytheta_fit_object_norm"] ** 2 for wi, r in zip(w, d["residuals"], strict=True)
    )
    wo = d["weighted_objective"]
    assert wo["this_fit"] == pytest.approx(mine, rel=1e-9)
    assert wo["xytheta_fit"] == pytest.approx(base, rel=1e-9)
    assert wo["this_fit"] <= wo["xytheta_fit"]  # the baseline is also a start of this fit
    assert f"minimised objective sum w D^2 {wo['this_fit']:.4g}" in err.splitlines()[-1]
    md = (out / "fit.md").read_text()
    assert md.index("Minimised objective") < md.index("| object norm (this fit)")


def test_controls_far_outside_the_data_warn_and_suggest_a_bspline(tmp_path, capsys):
    """Near-interpolating a noisy row of poses with one Bezier motion swings its control
    poses far past them; the B-spline fit of the shipped keyframes does not warn."""
    rng = np.random.default_rng(3)
    n = 8
    x, y = np.linspace(0, 7, n), rng.normal(0, 0.3, n)
    th = np.linspace(45, 150, n) + rng.normal(0, 6, n)
    f = tmp_path / "noisy.csv"
    f.write_text(
        "x,y,theta_deg\n"
        + "".join(
            f"{a!r},{b!r},{c!r}\n"
            for a, b, c in zip(x.tolist(), y.tolist(), th.tolist(), strict=True)
        )
    )
    out = tmp_path / "o"
    argv = ["fit", str(f), "--body", "box:4x0.4", "--out", str(out), "--kind", "bezier"]
    code, err = _run([*argv, "--controls", str(n - 1)], capsys)
    assert code == 0, err
    d = json.loads((out / "fit.json").read_text())
    ctrl_deg = [p["theta_deg"] for p in d["control_poses_principal"]]
    assert max(ctrl_deg) - 150 > 100 or 45 - min(ctrl_deg) > 100  # the case is what it says
    assert len(d["warnings"]) == 1 and "--kind bspline" in d["warnings"][0]
    assert "fit: warning: the fitted control poses reach" in err
    assert "**Warning**: the fitted control poses" in (out / "fit.md").read_text()
    code, err = _run(["fit", str(PLANK_CSV), "--body", "box:4x0.4", "--out", str(out)], capsys)
    assert code == 0 and "warning" not in err
    assert json.loads((out / "fit.json").read_text())["warnings"] == []

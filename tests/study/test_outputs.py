"""study.outputs: compare's output set, --resume, Ctrl-C, and the CLI end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shapemotion import _io, pipeline, study
from shapemotion.model import Circle, Obstacle
from study_cases import GRID, HAVE_RENDER, NO_RENDER, PAIR, TINY, counting_run


def test_compare_writes_four_files_as_one_set(tmp_path, baseline, monkeypatch):
    sets = []
    real = _io.write_outputs

    def record(outputs):
        sets.append(sorted(p.name for p in outputs))
        return real(outputs)

    monkeypatch.setattr(_io, "write_outputs", record)
    res = study.compare(TINY, out=tmp_path, workers=1, progress=False, png=HAVE_RENDER, **GRID)
    names = ["compare.csv", "compare.json", "compare.md"] + (["compare.png"] * HAVE_RENDER)
    assert sets == [sorted(names)]  # one call with the whole set
    assert res.rows == baseline.rows and not res.interrupted
    assert study.rows_from_csv((tmp_path / "compare.csv").read_text()) == res.rows
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data["columns"] == list(study.COLUMNS) and data["expected_rows"] == 6
    assert [r["e"] for r in data["rows"]] == [r["e"] for r in res.rows]
    ranked = study.rank_rows(res.rows, tolerance=study.outputs.length_tolerances(TINY))
    assert [res.rows[i] for i in data["ranking"]] == ranked
    assert data["ranking_key"] == study.RANKING
    assert data["grid"]["e"] == [0.1, 1.0] and len(data["grid"]["weights"]) == 3
    md = (tmp_path / "compare.md").read_text()
    assert md.startswith("# Comparison: tiny") and "| rank | mover |" in md
    assert f"Ranked: {study.RANKING}." in md
    if not HAVE_RENDER:
        pytest.skip(NO_RENDER)
    assert (tmp_path / "compare.png").read_bytes().startswith(b"\x89PNG")


def test_length_tolerance_is_the_collision_tolerance():
    # The bar is 2 x 0.2: its size (twice the farthest vertex from the centroid) is
    # 2 * hypot(1, 0.1); the default relative tolerance is 1e-3.
    tol = study.outputs.length_tolerances(TINY)
    assert tol == {"bar": pytest.approx(1e-3 * 2 * np.hypot(1.0, 0.1), rel=1e-12)}


def test_resume_skips_done_rows_and_equals_a_fresh_run(tmp_path, monkeypatch):
    grid = {"e": (0.1, 1.0), "weights": ((1, 1, 1), (1, 5, 1))}
    fresh = tmp_path / "fresh"
    study.compare(TINY, out=fresh, workers=1, progress=False, png=False, **grid)

    out = tmp_path / "resumed"
    calls: list = []
    monkeypatch.setattr(pipeline, "run_scenario", counting_run(calls))
    part = study.compare(
        TINY, out=out, workers=1, progress=False, png=False, e=(1.0,), weights=grid["weights"]
    )
    assert len(part.rows) == 2 and len(calls) == 2
    calls.clear()
    full = study.compare(TINY, out=out, workers=1, progress=False, png=False, resume=True, **grid)
    assert [c.e for c in calls] == [0.1, 0.1]  # only the missing rows ran
    assert len(full.rows) == 4 and len(full.paths) == 4
    assert (out / "compare.csv").read_text() == (fresh / "compare.csv").read_text()
    assert (out / "compare.md").read_text() == (fresh / "compare.md").read_text()
    # The paths of rows read back are the paths the run would give.
    ref = study.run_study(TINY, study.grid_points(TINY, **grid), workers=1, progress=False)
    for a, b in zip(full.paths, ref.paths, strict=True):
        np.testing.assert_array_equal(a["xy"], b["xy"])
    calls.clear()
    again = study.compare(TINY, out=out, workers=1, progress=False, png=False, resume=True, **grid)
    assert calls == [] and again.rows == full.rows


def test_resume_refuses_results_of_another_scenario(tmp_path):
    grid = {"e": (1.0,), "weights": ((1, 1, 1),)}
    study.compare(TINY, out=tmp_path, workers=1, progress=False, png=False, **grid)
    moved = TINY.replace(obstacles=(Obstacle("post", Circle(center=(4.0, 5.0), radius=0.3)),))
    with pytest.raises(ValueError, match=r"resume: .*compare.csv was written for another"):
        study.compare(
            moved, out=tmp_path, workers=1, progress=False, png=False, resume=True, **grid
        )


def test_resume_refuses_rows_made_varying_another_mover(tmp_path):
    study.compare(PAIR, out=tmp_path, workers=1, progress=False, png=False, e=(1.0,), mover="a")
    with pytest.raises(ValueError, match="written varying mover a, this study varies mover b"):
        study.compare(
            PAIR,
            out=tmp_path,
            workers=1,
            progress=False,
            png=False,
            e=(1.0,),
            mover="b",
            resume=True,
        )
    again = study.compare(
        PAIR, out=tmp_path, workers=1, progress=False, png=False, e=(1.0,), mover="a", resume=True
    )
    assert [r["mover"] for r in again.rows] == ["a"]


def test_interrupt_in_process_keeps_finished_rows_and_resume_completes(
    tmp_path, monkeypatch, baseline
):
    real = pipeline.run_scenario
    calls = []
    ctrl_c_at = [3]  # Ctrl-C during the third run, once

    def run(scenario, overrides=None, **kw):
        calls.append(overrides)
        if len(calls) == ctrl_c_at[0]:
            ctrl_c_at[0] = None
            raise KeyboardInterrupt
        return real(scenario, overrides, **kw)

    monkeypatch.setattr(pipeline, "run_scenario", run)
    res = study.compare(TINY, out=tmp_path, workers=1, progress=False, png=False, **GRID)
    assert res.interrupted and res.rows == baseline.rows[:2]
    assert study.rows_from_csv((tmp_path / "compare.csv").read_text()) == baseline.rows[:2]
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data["interrupted"] is True and data["expected_rows"] == 6
    assert "**Interrupted**" in (tmp_path / "compare.md").read_text()
    calls.clear()
    done = study.compare(
        TINY, out=tmp_path, workers=1, progress=False, png=False, resume=True, **GRID
    )
    assert len(calls) == 4 and not done.interrupted and done.rows == baseline.rows


def test_cli_compare_end_to_end(tmp_path, capsys):
    if not HAVE_RENDER:
        pytest.skip(NO_RENDER)
    from shapemotion.cli import main
    from shapemotion.scenario import load_scenario, scenario_to_toml

    path = tmp_path / "tiny.toml"
    path.write_text(scenario_to_toml(TINY), encoding="utf-8")
    sc = load_scenario(path)
    out = tmp_path / "out"
    assert (
        main(
            [
                "compare",
                str(path),
                "--e",
                "0.1,1",
                "--weights",
                "1,1,1;1,5,1",
                "--out",
                str(out),
                "--workers",
                "1",
            ]
        )
        == 0
    )
    assert "4 rows, 0 failed" in capsys.readouterr().err
    rows = study.rows_from_csv((out / "compare.csv").read_text())
    want = study.run_study(
        sc,
        study.grid_points(sc, e=(0.1, 1.0), weights=((1, 1, 1), (1, 5, 1))),
        workers=1,
        progress=False,
    )
    assert rows == want.rows
    assert (out / "compare.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.slow
def test_three_pose_post_ties_are_ranked_by_contact_fraction(tmp_path):
    """Issue 13 item 9, reproduced on the shipped grid: ranks 8-15 all hit the post
    0.5 deep (to within 2e-7, far inside the 4e-3 collision tolerance of the 4 x 0.4
    plank); their order must come from the next key, not from that noise."""
    from conftest import SCENARIOS
    from shapemotion.scenario import load_scenario

    sc = load_scenario(SCENARIOS / "three-pose-post.toml")
    res = study.compare(sc, out=tmp_path, workers=2, progress=False, png=False)
    data = json.loads((tmp_path / "compare.json").read_text())
    ranked = [res.rows[i] for i in data["ranking"]]
    deep = ranked[7:]
    assert len(deep) == 8
    assert all(abs(r["max_depth"] - 0.5) < 1e-6 for r in deep)
    fractions = [r["contact_fraction"] for r in deep]
    assert fractions == sorted(fractions)
    # Without the tolerance the noise decides, and it does not follow the fractions.
    noisy = [r["contact_fraction"] for r in study.rank_rows(res.rows)[7:]]
    assert noisy != sorted(noisy)

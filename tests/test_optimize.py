"""Motion design by optimisation: known optima, feasibility, determinism and bad input."""

from __future__ import annotations

import json
import math

import pytest

from shapemotion import optimize as opt
from shapemotion.pipeline import run_scenario
from shapemotion.scenario import ScenarioError, load_scenario, scenario_from_dict

PLANK = {"type": "box", "size": [4.0, 0.4]}


def _scenario(poses, *, obstacles=(), vary=None, budget=40, seed=0, clearance=None,
              objective=None, weights=None, e=None):
    mover = {"name": "plank", "body": PLANK, "poses": [list(p) for p in poses]}
    if weights is not None:
        mover["weights"] = list(weights)
    if e is not None:
        mover["e"] = e
    data = {"name": "t", "movers": [mover], "obstacles": list(obstacles)}
    if vary is not None:
        table = {"budget": budget, "seed": seed, "vary": vary}
        if clearance is not None:
            table["clearance"] = clearance
        if objective is not None:
            table["objective"] = objective
        data["optimize"] = table
    return scenario_from_dict(data)


def _post(name, x, y, r=0.5):
    return {"name": name, "type": "circle", "center": [x, y], "radius": r}


# A 4 x 0.4 plank from (0, 0) to (20, 0), its middle pose (10, y0): the path peaks
# at y0 / 2 (weights 1). The posts leave the gap y in [0.65, 1.35] at x = 10.
GAP = (_post("upper", 10.0, 1.85), _post("lower", 10.0, 0.15))


def _run(sc, tmp_path, name="out", **kw):
    problem = opt.problem_from(sc)
    return opt.optimize(sc, out=tmp_path / name, problem=problem, progress=False, **kw)


# --------------------------------------------------------------------------- the search


def test_finds_a_collision_free_motion_and_best_toml_confirms_it(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], obstacles=GAP,
                   vary={"poses[1]": {"y": [0, 6]}}, budget=30)
    assert run_scenario(sc).collided  # the given motion hits the upper post
    res = _run(sc, tmp_path)
    assert not res.baseline.feasible and res.baseline.index == 0
    assert res.best is not None and res.best.feasible and not res.best.collided
    out = tmp_path / "out"
    for name in ("best.toml", "optimize.json", "optimize.md", "optimize.png"):
        assert (out / name).is_file()
    again = run_scenario(load_scenario(out / "best.toml"))
    assert not again.collided
    m = again.movers[0]
    assert math.isclose(m.swept.area, res.best.objective, rel_tol=1e-12)
    assert math.isclose(m.collision.clearance.min, res.best.clearance, rel_tol=1e-12)
    rep = json.loads((out / "optimize.json").read_text())
    assert rep["best"]["feasible"] and rep["clearance_at_best"] == res.best.clearance
    assert rep["evaluations"] == len(rep["history"]) <= 30
    assert (out / "optimize.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_known_optimum_bent_path_has_a_v_shaped_minimum_at_zero(tmp_path):
    # Swept area of a plank aligned with its motion: 24 x 0.4 = 9.6 at y = 0, and
    # it grows at first order in |y| (a bent path tilts the direction of motion).
    sc = _scenario([(0, 0, 0), (10, 2, 0), (20, 0, 0)],
                   vary={"poses[1]": {"y": [-3, 3]}}, budget=60, seed=3)
    res = _run(sc, tmp_path)
    (y,) = res.best.x
    assert abs(y) < 1e-3
    assert math.isclose(res.best.objective, 9.6, rel_tol=1e-3)
    assert len(res.history) <= 60


def test_known_optimum_two_pose_translation_weights_change_nothing(tmp_path):
    # Pure translation: every weight gives the same segment, only reparametrised.
    sc = _scenario([(0, 0, 0), (10, 5, 0)], vary={"weights": [0.1, 10]}, budget=12)
    res = _run(sc, tmp_path)
    imp = res.report["improvement"]
    assert imp["within_error_bound"] is True
    assert imp["absolute"] == 0.0 and imp["relative"] == 0.0
    assert abs(imp["difference"]) <= imp["error_bound"]
    objs = [h.objective for h in res.history]
    assert max(objs) - min(objs) <= imp["error_bound"]
    assert "error_bound" in imp["note"]


def test_infeasible_candidates_are_never_chosen(tmp_path):
    # A post on the straight path: the smallest swept areas (y near 0) collide.
    sc = _scenario([(0, 0, 0), (10, 1, 0), (20, 0, 0)], obstacles=[_post("post", 10, 0)],
                   vary={"poses[1]": {"y": [-3, 3]}}, budget=25, clearance=0.1)
    res = _run(sc, tmp_path)
    feasible = [h for h in res.history if h.feasible]
    infeasible = [h for h in res.history if not h.feasible]
    assert infeasible and feasible
    assert res.best.feasible and res.best.clearance >= 0.1
    assert res.best.objective == min(h.objective for h in feasible)
    # ... and some infeasible candidates scored better: the choice mattered.
    assert any(h.objective is not None and h.objective < res.best.objective
               for h in infeasible)
    assert all(h.clearance is None or h.clearance < 0.1 or h.collided for h in infeasible)


def test_vanishing_denominators_are_infeasible_and_recorded(tmp_path):
    # theta 0 -> 150 deg with e = 0.1: f_y peaks near 1.88, so weights[1] below about
    # 0.47 make W cross zero.
    sc = _scenario([(0, 0, 0), (10, 0, 150)], e=0.1, vary={"weights": [0.1, 10]},
                   budget=12, objective="path_length")
    res = _run(sc, tmp_path)
    bad = [h for h in res.history if h.error is not None]
    assert bad and all("denominator" in h.error for h in bad)
    assert all(not h.feasible and h.objective is None for h in bad)
    assert res.best.feasible and res.best.error is None
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert any(h["error"] for h in rep["history"])
    load_scenario(tmp_path / "out" / "best.toml")  # the best always loads


def test_no_feasible_candidate_means_no_best(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 0, 0)], obstacles=[_post("wall", 5, 0, 3.0)],
                   vary={"weights": True}, budget=6)
    res = _run(sc, tmp_path)
    assert res.best is None and res.best_scenario is None
    assert not (tmp_path / "out" / "best.toml").exists()
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["best"] is None and rep["improvement"]["absolute"] is None
    assert "no feasible" in opt.summary_line(res)


def test_same_seed_same_result(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], obstacles=GAP,
                   vary={"weights": True, "poses[1]": {"y": [0, 6]}}, budget=12, seed=7,
                   objective="path_length")
    a = _run(sc, tmp_path, "a")
    b = _run(sc, tmp_path, "b")
    assert a.history == b.history
    assert a.best == b.best
    assert (tmp_path / "a" / "optimize.json").read_bytes() == \
        (tmp_path / "b" / "optimize.json").read_bytes()
    c = opt.optimize(sc, out=tmp_path / "c", problem=opt.problem_from(sc, seed=8, budget=4),
                     progress=False)
    assert [h.x for h in c.history[1:]] != [h.x for h in a.history[1:4]]


def test_same_result_whatever_the_worker_count(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], obstacles=GAP,
                   vary={"poses[1]": {"y": [0, 6]}}, budget=14, seed=2,
                   objective="object_norm_length")
    one = _run(sc, tmp_path, "one", workers=1)
    two = _run(sc, tmp_path, "two", workers=2)
    assert one.history == two.history
    assert one.best == two.best


def test_budget_counts_every_evaluation_and_baseline_is_first(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)],
                   vary={"weights": [0.2, 5], "e": [0.05, 1]}, budget=23)
    res = _run(sc, tmp_path)
    assert len(res.history) <= 23
    assert [h.index for h in res.history] == list(range(len(res.history)))
    assert res.history[0].x == (1.0, 1.0, pytest.approx(0.1))
    for h in res.history[1:]:
        w1, w2, e = h.x
        assert 0.2 <= w1 <= 5 and 0.2 <= w2 <= 5 and 0.05 <= e <= 1
    one = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=1)
    assert len(_run(one, tmp_path, "one").history) == 1


def test_ctrl_c_keeps_the_best_so_far_and_writes_outputs(tmp_path, monkeypatch):
    sc = _scenario([(0, 0, 0), (10, 2, 0), (20, 0, 0)],
                   vary={"poses[1]": {"y": [-3, 3]}}, budget=50)
    real = opt.evaluate
    calls = []

    def interrupt_after_eight(problem, x=None):
        calls.append(x)
        if len(calls) > 8:
            raise KeyboardInterrupt
        return real(problem, x)

    monkeypatch.setattr(opt, "evaluate", interrupt_after_eight)
    res = _run(sc, tmp_path)
    assert res.interrupted and len(res.history) == 8
    assert res.best.objective == min(h.objective for h in res.history if h.feasible)
    rep = json.loads((tmp_path / "out" / "optimize.json").read_text())
    assert rep["interrupted"] is True and rep["evaluations"] == 8
    assert (tmp_path / "out" / "best.toml").is_file()
    assert "interrupted" in opt.summary_line(res)


def test_best_toml_keeps_the_problem_and_round_trips(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], obstacles=GAP,
                   vary={"weights": True, "e": [0.05, 1],
                         "poses[1]": {"y": [0, 6], "theta": [-20, 20]}}, budget=12)
    res = _run(sc, tmp_path)
    back = load_scenario(tmp_path / "out" / "best.toml")
    assert back.optimize == sc.optimize
    assert back.movers == res.best_scenario.movers
    w1, w2, e, y, th = res.best.x
    m = back.movers[0]
    assert m.weights == (1.0, w1, w2) and m.e == e
    assert m.poses[1][1] == y and math.isclose(m.poses[1][2], th, rel_tol=1e-15)
    md = (tmp_path / "out" / "optimize.md").read_text()
    assert "| baseline | best |" in md and "poses[1].theta (°)" in md


def test_gif_of_the_best_motion(tmp_path):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=2)
    res = _run(sc, tmp_path, gif=True)
    gif = tmp_path / "out" / "best.gif"
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert gif in res.outputs and "best.gif" in res.report["outputs"]


# --------------------------------------------------------------------------- the problem


def test_problem_variables_and_merging():
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=9)
    p = opt.problem_from(sc)
    assert p.names == ("weights[1]", "weights[2]")
    assert all(v.log and (v.lo, v.hi) == (0.1, 10.0) for v in p.variables)
    assert p.budget == 9 and p.objective == "swept_area"
    # --vary replaces the table's vary; the other options replace single keys.
    q = opt.problem_from(sc, vary=["e=0.05:1", "poses[1].y=8:18", "poses[1].theta=-30:30"],
                         objective="path_length", clearance="0.25", budget="30", seed="4")
    assert q.names == ("e", "poses[1].y", "poses[1].theta")
    assert q.variables[2].lo == pytest.approx(-math.pi / 6)
    assert (q.objective, q.clearance, q.budget, q.seed) == ("path_length", 0.25, 30, 4)
    assert q.settings.objective == "path_length" and q.settings.e == (0.05, 1.0)
    # No [optimize] table: --vary is enough.
    bare = _scenario([(0, 0, 0), (10, 4, 0)])
    assert opt.problem_from(bare, vary="weights").names == ("weights[1]",)
    # The first weight is held at 1: weights are normalised by it.
    w = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], weights=(2, 1, 4),
                  vary={"weights": True})
    pw = opt.problem_from(w)
    assert list(pw.baseline_x()) == [0.5, 2.0]
    assert pw.apply([0.5, 2.0]).movers[0].weights == (1.0, 0.5, 2.0)


@pytest.mark.parametrize(("vary", "needle"), [
    ("weights=1:0.5", "need LO < HI"),
    ("weights=0:2", "weights must be > 0"),
    ("weights=a:b", "expected numbers"),
    ("e", "e needs a range"),
    ("e=0:1", "(0, 1]"),
    ("e=0.5:1.5", "(0, 1]"),
    ("e=0.1", "expected a range LO:HI"),
    ("poses[1].z=0:1", "unknown variable"),
    ("poses[1].y", "needs a range"),
    ("pose[1].y=0:1", "unknown variable"),
    ("poses[1].y=0:inf", "must be finite"),
])
def test_bad_vary_strings(vary, needle):
    with pytest.raises(ValueError) as info:
        opt.parse_vary([vary])
    msg = str(info.value)
    assert msg.startswith("--vary: ") and needle in msg and repr(vary) in msg
    assert "\n" not in msg


@pytest.mark.parametrize(("kw", "option", "value"), [
    ({"vary": ["poses[5].y=0:1"]}, "--vary", "poses[5]"),
    ({"vary": ["weights", "weights=1:2"]}, "--vary", "'weights'"),
    ({"objective": "area"}, "--objective", "'area'"),
    ({"clearance": "-1"}, "--clearance", "'-1'"),
    ({"clearance": "wide"}, "--clearance", "'wide'"),
    ({"budget": "0"}, "--budget", "'0'"),
    ({"budget": "1.5"}, "--budget", "'1.5'"),
    ({"seed": "-3"}, "--seed", "'-3'"),
    ({"mover": "box"}, "--mover", "'box'"),
])
def test_bad_options_name_the_option_and_value(kw, option, value):
    sc = _scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True})
    with pytest.raises(ValueError) as info:
        opt.problem_from(sc, **kw)
    msg = str(info.value)
    assert msg.startswith(option + ": ") and value in msg and "\n" not in msg


def test_nothing_to_vary():
    bare = _scenario([(0, 0, 0), (10, 4, 0)])
    with pytest.raises(ValueError, match=r"^--vary: nothing to vary"):
        opt.problem_from(bare)
    one = scenario_from_dict({"name": "t", "movers": [
        {"name": "a", "body": PLANK, "poses": [[0, 0, 0], [1, 0, 0]]},
        {"name": "b", "body": PLANK, "poses": [[0, 5, 0], [1, 5, 0]]}]})
    with pytest.raises(ValueError, match=r"^--mover: required"):
        opt.problem_from(one, vary="weights")


@pytest.mark.parametrize(("table", "field", "needle"), [
    ({"vary": {"e": [0, 1]}}, "optimize.vary.e[0]", "must be > 0, got 0"),
    ({"vary": {"weights": [2, 1]}}, "optimize.vary.weights", "need lo < hi"),
    ({"vary": {"poses[3]": {"y": [0, 1]}}}, "optimize.vary.poses[3]", "no control pose 3"),
    ({"objective": "area", "vary": {"weights": True}}, "optimize.objective", "'area'"),
    ({"clearance": -1, "vary": {"weights": True}}, "optimize.clearance", "-1"),
    ({"budget": 0, "vary": {"weights": True}}, "optimize.budget", "got 0"),
])
def test_bad_optimize_tables_name_the_field(table, field, needle):
    data = {"name": "t", "movers": [{"name": "plank", "body": PLANK,
                                     "poses": [[0, 0, 0], [10, 4, 0], [20, 0, 0]]}],
            "optimize": table}
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data, source="x.toml")
    err = info.value
    assert err.field == field and needle in err.message, str(err)
    assert "\n" not in str(err)


def test_shipped_two_posts_collides_as_given_and_has_an_optimize_table():
    from conftest import SCENARIOS

    sc = load_scenario(SCENARIOS / "two-posts.toml")
    assert run_scenario(sc, measures=False).collided
    p = opt.problem_from(sc)
    assert p.names == ("weights[1]", "weights[2]", "e", "poses[1].y", "poses[1].theta")
    assert p.clearance == 0.05
    # The middle pose (10, 2, 20 deg) with the default weights and e threads the gap.
    x = [1.0, 1.0, 0.1, 2.0, math.radians(20)]
    o = opt.evaluate(p, x)
    assert o.feasible and o.clearance > 0.05

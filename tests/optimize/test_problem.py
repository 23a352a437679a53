"""optimize.problem: variables, merging the table and options, bad input, ranges."""

from __future__ import annotations

import math

import pytest

from optimize_cases import PLANK, scenario
from shapemotion import optimize as opt
from shapemotion.pipeline import run_scenario
from shapemotion.scenario import ScenarioError, load_scenario, scenario_from_dict


def test_problem_variables_and_merging():
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True}, budget=9)
    p = opt.problem_from(sc)
    assert p.names == ("weights[1]", "weights[2]")
    assert all(v.log and (v.lo, v.hi) == (0.1, 10.0) for v in p.variables)
    assert p.budget == 9 and p.objective == "swept_area"
    # vary replaces the table's vary; the other options replace single keys.
    q = opt.problem_from(
        sc,
        vary=["e=0.05:1", "poses[1].y=8:18", "poses[1].theta=-30:30"],
        objective="path_length",
        clearance="0.25",
        budget="30",
        seed="4",
    )
    assert q.names == ("e", "poses[1].y", "poses[1].theta")
    assert q.variables[2].lo == pytest.approx(-math.pi / 6)
    assert (q.objective, q.clearance, q.budget, q.seed) == ("path_length", 0.25, 30, 4)
    assert q.settings.objective == "path_length" and q.settings.e == (0.05, 1.0)
    # No [optimize] table: vary is enough.
    bare = scenario([(0, 0, 0), (10, 4, 0)])
    assert opt.problem_from(bare, vary="weights").names == ("weights[1]",)
    # The first weight is held at 1: weights are normalised by it.
    w = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], weights=(2, 1, 4), vary={"weights": True})
    pw = opt.problem_from(w)
    assert list(pw.baseline_x()) == [0.5, 2.0]
    assert pw.apply([0.5, 2.0]).movers[0].weights == (1.0, 0.5, 2.0)


@pytest.mark.parametrize(
    ("vary", "needle"),
    [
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
    ],
)
def test_bad_vary_strings(vary, needle):
    with pytest.raises(ValueError) as info:
        opt.parse_vary([vary])
    msg = str(info.value)
    assert msg.startswith("vary: ") and needle in msg and repr(vary) in msg
    assert "\n" not in msg


@pytest.mark.parametrize(
    ("kw", "option", "value"),
    [
        ({"vary": ["poses[5].y=0:1"]}, "vary", "poses[5]"),
        ({"vary": ["weights", "weights=1:2"]}, "vary", "'weights'"),
        ({"objective": "area"}, "objective", "'area'"),
        ({"clearance": "-1"}, "clearance", "'-1'"),
        ({"clearance": "wide"}, "clearance", "'wide'"),
        ({"budget": "0"}, "budget", "'0'"),
        ({"budget": "1.5"}, "budget", "'1.5'"),
        ({"seed": "-3"}, "seed", "'-3'"),
        ({"mover": "box"}, "mover", "'box'"),
    ],
)
def test_bad_options_name_the_option_and_value(kw, option, value):
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": True})
    with pytest.raises(ValueError) as info:
        opt.problem_from(sc, **kw)
    msg = str(info.value)
    assert msg.startswith(option + ": ") and value in msg and "\n" not in msg


def test_nothing_to_vary():
    bare = scenario([(0, 0, 0), (10, 4, 0)])
    with pytest.raises(ValueError, match=r"^vary: nothing to vary"):
        opt.problem_from(bare)
    one = scenario_from_dict(
        {
            "name": "t",
            "movers": [
                {"name": "a", "body": PLANK, "poses": [[0, 0, 0], [1, 0, 0]]},
                {"name": "b", "body": PLANK, "poses": [[0, 5, 0], [1, 5, 0]]},
            ],
        }
    )
    with pytest.raises(ValueError, match=r"^mover: required"):
        opt.problem_from(one, vary="weights")


@pytest.mark.parametrize(
    ("table", "field", "needle"),
    [
        ({"vary": {"e": [0, 1]}}, "optimize.vary.e[0]", "must be > 0, got 0"),
        ({"vary": {"weights": [2, 1]}}, "optimize.vary.weights", "need lo < hi"),
        ({"vary": {"poses[3]": {"y": [0, 1]}}}, "optimize.vary.poses[3]", "no control pose 3"),
        ({"objective": "area", "vary": {"weights": True}}, "optimize.objective", "'area'"),
        ({"clearance": -1, "vary": {"weights": True}}, "optimize.clearance", "-1"),
        ({"budget": 0, "vary": {"weights": True}}, "optimize.budget", "got 0"),
    ],
)
def test_bad_optimize_tables_name_the_field(table, field, needle):
    data = {
        "name": "t",
        "movers": [{"name": "plank", "body": PLANK, "poses": [[0, 0, 0], [10, 4, 0], [20, 0, 0]]}],
        "optimize": table,
    }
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


def test_weight_ranges_beyond_the_supported_ratio_are_refused_when_parsed():
    """Issue 13 item 8: weights=1e-6:1e6 let weights differ by 1e12 (the first is held at
    1), far over LIMITS["weight_ratio"] = 1e4; 17 of 40 evaluations used to fail on it."""
    from shapemotion.errors import LimitError
    from shapemotion.model import LIMITS

    assert LIMITS["weight_ratio"] == 1e4
    with pytest.raises(
        LimitError,
        match=r"^vary: weights=1e-06:1e\+06 lets weights differ "
        r"by a factor of 1e\+12 .* supported ratio of 10000",
    ):
        opt.parse_vary(["weights=1e-6:1e6"])
    # The ratio is max(hi, 1) / min(lo, 1): 0.01:100 reaches 1e4 exactly (allowed) ...
    assert opt.parse_vary(["weights=0.01:100"]).weights == (0.01, 100.0)
    # ... and so does 2:1e4 (1 against 1e4), while 2:20000 does not, nor 1e-5:0.5.
    assert opt.parse_vary(["weights=2:10000"]).weights == (2.0, 1e4)
    for bad in ("weights=2:20000", "weights=1e-5:0.5"):
        with pytest.raises(LimitError, match="supported ratio"):
            opt.parse_vary([bad])
    # The same limit for a range from the [optimize] table.
    sc = scenario([(0, 0, 0), (10, 4, 0), (20, 0, 0)], vary={"weights": [1e-3, 1e3]})
    with pytest.raises(LimitError, match=r"^vary: weights=0.001:1000 lets weights differ"):
        opt.problem_from(sc)


# --- control poses of any motion kind (issue 14) --------------------------------------

_FIVE = [[0, 0, 0], [5, 3, 10], [10, 0, 20], [15, 3, 30], [20, 0, 40]]


def _kind_scenario(kind, poses=_FIVE, vary=None):
    mover = {"name": "plank", "body": PLANK, "poses": poses, "motion": kind, "samples": 5}
    data = {"name": "t", "movers": [mover]}
    if vary is not None:
        data["optimize"] = {"budget": 5, "vary": vary}
    return scenario_from_dict(data)


@pytest.mark.parametrize("kind", ["bspline", "through"])
def test_pose_variables_move_control_poses_of_any_kind(kind):
    sc = _kind_scenario(kind, vary={"poses[2]": {"y": [-4, 4], "theta": [0, 40]}})
    p = opt.problem_from(sc)
    assert p.names == ("poses[2].y", "poses[2].theta")
    assert list(p.baseline_x()) == pytest.approx([0.0, math.radians(20)])
    moved = p.apply([2.5, math.radians(35)])
    m = moved.movers[0]
    assert m.motion == kind and m.poses[2] == pytest.approx((10.0, 2.5, math.radians(35)))
    # The same motion as a file that writes the moved pose itself (a second route).
    poses = [list(q) for q in _FIVE]
    poses[2] = [10, 2.5, 35]
    direct = run_scenario(_kind_scenario(kind, poses)).movers[0]
    got = run_scenario(moved).movers[0]
    assert got.path_length == pytest.approx(direct.path_length, rel=1e-12)
    assert got.poses == pytest.approx(direct.poses, abs=1e-12)
    if kind == "through":
        # five keyframes at s = 0, 1/4, ..., 1 and five samples: sample 2 is keyframe 2
        assert got.poses[2] == pytest.approx((10.0, 2.5, math.radians(35)), abs=1e-12)
    outcome = opt.evaluate(p, [2.5, math.radians(35)])
    assert outcome.error is None


def test_through_mover_has_no_weights_to_vary():
    sc = _kind_scenario("through")
    with pytest.raises(ValueError, match=r'vary: weights: mover \'plank\' has motion "through"'):
        opt.problem_from(sc, vary="weights")
    with pytest.raises(ScenarioError, match=r"optimize.vary.weights: .*no weights to vary"):
        _kind_scenario("through", vary={"weights": True})

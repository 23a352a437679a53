"""study.grid: the product of e, weight sets and frames; one varied mover; the limit."""

from __future__ import annotations

import pytest

from shapemotion import study
from shapemotion.errors import LimitError
from shapemotion.model import LIMITS, Study
from study_cases import PAIR, TINY, bar


def test_grid_is_the_full_product_in_order():
    e = (0.1, 0.3, 0.5, 0.8, 1.0)
    w = ((1, 1, 1), (1, 0.25, 1), (1, 5, 1))
    points = study.grid_points(TINY, e=e, weights=w)
    assert len(points) == 15
    assert [(p.e, p.weights) for p in points] == [
        (ev, tuple(float(x) for x in wv)) for ev in e for wv in w
    ]
    # The only mover is the varied one, named in every point.
    assert all(p.mover == "bar" and p.frame is None for p in points)
    assert sum(len(study.point_movers(TINY, p)) for p in points) == 15
    both = study.grid_points(TINY, e=(0.5,), frames=("start", "world"))
    assert [(p.e, p.weights, p.frame) for p in both] == [(0.5, None, "start"), (0.5, None, "world")]


def test_several_movers_need_the_varied_one_named():
    """Issue 13 item 11: compare agrees with [study], which needs `mover` with several
    movers; it no longer varies every mover at once when mover is left out."""
    with pytest.raises(
        ValueError,
        match=r"^mover: required: the scenario has several "
        r"movers \(a, b\)",
    ):
        study.grid_points(PAIR, e=(0.5,))
    one = study.grid_points(PAIR, e=(0.5, 1.0), weights=((1, 2, 1),), mover="b")
    assert {p.mover for p in one} == {"b"}
    assert sum(len(study.point_movers(PAIR, p)) for p in one) == 2
    # [study].mover names it as well.
    table = PAIR.replace(study=Study(e=(0.5,), mover="a"))
    assert [p.mover for p in study.grid_points(table)] == ["a"]


def test_a_point_gives_the_varied_movers_row_only():
    rows = study.run_point(
        PAIR, study.grid_points(PAIR, e=(0.5,), weights=((1, 2, 1),), mover="b")[0]
    )
    assert [r["mover"] for r in rows] == ["b"]
    assert rows[0]["e"] == 0.5 and rows[0]["weights"] == (1.0, 2.0, 1.0)


def test_grid_from_the_study_table_and_command_line_wins():
    sc = TINY.replace(study=Study(e=(0.1, 0.5), weights=((1, 1, 1), (1, 2, 1)), frames=("world",)))
    points = study.grid_points(sc)
    assert [(p.e, p.weights, p.frame) for p in points] == [
        (0.1, (1, 1, 1), "world"),
        (0.1, (1, 2, 1), "world"),
        (0.5, (1, 1, 1), "world"),
        (0.5, (1, 2, 1), "world"),
    ]
    points = study.grid_points(sc, e=(1.0,), frames=("start",))
    assert [(p.e, p.weights, p.frame) for p in points] == [
        (1.0, (1, 1, 1), "start"),
        (1.0, (1, 2, 1), "start"),
    ]


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({}, "nothing to compare"),
        (
            {"e": (0.1,), "weights": ((1, 1),)},
            "weights[0]: mover 'bar' has 3 control poses, got 2 weights",
        ),
        ({"e": (0.1, 1.5)}, "e[1]: must be in (0, 1]"),
        ({"e": (0.1, 0.1)}, "e: lists 0.1 twice"),
        ({"weights": ((1, 1, 1), (1, 0, 1))}, "weights[1][1]: must be > 0"),
        ({"weights": ((1, 1, 1), (1, 1, 1))}, "weights: lists [1.0, 1.0, 1.0] twice"),
        ({"e": (0.5,), "frames": ("start", "sideways")}, "frames[1]: must be one of start, world"),
        ({"e": (0.5,), "mover": "nobody"}, "mover: no mover named 'nobody' (movers: bar)"),
    ],
)
def test_grid_errors_name_the_option(kwargs, fragment):
    with pytest.raises(ValueError) as info:
        study.grid_points(TINY, **kwargs)
    assert fragment in str(info.value)


def test_grid_error_names_the_study_table():
    sc = TINY.replace(
        movers=(*TINY.movers, bar("pair", poses=((0, 0, 0), (1, 1, 0)))),
        study=Study(weights=((1, 1, 1),), mover="pair"),
    )
    with pytest.raises(
        ValueError,
        match=r"study.weights\[0\]: mover 'pair' has 2 control "
        r"poses, got 3 weights",
    ):
        study.grid_points(sc)
    assert len(study.grid_points(sc, mover="bar")) == 1


def test_one_limit_for_the_file_and_the_command_line(set_limit):
    """Issue 13 item 11: LIMITS["study_points"] (256) bounds `compare --e` as it bounds
    [study]; the old CLI-only limit was 10,000 points."""
    assert LIMITS["study_points"] == 256
    e = tuple((k + 1) / 300 for k in range(257))  # 257 distinct e in (0, 1]
    with pytest.raises(
        LimitError,
        match=r"has 257 points \(257 e values from the arguments\), more than the limit "
        r"of 256 points per study",
    ):
        study.grid_points(TINY, e=e)
    assert len(study.grid_points(TINY, e=e[:256])) == 256
    # 3 e x 2 frames = 6 points: over a lowered limit of 5, the product counts.
    set_limit("study_points", 5)
    with pytest.raises(
        LimitError,
        match=r"has 6 points \(3 e values from the arguments, 2 frames from the arguments\), "
        r"more than the limit of 5",
    ):
        study.grid_points(TINY, e=(0.1, 0.2, 0.3), frames=("start", "world"))

"""study.formats: CSV round trip, ranking and its tie rule, the Markdown table."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given
from hypothesis import strategies as st

from shapemotion import study


def _row(name, collided, swept=None, depth=None, error="", **more):
    r = {c: None for c in study.COLUMNS}
    r.update(
        mover=name,
        e=0.5,
        weights=(1.0, 1.0),
        frame="start",
        collided=collided,
        swept_area=swept,
        max_depth=depth,
        error=error,
        **more,
    )
    if error:
        r["collided"] = None
    return r


def test_ranking_order():
    rows = [
        _row("fail-a", None, error="weights: the rational denominator vanishes"),
        _row("hit-deep", True, swept=1.0, depth=0.5),
        _row("clear-big", False, swept=30.0, depth=0.0),
        _row("hit-shallow", True, swept=50.0, depth=0.01),
        _row("clear-small", False, swept=10.0, depth=0.0),
        _row("fail-b", None, error="boom"),
        _row("clear-tie", False, swept=10.0, depth=0.0),
    ]
    got = [r["mover"] for r in study.rank_rows(rows)]
    assert got == [
        "clear-small",
        "clear-tie",
        "clear-big",
        "hit-shallow",
        "hit-deep",
        "fail-a",
        "fail-b",
    ]
    md = study.rows_to_markdown(rows)
    body = [ln for ln in md.splitlines() if ln.startswith("| ") and "rank" not in ln]
    assert [ln.split("|")[2].strip() for ln in body] == got
    assert "- rank 6: weights: the rational denominator vanishes" in md


def test_ties_within_the_tolerance_go_to_the_next_key():
    """Issue 13 item 9: depths 0.5 + noise of 1e-7 must not order rows; with a
    collision tolerance of 2e-3 they tie and the contact fraction decides."""
    rows = [
        _row("a", True, swept=5.0, depth=0.5 + 3e-7, contact_fraction=0.30),
        _row("b", True, swept=5.0, depth=0.5 + 1e-7, contact_fraction=0.50),
        _row("c", True, swept=5.0, depth=0.5, contact_fraction=0.40),
        _row("d", True, swept=5.0, depth=0.51, contact_fraction=0.01),  # really deeper
    ]
    by_noise = [r["mover"] for r in study.rank_rows(rows)]
    assert by_noise == ["c", "b", "a", "d"]  # tolerance 0: the noise decides
    ranked = [r["mover"] for r in study.rank_rows(rows, tolerance=2e-3)]
    assert ranked == ["a", "c", "b", "d"]
    # Per mover tolerances (mover name -> length): the same.
    tol = dict.fromkeys("abcd", 2e-3)
    assert [r["mover"] for r in study.rank_rows(rows, tolerance=tol)] == ranked


def test_equal_swept_areas_rank_by_clearance_then_grid_order():
    # Areas equal to 1e-12 relative (far below RANK_RTOL = 1e-9): larger clearance first.
    rows = [
        _row("near", False, swept=7.0, min_clearance=0.1, path_length=9.0),
        _row("far", False, swept=7.0 * (1 + 1e-12), min_clearance=0.3, path_length=9.0),
        _row("same", False, swept=7.0, min_clearance=0.1, path_length=9.0),
        _row("bigger", False, swept=7.0 * (1 + 1e-6), min_clearance=0.9, path_length=1.0),
    ]
    assert [r["mover"] for r in study.rank_rows(rows)] == ["far", "near", "same", "bigger"]


def test_a_tie_run_is_measured_from_its_start():
    # 0, 0.6, 1.2 with tolerance 1: 0 and 0.6 tie; 1.2 is more than 1 from 0, so it is
    # not pulled in by chaining through 0.6.
    rows = [
        _row(n, True, swept=1.0, depth=d, contact_fraction=f)
        for n, d, f in (("x", 1.2, 0.0), ("y", 0.6, 0.1), ("z", 0.0, 0.2))
    ]
    assert [r["mover"] for r in study.rank_rows(rows, tolerance=1.0)] == ["y", "z", "x"]


_num = st.one_of(st.none(), st.floats(allow_nan=False, allow_infinity=False))


@given(
    e=st.floats(min_value=1e-9, max_value=1.0),
    weights=st.lists(st.floats(min_value=1e-6, max_value=1e6), min_size=2, max_size=5),
    collided=st.one_of(st.none(), st.booleans()),
    numbers=st.lists(_num, min_size=8, max_size=8),
    name=st.text(min_size=1, max_size=12).filter(lambda s: s.strip() == s and "\r" not in s),
    error=st.text(max_size=30).filter(lambda s: "\r" not in s and "\n" not in s),
)
def test_csv_round_trips_exactly(e, weights, collided, numbers, name, error):
    row = {
        "mover": name,
        "e": e,
        "weights": tuple(weights),
        "frame": "world",
        "collided": collided,
        **dict(zip(study.NUMBERS, numbers, strict=True)),
        "error": error,
    }
    assert study.rows_from_csv(study.rows_to_csv([row, row])) == [row, row]


@given(
    st.lists(st.tuples(st.booleans(), st.floats(0, 10), st.floats(0, 1)), max_size=12),
    st.floats(0, 2),
)
def test_ranking_is_a_permutation_with_clear_rows_first(specs, tol):
    rows = [
        _row(
            str(k),
            hit,
            swept=1.0,
            depth=d if hit else 0.0,
            contact_fraction=f,
            min_clearance=-d if hit else d,
            path_length=1.0,
        )
        for k, (hit, d, f) in enumerate(specs)
    ]
    ranked = study.rank_rows(rows, tolerance=tol)
    assert sorted(map(id, ranked)) == sorted(map(id, rows))
    flags = [r["collided"] for r in ranked]
    assert flags == sorted(flags)  # every collision-free row before every colliding one
    hits = [r["max_depth"] for r in ranked if r["collided"]]
    # Within the colliding rows, depth never drops by more than the tolerance.
    assert all(b >= a - tol - 1e-12 for a, b in itertools.pairwise(hits))


def test_csv_refuses_other_files():
    with pytest.raises(ValueError, match="expected the header"):
        study.rows_from_csv("a,b\n1,2\n")
    good = study.rows_to_csv([_row("x", False, swept=1.0, depth=0.0)])
    with pytest.raises(ValueError, match="line 2: "):
        study.rows_from_csv(good.replace(",0.5,", ",zz,", 1))

"""docs/report.schema.json: it accepts every golden report and refuses broken ones."""

from __future__ import annotations

import copy
import json

import pytest

from conftest import ROOT

GOLDEN = sorted((ROOT / "tests" / "data" / "golden").glob("*.json"))


@pytest.mark.parametrize("path", GOLDEN, ids=[p.stem for p in GOLDEN])
def test_every_golden_report_matches_the_schema(path, report_validator):
    report_validator.validate(json.loads(path.read_text(encoding="utf-8")))


@pytest.mark.parametrize(
    ("where", "value"),
    [
        (("collided",), "yes"),  # not a boolean
        (("movers", 0, "motion", "e"), 1.5),  # e beyond 1
        (("movers", 0, "motion", "e_source"), "guess"),
        (("movers", 0, "collision", "first_contact_s"), 1.2),  # s beyond 1
        (("movers", 0, "swept_area"), -1.0),
        (("movers", 0, "unknown_key"), 0),  # keys must be documented
    ],
)
def test_the_schema_refuses_a_broken_report(where, value, report_validator):
    rep = json.loads((ROOT / "tests" / "data" / "golden" / "thin-wall.json").read_text())
    broken = copy.deepcopy(rep)
    node = broken
    for key in where[:-1]:
        node = node[key]
    node[where[-1]] = value
    assert not report_validator.is_valid(broken)
    assert report_validator.is_valid(rep)

"""Shared fixtures and hypothesis settings."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "ci",
    deadline=None,
    max_examples=60,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("ci" if os.environ.get("CI") else "default")

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"

DEG = np.pi / 180.0


@pytest.fixture
def paper_two():
    """Section 5, Eq. (32): P0 = (2, 4, 0°), P1 = (20, 10, −60°) in radians."""
    return np.array([[2.0, 4.0, 0.0], [20.0, 10.0, -60 * DEG]])


@pytest.fixture
def paper_three():
    """Section 5, Eq. (34): the middle pose (8, 15, −30°) added."""
    return np.array([[2.0, 4.0, 0.0], [8.0, 15.0, -30 * DEG], [20.0, 10.0, -60 * DEG]])


@pytest.fixture
def set_limit(monkeypatch):
    """Lower one of ``model.LIMITS`` for a test (the mapping itself is read-only).

    Every module that imported the mapping sees the new one.
    """
    import sys
    from types import MappingProxyType

    from shapemotion import model

    def set_(key, value):
        old = model.LIMITS
        new = MappingProxyType({**old, key: value})
        for mod in list(sys.modules.values()):
            if getattr(mod, "LIMITS", None) is old:
                monkeypatch.setattr(mod, "LIMITS", new)

    return set_


@pytest.fixture(scope="session")
def report_validator():
    """A JSON Schema validator for report.json (docs/report.schema.json)."""
    import json

    import jsonschema

    schema = json.loads((ROOT / "docs" / "report.schema.json").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture(autouse=True)
def _every_report_matches_its_schema(monkeypatch, report_validator):
    """Every report a test makes (through report.run_to_dict) must match the schema."""
    from shapemotion import report

    made = report.run_to_dict

    def checked(result):
        rep = made(result)
        errors = sorted(report_validator.iter_errors(rep), key=lambda e: list(e.path))
        if errors:
            first = errors[0]
            raise AssertionError(
                f"report.json does not match docs/report.schema.json at "
                f"{'/'.join(map(str, first.path))}: {first.message}"
            )
        return rep

    monkeypatch.setattr(report, "run_to_dict", checked)

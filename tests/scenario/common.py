"""Shared scenario-test data: the shipped and invalid files, a plank mover, loaders."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema

from shapemotion.model import Scenario
from shapemotion.scenario import ScenarioError, load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
INVALID = sorted((ROOT / "tests" / "data" / "invalid").glob("*.toml"))
SCHEMA = json.loads((ROOT / "docs" / "scenario.schema.json").read_text(encoding="utf-8"))
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)

PLANK = {
    "name": "plank",
    "body": {"type": "box", "size": [4.0, 0.4]},
    "poses": [[2, 4, 0], [8, 15, -30], [20, 10, -60]],
}


def one_mover(**changes) -> dict:
    return {"movers": [{**copy.deepcopy(PLANK), **changes}]}


def load_text(tmp_path, text: str, name: str = "s.toml") -> Scenario:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_scenario(path)


def expected_fragment(path: Path) -> str:
    first = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    assert first.startswith("# expect: "), f"{path.name}: first line must be '# expect: ...'"
    return first.removeprefix("# expect: ")


def loads(data) -> bool:
    """Whether ``data`` loads as a scenario (False for a ScenarioError)."""
    try:
        scenario_from_dict(data)
    except ScenarioError:
        return False
    return True

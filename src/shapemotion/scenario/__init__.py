"""Scenario files: strict TOML loading into :class:`shapemotion.model.Scenario`, and back.

A scenario file describes one or more movers (a body and its control poses),
static obstacles, dynamic props and optional ``[playback]``, ``[study]`` and
``[optimize]`` tables; ``docs/scenarios.md`` documents every key. Files use
**degrees** for angles, the model uses radians.

- :mod:`~shapemotion.scenario.keys`: every key of the format, once (loader, schema, docs).
- :mod:`~shapemotion.scenario.fields`: typed reads of one value at a scoped path.
- :mod:`~shapemotion.scenario.load`: files and dicts to a Scenario (movers, obstacles, props).
- :mod:`~shapemotion.scenario.tables`: the ``[playback]``, ``[study]``, ``[optimize]`` tables.
- :mod:`~shapemotion.scenario.preflight`: the one denominator check of a motion.
- :mod:`~shapemotion.scenario.write`: :func:`scenario_to_toml`.
- :mod:`~shapemotion.scenario.schema`: the generated JSON Schema and docs key tables.

Loading raises :class:`ScenarioError` for every problem, naming the file and the
exact field; :func:`scenario_to_toml` writes a file that loads back to an equal scenario.
"""

from shapemotion.errors import ScenarioError
from shapemotion.model import BODY_TYPES, DEFAULTS, LIMITS, OBJECTIVES, OBSTACLE_TYPES, PROP_TYPES
from shapemotion.scenario.load import load_scenario, scenario_from_dict
from shapemotion.scenario.preflight import motion_problem, mover_problem, principal_control
from shapemotion.scenario.schema import scenario_schema, schema_json
from shapemotion.scenario.write import scenario_to_dict, scenario_to_toml

__all__ = [
    "BODY_TYPES",
    "DEFAULT_WEIGHT_RANGE",
    "MAX_BUDGET",
    "OBJECTIVES",
    "OBSTACLE_TYPES",
    "PROP_TYPES",
    "ScenarioError",
    "load_scenario",
    "motion_problem",
    "mover_problem",
    "principal_control",
    "scenario_from_dict",
    "scenario_schema",
    "scenario_to_dict",
    "scenario_to_toml",
    "schema_json",
]

#: ``[optimize.vary] weights = true`` means this range for every weight but the first
#: (kept as names: ``shapemotion.optimize`` imports them).
DEFAULT_WEIGHT_RANGE = DEFAULTS["weight_range"]
MAX_BUDGET = LIMITS["budget"]

"""Golden reports: the restructuring (issue 11) must not change a single number.

Each case is a shipped scenario, run with or without command-line overrides, and its
``report.json`` recorded before the move. Every later run must give the same bytes,
apart from the ``version`` line. Regenerate deliberately, after a change that is meant
to alter results, with ``SHAPEMOTION_REGEN_GOLDEN=1 python -m pytest tests/test_golden.py``.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest

import shapemotion as sm
from shapemotion import report

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "data" / "golden"

#: (golden name, scenario file, overrides) - the overrides cover --e, --weights,
#: --frame, --samples, --tolerance and --mover, as a user would give them.
CASES = [(p.stem, p.name, {}) for p in sorted((ROOT / "scenarios").glob("*.toml"))] + [
    ("three-pose-post--e1", "three-pose-post.toml", {"e": 1.0}),
    ("three-pose-post--e0.5-w", "three-pose-post.toml", {"e": 0.5, "weights": (1, 0.25, 1)}),
    ("three-pose-post--tol", "three-pose-post.toml", {"tolerance": 1e-2}),
    ("corridor-bend--world", "corridor-bend.toml", {"frame": "world"}),
    ("thin-wall--samples7", "thin-wall.toml", {"samples": 7}),
    ("two-posts--w151", "two-posts.toml", {"weights": (1, 5, 1)}),
    ("narrow-gap--e0.3", "narrow-gap.toml", {"e": 0.3}),
    ("l-notch--samples51", "l-notch.toml", {"samples": 51}),
    ("crates--e0.2", "crates.toml", {"e": 0.2}),
    ("paper-two-poses--w15", "paper-two-poses.toml", {"weights": (1, 5)}),
    ("paper-three-poses--world-e0.8", "paper-three-poses.toml", {"frame": "world", "e": 0.8}),
    ("two-posts--mover-e1", "two-posts.toml", {"mover": "plank", "e": 1.0}),
    ("u-turn-frames--start", "u-turn-frames.toml", {"frame": "start"}),
    ("slalom-keyframes--e1", "slalom-keyframes.toml", {"e": 1.0}),
]

_VERSION = re.compile(r'^  "version": .*$', re.MULTILINE)


def _report_text(scenario_file: str, overrides: dict) -> str:
    sc = sm.load_scenario(f"scenarios/{scenario_file}")
    result = sm.run_scenario(sc, sm.Overrides(**overrides))
    return _VERSION.sub('  "version": "*",', report.to_json(report.run_to_dict(result)))


@pytest.mark.slow
@pytest.mark.parametrize(("name", "scenario_file", "overrides"), CASES, ids=[c[0] for c in CASES])
def test_report_is_byte_identical_to_golden(name, scenario_file, overrides, monkeypatch):
    monkeypatch.chdir(ROOT)  # `source` is the path as typed, relative to the checkout
    text = _report_text(scenario_file, overrides)
    path = GOLDEN / f"{name}.json"
    if os.environ.get("SHAPEMOTION_REGEN_GOLDEN"):
        path.write_text(text, encoding="utf-8")
    want = path.read_text(encoding="utf-8")
    rtol = float(os.environ.get("SHAPEMOTION_GOLDEN_RTOL", "0"))
    if rtol:  # other numpy/scipy releases (.ci/min-deps) round the last digits otherwise
        _assert_close(json.loads(text), json.loads(want), rtol, name)
    else:
        assert text == want


def _assert_close(got, want, rtol: float, where: str) -> None:
    """Equal structure and strings; numbers equal within ``rtol`` of the report's scale."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), where
        for k in want:
            _assert_close(got[k], want[k], rtol, f"{where}/{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _assert_close(g, w, rtol, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(want, bool):
        assert got == pytest.approx(want, rel=rtol, abs=rtol), where
    else:
        assert got == want, where

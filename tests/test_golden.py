"""Golden reports: every shipped scenario's ``report.json``, compared as numbers.

Each case is a shipped scenario, run with or without command-line overrides, against a
``report.json`` recorded earlier. The comparison rule, the one the README states:

- strings, booleans, integers, nulls and the structure (keys, list lengths) are exact;
- a float may differ from the golden one by at most ``rtol`` times its key's *scale*: the
  largest magnitude that key (its path with list indices dropped, e.g.
  ``movers/poses``) takes in any of the golden reports, or 1 where it is 0 everywhere.
  Over all reports, not one: a value that is rounding noise in one report (the
  deviation from the e = 1 motion at e = 1, about 1e-18) is measured against the
  lengths that key takes elsewhere.

``rtol`` is 1e-12 here. The last digits of a float depend on the CPU's SIMD paths and on
the numpy, scipy and shapely releases that pip picks, so bytes are not compared across
machines; ``.ci/min-deps`` uses 1e-9 for the oldest releases the floors allow
(``SHAPEMOTION_GOLDEN_RTOL``). On one machine with the same versions the same command
gives the same bytes, which ``test_same_run_gives_the_same_bytes`` checks. Regenerate
deliberately, after a change that is meant to alter results, with
``SHAPEMOTION_REGEN_GOLDEN=1 python -m pytest tests/test_golden.py``.
"""

from __future__ import annotations

import functools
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
    # scenes outside scenarios/ are named by their path from the checkout
    ("refine-stall", "tests/data/scenes/refine-stall.toml", {}),
]

_VERSION = re.compile(r'^  "version": .*$', re.MULTILINE)


def _report_text(scenario_file: str, overrides: dict) -> str:
    path = scenario_file if "/" in scenario_file else f"scenarios/{scenario_file}"
    sc = sm.load_scenario(path)
    result = sm.run_scenario(sc, sm.Overrides(**overrides))
    return _VERSION.sub('  "version": "*",', report.to_json(report.run_to_dict(result)))


#: the default tolerance of the comparison, relative to each key's scale
RTOL = 1e-12


@pytest.mark.slow
@pytest.mark.parametrize(("name", "scenario_file", "overrides"), CASES, ids=[c[0] for c in CASES])
def test_report_matches_golden(name, scenario_file, overrides, monkeypatch):
    monkeypatch.chdir(ROOT)  # `source` is the path as typed, relative to the checkout
    text = _report_text(scenario_file, overrides)
    path = GOLDEN / f"{name}.json"
    if os.environ.get("SHAPEMOTION_REGEN_GOLDEN"):
        path.write_text(text, encoding="utf-8")
    want = json.loads(path.read_text(encoding="utf-8"))
    rtol = float(os.environ.get("SHAPEMOTION_GOLDEN_RTOL", RTOL))
    assert_matches_golden(json.loads(text), want, rtol, name, golden_scales())


def test_same_run_gives_the_same_bytes(monkeypatch):
    # the promise on one machine with one set of versions: byte-identical reports
    monkeypatch.chdir(ROOT)
    first = _report_text("three-pose-post.toml", {})
    assert _report_text("three-pose-post.toml", {}) == first


def _key(path: str) -> str:
    return re.sub(r"\[\d+\]", "", path)


def key_scales(report) -> dict[str, float]:
    """The largest magnitude each key's floats take in ``report`` (keys without indices)."""
    scales: dict[str, float] = {}

    def walk(x, path):
        if isinstance(x, dict):
            for k, v in x.items():
                walk(v, f"{path}/{k}")
        elif isinstance(x, list):
            for i, v in enumerate(x):
                walk(v, f"{path}[{i}]")
        elif isinstance(x, float):
            key = _key(path)
            scales[key] = max(scales.get(key, 0.0), abs(x))

    walk(report, "")
    return scales


@functools.cache
def golden_scales() -> dict[str, float]:
    """Each key's scale over every golden report (see the module docstring)."""
    scales: dict[str, float] = {}
    for path in sorted(GOLDEN.glob("*.json")):
        for key, value in key_scales(json.loads(path.read_text(encoding="utf-8"))).items():
            scales[key] = max(scales.get(key, 0.0), value)
    return scales


def assert_matches_golden(got, want, rtol: float, where: str, scales=None) -> None:
    """Exact structure, strings, booleans and integers; floats within ``rtol`` of their
    key's scale (the module docstring states the rule). ``scales``: default, those of
    ``want`` alone."""
    scales = {**key_scales(want), **(scales or {})}

    def compare(g, w, path):
        at = f"{where}{path}"
        if isinstance(w, dict):
            assert isinstance(g, dict), at
            assert g.keys() == w.keys(), f"{at}: keys {sorted(g)} != {sorted(w)}"
            for k in w:
                compare(g[k], w[k], f"{path}/{k}")
        elif isinstance(w, list):
            assert isinstance(g, list) and len(g) == len(w), f"{at}: lengths differ"
            for i, (gi, wi) in enumerate(zip(g, w, strict=True)):
                compare(gi, wi, f"{path}[{i}]")
        elif isinstance(w, float):
            assert isinstance(g, float), f"{at}: {g!r} is not a float like {w!r}"
            scale = scales[_key(path)] or 1.0
            assert abs(g - w) <= rtol * scale, f"{at}: {g!r} != {w!r} (scale {scale:g})"
        else:
            assert type(g) is type(w) and g == w, f"{at}: {g!r} != {w!r}"

    compare(got, want, "")


def _moved(report, rel: float):
    """A copy of ``report`` with each float that is its key's largest scaled by 1 + rel."""
    out = json.loads(json.dumps(report))
    scales = key_scales(report)
    moved = 0

    def walk(x, path):
        nonlocal moved
        items = x.items() if isinstance(x, dict) else enumerate(x)
        for k, v in items:
            sub = f"{path}/{k}" if isinstance(x, dict) else f"{path}[{k}]"
            if isinstance(v, float) and v != 0.0 and abs(v) == scales[_key(sub)]:
                x[k] = v * (1.0 + rel)
                moved += 1
            elif isinstance(v, (dict, list)):
                walk(v, sub)

    walk(out, "")
    assert moved
    return out


def _each_moved(report, rel: float, scales):
    """Copies of ``report``, each with one float scaled by 1 + rel: every float that is
    its key's largest in ``report`` and at least 1e-3 of the key's scale in ``scales``
    (a smaller one moved by 1e-9 of itself stays within 1e-12 of the scale, by the rule)."""
    own = key_scales(report)
    paths = []

    def walk(x, path):
        items = x.items() if isinstance(x, dict) else enumerate(x)
        for k, v in items:
            sub = f"{path}/{k}" if isinstance(x, dict) else f"{path}[{k}]"
            key = _key(sub)
            if isinstance(v, float) and v != 0.0 and abs(v) == own[key]:
                if abs(v) >= 1e-3 * scales.get(key, 0.0):
                    paths.append((x, k))
            elif isinstance(v, (dict, list)):
                walk(v, sub)

    copy = json.loads(json.dumps(report))
    walk(copy, "")
    for holder, k in paths:
        old = holder[k]
        holder[k] = old * (1.0 + rel)
        yield copy
        holder[k] = old


@pytest.mark.parametrize("name", ["three-pose-post", "crates", "slalom-keyframes"])
def test_the_comparison_catches_any_float_moved_by_1e_9(name):
    want = json.loads((GOLDEN / f"{name}.json").read_text(encoding="utf-8"))
    scales = golden_scales()
    assert_matches_golden(_moved(want, 1e-13), want, RTOL, name, scales)  # within the rule
    count = 0
    for moved in _each_moved(want, 1e-9, scales):
        count += 1
        with pytest.raises(AssertionError):
            assert_matches_golden(moved, want, RTOL, name, scales)
    assert count >= 20  # nearly every key's largest float was tried


def test_the_comparison_is_exact_for_everything_but_floats():
    want = {"a": [1, "x", True, None, 0.5]}
    assert_matches_golden({"a": [1, "x", True, None, 0.5]}, want, RTOL, "t")
    for wrong in (
        {"a": [2, "x", True, None, 0.5]},
        {"a": [1, "y", True, None, 0.5]},
        {"a": [1, "x", False, None, 0.5]},
        {"a": [1, "x", True, 0.0, 0.5]},
        {"a": [1, "x", True, None]},
        {"a": [1, "x", True, None, 0.5], "b": 1},
        {"a": [1.0, "x", True, None, 0.5]},
    ):
        with pytest.raises(AssertionError):
            assert_matches_golden(wrong, want, RTOL, "t")

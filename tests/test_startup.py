"""Each command imports what it needs: a process that runs a scenario without drawing
loads no matplotlib, and neither it nor ``check`` loads scipy.optimize (about half a
second of start-up). Checked in a fresh interpreter by its ``sys.modules``, not by time."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "three-pose-post.toml"
WATCHED = ("matplotlib", "scipy.optimize", "PIL", "imageio", "distributed")

PROBE = """
import json, sys
from shapemotion.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as stop:
    code = stop.code
watched = {watched!r}
print(json.dumps([code, sorted(m for m in watched if m in sys.modules)]))
"""


def loaded_after(*argv: str) -> tuple[int, list[str]]:
    """Exit code of one CLI command in a fresh process, and which watched modules it loaded."""
    done = subprocess.run(
        [sys.executable, "-c", PROBE.format(watched=WATCHED), *argv],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    code, loaded = json.loads(done.stdout.strip().splitlines()[-1])
    return code, loaded


@pytest.mark.parametrize(
    "scenario", ["three-pose-post.toml", "slalom-keyframes.toml", "crates.toml"]
)
def test_run_without_figures_imports_no_plotting_and_no_optimiser(tmp_path, scenario):
    path = str(ROOT / "scenarios" / scenario)
    code, loaded = loaded_after("run", path, "--format", "none", "--out", str(tmp_path))
    assert code == 0
    assert (tmp_path / "report.json").is_file()  # it did run
    assert loaded == []


def test_check_imports_no_optimiser_and_no_plotting():
    code, loaded = loaded_after("check", str(SCENARIO))
    assert code == 0
    assert loaded == []


def test_the_probe_sees_an_import_when_there_is_one(tmp_path):
    # the same probe on a command that draws: matplotlib shows up, so an empty list above
    # means "not imported", not "the probe looks in the wrong place"
    gif = tmp_path / "a.png"
    code, loaded = loaded_after("render", str(SCENARIO), "-o", str(gif), "--size", "200x200")
    assert code == 0 and gif.is_file()
    assert "matplotlib" in loaded

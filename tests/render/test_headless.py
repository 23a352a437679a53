"""render works without a display or MPLBACKEND, and never imports pyplot."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import ROOT

HEADLESS = """
import math, sys
import shapemotion, shapemotion.render
assert "matplotlib" not in sys.modules, "matplotlib imported at import time"
from shapemotion.model import Box, Circle, Mover, Obstacle, Scenario
from shapemotion.pipeline import run_scenario
d = math.pi / 180
plank = Mover("plank", Box((4.0, 0.4)), ((2, 4, 0), (8, 15, -30 * d), (20, 10, -60 * d)),
              (1.0, 1.0, 1.0), e=1.0)
sc = Scenario("post", (plank,), (Obstacle("post", Circle((6.75, 8.3), 0.3)),))
res = run_scenario(sc, measures=False)
gif = shapemotion.render.render_gif(res, frames=3, size=(80, 80))
assert gif[:6] == b"GIF89a", gif[:6]
png = shapemotion.render.render_png(res, size=(200, 160))
assert png[:4] == b"\\x89PNG", png[:4]
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
print("ok", len(gif))
"""


def test_renders_without_display_or_backend():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    proc = subprocess.run(
        ["env", "-u", "DISPLAY", "-u", "MPLBACKEND", sys.executable, "-c", HEADLESS],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("ok")

"""Small scenarios shared by the tests of shapemotion.study (tests/study/)."""

from __future__ import annotations

import numpy as np

from shapemotion import pipeline
from shapemotion.model import Box, Circle, Mover, Obstacle, Scenario

DEG = np.pi / 180.0


def has_render() -> bool:
    try:
        from shapemotion import render
    except ImportError:
        return False
    return hasattr(render, "compare_png")


HAVE_RENDER = has_render()
NO_RENDER = "shapemotion.render.compare_png is not there yet: compare.png left out"


def bar(
    name="bar", poses=((0.0, 0.0, 0.0), (4.0, 2.0, -30 * DEG), (8.0, 0.0, -60 * DEG)), samples=11
):
    return Mover(
        name=name,
        body=Box(size=(2.0, 0.2)),
        poses=poses,
        weights=(1.0,) * len(poses),
        samples=samples,
    )


#: A 2 x 0.2 bar on the paper's kind of three-pose motion, a post on its way:
#: some combinations hit it, some do not. 11 samples: ~0.1 s a run.
TINY = Scenario(
    name="tiny",
    movers=(bar(),),
    obstacles=(Obstacle(name="post", shape=Circle(center=(4.0, 0.3), radius=0.3)),),
)
GRID = {"e": (0.1, 1.0), "weights": ((1, 1, 1), (1, 0.25, 1), (1, 5, 1))}

#: Two poses 150° apart: with e = 0.1, weights (1, 0.25) make the y denominator vanish.
TWO = Scenario(name="two", movers=(bar(poses=((0.0, 0.0, 0.0), (10.0, 10.0, 150 * DEG))),))

#: Two movers, the second 5 above the first (they never meet).
PAIR = TINY.replace(
    movers=(bar("a"), bar("b", poses=((0.0, 5.0, 0.0), (4.0, 7.0, 0.0), (8.0, 5.0, 0.0)))),
    obstacles=(),
)


def counting_run(calls: list):
    """A stand-in for run_scenario that records the overrides of every run."""
    real = pipeline.run_scenario

    def run(scenario, overrides=None, **kw):
        calls.append(overrides)
        return real(scenario, overrides, **kw)

    return run

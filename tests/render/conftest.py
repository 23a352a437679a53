"""Runs shared by the render tests."""

from __future__ import annotations

import pytest

from render.support import post_scenario
from shapemotion.model import Overrides
from shapemotion.pipeline import run_scenario


@pytest.fixture(scope="session")
def hit():
    res = run_scenario(post_scenario(1.0))
    assert res.movers[0].collision.collided
    return res


@pytest.fixture(scope="session")
def clear():
    res = run_scenario(post_scenario(1.0), Overrides(e=0.1))
    assert not res.movers[0].collision.collided
    return res

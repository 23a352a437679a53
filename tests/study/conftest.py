"""Fixtures of the study tests."""

from __future__ import annotations

import pytest

from shapemotion import study
from study_cases import GRID, TINY


@pytest.fixture(scope="session")
def baseline():
    """The TINY grid run in this process: the reference for the other executors."""
    return study.run_study(TINY, study.grid_points(TINY, **GRID), workers=1, progress=False)

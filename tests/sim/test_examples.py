"""The docstring examples of every sim module run and give what they show."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import shapemotion.sim

MODULES = ["shapemotion.sim"] + [
    f"shapemotion.sim.{m.name}" for m in pkgutil.iter_modules(shapemotion.sim.__path__)
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0

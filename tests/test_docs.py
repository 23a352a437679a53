"""The docstring examples are executable and must stay true."""

import doctest
import importlib
import pkgutil

import pytest

import shapemotion

MODULES = sorted(
    m.name for m in pkgutil.iter_modules(shapemotion.__path__, "shapemotion.")
    if m.name not in {"shapemotion.__main__"}
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0

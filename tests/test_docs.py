"""The docstring examples are executable and must stay true."""

import doctest
import importlib
import pkgutil

import pytest

import shapemotion

MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(shapemotion.__path__, "shapemotion.")
    if m.name not in {"shapemotion.__main__"}
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_readme_python_example_runs(monkeypatch):
    # The README's library example must stay runnable as written (from the repo root).
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    text = (root / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    monkeypatch.chdir(root)
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})

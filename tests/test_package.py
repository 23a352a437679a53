import subprocess
import sys

import shapemotion


def test_import_loads_no_heavy_dependency():
    code = (
        "import sys, shapemotion; "
        "print(sorted(m for m in ('pymunk', 'shapely', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_every_public_name_resolves():
    for name in shapemotion.__all__:
        assert getattr(shapemotion, name) is not None, name


def test_python_m_runs_the_cli():
    out = subprocess.run(
        [sys.executable, "-m", "shapemotion", "--version"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == f"shapemotion {shapemotion.__version__}"

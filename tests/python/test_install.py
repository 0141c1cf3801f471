"""The module imports with only the installed files: `cmake --install build --component
python` into a fresh prefix, then an isolated interpreter (no PYTHONPATH, no user site, run
from elsewhere) that sees only that folder runs a scenario."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import BUILD_DIR, SCENARIOS


def test_installed_module_runs_alone(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(BUILD_DIR), "--component", "python", "--prefix",
                    str(prefix)], check=True, capture_output=True, text=True)
    installed = sorted(p.relative_to(prefix) for p in prefix.rglob("*") if p.is_file())
    names = sorted(p.name for p in installed)
    modules = [n for n in names if n.startswith("_slamlab.") and n.endswith(".so")]
    assert len(modules) == 1
    assert sorted(set(names) - set(modules)) == ["__init__.py", "__init__.pyi", "mrclam.py",
                                                 "mrclam.pyi", "py.typed"]
    package = prefix / installed[0].parent
    assert all(p.parent == installed[0].parent for p in installed)
    site = package.parent
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import slamlab; "
        "assert slamlab.__file__.startswith(sys.argv[1]), slamlab.__file__; "
        "r = slamlab.run(slamlab.Scenario.from_file(sys.argv[2])); "
        "print(r.metrics['filters']['ekf']['status'], r.steps)"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    p = subprocess.run([sys.executable, "-I", "-c", code, str(site),
                        str(SCENARIOS / "seed-slam.json")],
                       cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["ok", "370"]
    # Only system libraries besides the module itself: slamlab's own are linked in.
    ldd = subprocess.run(["ldd", str(package / modules[0])], capture_output=True, text=True)
    assert "slamlab" not in ldd.stdout.replace(str(package / modules[0]), "")
    assert "not found" not in ldd.stdout


def test_install_folder_is_on_debians_path():
    """The default install folder (under /usr/local) is one Debian's python3 searches."""
    cache = (BUILD_DIR / "CMakeCache.txt").read_text()
    line = next(l for l in cache.splitlines() if l.startswith("SLAMLAB_PYTHON_INSTALL_DIR:"))
    folder = line.split("=", 1)[1]
    prefix = next(l for l in cache.splitlines() if l.startswith("CMAKE_INSTALL_PREFIX:"))
    path = Path(prefix.split("=", 1)[1]) / folder
    if sys.executable != "/usr/bin/python3" or not prefix.endswith("=/usr/local"):
        pytest.skip("not Debian's python3 with the default prefix")
    assert str(path) in sys.path, (path, sys.path)

"""rotlib is type-checked: `mypy --strict rotlib` passes, and the wheel says so (py.typed)."""
from __future__ import annotations

import subprocess
import sys

from conftest import ROOT


def test_mypy_strict_passes():
    process = subprocess.run([sys.executable, "-m", "mypy", "--strict", "rotlib"], cwd=ROOT,
                             capture_output=True, text=True)
    assert process.returncode == 0, f"mypy --strict rotlib failed:\n{process.stdout}{process.stderr}"
    assert "Success: no issues found" in process.stdout


def test_mypy_would_catch_a_wrong_return_type(tmp_path):
    """The check is real: the same invocation rejects a function that returns a str as an NDArray."""
    bad = tmp_path / "rotlib_typing_probe.py"
    bad.write_text("import numpy as np\nfrom numpy.typing import NDArray\n\n\n"
                   "def f(x: float) -> NDArray[np.float64]:\n    return str(x)\n")
    process = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(ROOT / ".mypy_cache"), str(bad)], cwd=tmp_path,
                             capture_output=True, text=True)
    assert process.returncode == 1 and "Incompatible return value type" in process.stdout, process.stdout


def test_py_typed_marker_is_shipped():
    assert (ROOT / "rotlib" / "py.typed").is_file()
    import tomllib

    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["rotlib"]
    assert "py.typed" in package_data

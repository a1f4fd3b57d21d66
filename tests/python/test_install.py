"""`cmake --install` puts the package into PREFIX/lib/python3.X/site-packages, importable from
there without the build tree (the extension finds libfras through its RPATH)."""

import os
import subprocess
import sys

import pytest


def test_installed_package_imports_and_runs(tmp_path):
    build = os.environ.get("FRAS_BINARY_DIR")
    site = os.environ.get("FRAS_PYTHON_INSTALL_DIR")
    if not build or not site:
        pytest.skip("FRAS_BINARY_DIR / FRAS_PYTHON_INSTALL_DIR are not set (ctest sets them)")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    assert (prefix / site / "fras" / "__init__.py").exists()
    # The types install with the package (PEP 561): the extension's stub and the marker.
    assert (prefix / site / "fras" / "_fras.pyi").exists()
    assert (prefix / site / "fras" / "py.typed").exists()
    env = {"PATH": os.environ.get("PATH", ""), "PYTHONPATH": str(prefix / site)}
    prefix = prefix.resolve()
    script = (
        "import fras, os; print(os.path.dirname(fras.__file__)); print(fras.default_asp_dir()); "
        "print(fras.parse_action('grasp(psm1,b(2,2))')['kind']); "
        "env = fras.RetractionEnv(overrides={'tissue.element_mm': 10, 'awareness.grid': 3}); "
        "print(env.reset(seed=2)[1]['context']['grid'])"
    )
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    # The installed knowledge base, found next to the installed libfras, not the source tree's.
    assert out.stdout.split() == [str(prefix / site / "fras"), str(prefix / "share" / "fras" / "asp"), "grasp", "3"]

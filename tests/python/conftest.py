"""Shared setup of the Python module's tests (run by ctest with PYTHONPATH at the build tree)."""

import os

import pytest

# A coarse tissue (10 mm elements, a 5 x 5 grid, one solver thread) keeps each episode well
# under a second; the loop and the module are the same as with the paper's mesh.
SMALL = {"tissue.element_mm": 10, "awareness.grid": 5, "solver.threads": 1}
SMALL_SET = [f"--set={k}={v}" for k, v in SMALL.items()]


@pytest.fixture
def cli():
    """Path of the fras executable of the same build."""
    path = os.environ.get("FRAS_CLI")
    if not path:
        pytest.skip("FRAS_CLI is not set (ctest sets it)")
    return path

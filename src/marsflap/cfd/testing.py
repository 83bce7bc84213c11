"""Test helpers: tests that need OpenFOAM skip with the reason when it is absent on a developer's
machine, but fail when the environment variable CI is set (CI installs OpenFOAM, see .ci/run)."""

import os

from marsflap.cfd.openfoam_env import openfoam_available


def require_openfoam():
    """Skip (developer machine) or fail (CI set) the calling test when OpenFOAM is missing."""
    import pytest

    ok, why = openfoam_available()
    if ok:
        return
    if os.environ.get("CI"):
        pytest.fail(f"OpenFOAM is required in CI (CI={os.environ['CI']!r}) but missing: {why}")
    pytest.skip(f"needs OpenFOAM: {why}")

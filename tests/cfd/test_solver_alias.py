"""The deprecated ``marsflap.solver`` path (renamed ``marsflap.cfd`` in issue 12) still imports, gives
the same objects as ``marsflap.cfd`` and warns; ``python -m marsflap.solver`` still runs."""

import importlib
import pkgutil
import subprocess
import sys
import warnings

import pytest

import marsflap
import marsflap.cfd


def _fresh_import():
    """Import ``marsflap.solver`` anew (drop the alias entries a previous import left)."""
    for name in [n for n in sys.modules if n == "marsflap.solver" or n.startswith("marsflap.solver.")]:
        del sys.modules[name]
    if hasattr(marsflap, "solver"):
        delattr(marsflap, "solver")
    return importlib.import_module("marsflap.solver")


def test_old_import_path_warns_and_names_the_new_one():
    with pytest.warns(DeprecationWarning, match=r"marsflap\.solver .*renamed marsflap\.cfd"):
        _fresh_import()


def test_every_submodule_is_the_cfd_module_itself():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        old = _fresh_import()
        import marsflap.solver.runner as old_runner
        from marsflap.solver.case import write_case
        from marsflap.solver.settings import RunSettings
        from marsflap.solver.design import design_from_sizing
    cfd_modules = {m.name for m in pkgutil.iter_modules(marsflap.cfd.__path__)} - {"__main__"}
    assert set(old.SUBMODULES) == cfd_modules
    for name in old.SUBMODULES:
        new = importlib.import_module(f"marsflap.cfd.{name}")
        assert sys.modules[f"marsflap.solver.{name}"] is new, name
        assert getattr(old, name) is new, name
    assert old_runner is marsflap.cfd.runner
    assert RunSettings is marsflap.cfd.settings.RunSettings and write_case is marsflap.cfd.case.write_case
    assert design_from_sizing is marsflap.cfd.design.design_from_sizing
    for name in marsflap.cfd.__all__:          # the package-level names too
        assert getattr(old, name) is getattr(marsflap.cfd, name), name


def test_a_monkeypatch_through_the_old_path_reaches_the_new_one(monkeypatch):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        old = _fresh_import()
    monkeypatch.setattr(old.openfoam_env, "openfoam_available", lambda: (False, "patched"))
    assert marsflap.cfd.openfoam_env.openfoam_available() == (False, "patched")


def test_python_m_marsflap_solver_still_runs_the_ns_commands():
    out = subprocess.run([sys.executable, "-m", "marsflap.solver", "--help"], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    for command in ("write", "run", "show"):
        assert command in out.stdout

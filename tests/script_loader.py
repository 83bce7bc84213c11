"""Import a run script (``runs/``) or benchmark (``bench/``) as a module, so tests can call its
``main(argv)`` on reduced inputs.

A script run as ``python runs/x.py`` finds ``runs/_common.py`` (the scripts' git tooling) because
Python puts the script's folder first on the path; a script loaded here gets the same module
registered as ``_common`` instead (``bench/_common.py`` is a link to it)."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def load_script(name, folder="runs"):
    """The module ``<repo>/<folder>/<name>.py``."""
    if "_common" not in sys.modules:
        sys.modules["_common"] = _load("_common", ROOT / "runs" / "_common.py")
    return _load(name, ROOT / folder / f"{name}.py")

"""Deprecated alias of :mod:`marsflap.cfd` (renamed: in OpenMDAO a "solver" is a
Newton or linear solver; this package held OpenFOAM case writing, running and reading back).

``import marsflap.solver`` and ``from marsflap.solver.<module> import ...`` keep working and give the
very same module objects as ``marsflap.cfd`` (so a monkeypatch through either name applies to both),
with a :class:`DeprecationWarning`; ``python -m marsflap.solver`` still runs ``marsflap ns``.
Import :mod:`marsflap.cfd` instead; this alias will be removed.
"""

import importlib
import sys
import warnings

warnings.warn("marsflap.solver is deprecated: it was renamed marsflap.cfd; import marsflap.cfd instead",
              DeprecationWarning, stacklevel=2)

from marsflap.cfd import *  # noqa: E402,F401,F403  (the package's public names, cfd.__all__)
from marsflap.cfd import __all__  # noqa: E402,F401

#: the submodules of marsflap.cfd that the old path aliases (``__main__`` is a file of its own here:
#: importing cfd's would run the command)
SUBMODULES = ("case", "design", "runner", "reader", "plots", "cli", "testing", "integrity",
              "openfoam_env", "processes", "progress", "signals", "status", "tool_runs", "json_files",
              "locks", "settings", "mesh_layout", "dictionaries", "wing_kinematics", "write_and_run")

for _name in SUBMODULES:
    _module = importlib.import_module(f"marsflap.cfd.{_name}")
    sys.modules[f"{__name__}.{_name}"] = _module
    globals()[_name] = _module
del _name, _module

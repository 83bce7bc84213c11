"""Where OpenFOAM is and the environment each of its tools runs in.

Debian's OpenFOAM v1912 (``docs/openfoam.md``) needs ``WM_PROJECT_DIR=/usr/share/openfoam`` and
``FOAM_CONFIG_ETC=/usr/share/openfoam/etc`` set for each tool (its bashrc cannot be sourced);
``mpirun`` needs ``--allow-run-as-root`` when run as root.  Another installation: source its
``etc/bashrc`` before running marsflap (``WM_PROJECT_DIR`` is then set and is kept), or set
``MARSFLAP_OPENFOAM_BIN`` to the directory holding its binaries.
"""

import os
import shutil
from pathlib import Path

DEBIAN_PROJECT_DIR = "/usr/share/openfoam"

MESH_TOOLS = ("blockMesh", "topoSet", "refineMesh", "createBaffles", "checkMesh")


class OpenFOAMNotFoundError(RuntimeError):
    """No usable OpenFOAM installation."""


def foam_environment(base=None):
    """The environment each OpenFOAM tool runs in (see module docstring)."""
    env = dict(os.environ if base is None else base)
    extra_bin = env.get("MARSFLAP_OPENFOAM_BIN")
    if extra_bin:
        env["PATH"] = extra_bin + os.pathsep + env.get("PATH", "")
    if not env.get("WM_PROJECT_DIR") and Path(DEBIAN_PROJECT_DIR, "etc", "controlDict").exists():
        env["WM_PROJECT_DIR"] = DEBIAN_PROJECT_DIR
        env["FOAM_CONFIG_ETC"] = DEBIAN_PROJECT_DIR + "/etc"
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    # ranks that wait yield the core: on a 2-core machine shared with other work, busy-waiting
    # ranks made a 2-rank run 3.5x slower than serial (measured, tiny case)
    env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
    return env


def find_openfoam(n_procs=1, env=None):
    """Paths of the tools a run needs, or OpenFOAMNotFoundError naming what is missing."""
    env = env or foam_environment()
    tools = MESH_TOOLS + ("pimpleFoam",) + (("decomposePar", "mpirun") if n_procs > 1 else ())
    found, missing = {}, []
    for tool in tools:
        path = shutil.which(tool, path=env.get("PATH"))
        (found.__setitem__(tool, path) if path else missing.append(tool))
    if missing:
        raise OpenFOAMNotFoundError(
            f"OpenFOAM tools not found on PATH: {', '.join(missing)}. Install OpenFOAM "
            f"(Debian/Ubuntu: apt-get install -y openfoam) or set MARSFLAP_OPENFOAM_BIN to the "
            f"directory of another installation's binaries (see docs/openfoam.md)")
    if not env.get("WM_PROJECT_DIR"):
        raise OpenFOAMNotFoundError(
            "OpenFOAM binaries found but WM_PROJECT_DIR is unset and /usr/share/openfoam/etc is "
            "absent: source your installation's etc/bashrc before running marsflap")
    return found


def openfoam_available():
    """(True, '') when the tools are found, else (False, reason)."""
    try:
        find_openfoam()
        return True, ""
    except OpenFOAMNotFoundError as exc:
        return False, str(exc)

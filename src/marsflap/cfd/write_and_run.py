"""The one write-then-run step of a Navier-Stokes case, which every NS study runs through:
:func:`write_and_run` (raises for a failed case) and :func:`case_task` (records a failure instead,
what :func:`marsflap.campaign.batch.run_batch` hands each case to its executor).  The
:class:`~marsflap.components.navier_stokes_verification.NavierStokesVerification` component calls
:func:`write_and_run` too, with its external-code run of ``python -m marsflap.cfd run``.
"""

import math
import os
import time
from pathlib import Path

from marsflap.cfd.case import write_case
from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.integrity import check_results
from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError, openfoam_available
from marsflap.cfd.reader import solver_version
from marsflap.cfd.runner import run_case
from marsflap.cfd.settings import RunSettings


def write_and_run(design, case_dir, settings, n_procs=1, wall_time_limit=3600.0, run=None):
    """Write the case of ``design`` at ``settings`` into ``case_dir`` and return its results (a dict,
    ``reader.summarise``):

    1. :func:`~marsflap.cfd.case.write_case` (an existing case of the same identity is kept, a design
       the mesh generator does not support raises ValueError);
    2. a finished case whose results pass :func:`~marsflap.cfd.integrity.check_results` is read back,
       not rerun;
    3. without OpenFOAM: OpenFOAMNotFoundError ``cannot run case DIR: WHY`` (saying so when the case
       holds stale results);
    4. else ``run(case_dir)``, which returns the results: by default
       :func:`~marsflap.cfd.runner.run_case` in this process (``n_procs`` MPI ranks,
       ``wall_time_limit`` seconds); it raises for a failed run (CaseFailedError,
       CaseInterruptedError, CaseBusyError)."""
    case_dir = Path(case_dir)
    write_case(design, case_dir, settings, n_procs=n_procs)
    state, res, checked = check_results(case_dir)
    if res is not None:
        return res
    ok, why = openfoam_available()
    if not ok:
        stale = f" (and its results are stale: {checked})" if state == "stale" else ""
        raise OpenFOAMNotFoundError(f"cannot run case {case_dir}: {why}{stale}")
    if run is None:
        return run_case(case_dir, n_procs=n_procs, wall_time_limit=wall_time_limit)
    return run(case_dir)


def finite_results(results):
    """The results without non-finite numbers and the log (a record is strict JSON)."""
    return {k: v for k, v in results.items()
            if k != "log" and not (isinstance(v, float) and not math.isfinite(v))}


def case_task(design_dict, settings_dict, case_dir, n_procs=1, wall_time_limit=3600.0, extras=None):
    """:func:`write_and_run` of one case on whatever process an executor picks (plain arguments, so
    that it pickles); never raises for a failed case.  ``extras(case_dir)`` (a module-level
    function) adds results of its own.  Returns {results (None when it failed, else
    :func:`finite_results`), error, solver_version, start, end, worker_pid}."""
    out = {"results": None, "error": None, "solver_version": "", "start": time.time(),
           "worker_pid": os.getpid()}
    try:
        res = write_and_run(FlappingDesign.from_dict(design_dict), case_dir, RunSettings(**settings_dict),
                            n_procs=n_procs, wall_time_limit=wall_time_limit)
        if extras is not None:
            res = {**res, **extras(case_dir)}
        out["results"] = finite_results(res)
        out["solver_version"] = solver_version(case_dir)
    except Exception as exc:      # recorded, not raised: the batch goes on
        out["error"] = f"{type(exc).__name__}: {exc}"
    out["end"] = time.time()
    return out

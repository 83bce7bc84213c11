"""Run a written case: mesh tools, optional decomposition, pimpleFoam; detect failure; read back.

Every tool's output goes to ``log.<tool>[.<stage>]`` in the case directory (:mod:`.tool_runs`).
The state of a case is kept in ``marsflap_status.json`` (:mod:`.status`) and the results in
``marsflap_results.json`` (:mod:`.integrity`), which is written only after the solver reached the
end time and the force history was read and checked; every read re-checks its hashes, and a
mismatch makes the case stale.  Running a case whose verified results exist returns them without
recomputing.

One process at a time writes or runs a case (``fcntl.flock`` on ``marsflap.lock``).  SIGTERM and
SIGINT are forwarded to the running tool's process group and mark the case ``interrupted``; a
``meshing``/``solving`` status with a dead PID (a runner killed by SIGKILL) is detected on the
next run, which stops the tool it orphaned.

foamlib is used for what it does well here, the dictionaries (``dictionaries.py``) and field files
(``plots.py``); the environment of the tools is :mod:`.openfoam_env`'s.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import time
from pathlib import Path

from marsflap.cfd.case import read_case_meta
from marsflap.cfd.locks import CaseBusyError, case_lock
from marsflap.cfd.mesh_layout import N_REFINE
from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.integrity import (RESULTS_FILE, VERIFIED, check_results, finished_results,
                                    write_results)
from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError, find_openfoam, foam_environment
from marsflap.cfd.processes import _stop_group, process_alive, process_start
from marsflap.cfd.progress import Progress
from marsflap.cfd.signals import _Signalled, signals_raise
from marsflap.cfd.status import (ACTIVE_STATES, CaseFailedError, CaseInterruptedError, _set_status,
                                 read_status)
from marsflap.cfd.tool_runs import _FORWARDED, _TIME, _forward_to_tools, _run_tool, courant_watch

def check_wall_time_limit(value, name="wall_time_limit"):
    """The wall-time limit in seconds as a float; ValueError unless positive and finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number of seconds") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} = {value!r} s is not allowed: it must be positive and finite "
                         f"(seconds)")
    return v


def case_state(case_dir):
    """``(state, message)`` of a case for people: ``done`` (with the check of its results),
    ``stale``, ``interrupted`` (also a run whose PID died: a stale PID), ``failed``, ``meshing``/
    ``solving`` (running), or ``written``."""
    state, res, msg = check_results(case_dir)
    if res is not None:
        return "done", f"done ({state})"
    if state == "stale":
        return "stale", msg
    st = read_status(case_dir) or {}
    s = st.get("state")
    if s in ACTIVE_STATES and not process_alive(st.get("pid"), st.get("pid_start")):
        return "interrupted", (f"interrupted: status {s!r} but its run (PID {st.get('pid')}) is "
                               f"gone (stale PID)")
    if s is None:
        return "written", "written, not run"
    return s, st.get("message") or s


def mesh_case(case_dir, env, deadline, progress=None):
    """blockMesh, N_REFINE x (topoSet + refineMesh), the wing faceZone, createBaffles, checkMesh."""
    case_dir = Path(case_dir)
    kw = {"progress": progress}
    meta = read_case_meta(case_dir)
    _run_tool(["blockMesh"], case_dir, "log.blockMesh", env, deadline, **kw)
    # the nested boxes, then the edge levels of a locally refined case (settings.REFINEMENTS)
    for i in range(1, N_REFINE + meta["layout"].get("edge_levels", 0) + 1):
        _run_tool(["topoSet", "-dict", f"system/topoSetDict.refine{i}"], case_dir,
                  f"log.topoSet.refine{i}", env, deadline, **kw)
        _run_tool(["refineMesh", "-dict", f"system/refineMeshDict.refine{i}", "-overwrite"],
                  case_dir, f"log.refineMesh.refine{i}", env, deadline, **kw)
    _run_tool(["topoSet", "-dict", "system/topoSetDict.wing"], case_dir, "log.topoSet.wing", env,
              deadline, **kw)
    _run_tool(["createBaffles", "-overwrite"], case_dir, "log.createBaffles", env, deadline, **kw)
    log = _run_tool(["checkMesh", "-constant"], case_dir, "log.checkMesh", env, deadline, **kw)
    text = log.read_text()
    m = re.search(r"^\s*cells:\s+(\d+)", text, re.M)
    n_cells = int(m.group(1)) if m else None
    wing_faces = _wing_faces(case_dir)
    h = meta["layout"]["h"]
    expected = meta["layout"].get("wing_faces_per_side",
                                  round(meta["layout"]["meshed_area"] / h ** 2))
    if wing_faces.get("wingUpper", 0) != expected or wing_faces.get("wingLower", 0) != expected:
        raise CaseFailedError(
            f"the wing baffles have {wing_faces} faces, expected {expected} on each side: the "
            f"planform was not captured (case {case_dir}, log {case_dir / 'log.createBaffles'})",
            str(case_dir), str(case_dir / "log.createBaffles"), "mesh")
    zero = case_dir / "0"
    if zero.exists():
        shutil.rmtree(zero)
    shutil.copytree(case_dir / "0.orig", zero)
    return {"cells": n_cells, "wing_faces_per_side": expected}


def _wing_faces(case_dir):
    text = (Path(case_dir) / "constant" / "polyMesh" / "boundary").read_text()
    out = {}
    for name in ("wingUpper", "wingLower"):
        m = re.search(name + r"\s*\{[^}]*?nFaces\s+(\d+);", text, re.S)
        if m:
            out[name] = int(m.group(1))
    return out


def _clean_outputs(case_dir):
    case_dir = Path(case_dir)
    for p in case_dir.iterdir():
        if p.name.startswith("processor") or p.name == "postProcessing":
            shutil.rmtree(p)
        elif p.is_dir() and _is_time_dir(p.name) and float(p.name) > 0:
            shutil.rmtree(p)


def _is_time_dir(name):
    try:
        float(name)
        return True
    except ValueError:
        return False


def _recover_stale(case_dir, progress=None):
    """Under the case lock: a status still ``meshing``/``solving`` is a run that did not end
    cleanly (its runner was killed, e.g. by SIGKILL).  If its PID still runs it is a runner that
    takes no lock (an older marsflap): CaseBusyError.  Otherwise the case is marked
    ``interrupted`` (stale PID) and a tool it left running in the case directory is stopped."""
    st = read_status(case_dir)
    if not st or st.get("state") not in ACTIVE_STATES:
        return None
    pid = st.get("pid")
    if pid != os.getpid() and process_alive(pid, st.get("pid_start")):
        raise CaseBusyError(f"case {case_dir} is being run by PID {pid} (status "
                            f"{st.get('state')!r}) although it holds no lock (an older marsflap?): "
                            f"wait for it to finish or stop that process", str(case_dir), pid)
    msg = (f"the run by PID {pid} ended without finishing (status {st.get('state')!r} with a "
           f"dead PID: stale)")
    tool_pid = st.get("tool_pid")
    if process_alive(tool_pid, st.get("tool_pid_start")):
        try:
            cwd = Path(os.readlink(f"/proc/{tool_pid}/cwd")).resolve()
        except OSError:
            cwd = None
        if cwd == Path(case_dir).resolve():
            _stop_group(tool_pid)
            msg += f"; stopped its orphaned {st.get('tool', 'tool')} (PID {tool_pid})"
    _set_status(case_dir, "interrupted", cause="stale PID", message=msg)
    if progress is not None:
        progress._line(f"previous run: {msg}")
    return msg


def run_case(case_dir, n_procs=None, wall_time_limit=3600.0, force=False, verbose=False,
             progress=None):
    """Mesh and solve a written case and return its results (a dict, see ``reader.summarise``).

    A finished case (results present, identity matching, hashes verified: :func:`check_results`)
    is read back, not rerun, unless ``force``; stale results are rerun.  Failures raise
    CaseFailedError naming the cause, the case directory and the log; the status file then reads
    ``failed`` and no results file exists.

    * One writer per case: the run holds the case lock (:func:`~marsflap.cfd.locks.case_lock`);
      a second run of the same case raises CaseBusyError naming the holder's PID.
    * SIGTERM and SIGINT (Ctrl-C) while it runs are forwarded to the running tool's process
      group; the case is marked ``interrupted`` and CaseInterruptedError is raised.  A run whose
      status is still ``meshing``/``solving`` with a dead PID (its runner was killed) is marked
      ``interrupted`` here, its orphaned tool stopped, and the case run again.
    * ``progress``: True (a :class:`Progress` on stderr), a Progress, or None (quiet).
    * ``wall_time_limit``: seconds, positive and finite.
    """
    from marsflap.cfd.reader import summarise  # local import: reader imports nothing of this

    wall_time_limit = check_wall_time_limit(wall_time_limit)
    case_dir = Path(case_dir).resolve()
    meta = read_case_meta(case_dir)
    design = FlappingDesign.from_dict(meta["design"])
    if progress is True:
        progress = Progress(case_dir, design.period, meta["settings"]["n_periods"])
    with case_lock(case_dir):
        _recover_stale(case_dir, progress)
        if not force:
            res = finished_results(case_dir)
            if res is not None:
                return res
        n_procs = int(n_procs or meta.get("n_procs", 1))
        env = foam_environment()
        try:
            tools = find_openfoam(n_procs, env)
        except OpenFOAMNotFoundError as exc:
            raise OpenFOAMNotFoundError(f"cannot run case {case_dir}: {exc}") from None
        try:
            with signals_raise(_forward_to_tools):
                return _run_pipeline(case_dir, meta, design, n_procs, env, tools,
                                     wall_time_limit, summarise, progress)
        except (_Signalled, KeyboardInterrupt) as exc:
            signum = getattr(exc, "signum", signal.SIGINT)
            name = signal.Signals(signum).name
            st = read_status(case_dir) or {}
            tool = (f"stopped {st['tool']} (PID {st['tool_pid']}) and its process group"
                    if st.get("tool_pid") else "no tool was running")
            msg = (f"run of case {case_dir} interrupted by {name}: {tool}; status "
                   f"'interrupted'")
            _set_status(case_dir, "interrupted", cause=name, message=msg)
            raise CaseInterruptedError(msg, str(case_dir), signum) from None
        finally:
            _FORWARDED.clear()
            if progress is not None:
                progress.close()


def _run_pipeline(case_dir, meta, design, n_procs, env, tools, wall_time_limit, summarise,
                  progress):
    rp = case_dir / RESULTS_FILE
    if rp.exists():
        rp.unlink()
    t0 = time.monotonic()
    deadline = t0 + float(wall_time_limit)
    timings = {}
    try:
        _set_status(case_dir, "meshing", pid=os.getpid(), pid_start=process_start(os.getpid()),
                    cause=None, message=None)
        mesh_info = mesh_case(case_dir, env, deadline, progress)
        timings["mesh_s"] = time.monotonic() - t0
        _clean_outputs(case_dir)
        if n_procs > 1:
            _write_decompose(case_dir, n_procs)
            _run_tool(["decomposePar", "-force"], case_dir, "log.decomposePar", env, deadline,
                      progress=progress)
            cmd = ["mpirun", "-np", str(n_procs)]
            if hasattr(os, "geteuid") and os.geteuid() == 0:
                cmd.append("--allow-run-as-root")
            cmd += ["--oversubscribe", tools["pimpleFoam"], "-parallel"]
        else:
            cmd = [tools["pimpleFoam"]]
        _set_status(case_dir, "solving", cells=mesh_info["cells"], n_procs=n_procs)
        t1 = time.monotonic()
        max_co = None if meta["settings"]["steps_per_period"] else meta["settings"]["max_courant"]
        log = _run_tool(cmd, case_dir, "log.pimpleFoam", env, deadline,
                        watch=courant_watch(max_co or 2.0), poll=1.0, progress=progress)
        n_steps = len(_TIME.findall(log.read_text(errors="replace")))
        periods = int(meta["settings"]["n_periods"])
        res = summarise(case_dir, meta, periods)
        extend_to = meta["settings"].get("extend_to")
        tol = meta["settings"].get("cycle_tolerance", 0.01)

        def converged(r):
            return r["cycle_change_CL"] is not None and r["cycle_change_CL"] < tol

        while extend_to and periods < extend_to and not converged(res):
            # one more period, restarted from the last written period end
            periods += 1
            if progress is not None:
                progress.extend(periods)
            _set_end_time(case_dir, periods * design.period)
            log = _run_tool(cmd, case_dir, f"log.pimpleFoam.period{periods}", env, deadline,
                            watch=courant_watch(max_co or 2.0), poll=1.0, progress=progress)
            n_steps += len(_TIME.findall(log.read_text(errors="replace")))
            res = summarise(case_dir, meta, periods)
        timings["solve_s"] = time.monotonic() - t1
        res.update(identity=meta["identity"], cells=mesh_info["cells"], n_procs=n_procs,
                   n_steps=n_steps, steps_per_period=n_steps / periods,
                   periods_converged=bool(converged(res)),
                   wall_s=time.monotonic() - t0, **timings,
                   log=str(log))
        write_results(case_dir, res)
        # the status keeps the results hash too: a results file stripped of its integrity block
        # is then not taken for a legacy one
        _set_status(case_dir, "done", wall_s=res["wall_s"], tool=None, tool_pid=None,
                    results_sha256=res["integrity"]["results"])
        res["results_check"] = VERIFIED
        return res
    except CaseFailedError as exc:
        _set_status(case_dir, "failed", cause=exc.cause, message=str(exc), log=exc.log)
        raise
    except Exception as exc:
        _set_status(case_dir, "failed", cause=type(exc).__name__, message=str(exc))
        raise CaseFailedError(f"{type(exc).__name__}: {exc} (case {case_dir})", str(case_dir),
                              None, type(exc).__name__) from exc


def _set_end_time(case_dir, end_time):
    """Continue a finished run to ``end_time`` from its latest written time."""
    from marsflap.cfd.dictionaries import _foamlib

    f = _foamlib()(Path(case_dir) / "system" / "controlDict")
    with f:
        f["startFrom"] = "latestTime"
        f["endTime"] = float(end_time)


def _write_decompose(case_dir, n_procs):
    from marsflap.cfd.dictionaries import _simple_split, write_dict
    meta = read_case_meta(case_dir)
    write_dict(Path(case_dir) / "system" / "decomposeParDict", "decomposeParDict", {
        "numberOfSubdomains": int(n_procs), "method": "simple",
        "simpleCoeffs": {"n": _simple_split(n_procs, meta["layout"]["background_cells"]),
                         "delta": 0.001}})

"""Run a written case: mesh tools, optional decomposition, pimpleFoam; detect failure; read back.

Every tool's output goes to ``log.<tool>[.<stage>]`` in the case directory.  The state of a case is
kept in ``marsflap_status.json`` (``meshing``/``solving``/``failed``/``interrupted``/``done``) and
the results in ``marsflap_results.json``, which is written (atomically, via a temporary file and
rename, strict JSON without NaN) only after the solver reached the end time and the force history
was read and checked.  The results file holds the sha256 of the force and moment files and of its
own content; every read re-checks them (:func:`check_results`), and a mismatch makes the case
stale.  Running a case whose verified results exist returns them without recomputing.

One process at a time writes or runs a case (``fcntl.flock`` on ``marsflap.lock``).  SIGTERM and
SIGINT are forwarded to the running tool's process group and mark the case ``interrupted``; a
``meshing``/``solving`` status with a dead PID (a runner killed by SIGKILL) is detected on the
next run, which stops the tool it orphaned.

The tools are run with ``subprocess`` rather than foamlib's ``FoamCase.run``: the runner needs
per-tool environments, ``--allow-run-as-root``, a log watcher that stops a diverging solver, a
wall-time limit over the whole chain and the kill of the tool's process group on exit; foamlib
is used for what it does well here, the dictionaries (``case.py``) and field files (``plots.py``).

Environment (``docs/openfoam.md``): Debian's OpenFOAM v1912 needs
``WM_PROJECT_DIR=/usr/share/openfoam`` and ``FOAM_CONFIG_ETC=/usr/share/openfoam/etc`` set for each
tool (its bashrc cannot be sourced); ``mpirun`` needs ``--allow-run-as-root`` when run as root.
Another installation: source its ``etc/bashrc`` before running marsflap (``WM_PROJECT_DIR`` is then
set and is kept), or set ``MARSFLAP_OPENFOAM_BIN`` to the directory holding its binaries.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from marsflap.cfd.case import (CASE_FILE, N_REFINE, CaseBusyError, case_lock, json_text,
                                  read_case_meta, read_json, write_json_atomic)
from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.processes import process_alive, process_start

STATUS_FILE = "marsflap_status.json"
RESULTS_FILE = "marsflap_results.json"

#: a Courant number above this (or above 10 x maxCo) stops the run as diverging
COURANT_RUNAWAY = 25.0

DEBIAN_PROJECT_DIR = "/usr/share/openfoam"

MESH_TOOLS = ("blockMesh", "topoSet", "refineMesh", "createBaffles", "checkMesh")


class OpenFOAMNotFoundError(RuntimeError):
    """No usable OpenFOAM installation."""


#: states of a run in progress; a status in one of them whose PID is dead is a stale run
ACTIVE_STATES = ("meshing", "solving")


class CaseFailedError(RuntimeError):
    """A case failed; the message names the cause, the case directory and the log."""

    def __init__(self, message, case_dir=None, log=None, cause="failed"):
        super().__init__(message)
        self.case_dir = case_dir
        self.log = log
        self.cause = cause


class CaseInterruptedError(KeyboardInterrupt):
    """A run was stopped by SIGTERM or SIGINT (Ctrl-C).  The tool it ran was stopped with it, and
    the case's status reads ``interrupted``.  A KeyboardInterrupt, so that ``except Exception``
    in a loop over cases does not carry on after the user asked to stop."""

    def __init__(self, message, case_dir=None, signum=None):
        super().__init__(message)
        self.case_dir = case_dir
        self.signum = signum

    def __str__(self):
        return self.args[0] if self.args else ""


class _Signalled(BaseException):
    """Raised in the main thread by the handler of :func:`signals_raise`."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


@contextlib.contextmanager
def signals_raise(on_signal=None):
    """Within the block, SIGTERM and SIGINT raise ``_Signalled(signum)`` after calling
    ``on_signal(signum)`` (which forwards the signal to a child); later signals during the
    cleanup are forwarded again but raise nothing.  Outside the main thread (where Python cannot
    install handlers) the block runs as is and relies on ``finally`` clean-up."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got = []

    def handler(signum, frame):
        if on_signal is not None:
            on_signal(signum)
        if not got:
            got.append(signum)
            raise _Signalled(signum)

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, h in previous.items():
            signal.signal(sig, h)


def process_group_members(pgid):
    """PIDs of the live (not zombie) processes in process group ``pgid`` (from /proc)."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] != "Z" and int(fields[2]) == int(pgid):
            out.append(int(d.name))
    return out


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


# ------------------------------------------------------------------------------------------
# environment
# ------------------------------------------------------------------------------------------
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


# ------------------------------------------------------------------------------------------
# status and results files
# ------------------------------------------------------------------------------------------
_write_json_atomic = write_json_atomic     # one strict (NaN-free) JSON writer: marsflap.cfd.case


def read_status(case_dir):
    """The case's status file as a dict, or None when there is none."""
    p = Path(case_dir) / STATUS_FILE
    return read_json(p) if p.exists() else None


def _set_status(case_dir, state, **extra):
    data = read_status(case_dir) or {}
    data.update(state=state, time=time.strftime("%Y-%m-%dT%H:%M:%S"), **extra)
    write_json_atomic(Path(case_dir) / STATUS_FILE, data)



# ------------------------------------------------------------------------------------------
# results integrity: hashes of the force history and of the results themselves
# ------------------------------------------------------------------------------------------
#: how a results file was checked on read (``results_check`` in what finished_results returns)
VERIFIED = "verified"                    #: the stored hashes match the files
VERIFIED_LEGACY = "verified-legacy"      #: no hashes (written before they existed); recomputed
                                         #: from the force history and equal to it
UNVERIFIED_LEGACY = "unverified-legacy"  #: no hashes and no force history to recompute from

#: results keys a legacy file is checked on (recomputed from the force history)
_LEGACY_KEYS = ("CL_mean", "L_mean", "CL_per_period", "CL_first_two_periods", "M_flap_mean",
                "M_pitch_mean", "P_aero_flap_mean", "P_aero_pitch_mean", "CP_aero_flap",
                "CP_aero_pitch", "CP_aero")


def _force_files(case_dir):
    """The force and moment files the reader reads, relative to ``case_dir``, sorted."""
    case_dir = Path(case_dir)
    root = case_dir / "postProcessing" / "forces"
    if not root.is_dir():
        return []
    return sorted(str(p.relative_to(case_dir)) for p in root.glob("*/*.dat")
                  if p.name in ("force.dat", "moment.dat"))


def _sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _results_digest(res):
    """sha256 of the results content (everything but the ``integrity`` block), canonical JSON."""
    body = {k: v for k, v in res.items() if k not in ("integrity", "results_check")}
    canon = json.dumps(json.loads(json_text(body)), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canon.encode()).hexdigest()


def _integrity(case_dir, res):
    files = _force_files(case_dir)
    return {"algorithm": "sha256",
            "force_files": {f: _sha256_file(Path(case_dir) / f) for f in files},
            "results": _results_digest(res)}


def write_results(case_dir, res):
    """Write the results file of ``case_dir`` (strict JSON, atomically) with its ``integrity``
    block: the sha256 of every force and moment file and of the results content, which
    :func:`check_results` re-checks on every read."""
    res["integrity"] = _integrity(case_dir, res)
    write_json_atomic(Path(case_dir) / RESULTS_FILE, res)
    return res


def _same(a, b, rel=1e-9):
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y, rel) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or abs(a - b) <= rel * max(abs(a), abs(b))
    return a == b


def check_results(case_dir):
    """How far the results of ``case_dir`` can be trusted: ``(state, results, message)``.

    ``state`` is ``none`` (no results file), ``stale`` (results is None; ``message`` says why:
    the force or moment file changed or is missing, the results file was edited, or it belongs
    to another case identity), or one of :data:`VERIFIED`, :data:`VERIFIED_LEGACY`,
    :data:`UNVERIFIED_LEGACY` with the results (which then carry ``results_check``).

    Results written before marsflap stored hashes are re-derived from the force history; they are
    trusted only when they match it (``verified-legacy``).  A legacy file whose force history is
    gone cannot be checked either way: it is read as ``unverified-legacy``, not as stale, so that
    finished NS runs of hours are not redone (their per-case records are committed), and its
    state says so.  A file written with hashes whose force history is gone is stale.
    """
    case_dir = Path(case_dir)
    rp = case_dir / RESULTS_FILE
    if not rp.exists() or not (case_dir / CASE_FILE).exists():
        return "none", None, f"{case_dir} holds no results file"
    try:
        res = read_json(rp)
    except ValueError as exc:
        return "stale", None, f"results of case {case_dir} are stale: {exc}"
    meta = read_case_meta(case_dir)
    if res.get("identity") != meta.get("identity"):
        return "stale", None, (f"results of case {case_dir} are stale: they belong to case "
                               f"identity {res.get('identity')}, not {meta.get('identity')}")
    integ = res.get("integrity")
    if integ is not None:
        stored = integ.get("force_files") or {}
        now = _force_files(case_dir)
        for f in sorted(set(stored) | set(now)):
            if f not in now:
                why = f"{f} is missing"
            elif f not in stored:
                why = f"{f} was added after the results were written"
            elif _sha256_file(case_dir / f) != stored[f]:
                why = f"{f} changed after the results were written (sha256 mismatch)"
            else:
                continue
            return "stale", None, f"results of case {case_dir} are stale: {why}"
        if not stored:
            return "stale", None, f"results of case {case_dir} are stale: no force files hashed"
        if _results_digest(res) != integ.get("results"):
            return "stale", None, (f"results of case {case_dir} are stale: {rp} was edited after "
                                   f"it was written (sha256 mismatch)")
        res["results_check"] = VERIFIED
        return VERIFIED, res, "results match the stored hashes"
    # legacy: written before the hashes existed
    if (read_status(case_dir) or {}).get("results_sha256"):
        return "stale", None, (f"results of case {case_dir} are stale: {rp} has no integrity "
                               f"block but its run stored hashed results")
    from marsflap.cfd.reader import ResultsError, summarise
    try:
        again = summarise(case_dir, meta, res.get("n_periods"))
    except ResultsError as exc:
        if _force_files(case_dir):
            return "stale", None, f"results of case {case_dir} are stale: {exc}"
        res["results_check"] = UNVERIFIED_LEGACY
        return UNVERIFIED_LEGACY, res, (f"results of case {case_dir} were written before marsflap "
                                        f"stored hashes and its force history is gone: not "
                                        f"verified")
    for k in _LEGACY_KEYS:
        if k in res and not _same(res[k], again[k]):
            return "stale", None, (f"results of case {case_dir} are stale: {k} = {res[k]!r} in "
                                   f"{rp} but {again[k]!r} from the force history")
    res["results_check"] = VERIFIED_LEGACY
    return VERIFIED_LEGACY, res, "legacy results (no hashes) match the force history"


def finished_results(case_dir):
    """The results of a finished case whose identity matches its metadata and whose force history
    and results file pass :func:`check_results`, else None (no results, or stale ones)."""
    state, res, _ = check_results(case_dir)
    return res if state in (VERIFIED, VERIFIED_LEGACY, UNVERIFIED_LEGACY) else None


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


# ------------------------------------------------------------------------------------------
# running tools
# ------------------------------------------------------------------------------------------
_COURANT = re.compile(r"^Courant Number mean:\s*(\S+)\s+max:\s*(\S+)", re.M)
_TIME = re.compile(r"^Time = (\S+)", re.M)


def _tail(path, n=15):
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    return "\n".join(lines[-n:])


def _run_tool(cmd, case_dir, log_name, env, deadline, watch=None, poll=0.5, progress=None):
    """Run ``cmd`` in ``case_dir`` with its output in ``log_name``; raise CaseFailedError on a
    non-zero exit, on the deadline, or when ``watch(log_text)`` returns a reason to stop.

    The tool runs in its own process group (so that a terminal's Ctrl-C does not hit it half-way
    through a write), recorded as ``tool_pid`` in the status file; a signal to the runner is
    forwarded to that group (:func:`run_case`), and the group is stopped whenever this returns
    or raises.  ``progress(new_log_text)`` is called as the log grows."""
    log = Path(case_dir) / log_name
    name = Path(cmd[0] if cmd[0] != "mpirun" else cmd[-2]).name    # mpirun ... pimpleFoam -parallel
    if progress is not None:
        progress.tool(name, log_name)
    with open(log, "w") as fh:
        proc = subprocess.Popen(cmd, cwd=case_dir, env=env, stdout=fh, stderr=subprocess.STDOUT,
                                start_new_session=True)
        _ACTIVE_TOOLS.append(proc)
        try:
            _set_status(case_dir, (read_status(case_dir) or {}).get("state", "running"),
                        tool=name, tool_pid=proc.pid,
                        tool_pid_start=process_start(proc.pid))
            rc = _supervise(proc, log, deadline, watch, poll, progress)
        finally:
            # never leave a solver running behind an interrupted or killed caller
            _ACTIVE_TOOLS.remove(proc)
            if proc.poll() is None:
                _kill(proc, _FORWARDED[-1] if _FORWARDED else signal.SIGTERM)
        if isinstance(rc, tuple):
            cause, text = rc
            name = cmd[0] if cmd[0] != "mpirun" else "mpirun " + Path(cmd[-2]).name
            raise CaseFailedError(f"{name} stopped: {text} (case {case_dir}, log {log})",
                                  str(case_dir), str(log), cause)
    if rc != 0:
        raise CaseFailedError(f"{' '.join(cmd)} exited with code {rc} (case {case_dir}, log {log}):\n"
                              f"{_tail(log)}", case_dir, str(log), "exit code")
    text = log.read_text(errors="replace")
    if "FOAM FATAL" in text:
        raise CaseFailedError(f"{cmd[0]} reported a FOAM FATAL error (case {case_dir}, log {log}):\n"
                              f"{_tail(log)}", case_dir, str(log), "fatal error")
    return log


#: tools running now (their process groups get a forwarded signal) and the signals forwarded
_ACTIVE_TOOLS = []
_FORWARDED = []


def _forward_to_tools(signum):
    """Send ``signum`` to the process group of every tool this process runs (signal handler)."""
    _FORWARDED.append(signum)
    for proc in list(_ACTIVE_TOOLS):
        try:
            os.killpg(proc.pid, signum)
        except (ProcessLookupError, PermissionError):
            pass


def _kill(proc, sig=signal.SIGTERM):
    """Stop ``proc``'s process group: ``sig``, then SIGKILL after 10 s."""
    try:
        os.killpg(proc.pid, sig)
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    except ProcessLookupError:
        pass
    _stop_group(proc.pid, grace=0.0)


def _stop_group(pgid, grace=10.0):
    """SIGTERM, then after ``grace`` s SIGKILL, whatever of process group ``pgid`` is left (an
    mpirun's ranks, a tool the runner's death orphaned)."""
    if not process_group_members(pgid):
        return
    try:
        os.killpg(pgid, signal.SIGTERM)
    except ProcessLookupError:
        return
    t_end = time.monotonic() + grace
    while process_group_members(pgid) and time.monotonic() < t_end:
        time.sleep(0.1)
    if process_group_members(pgid):
        try:
            os.killpg(pgid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        while process_group_members(pgid):
            time.sleep(0.05)


def _supervise(proc, log, deadline, watch, poll, progress=None):
    """Wait for ``proc``; return its exit code, or (cause, text) after stopping it."""
    pos, buf = 0, ""
    while True:
        try:
            rc = proc.wait(timeout=poll)
        except subprocess.TimeoutExpired:
            pass
        else:
            if progress is not None:        # what the tool wrote since the last poll
                with open(log, errors="replace") as rh:
                    rh.seek(pos)
                    progress.log_text(rh.read())
            return rc
        reason = None
        if time.monotonic() > deadline:
            reason = ("timeout", "wall-time limit reached")
        elif watch is not None or progress is not None:
            with open(log, errors="replace") as rh:
                rh.seek(pos)
                new = rh.read()
                pos = rh.tell()
            buf = (buf + new)[-20000:]
            if progress is not None:
                progress.log_text(new)
            reason = watch(buf) if watch is not None else None
        if reason:
            _kill(proc)
            return reason


def courant_watch(max_co):
    """A log watcher that stops the solver on NaN or a runaway Courant number."""
    limit = min(COURANT_RUNAWAY, 10.0 * max_co) if max_co else COURANT_RUNAWAY

    def watch(text):
        found = _COURANT.findall(text)
        if not found:
            return None
        mean, mx = found[-1]
        try:
            mx_v, mean_v = float(mx), float(mean)
        except ValueError:
            return ("nan", f"unreadable Courant number {mx!r}")
        if math.isnan(mx_v) or math.isnan(mean_v) or math.isinf(mx_v):
            return ("nan", "NaN in the solution (Courant number is nan)")
        if mx_v > limit:
            return ("courant", f"runaway Courant number {mx_v:g} > {limit:g}: the solution diverges")
        return None
    return watch


# ------------------------------------------------------------------------------------------
# the pipeline
# ------------------------------------------------------------------------------------------
def mesh_case(case_dir, env, deadline, progress=None):
    """blockMesh, N_REFINE x (topoSet + refineMesh), the wing faceZone, createBaffles, checkMesh."""
    case_dir = Path(case_dir)
    kw = {"progress": progress}
    meta = read_case_meta(case_dir)
    _run_tool(["blockMesh"], case_dir, "log.blockMesh", env, deadline, **kw)
    # the nested boxes, then the edge levels of a locally refined case (case.REFINEMENTS)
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


class Progress:
    """Progress of one run for people: the tool running and, while pimpleFoam runs, the periods
    simulated and the estimated time left.  On a terminal a tqdm bar (``stream.isatty()``);
    otherwise one plain line per tool and per simulated period, so that logs and pipes get it too.
    """

    def __init__(self, case_dir, period, n_periods, stream=None, bar=None):
        self.case = Path(case_dir).name
        self.period = float(period)
        self.n_periods = int(n_periods)
        self.stream = stream if stream is not None else sys.stderr
        self.use_bar = self.stream.isatty() if bar is None else bar
        self.t0 = time.monotonic()
        self.solve_t0 = None
        self.t_start = 0.0
        self.done_periods = 0
        self._bar = None
        self._solving = False

    def _line(self, text):
        print(f"[{self.case}] {text}", file=self.stream, flush=True)

    def tool(self, name, log_name):
        self._solving = name == "pimpleFoam"
        if self._solving:
            self.solve_t0 = time.monotonic()
            if self.use_bar and self._bar is None:
                from tqdm.auto import tqdm
                self._bar = tqdm(total=self.n_periods, desc=f"{self.case} pimpleFoam",
                                 unit="period", file=self.stream, smoothing=0.0,
                                 bar_format="{l_bar}{bar}| {n:.2f}/{total} periods "
                                            "[{elapsed}<{remaining}]")
                self._bar.update(self.done_periods)
            elif not self.use_bar:
                self._line(f"solving: pimpleFoam, periods {self.done_periods}/{self.n_periods} "
                           f"done ({log_name})")
        elif not self.use_bar or self._bar is None:
            self._line(f"{'meshing' if name in MESH_TOOLS else 'running'}: {name} ({log_name})")

    def extend(self, n_periods):
        """The run goes on to ``n_periods`` (an extended run)."""
        self.n_periods = int(n_periods)
        self.t_start = self.done_periods * self.period
        if self._bar is not None:
            self._bar.total = self.n_periods
            self._bar.refresh()

    def log_text(self, text):
        if not self._solving:
            return
        times = _TIME.findall(text)
        if not times:
            return
        try:
            t = float(times[-1])
        except ValueError:
            return
        periods = t / self.period
        if self._bar is not None:
            self._bar.update(max(0.0, min(periods, self.n_periods) - self._bar.n))
        full = min(int(periods + 1e-6), self.n_periods)
        while self.done_periods < full:
            self.done_periods += 1
            if self._bar is None:
                elapsed = time.monotonic() - self.solve_t0
                done = max(t - self.t_start, 1e-30)
                left = elapsed * max(self.n_periods * self.period - t, 0.0) / done
                self._line(f"solving: period {self.done_periods}/{self.n_periods} simulated "
                           f"(t = {t:.6g} s), {elapsed:.0f} s elapsed, ETA {left:.0f} s")

    def close(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None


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

    * One writer per case: the run holds the case lock (:func:`~marsflap.cfd.case.case_lock`);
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
    from marsflap.cfd.case import _foamlib

    f = _foamlib()(Path(case_dir) / "system" / "controlDict")
    with f:
        f["startFrom"] = "latestTime"
        f["endTime"] = float(end_time)


def _write_decompose(case_dir, n_procs):
    from marsflap.cfd.case import _simple_split, write_dict
    meta = read_case_meta(case_dir)
    write_dict(Path(case_dir) / "system" / "decomposeParDict", "decomposeParDict", {
        "numberOfSubdomains": int(n_procs), "method": "simple",
        "simpleCoeffs": {"n": _simple_split(n_procs, meta["layout"]["background_cells"]),
                         "delta": 0.001}})

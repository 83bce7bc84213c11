"""Run one OpenFOAM tool of a case under supervision: its output in a log, its own process group
(recorded in the case's status), a watcher of the log that stops a diverging solver, a deadline,
the forwarding of SIGTERM/SIGINT to it, and its stop whenever the run returns or raises.

The tools are run with ``subprocess`` rather than foamlib's ``FoamCase.run``: the runner needs
per-tool environments, ``--allow-run-as-root``, a log watcher that stops a diverging solver, a
wall-time limit over the whole chain and the kill of the tool's process group on exit.
"""

import math
import os
import re
import signal
import subprocess
import time
from pathlib import Path

from marsflap.cfd.processes import _stop_group, process_start
from marsflap.cfd.status import CaseFailedError, _set_status, read_status

#: a Courant number above this (or above 10 x maxCo) stops the run as diverging
COURANT_RUNAWAY = 25.0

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
    forwarded to that group (:func:`marsflap.cfd.runner.run_case`), and the group is stopped
    whenever this returns or raises.  ``progress(new_log_text)`` is called as the log grows."""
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

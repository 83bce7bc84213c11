"""Is a process alive, and is it still the same process?  For the case lock (``case.py``: the
holder a refused run names) and the runner's status machine (``runner.py``: a dead runner or solver
left behind); and the stop of a process group (a tool's, ``tool_runs.py``, or one a dead runner
orphaned).  On Linux the start time in ``/proc/<pid>/stat`` tells a reused PID from the original
and a zombie from a live process; elsewhere ``os.kill(pid, 0)``."""

import os
import signal
import time
from pathlib import Path


def process_start(pid):
    """Start time of process ``pid`` (clock ticks since boot), None if unknown or gone."""
    try:
        stat = Path(f"/proc/{int(pid)}/stat").read_text()
    except (OSError, ValueError, TypeError):
        return None
    fields = stat[stat.rindex(")") + 2:].split()
    return None if fields[0] == "Z" else int(fields[19])


def process_alive(pid, start=None):
    """True when process ``pid`` runs (and, when ``start`` was recorded, is the same process)."""
    if not isinstance(pid, int) or pid <= 0:
        return False
    now = process_start(pid)
    if now is None:
        if Path("/proc/self").exists():
            return False
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True
    return start is None or now == start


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

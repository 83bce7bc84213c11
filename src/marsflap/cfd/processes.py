"""Is a process alive, and is it still the same process?  For the case lock (``case.py``: the
holder a refused run names) and the runner's status machine (``runner.py``: a dead runner or solver
left behind).  On Linux the start time in ``/proc/<pid>/stat`` tells a reused PID from the original
and a zombie from a live process; elsewhere ``os.kill(pid, 0)``."""

import os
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

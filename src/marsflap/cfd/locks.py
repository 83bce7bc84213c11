"""The lock of a case directory: one process at a time writes or runs a case (``fcntl.flock`` on
``marsflap.lock``, which holds the holder's PID); another is refused with :class:`CaseBusyError`
naming the holder."""

import contextlib
import errno
import fcntl
import os
import time
from pathlib import Path

from marsflap.cfd.processes import process_alive

#: lock file of a case directory: held (``fcntl.flock``) by the one process that writes or runs the
#: case, and holding that process's PID.  marsflap creates it first, before any other file, so it
#: also marks a directory whose writing was interrupted (no CASE_FILE yet) as marsflap's own.
LOCK_FILE = "marsflap.lock"


class CaseBusyError(RuntimeError):
    """Another process holds the case directory's lock (it is writing or running that case)."""

    def __init__(self, message, case_dir=None, pid=None):
        super().__init__(message)
        self.case_dir = case_dir
        self.pid = pid


def _pid_in(lock_path):
    try:
        text = Path(lock_path).read_text().strip()
        return int(text.split()[0]) if text else None
    except (OSError, ValueError, IndexError):
        return None


#: how long (s) a refused process waits for the lock's holder to have written its PID.  The holder
#: writes it microseconds after taking the lock; the bound only covers a holder descheduled in that
#: gap on a loaded machine, and is kept well under a second so a refusal stays prompt.
HOLDER_PID_WAIT = 0.5


def _try_lock(fh, path, case_dir):
    """Take the lock on ``fh`` without blocking, or raise CaseBusyError naming the holder's PID.

    The holder writes its PID only after ``flock`` succeeds, and empties the file just before it
    unlocks; a process killed while holding leaves its (dead) PID behind for the next holder to
    overwrite.  So a refused process can see an empty file or a dead PID for a moment: it waits,
    at most HOLDER_PID_WAIT, for a live PID, re-trying the lock on every look, so that a holder
    that has just let go is not reported at all."""
    deadline = time.monotonic() + HOLDER_PID_WAIT
    while True:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise
        pid = _pid_in(path)
        if pid is not None and not process_alive(pid):
            pid = None          # a dead holder's PID, left for the next holder to overwrite
        if pid is not None or time.monotonic() >= deadline:
            raise CaseBusyError(f"case {case_dir} is in use by another marsflap process "
                                f"(PID {pid if pid is not None else 'unknown'}, lock {path}): "
                                f"wait for it to finish or stop that process", str(case_dir), pid)
        time.sleep(0.005)


@contextlib.contextmanager
def case_lock(case_dir):
    """Hold the exclusive lock of ``case_dir`` (``fcntl.flock`` on its LOCK_FILE, which then holds
    this process's PID) for the duration of the block; CaseBusyError naming the directory and the
    holder's PID when another process holds it (:func:`_try_lock` waits briefly for a holder that
    has taken the lock but not yet written its PID).  The lock is released when the block ends or
    the process dies (also by SIGKILL), so a dead holder never blocks the next run.  Tools a run
    starts do not inherit the lock (``subprocess`` closes file descriptors)."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    path = case_dir / LOCK_FILE
    fh = open(path, "a+")
    try:
        _try_lock(fh, path, case_dir)
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        try:
            yield path
        finally:
            fh.seek(0)
            fh.truncate()
            fh.flush()
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
    finally:
        fh.close()

"""The state of a case's run, kept in ``marsflap_status.json``: ``meshing``/``solving`` (with the
runner's and the running tool's PID), ``failed``, ``interrupted`` or ``done``; and the errors a run
raises when it fails or is interrupted."""

import time
from pathlib import Path

from marsflap.cfd.json_files import read_json, write_json_atomic

STATUS_FILE = "marsflap_status.json"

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


def read_status(case_dir):
    """The case's status file as a dict, or None when there is none."""
    p = Path(case_dir) / STATUS_FILE
    return read_json(p) if p.exists() else None


def _set_status(case_dir, state, **extra):
    data = read_status(case_dir) or {}
    data.update(state=state, time=time.strftime("%Y-%m-%dT%H:%M:%S"), **extra)
    write_json_atomic(Path(case_dir) / STATUS_FILE, data)

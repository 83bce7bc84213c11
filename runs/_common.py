"""The run scripts' git tooling (``runs/`` and, through the link ``bench/_common.py``, ``bench/``):
the per-case commits of the long, resumable NS batches and the commit a benchmark ran at.

Everything else the scripts share is library code (``marsflap.campaign.run_outputs``,
``marsflap.campaign.designs.sized_design``, ``marsflap.campaign.batch.parse_stop_at``); this file
exists because the installed library never runs git (``tests/test_architecture.py``).  A script
imports it as ``from _common import ...``: Python puts the script's own folder first on the path.
"""

import subprocess
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def head_commit(cwd=HERE):
    """The short commit of the checkout holding these scripts, or None outside a git checkout."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=cwd)
    except OSError:
        return None
    return head.stdout.strip() if head.returncode == 0 else None


def run_context(surrogate="default"):
    """:func:`marsflap.campaign.run_outputs.run_context` at this checkout's commit."""
    from marsflap.campaign.run_outputs import run_context as context
    return context(surrogate, head_commit())


def git_commit(paths, message, cwd=None, attempts=20):
    """``git add`` and commit only ``paths`` (retrying while another commit holds index.lock).
    Returns True when a commit was made, False when there was nothing to commit.  Used by the
    long NS batches, which commit each case as it lands so a stopped session loses nothing."""
    paths = [str(p) for p in paths]
    for i in range(attempts):
        add = subprocess.run(["git", "add", "--", *paths], cwd=cwd, capture_output=True, text=True)
        if add.returncode == 0:
            diff = subprocess.run(["git", "diff", "--cached", "--quiet", "--", *paths], cwd=cwd)
            if diff.returncode == 0:
                return False
            com = subprocess.run(["git", "commit", "-q", "-m", message, "--", *paths], cwd=cwd,
                                 capture_output=True, text=True)
            if com.returncode == 0:
                return True
            err = com.stderr
        else:
            err = add.stderr
        if "index.lock" not in err:
            raise RuntimeError(f"git commit of {paths} failed: {err.strip()}")
        time.sleep(1.0 + 0.5 * i)
    raise RuntimeError(f"git commit of {paths}: index.lock still held after {attempts} attempts")


def commit_or_warn(paths, message, cwd):
    """:func:`git_commit`, printing a warning instead of raising (the record stays on disk)."""
    try:
        return git_commit(paths, message, cwd=cwd)
    except (RuntimeError, OSError) as exc:
        print(f"WARNING: {exc}; the records stay in {', '.join(str(p) for p in paths)}", flush=True)
        return False

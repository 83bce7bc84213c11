"""The run scripts' git tooling (``runs/`` and, through the link ``bench/_common.py``, ``bench/``):
the per-case commits of the long, resumable NS batches and the commit a benchmark ran at; and the
arguments the NS validation scripts share (:func:`add_ns_study_arguments`, :func:`parse_ns_study_args`).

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


def chosen_level():
    """The mesh level the resolution study chose (runs/results/resolution_study/summary.json; the
    default level where it has not chosen)."""
    from marsflap.cfd.settings import recorded_level
    return recorded_level(HERE / "results" / "resolution_study" / "summary.json")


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


def add_ns_study_arguments(ap, out, results, n_periods, n_periods_help):
    """The arguments of an NS validation script: --out (cases), --levels, --n-procs, --n-periods,
    --wall-time-limit, --results (the recorded comparison), --commit and --estimate-only."""
    ap.add_argument("--out", default=out)
    ap.add_argument("--levels", default="medium,baseline,fine")
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--n-periods", type=int, default=n_periods, help=n_periods_help)
    ap.add_argument("--wall-time-limit", type=float, default=6 * 3600.0, help="seconds per case")
    ap.add_argument("--results", default=str(results), help="folder of the recorded comparison")
    ap.add_argument("--commit", action="store_true", help="git-commit the results after each case")
    ap.add_argument("--estimate-only", action="store_true", help="print the cost estimate and stop")


def parse_ns_study_args(ap, argv, periods_note):
    """``ap.parse_args(argv)`` of :func:`add_ns_study_arguments`' arguments, checked: the mesh levels
    (:func:`mesh_levels`), 2 <= n_periods <= 50 (``periods_note`` says why) and n_procs >= 1.
    Returns (args, levels)."""
    args = ap.parse_args(argv)
    levels = mesh_levels(ap, args.levels)
    if not 2 <= args.n_periods <= 50:
        ap.error(f"--n-periods = {args.n_periods} must be in [2, 50] ({periods_note})")
    if args.n_procs < 1:
        ap.error(f"--n-procs = {args.n_procs} must be at least 1")
    return args, levels


def mesh_levels(ap, text, allowed=None):
    """The comma-separated mesh levels of ``text``, or ``ap.error`` naming the first that is not one
    of ``allowed`` (default: every level of marsflap.cfd.settings.LEVELS)."""
    if allowed is None:
        from marsflap.cfd.settings import LEVELS as allowed
    levels = text.split(",")
    for lv in levels:
        if lv not in allowed:
            ap.error(f"--levels: {lv!r} is not a mesh level; allowed: {', '.join(allowed)}")
    return levels

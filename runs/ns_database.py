"""Run (or resume) the Navier-Stokes training set: the 125 grid cases of Pohly et al. (2021),
section 2.4.1, through the one NS batch runner (``marsflap.campaign.database.run_ns_database`` on
``marsflap.campaign.batch.run_batch``).  The v2 database (issue 13) is this script with
``--results runs/results/ns_database_v2``, run by ``runs/ns_v2_campaign.py``.

Finished cases are read back from their case directories, not rerun; failed ones are recorded and
the batch goes on (``--retry-failed`` tries them again).  After every case the per-case JSON and the
data set (``navier_stokes.csv/.json``) in the results directory are rewritten and, with
``--commit``, that directory alone is committed to git.

The level defaults to the one the resolution study chose (runs/results/resolution_study/).
"""

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from _common import chosen_level, commit_or_warn, git_commit  # noqa: E402,F401 (git_commit: tests)
from marsflap.campaign.batch import parse_stop_at  # noqa: E402
from marsflap.cfd.settings import LEVELS  # noqa: E402
from marsflap.campaign.database import run_ns_database  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "ns_database"
CASES = ROOT / "out" / "ns_database" / "cases"


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--level", choices=list(LEVELS), default=None,
                   help="mesh level (default: the resolution study's choice)")
    p.add_argument("--n-periods", type=int, default=4, help="flapping periods per case (>= 2)")
    p.add_argument("--n-procs", type=int, default=2, help="MPI ranks per case")
    p.add_argument("--limit", type=int, default=None, help="run at most N new cases")
    p.add_argument("--order", choices=("interleaved", "grid"), default="interleaved",
                   help="interleaved: every prefix of the batch spans the domain")
    p.add_argument("--commit", action="store_true", help="git-commit the results dir after each case")
    p.add_argument("--stop-at", default=None, help="HH:MM UTC after which no new case starts")
    p.add_argument("--retry-failed", action="store_true")
    p.add_argument("--wall-time-limit", type=float, default=3600.0, help="seconds per case")
    p.add_argument("--results", default=str(RESULTS))
    p.add_argument("--cases", default=str(CASES))
    p.add_argument("--case-ids", nargs="*", default=None, help="only these grid case ids")
    p.add_argument("--executor", choices=("serial", "mpi", "dask"), default="serial",
                   help="how cases run: one after the other, on MPI ranks (mpi4py.futures, run under "
                        "mpiexec -n N python -m mpi4py.futures), or on a Dask LocalCluster of 2 workers")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    if a.n_periods < 2:
        p.error(f"--n-periods = {a.n_periods} must be at least 2 (means are over periods 2..n)")
    if a.n_procs < 1:
        p.error("--n-procs must be at least 1")
    return a


def main(argv=None):
    a = parse_args(argv)
    level = a.level or chosen_level()
    results = Path(a.results).resolve()
    print(f"NS database: level {level}, {a.n_periods} periods, {a.n_procs} rank(s); results in "
          f"{results}, cases in {Path(a.cases).resolve()}", flush=True)

    def on_case(rec):
        msg = (f"NS database: case {rec['case_id']} ({rec['status']}"
               + (f", CL {rec['means']['periods-2-n']['CL']:.4f}, {rec['cost']['wall_s']:.0f} s"
                  if rec["status"] == "done" else "") + ")")
        print(msg, flush=True)
        if a.commit:                 # a failed commit must not stop the batch: a warning
            commit_or_warn([results], msg, ROOT)

    summary = run_ns_database(results, a.cases, level=level, n_periods=a.n_periods,
                              n_procs=a.n_procs, limit=a.limit, order=a.order,
                              retry_failed=a.retry_failed, wall_time_limit=a.wall_time_limit,
                              stop_at=parse_stop_at(a.stop_at), on_case=on_case,
                              progress=not a.no_progress, case_ids=a.case_ids, executor=a.executor)
    print(json.dumps(summary, indent=1))
    return 0 if summary["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

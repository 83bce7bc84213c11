"""The whole resolution study over the training box (issue 13, item 1), as one resumable batch.

Runs ``runs/resolution_study.py`` for the 8 corners and the centre of the (AR, k, Re) training box
(AR 2/6 x k 0.2/0.6 x Re 100/15 000, centre AR 4 / k 0.4 / Re 1 225), in passes from cheap to
expensive, every case committed as it finishes (``--commit``) and read back from its record when it
is already done, so a new session simply runs this again:

1. ``mesh``: coarse, medium, baseline, fine (6/8/10/13 cells per chord) at every point;
2. ``edges``: the edge-refined coarse..baseline at the centre and at AR 2 / k 0.6 / Re 100;
3. ``extra``: the extra-fine level (17 cells per chord) at every point;
4. ``time``: maxCo 2 / 0.5 / 0.25 and a 5-period run at the centre on the baseline level;
5. ``solver``: at the centre on the medium level (the v2 database's), the default solver settings
   rerun beside a looser pressure tolerance, one PISO corrector fewer and scotch decomposition
   (``marsflap.campaign.resolution_study.SOLVER_VARIANTS``); the plan is
   ``marsflap.campaign.resolution_study.box_plan``: throughput against what each costs in <CL>.

One NS job at a time (the studies run one after the other, each on ``--n-procs`` ranks).
``--stop-at HH:MM`` (UTC) starts no new study after that time; ``--dry-run`` prints the plan.

Then: python runs/box_convergence.py (the GCI table and figure).
"""

import argparse
import subprocess
import sys
import time
from pathlib import Path

from marsflap.campaign.batch import parse_stop_at
from marsflap.campaign.resolution_study import BOX_PASSES as PASSES
from marsflap.campaign.resolution_study import box_plan as plan

STUDY = Path(__file__).resolve().parent / "resolution_study.py"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--passes", default=",".join(PASSES))
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--out", default="out/box_study")
    ap.add_argument("--stop-at", default=None, help="HH:MM (UTC): start no new study after it")
    ap.add_argument("--dry-run", action="store_true")
    args = ap.parse_args(argv)
    try:
        steps = plan(args.passes.split(","))
    except ValueError as exc:
        ap.error(f"--passes: {exc}")
    stop = parse_stop_at(args.stop_at) if args.stop_at else None
    if args.dry_run:
        for name, study_argv in steps:
            print(f"{name:6s} python runs/resolution_study.py {' '.join(study_argv)}")
        return 0
    for name, study_argv in steps:
        if stop is not None and time.time() > stop:
            print(f"stop time {args.stop_at} reached: the remaining studies resume on the next run")
            return 0
        print(f"=== {time.strftime('%H:%M:%S')} {name}: {' '.join(study_argv)}", flush=True)
        subprocess.run([sys.executable, str(STUDY), *study_argv, "--out", args.out, "--n-procs",
                        str(args.n_procs), "--commit"])
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The NS database v2 campaign (issue 13) as ONE resumable batch, with its progress in numbers.

Stages, one NS job at a time, each resumable from its committed per-case records (``--commit``):

1. ``tuning``: the solver-settings variants at the box centre on the medium level, each beside the
   defaults rerun in the same conditions (``runs/box_study.py --passes solver``: throughput and what
   each costs in <CL>; the grid keeps the default settings, those the correction was learned at);
2. ``grid``: the 125 grid cases at the v2 settings -- medium mesh, 4 periods, maxCo 1, now with the
   phase-binned histories and both windows of every output (``runs/ns_database.py --results
   runs/results/ns_database_v2``).  The medium level is corrected by the mesh correction learned
   from the box study (``marsflap.campaign.mesh_correction``; the multi-fidelity route of issue 13,
   item 2: a uniform level meeting GCI 2 % is out of reach on this machine, docs/ns_database.md);
3. ``box``: the rest of the resolution study over the training box (``runs/box_study.py --passes
   extra,time``: extra-fine at the 9 box points, then maxCo 2 / 0.5 / 0.25 and 5 periods at the centre);
4. ``table3``: the 36 designs of Table 3 sized with the v2 model ('navier-stokes-v2', installed by
   ``runs/train_ns_surrogate.py --mesh-correction ... --phase --install`` once the grid is complete) at
   the same settings, their NS <CL> corrected like the data (``runs/fig6_ns_verification.py --surrogate
   navier-stokes-v2 --mesh-correction ... --record runs/results/fig6_ns_v2``): Fig. 6 at the v2
   settings and the NS histories of Fig. 7a.  Skipped, saying why, while the v2 model is not installed.

``runs/results/ns_v2_progress.{md,json}`` is rewritten (and committed) at every stage boundary and at
the end: cases done / planned per stage, machine hours spent, median case wall time, hours left.
"""

import argparse
import json
import sys
import time
import subprocess
from pathlib import Path

from _common import commit_or_warn
from marsflap.campaign import campaign_progress as cp
from marsflap.campaign.batch import parse_stop_at
from marsflap.surrogate import registry

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
STAGES = ("tuning", "grid", "box", "table3")
PROGRESS = RESULTS / "ns_v2_progress"
#: records of each stage and how many cases it plans
GRID_DIR = RESULTS / "ns_database_v2"
TABLE3_DIR = RESULTS / "fig6_ns_v2"
N_GRID, N_TABLE3 = 125, 36
CORRECTION = RESULTS / "mesh_correction" / "correction.json"


def progress():
    """{stage: {done, failed, planned, hours, median_case_s, hours_left}} from the committed records."""
    studies = RESULTS / "resolution_study"
    stages = {"tuning": lambda: cp.tuning_records(studies), "box": lambda: cp.box_records(studies),
              "grid": lambda: (cp.stage_records(GRID_DIR / "cases"), N_GRID),
              "table3": lambda: (cp.stage_records(TABLE3_DIR / "cases"), N_TABLE3)}
    return {stage: cp.stage_progress(*stages[stage]()) for stage in STAGES}


def write_progress(rows, commit=False):
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    PROGRESS.with_suffix(".md").write_text(cp.progress_markdown(rows, stamp, "runs/ns_v2_campaign.py"))
    PROGRESS.with_suffix(".json").write_text(json.dumps({"updated": stamp, "stages": rows}, indent=1) + "\n")
    if commit:
        commit_or_warn([PROGRESS.with_suffix(".md"), PROGRESS.with_suffix(".json")], "NS v2 campaign progress: "
                       + ", ".join(f"{s} {r['done']}/{r['planned']}" for s, r in rows.items()), ROOT)


def stage_argv(stage, args):
    """(script module, argv) of a stage."""
    common = ["--n-procs", str(args.n_procs)] + (["--stop-at", args.stop_at] if args.stop_at else [])
    if stage == "tuning":
        return "box_study", ["--passes", "solver", *common]
    if stage == "box":
        return "box_study", ["--passes", "extra,time", *common]
    if stage == "grid":
        return "ns_database", ["--level", "medium", "--n-periods", "4", "--results", str(GRID_DIR),
                               "--cases", str(ROOT / "out" / "ns_database_v2" / "cases"), "--commit",
                               "--no-progress", *common]
    return "fig6_ns_verification", ["--surrogate", "navier-stokes-v2", "--mesh-correction", str(CORRECTION),
                                    "--level", "medium", "--n-periods", "4", "--record", str(TABLE3_DIR),
                                    "--out", str(ROOT / "out" / "fig6_ns_v2"), "--commit", "--no-progress",
                                    "--run-first", "4,0.2", *common]      # Fig. 7a's four designs first


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stages", default=",".join(STAGES))
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--stop-at", default=None, help="HH:MM (UTC): start no new case after it")
    ap.add_argument("--progress-only", action="store_true", help="only rewrite the progress table")
    ap.add_argument("--no-commit", action="store_true", help="do not commit the progress table")
    args = ap.parse_args(argv)
    stages = args.stages.split(",")
    bad = [s for s in stages if s not in STAGES]
    if bad:
        ap.error(f"--stages: {bad[0]!r} is unknown; allowed: {', '.join(STAGES)}")
    stop = parse_stop_at(args.stop_at) if args.stop_at else None
    write_progress(progress(), commit=not args.no_commit and not args.progress_only)
    if args.progress_only:
        print(PROGRESS.with_suffix(".md").read_text())
        return 0
    for stage in stages:
        if stop is not None and time.time() > stop:
            print(f"stop time {args.stop_at} reached before stage {stage}", flush=True)
            break
        if stage == "table3" and "navier-stokes-v2" not in registry.MODELS:
            print("stage table3 skipped: the v2 model is not installed yet (train it from the complete grid: "
                  "runs/train_ns_surrogate.py --mesh-correction ... --phase --install)", flush=True)
            continue
        module, stage_args = stage_argv(stage, args)
        print(f"=== {time.strftime('%H:%M:%S')} stage {stage}: python runs/{module}.py {' '.join(stage_args)}",
              flush=True)
        rc = subprocess.run([sys.executable, str(HERE / f"{module}.py"), *stage_args]).returncode
        write_progress(progress(), commit=not args.no_commit)
        if rc not in (0, None):
            print(f"stage {stage} returned {rc} (failed cases are recorded); going on", flush=True)
    print(PROGRESS.with_suffix(".md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Validation of the OpenFOAM set-up against Li & Nabawy (2022): a hovering beta-planform wing.

Their publication, case files and data, and why their experimental anchor is not used: the docstring of
:mod:`marsflap.campaign.validation_li_nabawy`, which holds their reference numbers.

Cases go to OUT/cases; every finished case is recorded in
runs/results/validation/cases/li_nabawy_<point>_<level>_Co1_P5.json (a new clone resumes from the
records), the comparison in runs/results/validation/li_nabawy.{json,md,png}.
"""

import argparse
import json
import sys
from pathlib import Path

from _common import add_ns_study_arguments, parse_ns_study_args
from marsflap.campaign import records
from marsflap.campaign import validation_li_nabawy as _lib
from marsflap.campaign.batch import run_batch
from marsflap.campaign.case_cost import cost_estimate, estimated_cells
from marsflap.campaign.resolution_study import study_cases
from marsflap.campaign.validation_li_nabawy import (MAIN_POINT, REFERENCE, VARIANTS, base_point, design,
                                                  period_extras, row_of, write_outputs)
from marsflap.cfd.settings import RunSettings

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "validation"
REFERENCE_HISTORIES = RESULTS / "li_nabawy_reference.json"
#: the recorded resolution-study cases the cost model scales from (maxCo 1, 2 ranks)
STUDY_RESULTS = HERE / "results" / "resolution_study" / "results.csv"


def reference_histories(path=REFERENCE_HISTORIES):
    """The stored read-back of their plotted 5th-cycle C_L(t), C_D(t), or None."""
    return _lib.reference_histories(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_ns_study_arguments(ap, "out/validate_li_nabawy", RESULTS, 5, "periods per case (their mean: the 5th)")
    ap.add_argument("--point", action="append", default=[],
                    help=f"a further point of their sweep (repeatable); one of {', '.join(REFERENCE['points'])}")
    ap.add_argument("--variant", action="append", default=[],
                    help=f"also run a sensitivity variant of the set-up (repeatable); one of {', '.join(VARIANTS)}")
    ap.add_argument("--no-main-point", action="store_true",
                    help=f"run only the --point points, not {MAIN_POINT} (its records stay in the summary)")
    args, levels = parse_ns_study_args(ap, argv, "the mean is over the last period")
    points = ([] if args.no_main_point else [MAIN_POINT]) + [p for p in args.point if p != MAIN_POINT]
    if not points:
        ap.error("--no-main-point needs at least one --point")
    for p in points:
        if p not in REFERENCE["points"]:
            ap.error(f"--point: {p!r} is not a point of their sweep with a value in their files; allowed: "
                     f"{', '.join(REFERENCE['points'])}")
    for v in args.variant:
        if v not in VARIANTS:
            ap.error(f"--variant: {v!r} is unknown; allowed: {', '.join(VARIANTS)}")
    results, out = Path(args.results).resolve(), Path(args.out).resolve()
    if args.estimate_only:
        total = 0.0
        for p in points:
            d = design(p)
            est = cost_estimate(d, [lv for lv in levels if lv != "tiny"], args.n_periods, STUDY_RESULTS,
                                args.n_procs)
            for e in est:
                print(f"{p:11s} {e['level']:9s} {e['cells']:8d} cells, ~{e['steps_per_period']} steps/period, "
                      f"{e['n_periods']} periods: ~{e['seconds'] / 60:.0f} min on {args.n_procs} rank(s) "
                      f"(scaled from {e['scaled_from']})")
                total += e["seconds"]
            if "tiny" in levels:
                print(f"{p:11s} tiny      {estimated_cells(d, 'tiny'):8d} cells (test level, no cost model)")
            ref = REFERENCE["points"][p]
            print(f"{p:11s} theirs: <CL> {ref['CL_mean']:.4f}, <CD> {ref['CD_mean']:.4f} ({ref['where']})")
        print(f"total ~{total / 3600:.1f} h")
        return 0
    print(f"cases in {out / 'cases'}; records and comparison in {results}", flush=True)
    hist = reference_histories()
    old = results / "li_nabawy.json"
    rows_by_point = {}
    if old.exists():      # points recorded by earlier calls stay in the summary
        rows_by_point = {p: s["rows"] for p, s in json.loads(old.read_text())["points"].items()
                         if base_point(p) in REFERENCE["points"]}
    done = 0
    runs = [(p, v) for p in points for v in [None, *args.variant]]
    for p, variant in runs:
        d = design(p)
        key = p if variant is None else f"{p}+{variant}"
        study = f"li_nabawy_{p}" + ("" if variant is None else f"_{variant}")
        # levels not run in this call keep their recorded rows
        kept = [r for r in rows_by_point.get(key, []) if r["level"] not in levels]
        plan = [(study, RunSettings(level=lv, n_periods=args.n_periods, max_courant=1.0, write_fields=False,
                                    **({} if variant is None else VARIANTS[variant][0]))) for lv in levels]
        cases = study_cases(d, plan)

        def update(recs, key=key, kept=kept, cases=cases, p=p):
            rows = [row_of(key, c.settings.level, records.flat_results(recs[c.case_id]), REFERENCE["points"][p])
                    for c in cases if c.case_id in recs and recs[c.case_id]["status"] == "done"]
            rows_by_point[key] = sorted(kept + rows, key=lambda r: r["cells_per_chord"])
            write_outputs(rows_by_point, results, REFERENCE, hist)
            return len(rows)

        def after(case_id, rec, key=key):
            res = records.flat_results(rec)
            print(f"{case_id}: " + (f"cells {res['cells']}, <CL> period {args.n_periods} "
                                    f"{res['CL_per_period'][-1]:.4f}, <CD> {res['CD_per_period'][-1]:.4f}, "
                                    f"wall {res['wall_s']:.0f} s" if rec["status"] == "done"
                                    else f"FAILED: {rec['error']}"), flush=True)
            if args.commit and rec["status"] == "done":     # a read-back changes no record: nothing to commit
                from _common import commit_or_warn
                commit_or_warn([results], f"Li & Nabawy 2022 validation {key}: {case_id} done, <CL> period "
                               f"{args.n_periods} {res['CL_per_period'][-1]:.4f}", cwd=ROOT)

        recs, summary = run_batch(cases, None, out / "cases", results / "cases", n_procs=args.n_procs,
                                  wall_time_limit=args.wall_time_limit, retry_failed=True, match="case_dir",
                                  extras=period_extras, on_record=after, on_update=update, progress=False)
        for case_id in recs:
            if case_id not in summary["ran_ids"] and recs[case_id]["status"] == "done":
                print(f"{case_id}: read back from its record, <CL> period {args.n_periods} "
                      f"{recs[case_id]['per_period']['CL'][-1]:.4f}", flush=True)
        done += update(recs)
    if not done:
        print("no case finished: nothing recorded")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

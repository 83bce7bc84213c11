"""Validation of the OpenFOAM set-up on a hovering flapping wing: the model fruit-fly wing of
Wu & Sun (2004), J. Exp. Biol. 207:1137-1150 (typical case: SHF stroke of 150 deg, mid-stroke angle of
attack 40 deg, symmetrical flips over 20 % of the period, Re 200).

The reference, the set-up, what differs from the publication (its <C_L> is NOT yet entered: not
readable in the stored sources, see ``REFERENCE``) and the comparison are
``marsflap.campaign.validation_wu_sun``; the cases run through the one NS batch runner.  Until a
published value is entered (``REFERENCE`` or ``--reference-cl X --reference-where 'Fig. N'``) the
script records our <C_L> and the translational quasi-steady estimate and says that the 10 % target
is not yet judged.

Cases go to OUT/cases; every finished case is recorded in
runs/results/validation/cases/flapping_<level>_Co.._P...json (so a new clone resumes from the
records), the comparison in runs/results/validation/flapping_wing.{json,md,png}.
"""

import argparse
import json
import math
import sys
from pathlib import Path

from _common import add_ns_study_arguments, parse_ns_study_args
from marsflap.campaign import records
from marsflap.campaign import validation_wu_sun as ws
from marsflap.campaign.batch import run_batch
from marsflap.campaign.case_cost import cost_estimate, estimate_lines
from marsflap.cfd.integrity import finished_results
from marsflap.campaign.study_plots import plot_flapping_validation

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "validation"
#: the recorded resolution-study cases the cost model scales from (maxCo 1, 2 ranks)
STUDY_RESULTS = HERE / "results" / "resolution_study" / "results.csv"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_ns_study_arguments(ap, "out/validate_flapping_wing", RESULTS, 4, "periods per case (means over 2..n)")
    ap.add_argument("--reference-cl", type=float, default=None,
                    help="the publication's cycle-mean C_L of the case (overrides REFERENCE; needs "
                         "--reference-where)")
    ap.add_argument("--reference-where", default=None,
                    help="where in Wu & Sun (2004) the value stands, e.g. 'Table 2, Re = 200'")
    args, levels = parse_ns_study_args(ap, argv, "means are over periods 2..n")
    reference = dict(ws.REFERENCE)
    if (args.reference_cl is None) != (args.reference_where is None):
        ap.error("--reference-cl and --reference-where go together: a published value is recorded with "
                 "the figure or table it was read from")
    if args.reference_cl is not None:
        if not (math.isfinite(args.reference_cl) and args.reference_cl > 0):
            ap.error(f"--reference-cl = {args.reference_cl!r} must be a positive finite lift coefficient")
        reference.update(CL_mean=args.reference_cl, CL_mean_where=args.reference_where)
    d = ws.design(reference)
    results = Path(args.results).resolve()
    out = Path(args.out).resolve()
    if args.estimate_only:
        est = cost_estimate(d, [lv for lv in levels if lv != "tiny"], args.n_periods, STUDY_RESULTS, args.n_procs)
        print("\n".join(estimate_lines("", est, args.n_procs)))
        print(f"total ~{sum(e['seconds'] for e in est) / 3600:.1f} h")
        print(ws.estimate_comparison(d, reference))
        return 0
    print(f"cases in {out / 'cases'}; records and comparison in {results}", flush=True)
    cl_qs = ws.quasi_steady_cl(d)
    cases = ws.cases(levels, args.n_periods, reference)
    summary = {}

    def outputs(recs):
        rows, curves = [], {}
        for lv, c in zip(levels, cases):
            rec = recs.get(c.case_id)
            if rec is None or rec["status"] != "done":
                continue
            rows.append(ws.row_of(lv, records.flat_results(rec), cl_qs, reference))
            case = c.case_dir(out / "cases")
            if case.exists() and finished_results(case):
                from marsflap.cfd.reader import load_histories
                h = load_histories(case)
                curves[lv] = (h["t_over_T"], h["CL"])
        if rows:
            summary.update(ws.write_outputs(rows, d, cl_qs, results, reference))
            plot_flapping_validation(curves, cl_qs, reference["CL_mean"], results)
        return rows

    def after(case_id, rec):
        cl = rec["means"]["periods-2-n"].get("CL")
        print(f"{case_id}: " + (f"<CL> {cl:.4f}" if rec["status"] == "done" else f"FAILED: {rec['error']}"),
              flush=True)
        if args.commit and rec["status"] == "done":
            from _common import commit_or_warn
            commit_or_warn([results], f"Flapping-wing validation (Wu & Sun 2004): {case_id} done, "
                           f"<CL> {cl:.4f}", cwd=ROOT)

    recs, s = run_batch(cases, None, out / "cases", results / "cases", n_procs=args.n_procs,
                        wall_time_limit=args.wall_time_limit, retry_failed=True, match="case_dir",
                        on_record=after, on_update=outputs, progress=False)
    for case_id in recs:
        if case_id not in s["ran_ids"]:
            print(f"{case_id}: read back from its record", flush=True)
    rows = outputs(recs)
    if not rows:
        print("no case finished: nothing recorded")
        return 1
    print(json.dumps({"quasi_steady_CL": cl_qs, "verdict": summary["verdict"],
                      "rows": [{k: r[k] for k in ("level", "cells", "CL", "CL_diff_pct")} for r in rows]},
                     indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())

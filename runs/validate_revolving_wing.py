"""Validation of the OpenFOAM set-up against a published measurement: a wing revolving at 45 deg
(Dickinson, Lehmann & Sane 1999, Science 284:1954-1960: the fits to the measured translational
coefficients of a revolving robotic Drosophila wing, Re ~ 136).

The set-up, what it reproduces and what not, and the comparison are
``marsflap.campaign.validation_revolving``; the cases run through the one NS batch runner and are
recorded in runs/results/validation/cases/revolving_<level>_Co1_P1.json (a new clone resumes from them).

Cases go to OUT/cases, the recorded comparison to runs/results/validation/.
"""

import argparse
import sys
from pathlib import Path

from marsflap.campaign import records
from marsflap.campaign import validation_revolving as vr
from marsflap.campaign.batch import run_batch
from marsflap.campaign.study_plots import plot_revolving_validation
from marsflap.cfd.integrity import finished_results

RESULTS = Path(__file__).resolve().parent / "results" / "validation"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/validate_revolving_wing")
    ap.add_argument("--levels", default="medium,baseline,fine")
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--results", default=str(RESULTS), help="folder of the recorded comparison")
    args = ap.parse_args(argv)
    out, results = Path(args.out).resolve(), Path(args.results).resolve()
    print(f"cases in {out / 'cases'}; recorded comparison in {results}", flush=True)
    levels = args.levels.split(",")
    cases = vr.cases(levels)
    recs, _ = run_batch(cases, None, out / "cases", results / "cases", n_procs=args.n_procs,
                        wall_time_limit=3000, retry_failed=True, match="case_dir",
                        extras=vr.window_coefficients, progress=False)
    rows, curves = [], {}
    for lv, c in zip(levels, cases):
        rec = recs.get(c.case_id)
        if rec is None or rec["status"] != "done":
            print(f"{lv}: FAILED: {(rec or {}).get('error', 'not run')}", flush=True)
            continue
        r = vr.row_of(lv, records.flat_results(rec))
        rows.append(r)
        print(f"{lv:9s} cells {r['cells']:7d}: <CL> {r['CL']:.3f} (Dickinson 1999 {r['CL_ref']:.3f}, "
              f"{r['CL_diff_pct']:+.1f} %), <CD> {r['CD']:.3f} ({r['CD_ref']:.3f}, "
              f"{r['CD_diff_pct']:+.1f} %), wall {r['wall_s']:.0f} s", flush=True)
        case = c.case_dir(out / "cases")
        if case.exists() and finished_results(case):
            _, _, travel, CL, CD = vr.coefficients(case, vr.design())
            curves[lv] = (travel, CL, CD)
    if not rows:
        print("no case finished: nothing recorded")
        return 1
    vr.write_outputs(rows, results)
    plot_revolving_validation(curves, results)
    print(f"wrote {results / 'revolving_wing.json'} and {results / 'revolving_wing.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

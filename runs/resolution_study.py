"""Resolution study of the OpenFOAM verification (the analogue of Pohly et al. 2021, Appendix A,
Table A1 and Fig. A2) on the paper's 10 g / AR 4 / k 0.2 design, or another one.

The plan (parts mesh, time, periods, solver, extra), the records, the read-back and the summary are
``marsflap.campaign.resolution_study`` and ``resolution_report``; this script picks the design
(``--mass/--aspect-ratio/--k``, or ``--Re`` instead of the mass), the parts and levels, draws the
figure and commits (``--commit``, after every case).  Results go to runs/results/resolution_study/
(the Appendix A design), ``<m..g_AR.._k..>/`` or ``AR.._k.._Re../`` (``_edges`` appended with
``--refinement edges``) unless ``--results`` says otherwise; every case is recorded in
``RESULTS/cases/<study>_<level>_Co.._P...json`` and read back from there (a new clone resumes).
"""

import argparse
import json
import sys
from pathlib import Path

from _common import mesh_levels
from marsflap.campaign import records
from marsflap.campaign import resolution_report as report
from marsflap.campaign import resolution_study as rs
from marsflap.campaign.designs import mass_for_reynolds, sized_design
from marsflap.campaign.study_plots import plot_resolution_study
from marsflap.cfd.settings import LEVELS, REFINEMENTS

RESULTS = Path(__file__).resolve().parent / "results" / "resolution_study"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/resolution_study")
    ap.add_argument("--parts", default="mesh,time,periods")
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--time-level", default="medium", choices=list(LEVELS))
    ap.add_argument("--solver-level", default="medium", choices=list(LEVELS),
                    help="mesh level of part 'solver' (the solver-settings variants)")
    ap.add_argument("--wall-time-limit", type=float, default=3000.0)
    ap.add_argument("--summarise-only", action="store_true",
                    help="only read back the recorded cases and rewrite the summary")
    ap.add_argument("--mass", type=float, default=rs.DEFAULT_DESIGN[0], help="kg")
    ap.add_argument("--aspect-ratio", type=float, default=rs.DEFAULT_DESIGN[1])
    ap.add_argument("--k", type=float, default=rs.DEFAULT_DESIGN[2], help="reduced frequency (eq. 13)")
    ap.add_argument("--levels", default=None, help="comma-separated mesh levels (default: all)")
    ap.add_argument("--results", default=None, help="folder of the recorded results")
    ap.add_argument("--Re", type=float, default=None,
                    help="pick the design by Reynolds number (eq. 10, on U_ref) instead of --mass")
    ap.add_argument("--commit", action="store_true", help="git-commit the results folder after each case")
    ap.add_argument("--refinement", default="uniform", choices=list(REFINEMENTS),
                    help="local refinement at the wing's edges on top of each level (default uniform)")
    args = ap.parse_args(argv)
    if args.Re is not None:
        try:
            args.mass = mass_for_reynolds(args.Re, args.aspect_ratio, args.k, rs.STUDY_CL)
        except ValueError as exc:
            ap.error(f"--Re: {exc}")
    levels = None if args.levels is None else mesh_levels(ap, args.levels, rs.MESH_LEVELS)
    results = (Path(args.results).resolve() if args.results is not None else
               rs.results_folder(RESULTS, args.mass, args.aspect_ratio, args.k, args.Re, args.refinement))
    out = Path(args.out).resolve()
    print(f"cases in {out / 'cases'}; recorded results in {results}")
    design, info = sized_design(args.mass, args.aspect_ratio, args.k, fixed_cl=rs.STUDY_CL)
    if args.refinement != "uniform":     # uniform studies' summaries stay as they were
        info["refinement"] = args.refinement
    planned = rs.plan(args.parts.split(","), args.time_level, levels, args.refinement, args.solver_level)
    other = rs.recorded_rows_of_other_parts(results, design, planned, args.time_level, args.refinement,
                                            args.solver_level)

    def summarise(rows):
        return report.summarise(other + rows, info, args.time_level, results, plot=plot_resolution_study)

    def after(case_id, rec):
        res = records.flat_results(rec)
        print(f"{case_id}: " + (f"cells {res['cells']}, steps/period {res['steps_per_period']:.0f}, "
                                f"<CL> {res['CL_mean']:.4f}, per period "
                                f"{[round(x, 4) for x in res['CL_per_period']]}, wall {res['wall_s']:.0f} s"
                                if rec["status"] == "done" else f"FAILED: {rec['error']}"), flush=True)
        if args.commit:
            from _common import git_commit
            git_commit([results], f"Resolution study {results.name}: {case_id} ({rec['status']})",
                       cwd=Path(__file__).resolve().parents[1])

    rows, read_back, ran = rs.run_study(design, planned, results, out / "cases", args.n_procs,
                                        args.wall_time_limit, args.summarise_only,
                                        on_rows=summarise, on_record=after)
    for case_id in read_back:
        print(f"{case_id}: read back from its record", flush=True)
    if not rows:
        print("no case finished: nothing recorded")
        return 1
    if args.summarise_only and len(rows) + len(other) < report.recorded_rows(results):
        print(f"only {len(rows) + len(other)} of the {report.recorded_rows(results)} recorded cases have "
              f"a record under {results / 'cases'}: the recorded results in {results} are kept as they are")
        return 1
    summary = summarise(rows)
    print(json.dumps({k: summary[k] for k in ("mesh", "chosen_level", "time_step")}, indent=1,
                     default=float))
    if results.parent == RESULTS or results == RESULTS:
        print(f"index of the mesh checks: {report.write_checks_index(RESULTS)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Validation of the OpenFOAM set-up against Li & Nabawy (2022): a hovering beta-planform wing.

Publication (not produced here): G. Li and M. R. A. Nabawy (2022), "Wing planform effect on the
aerodynamics of insect wings", Insects 13(5):459.  OpenFOAM-7 pimpleFoam, laminar, one wing, no
body; their case files, kinematics generator and results are public (issue 19):

* lhooz/threeD_insectWings: ``templates/case_template`` (overset-free AMI sphere: ``blockMeshDict``
  scale 2.2, outer radius 2.42 m, snappyHexMesh wing region), ``controlDict`` (deltaT 1e-3 s,
  fixed; endTime 5.0 s: 5 cycles at f = 1 Hz), ``FOforceCoefficients`` (liftDir (1 0 0), Aref, magUInf
  from the kinematics generator), ``wing_geometry/ar3.0_ofs0.0_r1h0.5.STL`` (R = 180 mm, mean chord
  60 mm, 3 mm = 5 % thick, leading edge 0.25 c(r) ahead of the pitch axis);
* lhooz/flapping_wing_motion_scripts: ``kinematic_functions.py`` and
  ``flapping_benchmark_3d_wing_motions.py`` (the stroke and pitch functions, see
  ``marsflap.cfd.wing_kinematics.LiNabawyKinematics``), ``wplanform_data_re100.csv`` (R, f = 1 Hz,
  nu, S,
  U = 2 Phi f r2 R, r1_hat, r2_hat per AR), ``3dbm_kinematic_cases_re100/*.dat`` (the motion tables,
  which ``LiNabawyKinematics`` reproduces to 0.004 deg in stroke and 2e-7 deg in pitch);
* lhooz/0_plotting_scripts, ``geometry_effect_fw_figures/``: their cycle means (mean over
  t in [4, 5] s, the 5th cycle, of a spline of the history), ``figure_convergence/
  meancf_convergence.dat`` (3 and 6 million cells, dt 1e-3 and 5e-4), ``figure_transient_AR/
  meancf_transient_AR.dat`` (AR 1.5-7.5 at Re 100), ``figure_transient_Re/meancf_RE.dat`` (Re 100,
  1000, 8000 at AR 3), and the plotted C_L(t), C_D(t) of the 5th cycle as vector paths in
  ``figure_transient_AR/transient_AR.svg`` (their raw histories, geometry_effect_fw_data/, are not
  in the repository): :func:`svg_histories` reads them back (the cycle means of the read-back
  curves are within 0.2 % of their .dat values), stored in ``li_nabawy_reference.json``.

Experimental anchor: their Robofly comparison (``figure_validations/mcf_*.dat``, cases
``FF_validation_cases/`` after Dickinson et al. 1999) is NOT usable: the experimental series are not
in the repositories (``3_validation_data`` is not stored), the plotting script rescales them by an
unexplained factor (``vplotting_functions.py``: experiment / 1.1, Sun & Tang / 3.1), and the "mcf"
means carry no stated normalisation (their CFD: magUInf 16.09, Aref 1.5578, not tied to the
experiment's); their own CFD differs from the rescaled experiment by 18-28 %.

Usage:
  python runs/validate_li_nabawy.py [--levels medium,baseline,fine] [--n-procs 2] [--n-periods 5]
      [--point AR6_Re100 ...] [--out out/validate_li_nabawy] [--commit] [--estimate-only]
Cases go to OUT/cases; every finished case is recorded in
runs/results/validation/cases/li_nabawy_<point>_<level>_Co1_P5.json (a new clone resumes from the
records), the comparison in runs/results/validation/li_nabawy.{json,md,png}.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

from marsflap.campaign import records  # noqa: E402
from marsflap.campaign.batch import run_batch  # noqa: E402
from marsflap.campaign.case_cost import cost_estimate, estimated_cells  # noqa: E402
from marsflap.campaign.resolution_study import study_cases  # noqa: E402
from marsflap.cfd.settings import LEVELS, RunSettings  # noqa: E402

ROOT = HERE.parent
RESULTS = HERE / "results" / "validation"
REFERENCE_HISTORIES = RESULTS / "li_nabawy_reference.json"
#: the recorded resolution-study cases the cost model scales from (maxCo 1, 2 ranks)
STUDY_RESULTS = HERE / "results" / "resolution_study" / "results.csv"

from marsflap.campaign.validation_li_nabawy import (DIFFERENCES, MAIN_POINT, REFERENCE, TARGET_PCT,  # noqa: E402
                                                  VARIANTS, base_point, design, gci, period_extras, row_of)
from marsflap.campaign import validation_li_nabawy as _lib  # noqa: E402


def reference_histories(path=REFERENCE_HISTORIES):
    """The stored read-back of their plotted 5th-cycle C_L(t), C_D(t), or None."""
    return _lib.reference_histories(path)


def write_outputs(rows_by_point, results, reference=REFERENCE, hist=None):
    results = Path(results)
    results.mkdir(parents=True, exist_ok=True)
    points = {}
    for point, rows in rows_by_point.items():
        ref = reference["points"][base_point(point)]
        g = gci(rows)
        finest = max(rows, key=lambda r: r["cells_per_chord"]) if rows else None
        points[point] = {
            "reference": ref, "rows": rows, "grid_convergence": g,
            "verdict": None if finest is None else {
                "level": finest["level"], "CL_diff_pct": finest["CL_diff_pct"],
                "within_target": abs(finest["CL_diff_pct"]) <= TARGET_PCT}}
    summary = {"reference": {k: v for k, v in reference.items() if k != "points"},
               "target": f"last-period <CL> within {TARGET_PCT:g} % of theirs (issue 19)",
               "differences": DIFFERENCES, "points": points}
    (results / "li_nabawy.json").write_text(json.dumps(summary, indent=1, default=float))
    md = ["# Validation: beta-planform flapping wing against Li & Nabawy (2022)", "",
          reference["source"] + f", {reference['kind']}. Written by `runs/validate_li_nabawy.py`.", "",
          f"Kinematics from their generator: {reference['stroke_amplitude_deg']:g} deg stroke, trapezoidal speed "
          f"with sine ramps over {100 * reference['stroke_ramp_fraction']:g} % of the cycle, pitch +-45 deg with "
          f"raised-cosine flips over {100 * reference['rotation_fraction']:g} % of the cycle centred on reversal; "
          f"{reference['normalisation']}; {reference['averaging']}.", ""]
    for point, s in points.items():
        ref = s["reference"]
        variant = point.partition("+")[2]
        md += [f"## {point}: AR {ref['aspect_ratio']:g}, Re {ref['Re']:g}"
               + (f", sensitivity: {VARIANTS[variant][1]}" if variant else ""), "",
               f"Theirs: <CL> {ref['CL_mean']:.4f}" + (f" (3 M cells), {ref['CL_mean_fine']:.4f} (6 M)"
                                                       if "CL_mean_fine" in ref else "")
               + f", <CD> {ref['CD_mean']:.4f}; from {ref['where']}.", "",
               "| level | cells | steps/period | <CL> period 5 | vs theirs | vs 6 M | <CD> period 5 | vs theirs "
               "| <CL> per period | wall s |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in s["rows"]:
            f = (lambda v: "–" if v is None else f"{v:+.1f} %")
            cd = "–" if r["CD_last_period"] is None else f"{r['CD_last_period']:.3f}"
            md.append(f"| {r['level']} | {r['cells']} | {r['steps_per_period']:.0f} | {r['CL_last_period']:.3f} | "
                      f"{f(r['CL_diff_pct'])} | {f(r['CL_diff_pct_to_fine'])} | {cd} | {f(r['CD_diff_pct'])} | "
                      f"{', '.join(f'{x:.3f}' for x in r['CL_per_period'])} | {r['wall_s']:.0f} |")
        g = s["grid_convergence"]
        if g and "CL_last_period" in g:
            c = g["CL_last_period"]
            md += ["", f"GCI of <CL> ({', '.join(g['levels'])}): {100 * c['GCI_fine']:.1f} %, observed order "
                       f"{c['p_observed'] or 0:.2f} ({c['converges']}), extrapolated {c['phi_ext']:.3f}."]
        md.append("")
    md += ["How the set-ups differ:", ""] + [f"* {x}" for x in DIFFERENCES] + [
        "", f"Experimental anchor: {reference['experimental_anchor_status']}.", ""]
    (results / "li_nabawy.md").write_text("\n".join(md))
    _plot(points, hist, results)
    return summary


def _plot(points, hist, results):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for point, s in points.items():
        for r in s["rows"]:
            lh = r.get("last_period_histories")
            if lh:
                ax[0].plot(lh["phase"], lh["CL"], lw=1, label=f"ours {point} {r['level']}")
                ax[1].plot(lh["phase"], lh["CD"], lw=1, label=f"ours {point} {r['level']}")
        ref = (hist or {}).get("curves", {}).get(point)     # variants: their curve is drawn once
        if ref:
            for a, q in zip(ax, ("CL", "CD")):
                a.plot(np.array(ref["t"][q]) - 4.0, ref[q], "k--", lw=1.2, label=f"Li & Nabawy {point}")
    for a, q in zip(ax, ("$C_L$", "$C_D$")):
        a.set_xlabel("t/T in the 5th cycle")
        a.set_ylabel(q + " (0.5 rho U² S)")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=6)
    fig.suptitle("Li & Nabawy (2022) beta-planform wing: ours (OpenFOAM v1912) against theirs", fontsize=9)
    fig.tight_layout()
    fig.savefig(results / "li_nabawy.png", dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/validate_li_nabawy")
    ap.add_argument("--levels", default="medium,baseline,fine")
    ap.add_argument("--point", action="append", default=[],
                    help=f"a further point of their sweep (repeatable); one of {', '.join(REFERENCE['points'])}")
    ap.add_argument("--variant", action="append", default=[],
                    help=f"also run a sensitivity variant of the set-up (repeatable); one of {', '.join(VARIANTS)}")
    ap.add_argument("--no-main-point", action="store_true",
                    help=f"run only the --point points, not {MAIN_POINT} (its records stay in the summary)")
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--n-periods", type=int, default=5, help="periods per case (their mean: the 5th)")
    ap.add_argument("--wall-time-limit", type=float, default=6 * 3600.0, help="seconds per case")
    ap.add_argument("--results", default=str(RESULTS), help="folder of the recorded comparison")
    ap.add_argument("--commit", action="store_true", help="git-commit the results after each case")
    ap.add_argument("--estimate-only", action="store_true", help="print the cost estimate and stop")
    args = ap.parse_args(argv)
    levels = args.levels.split(",")
    for lv in levels:
        if lv not in LEVELS:
            ap.error(f"--levels: {lv!r} is not a mesh level; allowed: {', '.join(LEVELS)}")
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
    if not 2 <= args.n_periods <= 50:
        ap.error(f"--n-periods = {args.n_periods} must be in [2, 50] (the mean is over the last period)")
    if args.n_procs < 1:
        ap.error(f"--n-procs = {args.n_procs} must be at least 1")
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

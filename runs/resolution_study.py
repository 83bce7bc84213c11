"""Resolution study of the OpenFOAM verification (the analogue of Pohly et al. 2021, Appendix A,
Table A1 and Fig. A2) on the paper's 10 g / AR 4 / k 0.2 design.

* mesh: levels tiny/coarse/medium/baseline/fine (cells per mean chord 4/6/8/10/13) at maxCo 1,
  and extra-fine (17) with ``--parts ...,extra``;
* time step: maxCo 2, 1, 0.5, 0.25 on the medium mesh;
* periods: the medium case run for 5 periods, <CL> of every period;
* solver (``--parts solver``, level ``--solver-level``): the defaults rerun beside a looser pressure
  tolerance, one PISO corrector fewer and scotch decomposition (:data:`SOLVER_VARIANTS`), for the
  throughput (cell-steps per second) and what each costs in <CL>.

<CL> is the mean over the second period (2 periods per case, the first carries the impulsive
start); the periods run shows how much later periods change it.  A level "meets 2 %" when
its <CL> differs by less than 2 % from the next finer level's.  Every case is resumable: a finished
case directory is read back, not rerun; the summary is rewritten after every case, so a study cut
short still records what finished.

``--mass/--aspect-ratio/--k`` pick another design (e.g. 1 kg / AR 2 / k 0.2, Re about 14 000, to check
the chosen level near the top of the training grid); its results go to
runs/results/resolution_study/<m..g_AR.._k..>/ unless ``--results`` says otherwise.
``--levels`` restricts the mesh part to some levels.  ``--Re`` picks the design by its Reynolds number
instead of its mass (the mass that gives that Re at the fixed study <CL>; Re grows as the square root of
the mass), so the corners of the training box (Re 100 and 15 000) can be studied; its results go to
runs/results/resolution_study/AR.._k.._Re../.

Every finished case is also recorded as ``RESULTS/cases/<study>_<level>_Co.._P...json`` (the solver's
results without the log, in the one NS case-record schema, ``marsflap.campaign.records``), so a study resumes from its records in a new clone where the case
directories are gone; ``--commit`` commits the results folder after every case.  The summary reports
the observed order and the grid convergence index (Celik et al. 2008) of <CL>, C_P,flap and C_P,pitch
for every three consecutive mesh levels (``marsflap.campaign.grid_convergence``).

``--refinement edges`` (or ``edges2``) runs every case with one (two) further refinement levels in
thin regions around the leading edge, trailing edge and tip (``marsflap.cfd.settings.REFINEMENTS``) on
the same background levels; its results go to the design's folder name with ``_edges`` (``_edges2``)
appended, so they sit beside the uniform study of the same design.

Usage: python runs/resolution_study.py [--out out/resolution_study] [--parts mesh,time,periods,extra]
          [--mass 0.01 --aspect-ratio 4 --k 0.2] [--levels coarse,medium,baseline] [--results DIR]
          [--refinement uniform|edges|edges2]
(part 'extra' adds the extra-fine level, 17 cells per chord).
Cases go to OUT/cases/, the recorded results to runs/results/resolution_study/.
"""

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import git_commit, sized_design  # noqa: E402

from marsflap.campaign import records  # noqa: E402
from marsflap.campaign.grid_convergence import level_triples, observed_order  # noqa: E402
from marsflap.cfd.case import read_case_meta, write_case  # noqa: E402
from marsflap.cfd.settings import LEVELS, REFINEMENTS, RunSettings  # noqa: E402
from marsflap.cfd.integrity import finished_results  # noqa: E402
from marsflap.cfd.runner import run_case  # noqa: E402
from marsflap.cfd.status import CaseFailedError  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "resolution_study"
#: the paper's Appendix A design (10 g, AR 4, k 0.2): its results sit directly in RESULTS
DEFAULT_DESIGN = (0.01, 4.0, 0.2)
MESH_LEVELS = ["tiny", "coarse", "medium", "baseline", "fine", "extra-fine"]
COURANT = [2.0, 1.0, 0.5, 0.25]
N_PERIODS = 2
PERIODS_RUN = 5
#: the study pins its design with a fixed <CL> so that it does not move with the surrogate
STUDY_CL = 1.0
#: the quantities whose grid convergence index the summary reports (results keys)
GCI_QUANTITIES = ("CL_mean", "CP_aero_flap", "CP_aero_pitch")
#: results of a case kept in its per-case record (everything the solver returns except its log)
RECORD_DROP = ("log",)


def record_name(study, st):
    return f"{study}_{st.level}_Co{st.max_courant:g}_P{st.n_periods}{st.solver_suffix()}.json"


def write_record(results, study, st, case, res):
    """Keep a finished case's results in ``results/cases/`` as a schema-2 NS case record
    (``marsflap.campaign.records``: design from the case directory, or from the record it replaces
    when the case directory is gone; NaN-free JSON)."""
    path = Path(results) / "cases" / record_name(study, st)
    old = records.read_record(path) if path.exists() else None
    try:
        design = read_case_meta(case)["design"]
    except (OSError, ValueError, KeyError):
        design = old["design"] if old is not None else None
    rec = records.make_record(path.stem, design, st, case,
                              {k: v for k, v in res.items() if k not in RECORD_DROP},
                              solver_ver=records.solver_version(case) if Path(case).is_dir()
                              else ((old or {}).get("solver") or {}).get("version", ""))
    if design is None:
        rec["migrated_from"] = (old or {}).get("migrated_from", "resolution_study-v0")
    return records.write_record(path, rec)


def read_record(results, study, st, case):
    """The recorded results (the solver's flat results dict) of this case (same case name, i.e.
    same design and settings), else None.  Reads schema-2 and the earlier flat records."""
    path = Path(results) / "cases" / record_name(study, st)
    if not path.exists():
        return None
    rec = records.read_record(path)
    return records.flat_results(rec) if rec["case_dir"] == Path(case).name else None


def mass_for_reynolds(reynolds, aspect_ratio, k):
    """The mass whose fixed-<CL> design has Reynolds number ``reynolds`` (eq. 10-12: L = W gives
    Re proportional to sqrt(m) at fixed <CL>, density, viscosity and U_ref)."""
    _, ref = sized_design(0.01, aspect_ratio, k, fixed_cl=STUDY_CL)
    return 0.01 * (reynolds / ref["Re"]) ** 2


def grid_convergence(mesh):
    """GCI of each quantity for every three consecutive finished mesh levels (coarse to fine rows)."""
    out = []
    for fine, med, coarse in level_triples(mesh):
        h = [1.0 / r["cells_per_chord"] for r in (fine, med, coarse)]   # near-wing cell size / chord
        entry = {"levels": [fine["level"], med["level"], coarse["level"]]}
        for q in GCI_QUANTITIES:
            vals = [r.get(q) for r in (fine, med, coarse)]
            if any(v in (None, "") for v in vals):
                continue
            entry[q] = observed_order(h, [float(v) for v in vals])
        out.append(entry)
    return out


#: the solver-settings variants of part 'solver' (issue 13 item 2, throughput), each against the
#: defaults rerun beside it in the same conditions: a looser pressure tolerance, one PISO corrector
#: fewer, graph (scotch) instead of box (simple) decomposition
SOLVER_VARIANTS = ({}, {"p_tolerance": 1e-5}, {"n_correctors": 1}, {"decomposition": "scotch"})


def plan(parts, time_level, levels=None, refinement="uniform", solver_level="medium"):
    """(study, settings) of every case, cheapest first; ``levels`` restricts the mesh part;
    ``refinement`` (REFINEMENTS) is the local refinement of every case."""
    def mesh_level(lv):
        return "mesh" in parts and (levels is None or lv in levels)

    def settings(level, n_periods=N_PERIODS, max_courant=1.0, **solver):
        return RunSettings(level=level, n_periods=n_periods, max_courant=max_courant,
                           refinement=refinement, **solver)

    cases = [("mesh", settings(lv))
             for lv in MESH_LEVELS if lv not in ("fine", "extra-fine") and mesh_level(lv)]
    if "time" in parts:
        cases += [("time", settings(time_level, max_courant=co))
                  for co in (2.0, 0.5)]
    if "solver" in parts:
        cases += [("solver", settings(solver_level, **variant)) for variant in SOLVER_VARIANTS]
    if "periods" in parts:
        cases.append(("periods", settings(time_level, PERIODS_RUN)))
    if mesh_level("fine"):
        cases.append(("mesh", settings("fine")))
    if "time" in parts:
        cases.append(("time", settings(time_level, max_courant=0.25)))
    if "extra" in parts and (levels is None or "extra-fine" in levels):   # the most expensive last
        cases.append(("mesh", settings("extra-fine")))
    return cases


#: every part of a study (what :func:`recorded_rows_of_other_parts` looks for)
ALL_PARTS = ("mesh", "time", "solver", "periods", "extra")


def case_row(study, st, res=None):
    """The results.csv row of a case (``res``: the solver's flat results, None for a failed case)."""
    row = {"study": study + st.solver_suffix(), "level": st.level, "cells_per_chord": LEVELS[st.level].cells_per_chord,
           "max_courant": st.max_courant, "n_periods": st.n_periods}
    if res is not None:
        row.update({k: res[k] for k in ("cells", "steps_per_period", "CL_mean", "CL_per_period",
                                        "cycle_change_CL", "lift_to_weight", "CP_aero",
                                        "wall_s", "n_procs")}, status="done")
        row.update({k: res.get(k) for k in ("CL_first_two_periods", "CP_aero_flap", "CP_aero_pitch")})
    return row


def recorded_rows_of_other_parts(results, design, planned, time_level, refinement="uniform", solver_level="medium"):
    """Rows of the cases of this design recorded under ``results``/cases that ``planned`` ((study,
    settings) of this run) does not hold, so that a run of some parts (e.g. the solver pass alone)
    summarises the whole study instead of overwriting the other parts' results."""
    names = {record_name(study, st) for study, st in planned}
    rows = []
    for study, st in plan(ALL_PARTS, time_level, None, refinement, solver_level):
        if record_name(study, st) in names:
            continue
        res = read_record(results, study, st, design.case_name(st.identity()))
        if res is not None:
            rows.append({**case_row(study, st, res), "case": "(record)"})
    return rows


def summarise(rows, design_info, time_level, results=RESULTS):
    results.mkdir(parents=True, exist_ok=True)
    fields = ["study", "level", "cells_per_chord", "max_courant", "n_periods", "cells",
              "steps_per_period", "CL_mean", "CL_per_period", "cycle_change_CL", "lift_to_weight",
              "CP_aero", "CL_first_two_periods", "CP_aero_flap", "CP_aero_pitch", "wall_s", "n_procs",
              "status"]
    with open(results / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in fields})

    mesh = []
    for lv in MESH_LEVELS:
        m = [r for r in rows if r["study"] == "mesh" and r["level"] == lv and r["max_courant"] == 1.0
             and r["n_periods"] == N_PERIODS and r["status"] == "done"]
        if m:
            mesh.append(m[0])
    verdicts = []
    chosen = None
    for a, b in zip(mesh[:-1], mesh[1:]):
        diff = abs(a["CL_mean"] - b["CL_mean"]) / abs(b["CL_mean"])
        verdicts.append({"level": a["level"], "next_finer": b["level"], "rel_change": diff,
                         "meets_2pct": diff < 0.02})
    # the coarsest level that meets 2 % and whose finer levels all meet it too
    for i, v in enumerate(verdicts):
        if all(x["meets_2pct"] for x in verdicts[i:]):
            chosen = v["level"]
            break
    # the time-step ladder: the time part and the mesh part's case at the same level (maxCo 1); the
    # solver-settings variants, also at maxCo 1, are not time steps
    tsteps = sorted([r for r in rows if r["study"] in ("mesh", "time") and r["level"] == time_level
                     and r["n_periods"] == N_PERIODS and r["status"] == "done"], key=lambda r: -r["max_courant"])
    tverdicts = []
    for a, b in zip(tsteps[:-1], tsteps[1:]):
        diff = abs(a["CL_mean"] - b["CL_mean"]) / abs(b["CL_mean"])
        tverdicts.append({"max_courant": a["max_courant"], "next_smaller": b["max_courant"],
                          "rel_change": diff, "meets_2pct": diff < 0.02})
    per = [r for r in rows if r["study"] == "periods" and r["status"] == "done"]
    summary = {"design": design_info, "mesh": verdicts, "chosen_level": chosen,
               "grid_convergence": grid_convergence(mesh),
               "time_step": tverdicts, "time_step_level": time_level,
               "periods": per[0]["CL_per_period"] if per else None,
               "note": ("Levels scaled to this 2-core machine: the finest level run is "
                        + (f"'{mesh[-1]['level']}' ({mesh[-1]['cells_per_chord']:g} cells per mean "
                           f"chord, {mesh[-1]['cells'] / 1e3:.0f} k cells)" if mesh else "none")
                        + ", not the paper's 34 cells per chord (2.1 M cells). "
                        "Agreement between levels of one Cartesian layout (same boxes, planform "
                        "staircase) is mesh convergence, not accuracy.")}
    (results / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    _plot(rows, mesh, tsteps, per, results)
    _markdown(rows, summary, results)
    return summary


def _markdown(rows, summary, results):
    d = summary["design"]
    lines = ["# Resolution study (Table A1 analogue)", "",
             f"Design: m = {d['mass']} kg, AR {d['aspect_ratio']}, k {d['k']} (paper eq. 13), "
             f"Re {d['Re']:.1f}, Phi {d['Phi_deg']:.2f} deg, f {d['f']:.2f} Hz "
             f"({d['source']}). Written by `runs/resolution_study.py`; 2 MPI ranks on a 2-core "
             f"machine shared with other work (wall times are therefore upper bounds).", "",
             *([f"Local refinement '{d['refinement']}': every level's background (cells/chord below) "
                f"plus {REFINEMENTS[d['refinement']]} further level(s), each halving the cell size, "
                f"around the leading edge, trailing edge and tip (marsflap.cfd.case.EDGE_HALF_WIDTH).",
                ""] if d.get("refinement") else []),
             f"<CL> is the mean over period 2 of a {N_PERIODS}-period run (period 1 carries the "
             f"impulsive start).", "",
             "| study | level | cells/chord | maxCo | periods | cells | steps/period | <CL> | "
             "<CL> per period | wall s |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["status"] != "done":
            lines.append(f"| {r['study']} | {r['level']} | {r['cells_per_chord']:g} | "
                         f"{r['max_courant']:g} | {r['n_periods']} | | | {r['status']} | | |")
            continue
        lines.append(f"| {r['study']} | {r['level']} | {r['cells_per_chord']:g} | "
                     f"{r['max_courant']:g} | {r['n_periods']} | {r['cells']} | "
                     f"{r['steps_per_period']:.0f} | {r['CL_mean']:.4f} | "
                     f"{', '.join(f'{x:.4f}' for x in r['CL_per_period'])} | {r['wall_s']:.0f} |")
    lines += ["", "Mesh: change of <CL> against the next finer level", "",
              "| level | next finer | change | < 2 % |", "|---|---|---|---|"]
    lines += [f"| {v['level']} | {v['next_finer']} | {100 * v['rel_change']:.2f} % | "
              f"{'yes' if v['meets_2pct'] else 'no'} |" for v in summary["mesh"]]
    if summary["time_step"]:       # a mesh-only check has no time-step part
        lines += ["", f"Time step (level {summary['time_step_level']}): change against the next "
                  f"smaller maxCo", "", "| maxCo | next smaller | change | < 2 % |",
                  "|---|---|---|---|"]
        lines += [f"| {v['max_courant']:g} | {v['next_smaller']:g} | {100 * v['rel_change']:.2f} % | "
                  f"{'yes' if v['meets_2pct'] else 'no'} |" for v in summary["time_step"]]
    if summary["periods"]:
        cl = summary["periods"]
        ch = [abs(b - a) / abs(b) for a, b in zip(cl[:-1], cl[1:])]
        lines += ["", f"Periods (level {summary['time_step_level']}, maxCo 1): period-mean <CL> "
                  + ", ".join(f"{x:.4f}" for x in cl) + "; change from one period to the next "
                  + ", ".join(f"{100 * x:.2f} %" for x in ch) + "."]
    if summary.get("grid_convergence"):
        lines += ["", "Grid convergence index (Celik et al. 2008; h = 1/cells per chord; GCI of the finest "
                  "level of each triple, order bounded to [0.5, 2]):", "",
                  "| levels (fine, medium, coarse) | quantity | values | observed p | convergence | "
                  "extrapolated | GCI fine |", "|---|---|---|---|---|---|---|"]
        for g in summary["grid_convergence"]:
            for q in GCI_QUANTITIES:
                if q not in g:
                    continue
                e = g[q]
                p = "–" if e["p_observed"] is None else f"{e['p_observed']:.2f}"
                lines.append(f"| {', '.join(g['levels'])} | {q} | "
                             f"{', '.join(f'{v:.4f}' for v in e['phi'])} | {p} | {e['converges']} | "
                             f"{e['phi_ext']:.4f} | {100 * e['GCI_fine']:.2f} % |")
    chosen = summary["chosen_level"]
    lines += ["", (f"**Chosen level: {chosen}** (the coarsest level whose <CL> is within 2 % of the "
                   f"next finer level, with every finer pair also within 2 %)." if chosen else
                   "**No level chosen**: no level run is within 2 % of the next finer one; finer levels "
                   "are needed for this design."),
              "", summary["note"], ""]
    (results / "summary.md").write_text("\n".join(lines))


def _plot(rows, mesh, tsteps, per, results):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from marsflap.cfd.reader import load_histories

    # a mesh-only check (one time step, no periods run) gets the history and mesh panels only
    tsteps = tsteps if len(tsteps) > 1 else []
    n_panels = 2 + bool(tsteps) + bool(per)
    fig, axes = plt.subplots(1, n_panels, figsize=(4.3 * n_panels, 4))
    ax = list(axes[1:])
    for r in mesh:
        try:
            h = load_histories(r["case"])
        except (KeyError, OSError, RuntimeError):
            continue
        axes[0].plot(h["t_over_T"], h["CL"], lw=0.8, label=f"{r['level']} ({r['cells'] / 1e3:.0f}k)")
    axes[0].set_ylim(-1, 4)
    axes[0].set_xlabel("t / T")
    axes[0].set_ylabel(r"$C_L(t)$")
    axes[0].set_title("lift history per mesh level (cf. paper Fig. A2)")
    axes[0].legend(fontsize=7)
    axes[0].grid(alpha=0.3)
    if mesh:
        ax[0].plot([r["cells"] / 1e3 for r in mesh], [r["CL_mean"] for r in mesh], "o-")
        for r in mesh:
            ax[0].annotate(r["level"], (r["cells"] / 1e3, r["CL_mean"]), fontsize=8)
    ax[0].set_xlabel("cells (thousands)")
    ax[0].set_ylabel(r"$\langle C_L\rangle$ (period 2)")
    ax[0].set_title("mesh (maxCo 1)")
    if tsteps:
        a = ax[1]
        a.plot([r["steps_per_period"] for r in tsteps], [r["CL_mean"] for r in tsteps], "s-")
        for r in tsteps:
            a.annotate(f"Co {r['max_courant']:g}", (r["steps_per_period"], r["CL_mean"]), fontsize=8)
        a.set_xlabel("time steps per period")
        a.set_title("time step")
    if per:
        a = ax[-1]
        cl = per[0]["CL_per_period"]
        a.plot(range(1, len(cl) + 1), cl, "d-")
        a.set_xlabel("period")
        a.set_ylabel(r"$\langle C_L\rangle$ of the period")
        a.set_title("periods")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(results / "resolution_study.png", dpi=120)
    plt.close(fig)


def recorded_rows(results):
    """How many finished cases ``results/results.csv`` records (0 if none)."""
    path = Path(results) / "results.csv"
    if not path.exists():
        return 0
    with open(path, newline="") as fh:
        return sum(r["status"] == "done" for r in csv.DictReader(fh))


def write_checks_index(root=RESULTS):
    """``root/checks.md``: one line per studied design (the Appendix A design in ``root`` and every
    per-design folder below it): Re, cells of the medium level, and the change of <CL> from each
    level to the next finer one, so the chosen level's validity over the design space is on one page."""
    entries = []
    for path in [root / "summary.json", *sorted(root.glob("*/summary.json"))]:
        if not path.exists():
            continue
        s = json.loads(path.read_text())
        rows = {}
        csv_path = path.parent / "results.csv"
        if csv_path.exists():
            with open(csv_path, newline="") as fh:
                rows = {r["level"]: r for r in csv.DictReader(fh) if r["study"] == "mesh" and r["status"] == "done"}
        d = s["design"]
        changes = ", ".join(f"{v['level']} → {v['next_finer']} {100 * v['rel_change']:.1f} %" for v in s["mesh"])
        gci = [g for g in s.get("grid_convergence", []) if "CL_mean" in g]
        gci_text = (f"{100 * gci[-1]['CL_mean']['GCI_fine']:.1f} % at {gci[-1]['levels'][0]} "
                    f"(p {gci[-1]['CL_mean']['p_observed'] or 0:.2f}, {gci[-1]['CL_mean']['converges']})"
                    if gci else "")
        ref = f" ({d['refinement']})" if d.get("refinement") else ""
        entries.append(f"| {d['mass'] * 1e3:g} g{ref} | {d['aspect_ratio']:g} | {d['k']:g} | {d['Phi_deg']:.1f} | "
                       f"{d['Re']:.0f} | {rows.get('medium', {}).get('cells', '')} | {changes} | "
                       f"{s['chosen_level'] or 'none of those run'} | {gci_text} | `{path.parent.relative_to(root.parent)}` |")
    lines = ["# Mesh checks over the design space", "",
             "Written by `runs/resolution_study.py` from the recorded studies (fixed <CL> = 1 designs, "
             "<CL> over period 2 of 2, maxCo 1). The NS database and the Fig. 6 verification use the "
             "level chosen for the 10 g / AR 4 / k 0.2 design (`summary.json` here).", "",
             "| m | AR | k | Φ [deg] | Re | medium cells | change to the next finer level | 2 % met from | "
             "GCI of <CL>, finest triple | where |",
             "|---|---|---|---|---|---|---|---|---|---|", *entries, ""]
    (root / "checks.md").write_text("\n".join(lines))
    return root / "checks.md"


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
                    help="only read back finished cases and rewrite the summary")
    ap.add_argument("--mass", type=float, default=DEFAULT_DESIGN[0], help="kg")
    ap.add_argument("--aspect-ratio", type=float, default=DEFAULT_DESIGN[1])
    ap.add_argument("--k", type=float, default=DEFAULT_DESIGN[2], help="reduced frequency (eq. 13)")
    ap.add_argument("--levels", default=None, help="comma-separated mesh levels (default: all)")
    ap.add_argument("--results", default=None, help="folder of the recorded results")
    ap.add_argument("--Re", type=float, default=None,
                    help="pick the design by Reynolds number (eq. 10, on U_ref) instead of --mass")
    ap.add_argument("--commit", action="store_true", help="git-commit the results folder after each case")
    ap.add_argument("--refinement", default="uniform", choices=list(REFINEMENTS),
                    help="local refinement at the wing's edges on top of each level (default uniform)")
    args = ap.parse_args(argv)
    if args.Re is not None:
        if not (math.isfinite(args.Re) and args.Re > 0):
            ap.error(f"--Re: {args.Re!r} is not a positive finite Reynolds number")
        args.mass = mass_for_reynolds(args.Re, args.aspect_ratio, args.k)
    levels = None if args.levels is None else args.levels.split(",")
    for lv in levels or ():
        if lv not in MESH_LEVELS:
            ap.error(f"--levels: {lv!r} is not a mesh level; allowed: {', '.join(MESH_LEVELS)}")
    key = (args.mass, args.aspect_ratio, args.k)
    if args.results is not None:
        results = Path(args.results).resolve()
    elif args.Re is not None:
        results = RESULTS / f"AR{args.aspect_ratio:g}_k{args.k:g}_Re{args.Re:g}"
    elif key == DEFAULT_DESIGN:
        results = RESULTS
    else:
        results = RESULTS / f"m{args.mass * 1e3:g}g_AR{args.aspect_ratio:g}_k{args.k:g}"
    if args.refinement != "uniform" and args.results is None:
        # beside the uniform study of the design (the Appendix A design's sits in RESULTS itself)
        results = (RESULTS / f"m{args.mass * 1e3:g}g_AR{args.aspect_ratio:g}_k{args.k:g}"
                   if results == RESULTS else results)
        results = results.with_name(f"{results.name}_{args.refinement}")
    out = Path(args.out).resolve()
    print(f"cases in {out / 'cases'}; recorded results in {results}")
    design, info = sized_design(*key, fixed_cl=STUDY_CL)
    if args.refinement != "uniform":     # uniform studies' summaries stay as they were
        info["refinement"] = args.refinement
    planned = plan(args.parts.split(","), args.time_level, levels, args.refinement, args.solver_level)
    rows = recorded_rows_of_other_parts(results, design, planned, args.time_level, args.refinement,
                                        args.solver_level)
    summary = None
    for study, st in planned:
        case = out / "cases" / design.case_name(st.identity())
        read_back = False
        row = case_row(study, st)
        try:
            if args.summarise_only:
                res = finished_results(case) if case.exists() else None
                if res is None:              # only recorded: read back, not rewritten
                    res = read_record(results, study, st, case)
                    read_back = True
                if res is None:
                    continue
            elif not (case.exists() and finished_results(case)) and read_record(results, study, st, case):
                res = read_record(results, study, st, case)
                read_back = True
                print(f"{study:8s} {st.level:9s} Co {st.max_courant:<5g} P {st.n_periods}: read back from "
                      f"its record, <CL> {res['CL_mean']:.4f}", flush=True)
            else:
                write_case(design, case, st, n_procs=args.n_procs)
                t0 = time.time()
                res = run_case(case, n_procs=args.n_procs, wall_time_limit=args.wall_time_limit)
                print(f"{study:8s} {st.level:9s} Co {st.max_courant:<5g} P {st.n_periods}: "
                      f"cells {res['cells']}, steps/period {res['steps_per_period']:.0f}, "
                      f"<CL> {res['CL_mean']:.4f}, per period "
                      f"{[round(x, 4) for x in res['CL_per_period']]}, wall {res['wall_s']:.0f} s "
                      f"(this call {time.time() - t0:.0f} s)", flush=True)
            row = {**case_row(study, st, res), "case": str(case)}
            if not read_back:           # a record read back stays as committed (no new timestamp)
                write_record(results, study, st, case, res)
        except CaseFailedError as exc:
            print(f"{study} {st.level} Co {st.max_courant}: FAILED: {exc}", flush=True)
            row["status"] = f"failed: {exc.cause}"
        rows.append(row)
        if not args.summarise_only:          # a running study records after every case
            summary = summarise(rows, info, args.time_level, results)
            if args.commit:
                git_commit([results], f"Resolution study {results.name}: {row['study']} {st.level} "
                           f"Co {st.max_courant:g} P {st.n_periods} ({row['status']})",
                           cwd=Path(__file__).resolve().parents[1])
    if args.summarise_only and rows:
        recorded = recorded_rows(results)
        if len(rows) < recorded:
            print(f"only {len(rows)} of the {recorded} recorded cases have their case directory under "
                  f"{out / 'cases'}: the recorded results in {results} are kept as they are")
            return 1
        summary = summarise(rows, info, args.time_level, results)
    if summary is None:
        print("no case finished: nothing recorded")
        return 1
    print(json.dumps({k: summary[k] for k in ("mesh", "chosen_level", "time_step")}, indent=1,
                     default=float))
    if results.parent == RESULTS or results == RESULTS:
        print(f"index of the mesh checks: {write_checks_index()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

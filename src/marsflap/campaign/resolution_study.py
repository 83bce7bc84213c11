"""The resolution study of the OpenFOAM verification (the analogue of Pohly et al. 2021, Appendix A,
Table A1 and Fig. A2), as a plan of NS cases run by :func:`marsflap.campaign.batch.run_batch`.

* mesh: levels tiny/coarse/medium/baseline/fine (cells per mean chord 4/6/8/10/13) at maxCo 1, and
  extra-fine (17) with part ``extra``;
* time step: maxCo 2, 1, 0.5, 0.25 on the ``time_level`` mesh;
* periods: the ``time_level`` case run for :data:`PERIODS_RUN` periods, <CL> of every period;
* solver: the default solver settings rerun beside the :data:`SOLVER_VARIANTS`.

The design is pinned with a fixed <CL> (:data:`STUDY_CL`, :func:`marsflap.campaign.designs.sized_design`)
so that it does not move with the surrogate.  Each case keeps one schema-2 record,
``<results>/cases/<study>_<level>_Co.._P..<solver suffix>.json`` (:func:`record_name`), read back when
its case directory name (design and settings) is the one planned; the summary, its tables and the
index of all studies are written by :mod:`.resolution_report`.
"""

from __future__ import annotations

from pathlib import Path

from marsflap.cfd.settings import LEVELS, RunSettings

from . import records as rec_mod
from .batch import Case, recorded, run_batch
from .grid_convergence import level_triples, observed_order

#: the paper's Appendix A design (10 g, AR 4, k 0.2): its results sit directly in the study root
DEFAULT_DESIGN = (0.01, 4.0, 0.2)
MESH_LEVELS = ["tiny", "coarse", "medium", "baseline", "fine", "extra-fine"]
COURANT = [2.0, 1.0, 0.5, 0.25]
N_PERIODS = 2
PERIODS_RUN = 5
#: the study pins its design with a fixed <CL> so that it does not move with the surrogate
STUDY_CL = 1.0
#: the quantities whose grid convergence index the summary reports (results keys)
GCI_QUANTITIES = ("CL_mean", "CP_aero_flap", "CP_aero_pitch")
#: the solver-settings variants of part 'solver' (throughput), each against the defaults rerun beside it
#: in the same conditions: a looser pressure tolerance, one PISO corrector fewer, graph (scotch) instead
#: of box (simple) decomposition
SOLVER_VARIANTS = ({}, {"p_tolerance": 1e-5}, {"n_correctors": 1}, {"decomposition": "scotch"})
#: every part of a study (what :func:`recorded_rows_of_other_parts` looks for)
ALL_PARTS = ("mesh", "time", "solver", "periods", "extra")
#: the columns of a study's results.csv
ROW_FIELDS = ["study", "level", "cells_per_chord", "max_courant", "n_periods", "cells",
              "steps_per_period", "CL_mean", "CL_per_period", "cycle_change_CL", "lift_to_weight",
              "CP_aero", "CL_first_two_periods", "CP_aero_flap", "CP_aero_pitch", "wall_s", "n_procs",
              "status"]


def record_name(study, st):
    """File name of the record of a case of part ``study`` at settings ``st``."""
    return f"{study}_{st.level}_Co{st.max_courant:g}_P{st.n_periods}{st.solver_suffix()}.json"


def read_record(results, study, st, case):
    """The recorded results (the solver's flat results dict) of this case (same case directory name,
    i.e. same design and settings) under ``results/cases``, else None."""
    path = Path(results) / "cases" / record_name(study, st)
    if not path.exists():
        return None
    rec = rec_mod.read_record(path)
    return rec_mod.flat_results(rec) if rec["case_dir"] == Path(case).name else None


def results_folder(root, mass, aspect_ratio, k, Re=None, refinement="uniform"):
    """Where a study's records and summary go under ``root`` (runs/results/resolution_study): the root
    itself for the Appendix A design, ``AR.._k.._Re..`` for a design picked by Re, else
    ``m..g_AR.._k..``; ``_<refinement>`` appended for a locally refined study."""
    root = Path(root)
    if Re is not None:
        results = root / f"AR{aspect_ratio:g}_k{k:g}_Re{Re:g}"
    elif (mass, aspect_ratio, k) == DEFAULT_DESIGN:
        results = root
    else:
        results = root / f"m{mass * 1e3:g}g_AR{aspect_ratio:g}_k{k:g}"
    if refinement != "uniform":      # beside the uniform study of the design
        if results == root:
            results = root / f"m{mass * 1e3:g}g_AR{aspect_ratio:g}_k{k:g}"
        results = results.with_name(f"{results.name}_{refinement}")
    return results


def plan(parts, time_level, levels=None, refinement="uniform", solver_level="medium"):
    """(study, settings) of every case, cheapest first; ``levels`` restricts the mesh part;
    ``refinement`` (marsflap.cfd.settings.REFINEMENTS) is the local refinement of every case."""
    def mesh_level(lv):
        return "mesh" in parts and (levels is None or lv in levels)

    def settings(level, n_periods=N_PERIODS, max_courant=1.0, **solver):
        return RunSettings(level=level, n_periods=n_periods, max_courant=max_courant,
                           refinement=refinement, **solver)

    cases = [("mesh", settings(lv))
             for lv in MESH_LEVELS if lv not in ("fine", "extra-fine") and mesh_level(lv)]
    if "time" in parts:
        cases += [("time", settings(time_level, max_courant=co)) for co in (2.0, 0.5)]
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


def study_cases(design, planned, prefix=""):
    """The batch of a plan: one :class:`~.batch.Case` per (study, settings), its id the record's stem
    (``prefix`` before it: the validations' point names)."""
    return [Case(prefix + Path(record_name(study, st)).stem, design, {}, st) for study, st in planned]


def case_row(study, st, res=None):
    """The results.csv row of a case (``res``: the solver's flat results, None for a failed case)."""
    row = {"study": study + st.solver_suffix(), "level": st.level,
           "cells_per_chord": LEVELS[st.level].cells_per_chord, "max_courant": st.max_courant,
           "n_periods": st.n_periods}
    if res is not None:
        row.update({k: res[k] for k in ("cells", "steps_per_period", "CL_mean", "CL_per_period",
                                        "cycle_change_CL", "lift_to_weight", "CP_aero",
                                        "wall_s", "n_procs")}, status="done")
        row.update({k: res.get(k) for k in ("CL_first_two_periods", "CP_aero_flap", "CP_aero_pitch")})
    return row


def recorded_rows_of_other_parts(results, design, planned, time_level, refinement="uniform",
                                 solver_level="medium"):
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


def rows_of(planned, cases, recs, cases_dir):
    """results.csv rows of the planned cases that have a record (plan order); a failed case's row says
    why in ``status``."""
    rows = []
    for (study, st), c in zip(planned, cases):
        rec = recs.get(c.case_id)
        if rec is None or rec["status"] == "not_run":
            continue
        if rec["status"] == "done":
            rows.append({**case_row(study, st, rec_mod.flat_results(rec)),
                         "case": str(c.case_dir(cases_dir))})
        else:
            rows.append({**case_row(study, st), "status": f"failed: {rec['error']}"})
    return rows


def run_study(design, planned, results, cases_dir, n_procs=2, wall_time_limit=3000.0,
              summarise_only=False, on_rows=None, on_record=None, progress=False):
    """Run (or read back) the planned cases of a study; returns ``(rows, read_back, ran)``: the
    results.csv rows of the planned cases with a record, the ids read back from their records and the
    ids run.  ``summarise_only``: read the records only, run nothing, create nothing.  ``on_rows(rows)``
    is called after every case that ran (the summary of a running study); ``on_record(case_id,
    record)`` too (commits).  Failed cases are recorded with their error and rerun by the next call."""
    cases = study_cases(design, planned)
    records_dir = Path(results) / "cases"
    if summarise_only:
        recs = recorded(cases, None, records_dir, match="case_dir")
        return rows_of(planned, cases, recs, cases_dir), list(recs), []
    update = None if on_rows is None else (lambda recs: on_rows(rows_of(planned, cases, recs, cases_dir)))
    recs, summary = run_batch(cases, None, cases_dir, records_dir, n_procs=n_procs,
                              wall_time_limit=wall_time_limit, retry_failed=True, match="case_dir",
                              on_record=on_record, on_update=update, progress=progress,
                              desc="resolution study")
    read_back = [i for i in recs if i not in summary["ran_ids"]]
    return rows_of(planned, cases, recs, cases_dir), read_back, summary["ran_ids"]


# ------------------------------------------------------------------------------------------------
# the resolution study over the training box: the 8 corners and the centre, in passes
# ------------------------------------------------------------------------------------------------
#: centre of the (AR, k, Re) training box (Re 1225: the grid's middle level, 1224.74, rounded)
BOX_CENTRE = (4.0, 0.4, 1225.0)
BOX_CORNERS = [(ar, k, re) for k in (0.6, 0.2) for re in (100.0, 15000.0) for ar in (2.0, 6.0)]
BOX_POINTS = [BOX_CENTRE, *BOX_CORNERS]
#: the passes of the box study, cheap to expensive
BOX_PASSES = ("mesh", "edges", "extra", "time", "solver")


def box_plan(passes=BOX_PASSES):
    """[(pass, argv of runs/resolution_study.py)] in the order they run: ``mesh`` (coarse..fine at every
    point), ``edges`` (edge-refined coarse..baseline at the centre and at AR 2 / k 0.6 / Re 100),
    ``extra`` (extra-fine at every point), ``time`` (the maxCo ladder and 5 periods at the centre, on
    the baseline level) and ``solver`` (:data:`SOLVER_VARIANTS` at the centre, medium level)."""
    out = []
    for name in passes:
        if name not in BOX_PASSES:
            raise ValueError(f"pass {name!r} is unknown; allowed: {', '.join(BOX_PASSES)}")
        for ar, k, re in BOX_POINTS:
            base = ["--Re", f"{re:g}", "--aspect-ratio", f"{ar:g}", "--k", f"{k:g}"]
            if name == "mesh":
                out.append((name, base + ["--parts", "mesh", "--levels", "coarse,medium,baseline,fine"]))
            elif name == "edges" and ((ar, k, re) == BOX_CENTRE or (ar, k, re) == (2.0, 0.6, 100.0)):
                out.append((name, base + ["--parts", "mesh", "--levels", "coarse,medium,baseline",
                                          "--refinement", "edges"]))
            elif name == "extra":
                out.append((name, base + ["--parts", "mesh,extra", "--levels",
                                          "coarse,medium,baseline,fine,extra-fine", "--wall-time-limit", "5400"]))
            elif name == "time" and (ar, k, re) == BOX_CENTRE:
                out.append((name, base + ["--parts", "time,periods", "--time-level", "baseline"]))
            elif name == "solver" and (ar, k, re) == BOX_CENTRE:
                out.append((name, base + ["--parts", "solver", "--solver-level", "medium"]))
    return out

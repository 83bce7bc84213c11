"""The summary of a resolution study (:mod:`.resolution_study`): its results.csv, summary.json
(the change of <CL> between levels, the chosen level, the time-step ladder, the periods and the grid
convergence index of Celik et al. 2008) and summary.md, and the one-page index (checks.md) of every
study of the design space."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from marsflap.cfd.settings import REFINEMENTS

from .resolution_study import GCI_QUANTITIES, MESH_LEVELS, N_PERIODS, ROW_FIELDS, grid_convergence


def summarise(rows, design_info, time_level, results, plot=None):
    """Write ``results``/results.csv, summary.json and summary.md of a study's rows; returns the
    summary.  ``plot(rows, mesh, time_steps, periods, results)`` draws the figure (the script's)."""
    results = Path(results)
    results.mkdir(parents=True, exist_ok=True)
    with open(results / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=ROW_FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in ROW_FIELDS})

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
    if plot is not None:
        plot(rows, mesh, tsteps, per, results)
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
                f"around the leading edge, trailing edge and tip (marsflap.cfd.mesh_layout.EDGE_HALF_WIDTH).",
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


def recorded_rows(results):
    """How many finished cases ``results/results.csv`` records (0 if none)."""
    path = Path(results) / "results.csv"
    if not path.exists():
        return 0
    with open(path, newline="") as fh:
        return sum(r["status"] == "done" for r in csv.DictReader(fh))


def write_checks_index(root):
    """``root/checks.md``: one line per studied design (the Appendix A design in ``root`` and every
    per-design folder below it): Re, cells of the medium level, and the change of <CL> from each
    level to the next finer one, so the chosen level's validity over the design space is on one page."""
    root = Path(root)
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


# ------------------------------------------------------------------------------------------------
# grid convergence over the training box: the table of every study's triples, attached to the records
# ------------------------------------------------------------------------------------------------
#: the quantities of the box table and their labels
BOX_QUANTITIES = {"CL_mean": "<CL>", "CP_aero_flap": "C_P,flap", "CP_aero_pitch": "C_P,pitch"}
#: the GCI a level should reach
GCI_TARGET = 0.02


def _cost(folder, level):
    """(cells x steps, wall s) of the uniform mesh case of ``level`` in a study folder, from its record."""
    from .records import flat_results, read_record

    path = folder / "cases" / f"mesh_{level}_Co1_P2.json"
    if not path.exists():
        return None, None
    rec = flat_results(read_record(path))        # schema 2 or a legacy record
    return rec["cells"] * rec["n_steps"], rec["wall_s"]


def box_rows(root):
    """One row per (study, mesh triple, quantity) of every study under ``root`` with a grid convergence
    entry: its values, observed order, convergence type, GCI and the cost of its finest level."""
    rows = []
    for path in sorted(Path(root).glob("*/summary.json")):
        s = json.loads(path.read_text())
        d = s["design"]
        for g in s.get("grid_convergence") or []:
            cell_steps, wall = _cost(path.parent, g["levels"][0])
            for q in BOX_QUANTITIES:
                if q not in g:
                    continue
                e = g[q]
                rows.append({"study": path.parent.name, "aspect_ratio": d["aspect_ratio"], "k": d["k"],
                             "Re": d["Re"], "levels": "/".join(g["levels"]), "quantity": q,
                             "fine": e["phi"][0], "medium": e["phi"][1], "coarse": e["phi"][2],
                             "p_observed": e["p_observed"], "converges": e["converges"],
                             "phi_ext": e["phi_ext"], "GCI_fine": e["GCI_fine"],
                             "cell_steps": cell_steps, "wall_s": wall})
    return rows


def write_box_table(rows, root):
    """box_gci.csv and box_gci.md in ``root`` (the figure is the script's)."""
    root = Path(root)
    fields = list(rows[0])
    with open(root / "box_gci.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    lines = ["# Grid convergence over the training box", "",
             "Written by `runs/box_convergence.py` from the recorded resolution studies (fixed <CL> = 1 "
             "designs, <CL> over period 2 of 2, maxCo 1, 2 ranks on a shared 2-core machine). GCI of the "
             "finest level of each triple (Celik et al. 2008, Fs 1.25, observed order bounded to [0.5, 2]); "
             "levels coarse/medium/baseline/fine/extra-fine = 6/8/10/13/17 cells per mean chord. "
             "'diverging' or 'oscillatory' triples are outside the asymptotic range: their GCI is indicative "
             "only.", "",
             "| study | AR | k | Re | levels (fine/medium/coarse) | quantity | values | p | convergence | "
             "GCI | finest-level cost (cell-steps, wall s) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        p = "–" if r["p_observed"] is None else f"{r['p_observed']:.2f}"
        cost = "" if r["cell_steps"] is None else f"{r['cell_steps'] / 1e6:.0f} M, {r['wall_s']:.0f} s"
        lines.append(f"| {r['study']} | {r['aspect_ratio']:g} | {r['k']:g} | {r['Re']:.0f} | {r['levels']} | "
                     f"{BOX_QUANTITIES[r['quantity']]} | {r['fine']:.4f}, {r['medium']:.4f}, {r['coarse']:.4f} | "
                     f"{p} | {r['converges']} | {100 * r['GCI_fine']:.1f} % | {cost} |")
    ok = [r for r in rows if r["GCI_fine"] <= GCI_TARGET and r["converges"] == "monotone"]
    finest = {}
    for r in rows:                      # triples are listed coarse to fine: the last one is the finest
        finest[(r["study"], r["quantity"])] = r
    met = sum(1 for r in finest.values() if r["GCI_fine"] <= GCI_TARGET and r["converges"] == "monotone")
    lines += ["", f"At the finest triple of each study, {met} of {len(finest)} (study, quantity) pairs meet "
              f"GCI <= 2 % with monotone convergence; {len(ok)} of {len(rows)} triples in all.", ""]
    (root / "box_gci.md").write_text("\n".join(lines))


def _same_point(a, b, rel=1e-3):
    return all(abs(a[k] - b[k]) <= rel * abs(b[k]) for k in b)


def attach_resolution(rows, records_dir, root, repo):
    """Write the triples of every uniform study (not the ``_edges`` ones, a different refinement) into the
    record under ``records_dir``/cases at the same (AR, k, Re) (within 0.1 %: the centre study ran at
    Re 1225, the grid point is 1224.74); ``source`` names the study folder relative to ``repo``.
    Returns the rewritten record paths."""
    from .records import read_record, write_record
    from .run_outputs import relative_path

    by_study = {}
    for r in rows:
        if not r["study"].endswith("_edges"):
            by_study.setdefault(r["study"], []).append(r)
    written = []
    for path in sorted((Path(records_dir) / "cases").glob("*.json")):
        rec = read_record(path)
        pt = rec["point"]
        if not {"aspect_ratio", "reduced_frequency", "Re"} <= set(pt):
            continue
        for study, triples in by_study.items():
            t0 = triples[0]
            if not _same_point({"aspect_ratio": pt["aspect_ratio"], "k": pt["reduced_frequency"], "Re": pt["Re"]},
                               {"aspect_ratio": t0["aspect_ratio"], "k": t0["k"], "Re": t0["Re"]}):
                continue
            res = {"source": relative_path(Path(root, study), repo),
                   "note": (f"resolution study at AR {t0['aspect_ratio']:g}, k {t0['k']:g}, Re {t0['Re']:g} (a "
                            "fixed-<CL> design with the same AR, k, Re): means over period 2 of 2, maxCo 1; GCI "
                            "of the finest level of each triple (Celik et al. 2008, Fs 1.25); 'oscillatory' and "
                            "'diverging' triples are outside the asymptotic range. See box_gci.md"),
                   "triples": [{"levels": r["levels"].split("/"), "quantity": r["quantity"],
                                "values": [r["fine"], r["medium"], r["coarse"]], "p_observed": r["p_observed"],
                                "converges": r["converges"], "phi_ext": r["phi_ext"], "GCI_fine": r["GCI_fine"]}
                               for r in triples]}
            if rec.get("resolution") != res:
                rec["resolution"] = res
                write_record(path, rec)
                written.append(path)
    return written

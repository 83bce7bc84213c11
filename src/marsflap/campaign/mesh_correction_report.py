"""The report of the mesh correction of the NS database (``runs/mesh_correction.py``): the database's
medium-level points, the correction applied to them, the averaging-window check, ``correction.json`` /
``correction.md`` and the cost-against-error curve (:mod:`.correction_cost`).  The correction itself
is :mod:`.mesh_correction`; the figures :mod:`.mesh_correction_plots`."""

import json
import math
from pathlib import Path

import numpy as np

from . import correction_cost as cc
from . import mesh_correction as mc
from . import mesh_ladders as ml
from . import records
from .mesh_correction_plots import plot_cost_curve
from .run_outputs import relative_path


def database_points(database):
    """(case_id, AR, k, Re, {quantity: medium value}) of every finished database record."""
    recs = records.read_records(Path(database) / "cases")
    if not recs:
        raise ValueError(f"no NS database records under {Path(database) / 'cases'}")
    out = []
    for cid, rec in recs.items():
        if rec["status"] != "done":
            continue
        level = (rec.get("settings") or {}).get("level")
        if level != ml.REFERENCE_LEVEL:
            raise ValueError(f"database record {cid}: level {level!r}, the correction is for "
                             f"{ml.REFERENCE_LEVEL!r}")
        p = rec["point"]
        out.append((cid, float(p["aspect_ratio"]), float(p["reduced_frequency"]), float(p["Re"]),
                    {q: rec["means"][ml.WINDOW].get(q) for q in ml.QUANTITIES}, rec["settings"]))
    return out


def apply_to_database(result, db):
    """Per record: r and the corrected value of each quantity; per quantity: ranges."""
    rows, summary = [], {}
    X = np.array([[d[1], d[2], d[3]] for d in db])
    for q, res in result["quantities"].items():
        r, parts = res["model"].evaluate(X[:, 0], X[:, 1], X[:, 2])
        med = np.array([d[4][q] for d in db], dtype=float)
        cor = med * r
        summary[q] = {"r_min": float(r.min()), "r_max": float(r.max()), "medium_min": float(med.min()),
                      "medium_max": float(med.max()), "corrected_min": float(cor.min()),
                      "corrected_max": float(cor.max()), "n_records": len(db)}
        for i, d in enumerate(db):
            if len(rows) <= i:
                rows.append({"case_id": d[0], "aspect_ratio": d[1], "k": d[2], "Re": d[3]})
            rows[i][f"{q}_medium"] = float(med[i])
            rows[i][f"r_{q}"] = float(r[i])
            rows[i][f"{q}_corrected"] = float(cor[i])
    return rows, summary


def window_check(result, db):
    """Where a study point coincides with a database point: the database's medium value (periods 2..n
    of its n periods) over the study's medium value (period 2 of 2), per quantity.  The ratio is applied
    across the two windows; this shows how far they differ."""
    out = []
    pts = result["quantities"]["CL"]["points"]
    for p in pts:
        for d in db:
            if (abs(d[1] - p["aspect_ratio"]) < 1e-9 and abs(d[2] - p["k"]) < 1e-9
                    and abs(math.log(d[3] / p["Re"])) < 1e-3):
                row = {"study": p["study"], "case_id": d[0], "n_periods": d[5].get("n_periods")}
                for q, res in result["quantities"].items():
                    sp = next(x for x in res["points"] if x["study"] == p["study"])
                    row[q] = d[4][q] / sp["reference"]
                out.append(row)
    return out


def to_json(result, db_rows, db_summary, checks, sensitivity, studies, database, root):
    """correction.json: the ladders, per quantity the points, candidates, chosen model and errors, the
    window check and the database records corrected (paths relative to ``root``)."""
    lad = [{"study": l.study, "family": l.family, "aspect_ratio": l.aspect_ratio, "k": l.k, "Re": l.Re,
            "levels": list(l.levels), "cells_per_chord": list(l.cells_per_chord),
            "values": {q: list(v) for q, v in l.values.items()}, "files": list(l.files)}
           for l in result["ladders"]]
    qs = {}
    for q, r in result["quantities"].items():
        qs[q] = {"label": ml.QUANTITIES[q], "points": r["points"], "excluded": r["excluded"],
                 "candidates": {c: (None if v is None else {"n_terms": len(mc.CANDIDATE_BASES[c]), **v})
                                for c, v in r["loo"].items()},
                 "chosen": r["chosen"], "model": r["model"].to_dict(), "loo_rms": r["loo_rms"],
                 "uncorrected_rms": r["uncorrected_rms"], "u_target_rms": r["u_target_rms"],
                 "combined_error": r["combined_error"], "database": db_summary[q],
                 "combined_error_fs_1.25": sensitivity[q]}
    return {"source": "runs/mesh_correction.py (marsflap.campaign.mesh_correction)",
            "studies": relative_path(studies, root), "database": relative_path(database, root), "window": ml.WINDOW,
            "reference_level": ml.REFERENCE_LEVEL, "fs_non_asymptotic": ml.FS_NON_ASYMPTOTIC,
            "weighted": True, "selection": "leave-one-out, one-standard-error rule",
            "rule": ("target: finest three levels; monotone -> Richardson phi_ext (Celik et al. 2008, p in "
                     "[0.5, 2]), U = GCI_fine |phi1|; oscillatory/diverging/unchanged -> finest value, "
                     f"U = {ml.FS_NON_ASYMPTOTIC:g} x half the range of the three"),
            "ladders": lad, "quantities": qs, "window_check": checks, "database_records": db_rows}


def _f(x, fmt="{:.4f}"):
    return "–" if x is None else fmt.format(x)


def to_markdown(result, db_summary, checks, sensitivity):
    """correction.md: the summary and, per quantity, the points, the candidates and the model."""
    L = ["# Mesh correction of the NS database (medium level)", "",
         "Written by `runs/mesh_correction.py` (`marsflap.campaign.mesh_correction`) from the resolution-study "
         "records (uniform refinement, maxCo 1, 2 periods, means over period 2) and the 125 NS database "
         "records (medium level, 4 periods, means over periods 2-4).", "",
         "**Target** at each study point: from the finest three levels.  Monotone triple -> Richardson "
         "extrapolation (Celik et al. 2008, observed order bounded to [0.5, 2]) with U = GCI_fine x |finest|; "
         f"oscillatory, diverging or unchanged triple -> the finest value with U = {ml.FS_NON_ASYMPTOTIC:g} x half the "
         "range of the three (no extrapolation outside the asymptotic range).  **r** = target / medium, "
         "u_r = U / medium.  **Model**: weighted least squares (weights 1/u_r^2) on a polynomial basis in the "
         "normalised AR, k and ln Re, chosen by leave-one-out cross-validation with the one-standard-error rule. "
         "**LOO error**: the corrected medium value of a point, from the model fitted without it, against the "
         "point's target (corners are then extrapolated: pessimistic for interior points).  **Combined error** "
         "= sqrt(LOO rms^2 + rms(U/target)^2).", ""]
    excl = result["quantities"]["CL"]["excluded"]
    if excl:
        L += ["Ladders left out: " + "; ".join(f"{s} ({why})" for s, why in excl) + ".", ""]
    L += ["## Summary", "",
          "| quantity | model chosen | LOO rms of corrected medium | medium's own error (rms) | target "
          "uncertainty (rms) | combined error of corrected data | combined, with Fs 1.25 on the half range | "
          "r over the database | corrected range over the database |", "|---|---|---|---|---|---|---|---|---|"]
    for q, r in result["quantities"].items():
        d = db_summary[q]
        L.append(f"| {ml.QUANTITIES[q]} | {r['chosen']} | {100 * r['loo_rms']:.1f} % | "
                 f"{100 * r['uncorrected_rms']:.1f} % | {100 * r['u_target_rms']:.1f} % | "
                 f"**{100 * r['combined_error']:.1f} %** | {100 * sensitivity[q]:.1f} % | "
                 f"{d['r_min']:.3f} - {d['r_max']:.3f} | {d['corrected_min']:.3f} - {d['corrected_max']:.3f} "
                 f"(medium {d['medium_min']:.3f} - {d['medium_max']:.3f}) |")
    for q, r in result["quantities"].items():
        L += ["", f"## {ml.QUANTITIES[q]}", "",
              "| study | AR | k | Re | values coarse→fine (levels) | convergence of finest triple | p | method | "
              "target ± U | r ± u_r | LOO r | LOO error |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        loo = r["loo"][r["chosen"]]
        for p, rh, e in zip(r["points"], loo["r_hat"], loo["errors"]):
            vals = ", ".join(f"{v:.4f}" for v in p["values"])
            L.append(f"| {p['study']} | {p['aspect_ratio']:g} | {p['k']:g} | {p['Re']:.0f} | {vals} "
                     f"({'/'.join(p['levels'])}) | {p['converges']} | {_f(p['p_observed'], '{:.2f}')} | "
                     f"{p['method']} | {p['target']:.4f} ± {p['u_target']:.4f} | {p['r']:.3f} ± {p['u_r']:.3f} | "
                     f"{rh:.3f} | {100 * e:+.1f} % |")
        m = r["model"]
        L += ["", "Candidates (leave-one-out rms of the corrected medium value; '–': not assessable):", "",
              "| basis | terms | LOO rms |", "|---|---|---|"]
        for c, v in r["loo"].items():
            err = "–" if v is None else f"{100 * v['rms']:.2f} %"
            L.append(f"| {c}{' (chosen)' if c == r['chosen'] else ''} | {len(mc.CANDIDATE_BASES[c])} | {err} |")
        terms = " ".join(f"{'-' if c < 0 else '+'} {abs(c):.5f}·{_term(e)}" for c, e in zip(m.coefficients, m.exponents))
        (a0, a1), (k0, k1), (r0, r1) = (m.box[v] for v in mc.VARIABLES)
        L += ["", f"Model: r = {terms.lstrip('+ ')}, with a = (AR - {(a0 + a1) / 2:g})/{(a1 - a0) / 2:g}, "
                  f"kk = (k - {(k0 + k1) / 2:g})/{(k1 - k0) / 2:g}, l = ln(Re/{math.sqrt(r0 * r1):.1f})/"
                  f"{math.log(r1 / r0) / 2:.4f} (the box of the points: AR [{a0:g}, {a1:g}], k [{k0:g}, {k1:g}], "
                  f"Re [{r0:.0f}, {r1:.0f}]); weighted: {m.weighted}."]
    if checks:
        L += ["", "## Averaging window check", "",
              "Where a study point is a database point: database medium value (periods 2-4) / study medium value "
              "(period 2).  The ratio r is learned on period 2 and applied to periods 2-4.", "",
              "| study | database case | " + " | ".join(ml.QUANTITIES.values()) + " |",
              "|---|---|" + "---|" * len(ml.QUANTITIES)]
        for c in checks:
            L.append(f"| {c['study']} | {c['case_id']} | " + " | ".join(f"{c[q]:.3f}" for q in ml.QUANTITIES) + " |")
    return "\n".join(L) + "\n"


def _term(e):
    names = ("a", "kk", "l")
    s = "·".join(n if k == 1 else f"{n}^{k}" for n, k in zip(names, e) if k)
    return s or "1"


def write_cost_curve(studies, out):
    """cost_curve.{json,md,png} in ``out`` from the ladders under ``studies``."""
    ladders = ml.read_ladders(studies)
    curve, floor = cc.cost_error_curve(ladders, studies), cc.floor_by_finest_level(ladders, studies)
    (out / "cost_curve.json").write_text(json.dumps({"by_level": curve, "floor": floor}, indent=1,
                                                    allow_nan=False) + "\n")
    md = ("# Cost against error of the mesh-corrected NS data\n\nWritten by `runs/mesh_correction.py` "
          "(`marsflap.campaign.correction_cost`). Precision against marsflap's own finer meshes, not "
          "accuracy.\n\n## By database level\n\n" + cc.curve_markdown(curve)
          + "\n\n## The floor: target uncertainty against the ladders' finest level\n\n" + cc.floor_markdown(floor) + "\n")
    (out / "cost_curve.md").write_text(md)
    plot_cost_curve(curve, floor, out / "cost_curve.png")
    return md

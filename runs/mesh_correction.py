"""Mesh correction of the NS database (issue 13): medium-level means times a ratio r(AR, k, Re) learned
from the resolution studies at finer levels (``marsflap.campaign.mesh_correction``).

Reads every resolution-study record under runs/results/resolution_study/ (uniform ladders of
``mesh_<level>_Co1_P2`` records; the ``_edges`` studies are read and listed but left out) and the NS
database records (runs/results/ns_database/cases/, medium level), and writes
runs/results/mesh_correction/:

* correction.json -- per quantity: the points (levels, target, method, uncertainty, r), every candidate
  basis with its leave-one-out errors, the chosen model (coefficients, box), the combined error of the
  corrected data, and the correction applied to each database record;
* correction.md -- the same as tables;
* correction.png -- r at the points and the fitted model across k, for AR 2 / 4 / 6 (model lines at
  Re 100, 1225, 15 000);
* cost_curve.{json,md,png} -- cost against error (``marsflap.campaign.correction_cost``): the error of
  data at each candidate database level (coarse, medium, baseline), uncorrected and corrected, against
  the cost of a case, and the floor set by the targets' uncertainty against the ladders' finest level.

Nothing is run (no NS); re-running the script picks up records added since (e.g. the extra-fine pass:
a ladder's finest three levels are used).

Usage: python runs/mesh_correction.py [--studies DIR] [--database DIR] [--out DIR]
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np


from marsflap.campaign import correction_cost as cc  # noqa: E402
from marsflap.campaign import mesh_correction as mc  # noqa: E402
from marsflap.campaign import mesh_ladders as ml  # noqa: E402
from marsflap.campaign import records  # noqa: E402

HERE = Path(__file__).resolve().parent
STUDIES = HERE / "results" / "resolution_study"
DATABASE = HERE / "results" / "ns_database"
OUT = HERE / "results" / "mesh_correction"
#: Re of the model lines in the figure (the database grid's lowest, middle and highest)
FIGURE_RE = (100.0, 1224.744871391589, 15000.0)
FIGURE_AR = (2.0, 4.0, 6.0)


def _rel(path):
    try:
        return Path(path).resolve().relative_to(HERE.parent).as_posix()
    except ValueError:
        return str(path)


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


def to_json(result, db_rows, db_summary, checks, sensitivity, studies, database):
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
            "studies": _rel(studies), "database": _rel(database), "window": ml.WINDOW,
            "reference_level": ml.REFERENCE_LEVEL, "fs_non_asymptotic": ml.FS_NON_ASYMPTOTIC,
            "weighted": True, "selection": "leave-one-out, one-standard-error rule",
            "rule": ("target: finest three levels; monotone -> Richardson phi_ext (Celik et al. 2008, p in "
                     "[0.5, 2]), U = GCI_fine |phi1|; oscillatory/diverging/unchanged -> finest value, "
                     f"U = {ml.FS_NON_ASYMPTOTIC:g} x half the range of the three"),
            "ladders": lad, "quantities": qs, "window_check": checks, "database_records": db_rows}


def _f(x, fmt="{:.4f}"):
    return "–" if x is None else fmt.format(x)


def to_markdown(result, db_summary, checks, sensitivity):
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


def plot(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    qs = list(result["quantities"])
    fig, axes = plt.subplots(len(qs), len(FIGURE_AR), figsize=(13, 3.3 * len(qs)), sharex=True, squeeze=False)
    lo, hi = math.log(100.0), math.log(15000.0)
    cmap = plt.cm.viridis
    col = lambda re: cmap(0.85 * min(max((math.log(re) - lo) / (hi - lo), 0.0), 1.0))  # noqa: E731
    for i, q in enumerate(qs):
        res = result["quantities"][q]
        m = res["model"]
        kk = np.linspace(m.box["k"][0], m.box["k"][1], 60)
        for j, ar in enumerate(FIGURE_AR):
            ax = axes[i, j]
            if m.box["aspect_ratio"][0] - 1e-9 <= ar <= m.box["aspect_ratio"][1] + 1e-9:
                for re in FIGURE_RE:
                    if m.box["Re"][0] * (1 - 1e-9) <= re <= m.box["Re"][1] * (1 + 1e-9):
                        r, _ = m.evaluate(ar, kk, re)
                        ax.plot(kk, r, "-", color=col(re), lw=1.5, label=f"model, Re {re:.0f}")
            for p in res["points"]:
                near = min(FIGURE_AR, key=lambda a: abs(a - p["aspect_ratio"]))
                if near != ar:
                    continue
                exact = abs(p["aspect_ratio"] - ar) < 1e-9
                mk = "o" if p["method"] == "richardson" else "s"
                ax.errorbar(p["k"], p["r"], yerr=p["u_r"], fmt=mk, color=col(p["Re"]),
                            mfc=col(p["Re"]) if exact else "none", capsize=3, ms=6,
                            label=f"{p['study']} ({p['method']})")
            ax.axhline(1.0, color="k", lw=0.6, ls=":")
            ax.set_title(f"{ml.QUANTITIES[q]}, AR {ar:g}  (model: {res['chosen']})", fontsize=9)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel("r = converged / medium")
            if i == len(qs) - 1:
                ax.set_xlabel("k")
            ax.legend(fontsize=6, loc="best")
    fig.suptitle("Mesh correction ratio: points (circle: Richardson target, square: finest level; bars: U) "
                 "and the fitted model; colour = Re", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_cost_curve(curve, floor, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    qs = list(ml.QUANTITIES)
    fig, axes = plt.subplots(1, len(qs), figsize=(13, 3.8), sharey=True)
    for ax, q in zip(axes, qs):
        rows = [r for r in curve["levels"] if r["cost"] and "error" not in r["quantities"][q]]
        x = [r["cost"]["cell_steps_per_period"] for r in rows]
        for key, style, label in (("uncorrected_rms", "o--", "data at the level, uncorrected (rms)"),
                                  ("loo_rms", "s-", "corrected, leave-one-out (rms)"),
                                  ("combined_error", "D-", "corrected, combined error (stated)")):
            ax.plot(x, [100 * r["quantities"][q][key] for r in rows], style, label=label)
        for r, xi in zip(rows, x):
            ax.annotate(r["level"], (xi, 100 * r["quantities"][q]["combined_error"]), fontsize=7,
                        textcoords="offset points", xytext=(3, 4))
        fr = [r for r in floor["rows"] if r["cost"] and r["u_target_rms"].get(q) is not None]
        ax.plot([r["cost"]["cell_steps_per_period"] for r in fr], [100 * r["u_target_rms"][q] for r in fr],
                "k^:", label=f"floor: target uncertainty vs finest level ({floor['n_ladders']} ladders)")
        for r in fr:
            ax.annotate(f"finest {r['finest']}", (r["cost"]["cell_steps_per_period"], 100 * r["u_target_rms"][q]),
                        fontsize=7, textcoords="offset points", xytext=(3, -10))
        ax.axhline(5.0 if q == "CL" else 7.0, color="r", lw=0.8, ls=":", label="issue 19 goal")
        ax.set_xscale("log")
        ax.set_title(ml.QUANTITIES[q], fontsize=10)
        ax.set_xlabel("cost of one case: cells x time steps per period")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("relative error (%)")
    axes[-1].legend(fontsize=7, loc="upper right")
    fig.suptitle("Mesh-corrected NS data: error against the cost of a case (precision against marsflap's "
                 "own finer meshes)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--studies", type=Path, default=STUDIES)
    ap.add_argument("--database", type=Path, default=DATABASE)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    result = mc.build_correction(args.studies)
    alt = mc.build_correction(args.studies, fs_non_asymptotic=1.25)
    sensitivity = {q: alt["quantities"][q]["combined_error"] for q in result["quantities"]}
    db = database_points(args.database)
    db_rows, db_summary = apply_to_database(result, db)
    checks = window_check(result, db)
    args.out.mkdir(parents=True, exist_ok=True)
    data = to_json(result, db_rows, db_summary, checks, sensitivity, args.studies, args.database)
    (args.out / "correction.json").write_text(json.dumps(data, indent=1, allow_nan=False) + "\n")
    md = to_markdown(result, db_summary, checks, sensitivity)
    (args.out / "correction.md").write_text(md)
    plot(result, args.out / "correction.png")
    print(md)
    print(write_cost_curve(args.studies, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

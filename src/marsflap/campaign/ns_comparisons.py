"""Point-by-point comparisons of NS data sets (the training set's format,
:class:`marsflap.surrogate.dataset.Dataset`): the quasi-steady model against NS
(``runs/compare_qs_ns.py``) and one grid at two mesh levels (``runs/compare_mesh_levels.py``).

Differences are eq. 7 of Pohly et al. (2021) with the better data as the reference:
(NS - QS)/NS x 100, and (fine - coarse)/fine x 100.  Only cases present in both sets are compared.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from marsflap.surrogate.dataset import Dataset

from .run_outputs import relative_path

QUANTITIES = ("CL", "CP_aero_flap", "CP_aero_pitch")
TOLERANCE_PCT = 10.0     # the paper's +-10 % band of Fig. 6


def eq7(ns, qs):
    """Eq. 7 of Pohly et al. (2021) with NS as the truth: (ns - qs)/ns x 100."""
    return (ns - qs) / ns * 100.0


def compare_qs_ns(ns_path, qs_path, root):
    """Rows (one per NS case present in both sets) and the summary dict of the quasi-steady data set
    against the NS one (eq. 7 with NS as the truth); paths recorded relative to ``root``."""
    ns, qs = Dataset.load(ns_path), Dataset.load(qs_path)
    rows = []
    for cid, j, i in qs.matched_cases(ns):
        r = {"case_id": cid, "aspect_ratio": ns.inputs["aspect_ratio"][i],
             "k": ns.inputs["reduced_frequency"][i], "Re": ns.inputs["Re"][i]}
        for q in QUANTITIES:
            r[f"{q}_QS"] = float(qs.outputs[q][j])
            r[f"{q}_NS"] = float(ns.outputs[q][i])
            r[f"{q}_diff_pct"] = float(eq7(r[f"{q}_NS"], r[f"{q}_QS"]))
        r["CL_verdict"] = ("quasi-steady good enough" if abs(r["CL_diff_pct"]) <= TOLERANCE_PCT
                           else "quasi-steady off by more than 10 %")
        rows.append(r)
    if not rows:
        raise ValueError(f"no case of {ns_path} is in {qs_path}")
    summary = {"n_cases": len(rows), "n_grid": 125, "ns_dataset": relative_path(ns_path, root),
               "ns_source": ns.source.get("label", ""), "qs_dataset": relative_path(qs_path, root),
               "tolerance_pct": TOLERANCE_PCT, "by_quantity": {}, "by_level": {}}
    for q in QUANTITIES:
        d = np.abs([r[f"{q}_diff_pct"] for r in rows])
        summary["by_quantity"][q] = {"mean_abs_pct": float(d.mean()), "max_abs_pct": float(d.max()),
                                     "n_within_tolerance": int(np.sum(d <= TOLERANCE_PCT))}
    for key in ("aspect_ratio", "k", "Re"):
        lv = {}
        for v in sorted({r[key] for r in rows}):
            d = np.array([r["CL_diff_pct"] for r in rows if r[key] == v])
            lv[f"{v:.6g}"] = {"n": int(d.size), "mean_CL_diff_pct": float(d.mean()),
                              "max_abs_CL_diff_pct": float(np.abs(d).max())}
        summary["by_level"][key] = lv
    return rows, summary


def write_qs_ns(rows, summary, out):
    """compare_qs_ns.csv, .md and summary.json in ``out`` (the figure is the script's)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    keys = list(rows[0])
    with open(out / "compare_qs_ns.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, keys)
        w.writeheader()
        w.writerows(rows)
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    cols = ["case_id", "aspect_ratio", "k", "Re", "CL_QS", "CL_NS", "CL_diff_pct",
            "CP_aero_flap_QS", "CP_aero_flap_NS", "CP_aero_pitch_QS", "CP_aero_pitch_NS", "CL_verdict"]
    md = [f"# Quasi-steady vs Navier-Stokes ({summary['n_cases']} of {summary['n_grid']} grid cases)",
          "", f"NS: {summary['ns_source']}. Differences are eq. 7 of Pohly et al. (2021) with NS as "
              f"the truth, (NS - QS)/NS x 100.", "",
          "| quantity | mean abs % | max abs % | within 10 % |", "|---|---|---|---|"]
    for q, s in summary["by_quantity"].items():
        md.append(f"| {q} | {s['mean_abs_pct']:.1f} | {s['max_abs_pct']:.1f} | "
                  f"{s['n_within_tolerance']}/{summary['n_cases']} |")
    for key, lv in summary["by_level"].items():
        md += ["", f"<CL> difference by {key}:", "", "| level | n | mean % | max abs % |",
               "|---|---|---|---|"]
        md += [f"| {v} | {s['n']} | {s['mean_CL_diff_pct']:+.1f} | {s['max_abs_CL_diff_pct']:.1f} |"
               for v, s in lv.items()]
    md += ["", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    md += ["| " + " | ".join(fmt(r[c]) for c in cols) + " |" for r in rows]
    (out / "compare_qs_ns.md").write_text("\n".join(md) + "\n")
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")


def level_of(ds):
    """The one mesh level a data set was run at (its provenance), or raise."""
    levels = sorted(set(ds.provenance.get("level", [])))
    if len(levels) != 1:
        raise ValueError(f"data set {ds.name!r}: expected one mesh level in its provenance, found {levels}")
    return levels[0]


def compare_mesh_levels(coarse_path, fine_path, root):
    """Rows (one per case finished in both sets) and the summary dict of two NS data sets of the same
    grid at different mesh levels ((fine - coarse)/fine x 100); paths recorded relative to ``root``."""
    coarse, fine = Dataset.load(coarse_path), Dataset.load(fine_path)
    lc, lf = level_of(coarse), level_of(fine)
    if lc == lf:
        raise ValueError(f"both data sets are at level {lc!r}: nothing to compare")
    rows = []
    for cid, i, j in coarse.matched_cases(fine):
        r = {"case_id": cid, "aspect_ratio": float(fine.inputs["aspect_ratio"][j]),
             "k": float(fine.inputs["reduced_frequency"][j]), "Re": float(fine.inputs["Re"][j])}
        for q in QUANTITIES:
            a, b = float(coarse.outputs[q][i]), float(fine.outputs[q][j])
            r[f"{q}_{lc}"], r[f"{q}_{lf}"] = a, b
            r[f"{q}_diff_pct"] = (b - a) / b * 100.0
        for name, ds, k in (("cycle_change_CL", coarse, i), ("cycle_change_CL", fine, j)):
            r[f"{name}_{level_of(ds)}"] = float(ds.provenance[name][k])
        r[f"cells_{lc}"], r[f"cells_{lf}"] = int(coarse.provenance["cells"][i]), int(fine.provenance["cells"][j])
        rows.append(r)
    summary = {"coarse": relative_path(coarse_path, root), "fine": relative_path(fine_path, root),
               "coarse_level": lc, "fine_level": lf, "n_cases": len(rows), "by_quantity": {}, "by_k": {}}
    if rows:
        for q in QUANTITIES:
            d = np.array([r[f"{q}_diff_pct"] for r in rows])
            summary["by_quantity"][q] = {"mean_pct": float(d.mean()), "min_pct": float(d.min()),
                                         "max_pct": float(d.max())}
        for k in sorted({r["k"] for r in rows}):
            d = np.array([r["CL_diff_pct"] for r in rows if r["k"] == k])
            summary["by_k"][f"{k:g}"] = {"n": int(d.size), "CL_mean_pct": float(d.mean())}
    return rows, summary


def write_mesh_levels(rows, summary, out):
    """compare_mesh_levels.csv, .md and summary.json in ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if rows:
        with open(out / "compare_mesh_levels.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    lc, lf = summary["coarse_level"], summary["fine_level"]
    lines = [f"# NS data: {lc} vs {lf} mesh, point by point", "",
             f"`{summary['coarse']}` ({lc}) against `{summary['fine']}` ({lf}); written by "
             f"`runs/compare_mesh_levels.py`. diff = ({lf} - {lc})/{lf} x 100 (eq. 7 with the finer level "
             f"as the reference): positive where the {lc} mesh is low. {summary['n_cases']} cases finished "
             f"in both.", ""]
    if rows:
        lines += ["| quantity | mean | min | max |", "|---|---|---|---|"]
        lines += [f"| {q} | {v['mean_pct']:+.2f} % | {v['min_pct']:+.2f} % | {v['max_pct']:+.2f} % |"
                  for q, v in summary["by_quantity"].items()]
        lines += ["", "| case | AR | k | Re | <CL> " + lc + " | <CL> " + lf + " | diff | C_P,flap diff | "
                  "C_P,pitch diff | cycle change " + lf + " |", "|---|---|---|---|---|---|---|---|---|---|"]
        lines += [f"| {r['case_id']} | {r['aspect_ratio']:g} | {r['k']:g} | {r['Re']:.0f} | "
                  f"{r['CL_' + lc]:.4f} | {r['CL_' + lf]:.4f} | {r['CL_diff_pct']:+.2f} % | "
                  f"{r['CP_aero_flap_diff_pct']:+.2f} % | {r['CP_aero_pitch_diff_pct']:+.2f} % | "
                  f"{100 * r['cycle_change_CL_' + lf]:.2f} % |" for r in rows]
    (out / "compare_mesh_levels.md").write_text("\n".join(lines) + "\n")

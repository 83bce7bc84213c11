"""Two NS data sets of the same grid at different mesh levels, point by point: how much the coarser
level's <CL>, C_P,flap and C_P,pitch differ from the finer one's (the mesh error the surrogate trained
on the coarser set inherits).

Default: the NS database (medium) against the AR 2 cases rerun at the baseline level
(``runs/results/ns_database_ar2_baseline/``), after the mesh checks of the resolution study found the
medium level 5-7 % low at AR 2 (``runs/results/resolution_study/checks.md``).  The difference is the
eq. 7 form of Pohly et al. (2021) with the finer level as the reference: (fine - coarse)/fine x 100.
Only cases finished in both sets are compared, so a partial rerun gives a partial table.

Usage: python runs/compare_mesh_levels.py [--coarse CSV] [--fine CSV] [--out DIR]
Writes compare_mesh_levels.csv, compare_mesh_levels.md and summary.json under OUT
(default runs/results/compare_mesh_levels/).
"""

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from marsflap.campaign.run_outputs import relative_path  # noqa: E402
from marsflap.surrogate.dataset import Dataset

HERE = Path(__file__).resolve().parent
COARSE = HERE / "results" / "ns_database" / "navier_stokes.csv"
FINE = HERE / "results" / "ns_database_ar2_baseline" / "navier_stokes.csv"
OUT = HERE / "results" / "compare_mesh_levels"
QUANTITIES = ("CL", "CP_aero_flap", "CP_aero_pitch")


def level_of(ds):
    """The one mesh level a data set was run at (its provenance), or raise."""
    levels = sorted(set(ds.provenance.get("level", [])))
    if len(levels) != 1:
        raise ValueError(f"data set {ds.name!r}: expected one mesh level in its provenance, found {levels}")
    return levels[0]


def compare(coarse_path=COARSE, fine_path=FINE):
    """Rows (one per case finished in both sets) and the summary dict."""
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
    summary = {"coarse": relative_path(coarse_path, HERE.parent), "fine": relative_path(fine_path, HERE.parent),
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


def write(rows, summary, out):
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--coarse", default=str(COARSE))
    ap.add_argument("--fine", default=str(FINE))
    ap.add_argument("--out", default=str(OUT))
    a = ap.parse_args(argv)
    out = Path(a.out)
    rows, summary = compare(Path(a.coarse), Path(a.fine))
    write(rows, summary, out)
    for q, v in summary["by_quantity"].items():
        print(f"{q}: {summary['fine_level']} vs {summary['coarse_level']} mean {v['mean_pct']:+.2f} %, "
              f"range {v['min_pct']:+.2f} to {v['max_pct']:+.2f} % over {summary['n_cases']} cases")
    print(f"wrote {out / 'compare_mesh_levels.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

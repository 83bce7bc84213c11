"""Quasi-steady vs Navier-Stokes over (AR, k, Re): where the cheap model departs from NS.

Both data sets live on the same 5 x 5 x 5 grid (``marsflap.surrogate.grid``) with the same
(AR, k, Re) -> kinematics mapping, so they compare point by point (by ``case_id``).  For every NS
case available the table gives <CL>, C_P,flap and C_P,pitch of both and the eq. 7 difference of
Pohly et al. (2021), (y_NS - y_QS)/y_NS x 100; the summary gives the mean and max |difference| per
level of AR, k and Re, and a verdict per case (|diff| <= 10 %: 'quasi-steady good enough', the
paper's Fig. 6 tolerance).

Usage: python runs/compare_qs_ns.py [--ns runs/results/ns_database/navier_stokes.csv]
          [--qs <shipped quasi_steady.csv>] [--out runs/results/compare_qs_ns]
Writes compare_qs_ns.csv, compare_qs_ns.md, summary.json and compare_qs_ns.png under OUT.
"""

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from marsflap.campaign.run_outputs import relative_path  # noqa: E402
from marsflap.surrogate.dataset import Dataset
from marsflap.surrogate.registry import MODELS

HERE = Path(__file__).resolve().parent
NS = HERE / "results" / "ns_database" / "navier_stokes.csv"
QS = MODELS["quasi-steady"] / "quasi_steady.csv"
OUT = HERE / "results" / "compare_qs_ns"
QUANTITIES = ("CL", "CP_aero_flap", "CP_aero_pitch")
TOLERANCE_PCT = 10.0     # the paper's +-10 % band of Fig. 6


def eq7(ns, qs):
    """Eq. 7 of Pohly et al. (2021) with NS as the truth: (ns - qs)/ns x 100."""
    return (ns - qs) / ns * 100.0


def compare(ns_path=NS, qs_path=QS):
    """Rows (one per NS case present in both sets) and the summary dict."""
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
    summary = {"n_cases": len(rows), "n_grid": 125, "ns_dataset": relative_path(ns_path, HERE.parent),
               "ns_source": ns.source.get("label", ""), "qs_dataset": relative_path(qs_path, HERE.parent),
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


def write(rows, summary, out):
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
    plot(rows, summary, out / "compare_qs_ns.png")


def plot(rows, summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    ar = np.array([r["aspect_ratio"] for r in rows])
    k = np.array([r["k"] for r in rows])
    re = np.array([r["Re"] for r in rows])
    markers = {0.2: "o", 0.3: "v", 0.4: "s", 0.5: "D", 0.6: "^"}
    ax = axes[0]
    for kv in sorted(set(k)):
        m = k == kv
        sc = ax.scatter(re[m], [r["CL_diff_pct"] for r, mm in zip(rows, m) if mm], c=ar[m],
                        cmap="viridis", vmin=2, vmax=6, marker=markers.get(round(kv, 2), "x"),
                        label=f"k {kv:g}")
    ax.axhspan(-TOLERANCE_PCT, TOLERANCE_PCT, color="tab:green", alpha=0.15)
    ax.set_xscale("log")
    ax.set_xlabel("Re")
    ax.set_ylabel(r"$\langle C_L\rangle$: (NS - QS)/NS [%]")
    ax.legend(fontsize=7)
    fig.colorbar(sc, ax=ax, label="AR")
    for ax, q, lab in ((axes[1], "CL", r"$\langle C_L\rangle$"),
                       (axes[2], "CP_aero_flap", r"$C_{P,flap}$")):
        x = np.array([r[f"{q}_QS"] for r in rows])
        y = np.array([r[f"{q}_NS"] for r in rows])
        ax.scatter(x, y, c=ar, cmap="viridis", vmin=2, vmax=6, s=18)
        lim = [0, 1.05 * max(x.max(), y.max())]
        ax.plot(lim, lim, "k-", lw=0.8)
        ax.plot(lim, [v * 1.1 for v in lim], "k:", lw=0.6)
        ax.plot(lim, [v * 0.9 for v in lim], "k:", lw=0.6)
        ax.set_xlabel(f"{lab} quasi-steady")
        ax.set_ylabel(f"{lab} Navier-Stokes")
    fig.suptitle(f"Quasi-steady vs NS, {summary['n_cases']} of {summary['n_grid']} grid cases "
                 f"({summary['ns_source']})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--ns", default=str(NS))
    p.add_argument("--qs", default=str(QS))
    p.add_argument("--out", default=str(OUT))
    a = p.parse_args(argv)
    rows, summary = compare(a.ns, a.qs)
    write(rows, summary, Path(a.out))
    for q, s in summary["by_quantity"].items():
        print(f"{q}: mean |NS - QS|/NS {s['mean_abs_pct']:.1f} %, max {s['max_abs_pct']:.1f} %, "
              f"{s['n_within_tolerance']}/{summary['n_cases']} within {TOLERANCE_PCT:g} %")
    print(f"wrote {a.out}/compare_qs_ns.(csv|md|png), summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())

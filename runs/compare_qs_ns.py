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
import sys
from pathlib import Path

import numpy as np

from marsflap.campaign import ns_comparisons as nc
from marsflap.surrogate.registry import MODELS

HERE = Path(__file__).resolve().parent
NS = HERE / "results" / "ns_database" / "navier_stokes.csv"
QS = MODELS["quasi-steady"] / "quasi_steady.csv"
OUT = HERE / "results" / "compare_qs_ns"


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
    ax.axhspan(-nc.TOLERANCE_PCT, nc.TOLERANCE_PCT, color="tab:green", alpha=0.15)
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
    rows, summary = nc.compare_qs_ns(a.ns, a.qs, HERE.parent)
    nc.write_qs_ns(rows, summary, Path(a.out))
    plot(rows, summary, Path(a.out) / "compare_qs_ns.png")
    for q, s in summary["by_quantity"].items():
        print(f"{q}: mean |NS - QS|/NS {s['mean_abs_pct']:.1f} %, max {s['max_abs_pct']:.1f} %, "
              f"{s['n_within_tolerance']}/{summary['n_cases']} within {nc.TOLERANCE_PCT:g} %")
    print(f"wrote {a.out}/compare_qs_ns.(csv|md|png), summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())

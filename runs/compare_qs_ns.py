"""Quasi-steady vs Navier-Stokes over (AR, k, Re): where the cheap model departs from NS.

Both data sets live on the same 5 x 5 x 5 grid (``marsflap.surrogate.grid``) with the same
(AR, k, Re) -> kinematics mapping, so they compare point by point (by ``case_id``).  For every NS
case available the table gives <CL>, C_P,flap and C_P,pitch of both and the eq. 7 difference of
Pohly et al. (2021), (y_NS - y_QS)/y_NS x 100; the summary gives the mean and max |difference| per
level of AR, k and Re, and a verdict per case (|diff| <= 10 %: 'quasi-steady good enough', the
paper's Fig. 6 tolerance).

Writes compare_qs_ns.csv, compare_qs_ns.md, summary.json and compare_qs_ns.png under OUT.
"""

import argparse
import sys
from pathlib import Path

from marsflap.campaign import ns_comparisons as nc
from marsflap.campaign.study_plots import plot_qs_ns
from marsflap.surrogate.registry import MODELS

HERE = Path(__file__).resolve().parent
NS = HERE / "results" / "ns_database" / "navier_stokes.csv"
QS = MODELS["quasi-steady"] / "quasi_steady.csv"
OUT = HERE / "results" / "compare_qs_ns"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--ns", default=str(NS))
    p.add_argument("--qs", default=str(QS))
    p.add_argument("--out", default=str(OUT))
    a = p.parse_args(argv)
    rows, summary = nc.compare_qs_ns(a.ns, a.qs, HERE.parent)
    nc.write_qs_ns(rows, summary, Path(a.out))
    plot_qs_ns(rows, summary, Path(a.out) / "compare_qs_ns.png")
    for q, s in summary["by_quantity"].items():
        print(f"{q}: mean |NS - QS|/NS {s['mean_abs_pct']:.1f} %, max {s['max_abs_pct']:.1f} %, "
              f"{s['n_within_tolerance']}/{summary['n_cases']} within {nc.TOLERANCE_PCT:g} %")
    print(f"wrote {a.out}/compare_qs_ns.(csv|md|png), summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())

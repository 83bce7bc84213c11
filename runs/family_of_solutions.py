"""The family of solutions of Pohly et al. (2021), Fig. 5: wing span R, Reynolds number Re,
flapping frequency f and amplitude Phi against vehicle mass, 1 g to 1 kg, for AR 2, 4, 6 and
k 0.2, 0.6, on the full vehicle model (HoverVehicle: sizing + power + endurance).

The family is solved twice: through OpenMDAO's DOEDriver with a case list (one design per case,
recorded with SqliteRecorder, read back with CaseReader; a failed case is recorded and the DOE goes
on) and as one vectorised problem (num_nodes = all designs).  The script checks that both give the
same numbers and says which was faster.

Writes cases.sqlite, family.csv, summary.json and fig5_family.png under OUT.
"""

import argparse
import os
import sys

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.explore.design_plots import plot_family  # noqa: E402
from marsflap.explore.family import FAMILY_CSV_ORDER, RE_LIMIT, family_study  # noqa: E402
from marsflap.campaign.run_outputs import output_dir, write_csv, write_json  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=None, help="output folder (default out/family_of_solutions)")
    p.add_argument("--n-mass", type=int, default=30, help="log-spaced masses from 1 g to 1 kg (>= 2)")
    p.add_argument("--reduced", action="store_true", help="4 masses only (tests)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    if a.reduced:
        a.n_mass = 4
    if a.n_mass < 2:
        p.error(f"--n-mass = {a.n_mass} must be at least 2")
    return a


def main(argv=None):
    a = parse_args(argv)
    out = output_dir("family_of_solutions", a.out)
    fam, summary, worst = family_study(a.n_mass, out / "cases.sqlite", progress=not a.no_progress)
    ok = fam["success"]
    write_csv(out / "family.csv", fam, order=FAMILY_CSV_ORDER)
    write_json(out / "summary.json", summary)
    plot_family(fam, out / "fig5_family.png")
    print(f"{summary['cases']} designs: DOEDriver {summary['doe_wall_s']:.2f} s ({summary['doe_per_case_ms']:.1f} ms/case), "
          f"vectorised {summary['vectorised_wall_s']:.2f} s: the {summary['faster']} solve is "
          f"{summary['speed_ratio']:.1f}x faster")
    print(f"largest relative difference DOE vs vectorised: {worst:.2e}; {summary['failed']} failed case(s)")
    print(f"Re {summary['Re_range'][0]:.0f}-{summary['Re_range'][1]:.0f}, "
          f"{summary['designs_above_Re_limit']} design(s) above Re = {RE_LIMIT:g}")
    if ok.any() and not worst < 1e-8:
        print("ERROR: the DOE and the vectorised solve disagree", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Two NS data sets of the same grid at different mesh levels, point by point: how much the coarser
level's <CL>, C_P,flap and C_P,pitch differ from the finer one's (the mesh error the surrogate trained
on the coarser set inherits).

Default: the NS database (medium) against the AR 2 cases rerun at the baseline level
(``runs/results/ns_database_ar2_baseline/``), after the mesh checks of the resolution study found the
medium level 5-7 % low at AR 2 (``runs/results/resolution_study/checks.md``).  The difference is the
eq. 7 form of Pohly et al. (2021) with the finer level as the reference: (fine - coarse)/fine x 100.
Only cases finished in both sets are compared, so a partial rerun gives a partial table.

Writes compare_mesh_levels.csv, compare_mesh_levels.md and summary.json under OUT
(default runs/results/compare_mesh_levels/).
"""

import argparse
import sys
from pathlib import Path

from marsflap.campaign import ns_comparisons as nc

HERE = Path(__file__).resolve().parent
COARSE = HERE / "results" / "ns_database" / "navier_stokes.csv"
FINE = HERE / "results" / "ns_database_ar2_baseline" / "navier_stokes.csv"
OUT = HERE / "results" / "compare_mesh_levels"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--coarse", default=str(COARSE))
    ap.add_argument("--fine", default=str(FINE))
    ap.add_argument("--out", default=str(OUT))
    a = ap.parse_args(argv)
    out = Path(a.out)
    rows, summary = nc.compare_mesh_levels(Path(a.coarse), Path(a.fine), HERE.parent)
    nc.write_mesh_levels(rows, summary, out)
    for q, v in summary["by_quantity"].items():
        print(f"{q}: {summary['fine_level']} vs {summary['coarse_level']} mean {v['mean_pct']:+.2f} %, "
              f"range {v['min_pct']:+.2f} to {v['max_pct']:+.2f} % over {summary['n_cases']} cases")
    print(f"wrote {out / 'compare_mesh_levels.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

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
"""

import argparse
import json
import sys
from pathlib import Path

from marsflap.campaign import mesh_correction as mc
from marsflap.campaign.mesh_correction_plots import plot
from marsflap.campaign.mesh_correction_report import (apply_to_database, database_points, to_json, to_markdown,
                                                      window_check, write_cost_curve)

HERE = Path(__file__).resolve().parent
STUDIES = HERE / "results" / "resolution_study"
DATABASE = HERE / "results" / "ns_database"
OUT = HERE / "results" / "mesh_correction"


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
    data = to_json(result, db_rows, db_summary, checks, sensitivity, args.studies, args.database, HERE.parent)
    (args.out / "correction.json").write_text(json.dumps(data, indent=1, allow_nan=False) + "\n")
    md = to_markdown(result, db_summary, checks, sensitivity)
    (args.out / "correction.md").write_text(md)
    plot(result, args.out / "correction.png")
    print(md)
    print(write_cost_curve(args.studies, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

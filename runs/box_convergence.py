"""Grid convergence over the training box (issue 13, item 1): one table and the cost-versus-GCI curve.

The table and the records' ``resolution`` field are ``marsflap.campaign.resolution_report``
(``box_rows``, ``write_box_table``, ``attach_resolution``). Reads every resolution study recorded under runs/results/resolution_study/ (``summary.json`` with its
``grid_convergence`` entries, written by ``runs/resolution_study.py``, and the per-case records for the
cost) and writes runs/results/resolution_study/box_gci.{md,csv,png}:

* per design and mesh triple: the observed order, the convergence type and the GCI of <CL>, C_P,flap
  and C_P,pitch (Celik et al. 2008, Fs = 1.25, order bounded to [0.5, 2]; ``marsflap.campaign
  .grid_convergence``), and the cost of the finest level of the triple (cells x time steps, wall s);
* the figure: GCI of each quantity against the cost of its finest level, one line per design, with the
  2 % target drawn, so the level needed for 2 % (or how far it is out of reach) can be read off.

A triple whose changes grow ('diverging') or alternate ('oscillatory') has no asymptotic-range GCI; it
is listed and drawn hollow, not counted as converged.  Designs are the fixed-<CL> study designs (the
mass picks Re; <CL> over period 2 of 2, maxCo 1).

``--attach-to DIR`` also writes each uniform study's triples into the NS record at the same (AR, k, Re)
point under DIR/cases (the ``resolution`` field of the schema-2 record, issue 13 item 3: "the GCI, where
a case was run at more than one level"); the box corners and centre are grid points, so the v2 database
records there carry their grid convergence (``--commit`` commits the rewritten records).
"""

import sys
from pathlib import Path

from marsflap.campaign.resolution_report import attach_resolution, box_rows, write_box_table
from marsflap.campaign.study_plots import plot_box_convergence

REPO = Path(__file__).resolve().parents[1]
STUDIES = REPO / "runs" / "results" / "resolution_study"


def attach(rows, records_dir, root=STUDIES):
    return attach_resolution(rows, records_dir, root, REPO)


def main(argv=None, root=STUDIES):
    import argparse
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--attach-to", default=None, help="NS results folder whose records get the studies' GCI")
    p.add_argument("--commit", action="store_true", help="git-commit the records rewritten by --attach-to")
    a = p.parse_args(argv)
    rows = box_rows(root)
    if not rows:
        print(f"no study with three or more mesh levels under {root}")
        return 1
    write_box_table(rows, root)
    plot_box_convergence(rows, root)
    print((root / "box_gci.md").read_text())
    if a.attach_to:
        written = attach(rows, a.attach_to, root)
        print(f"grid convergence written into {len(written)} record(s) under {a.attach_to}")
        if a.commit and written:
            from _common import git_commit  # noqa: E402
            git_commit([str(p) for p in written], f"NS records: grid convergence of {len(written)} box "
                                                  "point(s) attached (runs/box_convergence.py --attach-to)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

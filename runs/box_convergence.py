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

Usage: python runs/box_convergence.py [--attach-to runs/results/ns_database_v2] [--commit]
"""

import sys
from pathlib import Path

from marsflap.campaign.resolution_report import BOX_QUANTITIES as QUANTITIES
from marsflap.campaign.resolution_report import GCI_TARGET as TARGET
from marsflap.campaign.resolution_report import attach_resolution, box_rows, write_box_table

REPO = Path(__file__).resolve().parents[1]
STUDIES = REPO / "runs" / "results" / "resolution_study"


def attach(rows, records_dir, root=STUDIES):
    return attach_resolution(rows, records_dir, root, REPO)


def _plot(rows, root):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    studies = sorted({r["study"] for r in rows})
    colours = {s: plt.cm.tab10(i % 10) for i, s in enumerate(studies)}
    for ax, (q, label) in zip(axes, QUANTITIES.items()):
        for s in studies:
            pts = [r for r in rows if r["study"] == s and r["quantity"] == q and r["cell_steps"]]
            if not pts:
                continue
            x = [r["cell_steps"] for r in pts]
            y = [100 * r["GCI_fine"] for r in pts]
            ax.plot(x, y, "-", color=colours[s], lw=1, label=s)
            for xi, yi, r in zip(x, y, pts):
                ax.plot(xi, yi, "o", color=colours[s],
                        mfc=colours[s] if r["converges"] == "monotone" else "none")
        ax.axhline(100 * TARGET, color="k", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost of the finest level of the triple (cells x time steps)")
        ax.set_title(f"GCI of {label}")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("GCI of the finest level [%] (hollow: not monotone)")
    axes[-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(root / "box_gci.png", dpi=110)
    plt.close(fig)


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
    _plot(rows, root)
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

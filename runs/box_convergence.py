"""Grid convergence over the training box (issue 13, item 1): one table and the cost-versus-GCI curve.

Reads every resolution study recorded under runs/results/resolution_study/ (``summary.json`` with its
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

import csv
import json
import sys
from pathlib import Path


from marsflap.campaign.run_outputs import relative_path  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
STUDIES = REPO / "runs" / "results" / "resolution_study"
QUANTITIES = {"CL_mean": "<CL>", "CP_aero_flap": "C_P,flap", "CP_aero_pitch": "C_P,pitch"}
TARGET = 0.02


def _cost(folder, level):
    """(cells x steps, wall s) of the uniform mesh case of ``level`` in a study folder, from its record."""
    from marsflap.campaign.records import flat_results, read_record

    path = folder / "cases" / f"mesh_{level}_Co1_P2.json"
    if not path.exists():
        return None, None
    rec = flat_results(read_record(path))        # schema 2 or a legacy record
    return rec["cells"] * rec["n_steps"], rec["wall_s"]


def box_rows(root=STUDIES):
    rows = []
    for path in sorted(Path(root).glob("*/summary.json")):
        s = json.loads(path.read_text())
        d = s["design"]
        for g in s.get("grid_convergence") or []:
            cell_steps, wall = _cost(path.parent, g["levels"][0])
            for q in QUANTITIES:
                if q not in g:
                    continue
                e = g[q]
                rows.append({"study": path.parent.name, "aspect_ratio": d["aspect_ratio"], "k": d["k"],
                             "Re": d["Re"], "levels": "/".join(g["levels"]), "quantity": q,
                             "fine": e["phi"][0], "medium": e["phi"][1], "coarse": e["phi"][2],
                             "p_observed": e["p_observed"], "converges": e["converges"],
                             "phi_ext": e["phi_ext"], "GCI_fine": e["GCI_fine"],
                             "cell_steps": cell_steps, "wall_s": wall})
    return rows


def write(rows, root=STUDIES):
    """box_gci.{csv,md,png} in ``root``."""
    fields = list(rows[0])
    with open(root / "box_gci.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    lines = ["# Grid convergence over the training box", "",
             "Written by `runs/box_convergence.py` from the recorded resolution studies (fixed <CL> = 1 "
             "designs, <CL> over period 2 of 2, maxCo 1, 2 ranks on a shared 2-core machine). GCI of the "
             "finest level of each triple (Celik et al. 2008, Fs 1.25, observed order bounded to [0.5, 2]); "
             "levels coarse/medium/baseline/fine/extra-fine = 6/8/10/13/17 cells per mean chord. "
             "'diverging' or 'oscillatory' triples are outside the asymptotic range: their GCI is indicative "
             "only.", "",
             "| study | AR | k | Re | levels (fine/medium/coarse) | quantity | values | p | convergence | "
             "GCI | finest-level cost (cell-steps, wall s) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        p = "–" if r["p_observed"] is None else f"{r['p_observed']:.2f}"
        cost = "" if r["cell_steps"] is None else f"{r['cell_steps'] / 1e6:.0f} M, {r['wall_s']:.0f} s"
        lines.append(f"| {r['study']} | {r['aspect_ratio']:g} | {r['k']:g} | {r['Re']:.0f} | {r['levels']} | "
                     f"{QUANTITIES[r['quantity']]} | {r['fine']:.4f}, {r['medium']:.4f}, {r['coarse']:.4f} | "
                     f"{p} | {r['converges']} | {100 * r['GCI_fine']:.1f} % | {cost} |")
    ok = [r for r in rows if r["GCI_fine"] <= TARGET and r["converges"] == "monotone"]
    finest = {}
    for r in rows:                      # triples are listed coarse to fine: the last one is the finest
        finest[(r["study"], r["quantity"])] = r
    met = sum(1 for r in finest.values() if r["GCI_fine"] <= TARGET and r["converges"] == "monotone")
    lines += ["", f"At the finest triple of each study, {met} of {len(finest)} (study, quantity) pairs meet "
              f"GCI <= 2 % with monotone convergence; {len(ok)} of {len(rows)} triples in all.", ""]
    (root / "box_gci.md").write_text("\n".join(lines))
    _plot(rows, root)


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


def _same_point(a, b, rel=1e-3):
    return all(abs(a[k] - b[k]) <= rel * abs(b[k]) for k in b)


def attach(rows, records_dir, root=STUDIES):
    """Write the triples of every uniform study (not the ``_edges`` ones, a different refinement) into the
    record under ``records_dir``/cases at the same (AR, k, Re) (within 0.1 %: the centre study ran at
    Re 1225, the grid point is 1224.74).  Returns the rewritten record paths."""
    from marsflap.campaign.records import read_record, write_record

    by_study = {}
    for r in rows:
        if not r["study"].endswith("_edges"):
            by_study.setdefault(r["study"], []).append(r)
    written = []
    for path in sorted((Path(records_dir) / "cases").glob("*.json")):
        rec = read_record(path)
        pt = rec["point"]
        if not {"aspect_ratio", "reduced_frequency", "Re"} <= set(pt):
            continue
        for study, triples in by_study.items():
            t0 = triples[0]
            if not _same_point({"aspect_ratio": pt["aspect_ratio"], "k": pt["reduced_frequency"], "Re": pt["Re"]},
                               {"aspect_ratio": t0["aspect_ratio"], "k": t0["k"], "Re": t0["Re"]}):
                continue
            res = {"source": relative_path(Path(root, study), REPO),
                   "note": (f"resolution study at AR {t0['aspect_ratio']:g}, k {t0['k']:g}, Re {t0['Re']:g} (a "
                            "fixed-<CL> design with the same AR, k, Re): means over period 2 of 2, maxCo 1; GCI "
                            "of the finest level of each triple (Celik et al. 2008, Fs 1.25); 'oscillatory' and "
                            "'diverging' triples are outside the asymptotic range. See box_gci.md"),
                   "triples": [{"levels": r["levels"].split("/"), "quantity": r["quantity"],
                                "values": [r["fine"], r["medium"], r["coarse"]], "p_observed": r["p_observed"],
                                "converges": r["converges"], "phi_ext": r["phi_ext"], "GCI_fine": r["GCI_fine"]}
                               for r in triples]}
            if rec.get("resolution") != res:
                rec["resolution"] = res
                write_record(path, rec)
                written.append(path)
    return written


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
    write(rows, root)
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

"""A Fig. 7a analogue (Pohly et al. 2021, section 3.3): C_L(t) over a cycle for the 1, 10, 100 and
1000 g vehicles at AR 4, k 0.2, the phase-resolved surrogate against Navier-Stokes.

The rows and tables are ``marsflap.campaign.lift_histories``.  Each design is sized with ``--surrogate`` (the shipped model by default); its lift history over one
period comes from the phase model of ``--phase-surrogate`` (:mod:`marsflap.surrogate.phase_model`:
Fourier series of C_L(tau); the title names its data and fidelity) and, where a record of the same
design with phase-binned histories exists under ``--records`` (the v2 Table 3 runs,
``runs/results/fig6_ns_v2/cases``), the NS phase-bin means over the averaged periods.  The table
gives <CL> of both and the rms difference of the histories (bin means of the series against the NS
bins) over the amplitude of the NS history.

Usage: python runs/fig7a_lift_histories.py [--phase-surrogate default] [--records DIR]
          [--mesh-correction runs/results/mesh_correction/correction.json]
          [--out out/fig7a_lift_histories] [--docs]
Writes fig7a_lift_histories.png, .csv and .md to OUT (and the PNG to docs/figures with --docs).
"""

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from marsflap.campaign.lift_histories import ASPECT_RATIO, K, histories, write_tables  # noqa: E402
from marsflap.campaign.run_outputs import save_figure  # noqa: E402

HERE = Path(__file__).resolve().parent
RECORDS = HERE / "results" / "fig6_ns_v2" / "cases"
DOCS = HERE.parent / "docs" / "figures"


def plot(rows, label, path, docs_dir=None, ns_label="medium mesh"):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, col in zip(rows, colours):
        ax.plot(row["tau"], row["CL_surrogate"], color=col, label=f"{row['mass_g']:g} g, surrogate")
        if row["ns"] is not None:
            ax.plot(row["ns"]["phase"], row["ns"]["CL"], "o", ms=3, color=col,
                    label=f"{row['mass_g']:g} g, NS ({ns_label})")
    ax.set_xlabel("t / T")
    ax.set_ylabel("C_L (one wing, on 0.5 rho U_ref^2 S)")
    pending = [f"{r['mass_g']:g} g" for r in rows if r["ns"] is None]
    ax.set_title(f"C_L over a cycle, AR {ASPECT_RATIO:g}, k {K:g}\nsurrogate: {label}"
                 + (f"\nNS pending for {', '.join(pending)}" if pending else ""), fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    save_figure(fig, path, docs_dir)


def main(argv=None):
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument("--phase-surrogate", default="default")
    ap_.add_argument("--mesh-correction", default=None,
                     help="correction.json: scale the NS histories by r_CL (compare with a corrected model)")
    ap_.add_argument("--surrogate", default="default")
    ap_.add_argument("--records", default=str(RECORDS))
    ap_.add_argument("--out", default="out/fig7a_lift_histories")
    ap_.add_argument("--docs", action="store_true", help="also write the PNG to docs/figures")
    args = ap_.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, label = histories(args.phase_surrogate, args.records, args.surrogate,
                            mesh_correction=args.mesh_correction)
    ns_label = "medium mesh x mesh correction" if args.mesh_correction else "medium mesh"
    plot(rows, label, out / "fig7a_lift_histories.png", DOCS if args.docs else None, ns_label)
    write_tables(rows, label, out, ns_label)
    print((out / "fig7a_lift_histories.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())

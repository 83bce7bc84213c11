"""A Fig. 7a analogue (Pohly et al. 2021, section 3.3): C_L(t) over a cycle for the 1, 10, 100 and
1000 g vehicles at AR 4, k 0.2, the phase-resolved surrogate against Navier-Stokes.

The rows and tables are ``marsflap.campaign.lift_histories``.  Each design is sized with ``--surrogate`` (the shipped model by default); its lift history over one
period comes from the phase model of ``--phase-surrogate`` (:mod:`marsflap.surrogate.phase_model`:
Fourier series of C_L(tau); the title names its data and fidelity) and, where a record of the same
design with phase-binned histories exists under ``--records`` (the Table 3 runs at the v3 settings,
``runs/results/fig6_ns_v3/cases``, by default scaled by the v3 mesh correction as the default model's
training histories were), the NS phase-bin means over the averaged periods.  The table
gives <CL> of both and the rms difference of the histories (bin means of the series against the NS
bins) over the amplitude of the NS history.

Writes fig7a_lift_histories.png, .csv and .md to OUT (and the PNG to docs/figures with --docs).
"""

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.lift_histories import histories, write_tables  # noqa: E402
from marsflap.campaign.study_plots import plot_lift_histories as plot  # noqa: E402

HERE = Path(__file__).resolve().parent
RECORDS = HERE / "results" / "fig6_ns_v3" / "cases"
CORRECTION = HERE / "results" / "mesh_correction_v3" / "correction.json"
DOCS = HERE.parent / "docs" / "figures"


def main(argv=None):
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument("--phase-surrogate", default="default")
    ap_.add_argument("--mesh-correction", default=str(CORRECTION),
                     help="correction.json: scale the NS histories by r_CL (compare with a corrected model; "
                          "default the v3 one; 'none': the medium-mesh histories as they are)")
    ap_.add_argument("--surrogate", default="default")
    ap_.add_argument("--records", default=str(RECORDS))
    ap_.add_argument("--out", default="out/fig7a_lift_histories")
    ap_.add_argument("--docs", action="store_true", help="also write the PNG to docs/figures")
    args = ap_.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    correction = None if args.mesh_correction == "none" else args.mesh_correction
    rows, label = histories(args.phase_surrogate, args.records, args.surrogate, mesh_correction=correction)
    ns_label = (f"{Path(args.records).parent.name}, "
                + ("medium mesh x mesh correction" if correction else "medium mesh"))
    plot(rows, label, out / "fig7a_lift_histories.png", DOCS if args.docs else None, ns_label)
    write_tables(rows, label, out, ns_label)
    print((out / "fig7a_lift_histories.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())

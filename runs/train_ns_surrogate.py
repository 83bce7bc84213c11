"""Train the <CL> and aerodynamic power networks on the Navier-Stokes data set (Pohly et al. 2021,
section 2.4.1: 3-64-64-1, 100/25 split by case with a fixed seed) and report the eq. 7 errors on
the held-out cases next to the paper's (8.8 % max, 0.14 % min, 2.5 % mean).

The split is the full grid's (``marsflap.campaign.database.dataset_from_records``): a partial set
keeps the held-out cases it has.  ``--install`` writes the model into the package
(``src/marsflap/surrogate/data/navier_stokes``, registered as 'navier-stokes') and is refused
unless the data set is complete (125 cases); otherwise the model goes to ``--out`` and can be
selected by its path (``HoverSizing(surrogate='out/ns_surrogate')``).  The shipped default is not
switched here.

``--averaging`` picks the window of the means: 'periods-2-n' (default: the data set CSV as given,
periods 2..n, the periodic state; installs as 'navier-stokes') or 'first-two-periods' (the paper's
eq. 2: the data set is rebuilt from the per-case records beside the CSV, ``cases/*.json``, with
their ``CL_first_two_periods``; <CL> only, the power coefficients were not recorded for that window;
installs as 'navier-stokes-first-two-periods').

``--mesh-correction FILE`` (issue 13, the multi-fidelity route): every output is multiplied by the
mesh correction r(AR, k, Re) of ``runs/mesh_correction.py`` (``correction.json``) before training,
and the model is labelled so.  ``--phase`` also trains the phase-resolved model (C_L, C_M,flap,
C_M,pitch over the cycle, :mod:`marsflap.surrogate.phase_model`) from the per-case records beside the
data set that hold phase-binned histories (the v2 records), corrected the same way with
``--mesh-correction``; it is what ``power_model='eq16-18'`` needs.  ``--install`` with both installs
the v2 model ('navier-stokes-v2', ``src/marsflap/surrogate/data/navier_stokes_v2``; from the complete
v2 database only), or with ``--install-as navier-stokes-v3`` the v3 model (the same database times the
correction refit with the interior ladders of issue 19, ``src/marsflap/surrogate/data/navier_stokes_v3``).

``--phase-only`` adds the phase-resolved model to a directory that already has the networks of the
means (their files stay untouched): with ``--install`` and no correction, to the medium model
'navier-stokes', trained from the v2 records (whose means reproduce the v1 medium records to
round-off), so that ``power_model='eq16-18'`` works with the medium model too.
"""

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.database import AVERAGING  # noqa: E402
from marsflap.campaign.ns_training import train_ns_surrogate  # noqa: E402

HERE = Path(__file__).resolve().parent
DATASET = HERE / "results" / "ns_database" / "navier_stokes.csv"


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", default=str(DATASET), help="NS data set CSV (or JSON)")
    p.add_argument("--out", default="out/ns_surrogate", help="model directory (without --install)")
    p.add_argument("--install", action="store_true",
                   help="write into the package as 'navier-stokes' (complete data set only)")
    p.add_argument("--members", type=int, default=5, help="ensemble members per output")
    p.add_argument("--adam-steps", type=int, default=1500)
    p.add_argument("--lbfgs-steps", type=int, default=300)
    p.add_argument("--record", default=None, help="also write metrics.json/.md here")
    p.add_argument("--averaging", default="periods-2-n", choices=sorted(AVERAGING),
                   help="window of the means (default periods-2-n; first-two-periods: the paper's eq. 2)")
    p.add_argument("--mesh-correction", default=None, help="correction.json of runs/mesh_correction.py")
    p.add_argument("--phase", action="store_true", help="also train the phase-resolved model from the records")
    p.add_argument("--install-as", default="navier-stokes-v2", choices=("navier-stokes-v2", "navier-stokes-v3"),
                   help="registered name a corrected model (--mesh-correction --phase --install) installs as "
                        "(default navier-stokes-v2; navier-stokes-v3: the correction refit with the interior ladders)")
    p.add_argument("--phase-only", action="store_true",
                   help="train only the phase-resolved model (implies --phase) and add it to the model directory, "
                        "keeping its networks of the means; with --install and without --mesh-correction: the "
                        "medium model 'navier-stokes' (its means equal the v2 records' to round-off)")
    p.add_argument("--no-progress", action="store_true")
    return p.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    try:
        out, summary, md, stem = train_ns_surrogate(a, HERE.parent)
    except ValueError as exc:
        raise SystemExit(str(exc))
    (out / f"{stem}training_summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    (out / f"{stem}metrics.md").write_text(md)
    if a.record:
        rec = Path(a.record)
        rec.mkdir(parents=True, exist_ok=True)
        (rec / f"{stem}metrics.json").write_text(json.dumps(summary, indent=1) + "\n")
        (rec / f"{stem}metrics.md").write_text(md)
    print(md)
    print(f"model written to {out}" + ("" if a.install else
          f" (select it with surrogate='{out}'; not registered: the data set is "
          f"{'complete' if summary['complete'] else 'partial'})"))
    return 0

if __name__ == "__main__":
    sys.exit(main())

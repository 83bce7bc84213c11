"""Verify the paper's 10 g / AR 4 / k 0.2 Mars vehicle with OpenFOAM (Pohly et al. 2021, Fig. 6-7).

The problem holds the sizing group (surrogate <CL>, Newton-solved 2<L> = W) and the
NavierStokesVerification component fed by its outputs, at the resolution level the resolution
study chose (runs/results/resolution_study/summary.json; the default level if it has not chosen).
Prints <CL> surrogate vs Navier-Stokes and 2<L>_NS/W, writes the lift history and a chordwise
flow slice (spanwise vorticity and Q at mid-stroke of the last period) as PNG.

Cases and pictures go to OUT; the numbers to runs/results/verify_design/.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.design_verification import verification_problem, verification_record  # noqa: E402
from _common import chosen_level  # noqa: E402
from marsflap.cfd.settings import LEVELS  # noqa: E402
from marsflap.cfd.plots import plot_flow_slice, plot_lift_history  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "verify_design"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/verify_design")
    ap.add_argument("--level", default=None, choices=list(LEVELS))
    ap.add_argument("--n-periods", type=int, default=4)
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--mass", type=float, default=0.01, help="kg")
    ap.add_argument("--aspect-ratio", type=float, default=4.0)
    ap.add_argument("--k", type=float, default=0.2)
    ap.add_argument("--surrogate", default="default", help="model name or directory that sizes the design")
    ap.add_argument("--results", default=str(RESULTS), help="folder of the recorded numbers and pictures")
    args = ap.parse_args(argv)
    results = Path(args.results).resolve()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    level = args.level or chosen_level()
    print(f"level {level}; cases and pictures in {out}; numbers in {results}", flush=True)
    prob = verification_problem(level, args.n_periods, args.n_procs, out / "cases", args.mass,
                 args.aspect_ratio, args.k, args.surrogate)
    t0 = time.time()
    prob.run_model()
    wall = time.time() - t0
    row, case = verification_record(prob, args.surrogate, level, args.n_periods, args.n_procs)
    row.update(mass_kg=args.mass, aspect_ratio=args.aspect_ratio, k=args.k, this_call_wall_s=wall, case=case.name)
    print(f"<CL> surrogate {row['CL_surrogate']:.4f}  vs  NS {row['CL_NS']:.4f} "
          f"(eq. 7 difference {row['CL_diff_pct_eq7']:+.1f} %)")
    print(f"2<L>_NS / W = {row['lift_to_weight_NS']:.4f}   (per-period <CL> "
          f"{[round(x, 4) for x in row['CL_per_period']]}, last-period change "
          f"{100 * row['cycle_change_CL']:.2f} %)")
    print(f"C_P aero NS: flap {row['CP_aero_flap_NS']:.3f}, pitch {row['CP_aero_pitch_NS']:.3f}; "
          f"{row['cells']} cells, {row['steps_per_period']:.0f} steps/period, "
          f"case wall {row['case_wall_s']:.0f} s on {args.n_procs} rank(s)")
    lift_png = plot_lift_history(case, out / "lift_history.png",
                                 title=f"{args.mass * 1e3:g} g, AR {args.aspect_ratio:g}, "
                                       f"k {args.k:g}, Re {row['Re']:.0f} ({level} mesh)",
                                 cl_reference=row["CL_surrogate"])
    results.mkdir(parents=True, exist_ok=True)
    plot_lift_history(case, results / "lift_history.png",
                      title=f"{args.mass * 1e3:g} g, AR {args.aspect_ratio:g}, k {args.k:g}, "
                            f"Re {row['Re']:.0f} ({level} mesh)", cl_reference=row["CL_surrogate"])
    written = [lift_png]
    try:
        tname = plot_flow_slice(case, out / "flow_slice.png")
        plot_flow_slice(case, results / "flow_slice.png", time_name=tname)
        row["flow_slice_time_s"] = float(tname)
        written.append(out / "flow_slice.png")
    except (FileNotFoundError, OSError, subprocess.CalledProcessError) as exc:
        print(f"no flow picture: {exc}")
    (results / "result.json").write_text(json.dumps(row, indent=1, default=float))
    print(f"wrote {', '.join(map(str, written))} and {results / 'result.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

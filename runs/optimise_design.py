"""Gradient-based design of a Mars hover vehicle of given mass (beyond Pohly et al. 2021, which left
optimisation for later work), checked against a brute-force grid of the same model.

(a) minimise the mean specific power <P*> (eq. 19) over AR and k (and, with --free-mach, the tip
    Mach number M_max of eq. 8, in [0.02, 0.1]: the paper's limit as its upper bound);
(b) maximise the flight time (eq. 21) for a required payload over AR, k and the battery fraction mu
    (and M_max with --free-mach);
subject to Re <= 10 000 (insect regime, section 3.1), Phi <= 90 deg, the surrogates' training
domain and, with --max-local-mach M, the cycle-maximum Mach number over the wing (flap and pitch
velocity together; eq. 8 bounds only the tip) <= M.  Drivers: ScipyOptimizeDriver SLSQP and IPOPT through casadi, both on OpenMDAO's analytic
total derivatives through the Newton-solved sizing.  Then the Pareto front of payload vs flight
time (problem (b) at a sweep of required payloads) over the cloud of grid designs x battery
fractions, and one analytic compute_totals of the flight time w.r.t. (AR, k) against central
finite differences.

Writes summary.json, pareto.csv, pareto.png and landscape.png under OUT (default out/optimise_design).
Exits 1 if an optimum and the grid disagree.

--kinematics (issue 22, item 3): the three problems of explore.optimisation_study.kinematics_optimisation_study
(min <P*> rigid and flexible, max flight time at the payload) over (AR, k, A, delta, M_tip) at --masses against
the paper's kinematics; writes summary.json, table.csv, table.md and kinematics_gains.png.
"""

import argparse
import os
import sys

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.cli_arguments import parse_mass  # noqa: E402
from marsflap.explore.design_plots import plot_landscape, plot_pareto  # noqa: E402
from marsflap.explore.optimisation_study import (kinematics_optimisation_study, optimisation_study,  # noqa: E402
                                                 write_kinematics_outputs)
from marsflap.campaign.run_outputs import machine_info, output_dir, write_csv, write_json  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--mass", type=parse_mass, default=1.0, help="vehicle mass with units (default 1kg)")
    p.add_argument("--payload-fraction", type=float, default=0.3, help="required payload / m for (b), in [0, 1)")
    p.add_argument("--free-mach", action="store_true", help="also choose M_max in [0.02, 0.1]")
    p.add_argument("--max-local-mach", type=float, default=None,
                   help="constrain the cycle-maximum Mach number over the wing (flap + pitch) to at most this")
    p.add_argument("--inertia", choices=("paper", "rigid-body"), default="paper",
                   help="inertial power model (default: the paper's)")
    p.add_argument("--driver", choices=("both", "SLSQP", "IPOPT"), default="both")
    p.add_argument("--grid", type=int, default=41, help="brute-force levels of AR and of k (>= 3)")
    p.add_argument("--pareto-points", type=int, default=9, help="required payloads on the front (>= 2)")
    p.add_argument("--reduced", action="store_true", help="grid 9, 3 Pareto points (tests)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--kinematics", action="store_true", help="issue 22: also choose A and delta (five-input model)")
    p.add_argument("--masses", type=lambda t: [parse_mass(v) for v in t.split(",")], default=[1e-3, 1e-2, 0.1, 1.0],
                   help="with --kinematics: comma-separated masses (default 1g,10g,100g,1kg)")
    p.add_argument("--surrogate", default="quasi-steady-kinematics", help="with --kinematics: a five-input model")
    p.add_argument("--span-factor", type=float, default=1.5, help="with --kinematics: span limit / the paper design's")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    if a.reduced:
        a.grid, a.pareto_points = 9, 3
    if not 0.0 <= a.payload_fraction < 1.0:
        p.error(f"--payload-fraction = {a.payload_fraction:g} is outside [0, 1)")
    if a.max_local_mach is not None and not (np.isfinite(a.max_local_mach) and 0.0 < a.max_local_mach < 1.0):
        p.error(f"--max-local-mach = {a.max_local_mach:g} must be a finite number in (0, 1)")
    if a.grid < 3 or a.pareto_points < 2:
        p.error("--grid must be >= 3 and --pareto-points >= 2")
    return a


def main(argv=None):
    a = parse_args(argv)
    out = output_dir("optimise_design", a.out)
    if a.kinematics:
        study = kinematics_optimisation_study(
            a.masses, a.surrogate, a.payload_fraction, 0.3 if a.max_local_mach is None else a.max_local_mach,
            a.span_factor, drivers=("SLSQP", "IPOPT") if a.driver == "both" else (a.driver,),
            grid=(3, 3, 3, 3) if a.reduced else (5, 3, 5, 5), progress=not a.no_progress)
        study["settings"]["machine"] = machine_info()
        print("\n".join(str(p) for p in write_kinematics_outputs(study, out)))
        return 0 if all(r["success"] and r["grid_agrees"] for r in study["rows"]) else 1
    m = a.mass
    summary, front, plots, all_agree = optimisation_study(
        m, a.payload_fraction, a.free_mach, a.max_local_mach, a.inertia, a.driver, a.grid, a.pareto_points,
        progress=not a.no_progress, machine=machine_info())
    front_ok = all(c["success"] and c["relative_gain_over_grid"] >= -1e-6 for c in summary["pareto_front"])
    write_csv(out / "pareto.csv", {k: [r[k] for r in front] for k in
                                   ("payload_fraction_required", "payload_kg", "flight_time_min", "battery_fraction",
                                    "aspect_ratio", "reduced_frequency", "mach_max", "P_total_W", "success")})
    title = f"m = {m * 1e3:g} g on Mars{' (M_max free)' if a.free_mach else ', M_max = 0.1'}"
    plot_pareto(*plots["cloud"], front, out / "pareto.png", title)
    plot_landscape(plots["grid_sp"], summary["problems"]["specific_power"]["optima"], plots["best_sp"],
                   out / "landscape.png", title + ": <P*> over the training domain")
    write_json(out / "summary.json", summary)
    tc = summary["total_derivative_check"]
    print(f"compute_totals of flight_time w.r.t. (AR, k): {tc['analytic_s'] * 1e3:.1f} ms analytic vs "
          f"{tc['central_fd_s'] * 1e3:.1f} ms central FD, largest difference {tc['max_relative_difference']:.1e} "
          f"(relative to the gradient)")
    print(f"Pareto front: {len(front)} points, {'all at least as good as the grid' if front_ok else 'WORSE than the grid'}")
    if not all_agree:
        print("ERROR: an optimum disagrees with the brute-force grid", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

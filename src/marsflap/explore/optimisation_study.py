"""Gradient-based design of a Mars hover vehicle of given mass, checked against a brute-force grid of
the same model (``runs/optimise_design.py`` writes and draws :func:`optimisation_study`'s results):
(a) minimum specific power <P*> (eq. 19) over AR, k (and the tip Mach number); (b) maximum flight time
(eq. 21) for a required payload over AR, k and the battery fraction; the Pareto front of payload vs
flight time against the cloud of grid designs x battery fractions; one analytic compute_totals against
central finite differences.
"""

from __future__ import annotations

import numpy as np

from marsflap.physics.power import BATTERY_SPECIFIC_ENERGY_DEFAULT, flight_time

from .design_limits import MACH_LIMIT_DEFAULT, MACH_MIN_DEFAULT, RE_MAX_DEFAULT
from .grid_check import brute_force, compare_with_grid
from .optimise import build_design_problem, finite_difference_check, non_dominated, pareto_front, run_design

#: the free tip Mach number's bounds; the grid takes the lowest feasible M in them at each (AR, k)
MACH_BOUNDS_FREE = (MACH_MIN_DEFAULT, MACH_LIMIT_DEFAULT)


def optimisation_study(mass, payload_fraction=0.3, free_mach=False, max_local_mach=None, inertia="paper",
                       driver="both", grid_levels=41, pareto_points=9, progress=True, machine=None):
    """Run both problems, their grid checks and the Pareto front; returns ``(summary, front, plot_data,
    all_agree)``: the summary dict, the front's rows, {'grid_sp', 'best_sp', 'cloud': (payload, flight
    time, non-dominated mask)} for the figures, and whether every optimum agrees with its grid."""
    m = mass
    drivers = ("SLSQP", "IPOPT") if driver == "both" else (driver,)
    mach_levels = MACH_BOUNDS_FREE if free_mach else (0.1,)
    summary = {"mass_kg": m, "free_mach": free_mach, "payload_fraction_required": payload_fraction,
               "re_max": RE_MAX_DEFAULT, "phi_max_deg": 90.0, "grid_levels": grid_levels,
               "mach_levels_grid": list(mach_levels), "max_local_mach": max_local_mach, "inertia": inertia,
               "machine": machine, "problems": {}}
    extra = dict(max_local_mach=max_local_mach, inertia=inertia)
    all_agree = True
    grids = {}
    for objective, payload in (("specific_power", None), ("flight_time", payload_fraction * m)):
        best, grid, grid_s = brute_force(m, objective, payload, n_ar=grid_levels, n_k=grid_levels,
                                         **({"mach_bounds": MACH_BOUNDS_FREE} if free_mach else {}), **extra)
        grids[objective] = (best, grid)
        entry = {"grid_best": {k: v for k, v in best.items()}, "grid_wall_s": grid_s, "grid_points": len(grid["Re"]),
                 "optima": {}}
        for drv in drivers:
            design = build_design_problem(m, objective, payload=payload, free_mach=free_mach, driver=drv, **extra)
            res = run_design(design)
            cmp = compare_with_grid(res, best, objective)
            all_agree &= cmp["agree"] and res["success"]
            res["comparison_with_grid"] = cmp
            entry["optima"][drv] = res
            if objective == "flight_time" and drv == drivers[0]:
                summary["total_derivative_check"] = finite_difference_check(design.problem)
            print(f"({'a' if objective == 'specific_power' else 'b'}) {objective:15s} {drv:5s}: AR {res['aspect_ratio']:.4f} "
                  f"k {res['reduced_frequency']:.4f} M {res['mach_max']:.4f} M_local {res['local_mach_max']:.4f} mu {res['battery_fraction']:.4f} -> "
                  f"P* {res['P_specific_W_per_kg']:.5g} W/kg, t_f {res['flight_time_min']:.5g} min, Re {res['Re']:.0f} "
                  f"[{res['wall_s']:.2f} s, {res['model_evals']} model / {res['deriv_evals']} derivative evaluations]; "
                  f"grid best AR {best['aspect_ratio']:.3f} k {best['reduced_frequency']:.3f}: "
                  f"{'agree' if cmp['agree'] else 'DISAGREE'} (objective {cmp['relative_difference']:+.2e} relative)")
        summary["problems"][objective] = entry
    # Pareto front: payload vs flight time
    fracs = np.linspace(0.0, 0.9, pareto_points)
    front = pareto_front(m, fracs, free_mach=free_mach, driver=drivers[0], progress=progress, **extra)
    best_sp, grid_sp = grids["specific_power"]
    feas = grid_sp["feasible"]
    mus = np.linspace(0.0, 1.0, 41)
    P = grid_sp["P_total_W"][feas]
    cloud_mu = np.repeat(mus[None, :], len(P), axis=0).ravel()
    cloud_P = np.repeat(P[:, None], len(mus), axis=1).ravel()
    cloud_tf = flight_time(cloud_P, m, cloud_mu, BATTERY_SPECIFIC_ENERGY_DEFAULT) / 60.0    # eq. 21, min
    cloud_payload = (1.0 - cloud_mu) * m
    nd = non_dominated(cloud_payload, cloud_tf)
    # each front point vs the best grid design at the same payload (mu = 1 - payload/m)
    front_check = []
    for r in front:
        tf_grid = float(np.max(flight_time(P, m, 1.0 - r["payload_fraction_required"], BATTERY_SPECIFIC_ENERGY_DEFAULT)) / 60.0)
        front_check.append({"payload_kg": r["payload_kg"], "flight_time_min": r["flight_time_min"],
                            "grid_best_flight_time_min": tf_grid,
                            "relative_gain_over_grid": (r["flight_time_min"] - tf_grid) / tf_grid if tf_grid else 0.0,
                            "success": r["success"]})
    front_ok = all(c["success"] and c["relative_gain_over_grid"] >= -1e-6 for c in front_check)
    all_agree &= front_ok
    summary["pareto_front"] = front_check
    summary["all_agree"] = bool(all_agree)
    return summary, front, {"grid_sp": grid_sp, "best_sp": best_sp,
                            "cloud": (cloud_payload, cloud_tf, nd)}, all_agree

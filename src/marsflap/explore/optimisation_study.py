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


# ---- issue 22, item 3: optimised kinematics against the paper's -----------------------------------------
#: the masses (kg) of issue 22's kinematics optimisation
KINEMATICS_STUDY_MASSES = (0.001, 0.01, 0.1, 1.0)
#: its three problems: key -> (objective of build_design_problem, flexible)
KINEMATICS_PROBLEMS = {"rigid_power": ("specific_power", False), "flexible_power": ("specific_power", True),
                       "flight_time": ("flight_time", False)}
#: the references, both at the paper's A = 45 deg and delta = 2 with AR and k optimised: the tip Mach number
#: at the paper's 0.1 (eq. 8 as an equality), and free in (MACH_MIN_DEFAULT, 0.1)
KINEMATICS_BASELINES = {"paper_mach_0.1": False, "paper_free_tip": True}


def fidelity_label(surrogate):
    """'LOW FIDELITY (quasi-steady; band: ...)' for a low-fidelity model, with its stated rms difference to
    the NS data (registry.LOW_FIDELITY_ERROR), else the model's description (registry.describe)."""
    from ..surrogate import registry
    if registry._trained_on(surrogate).get("dataset") in registry.LOW_FIDELITY_ERROR["datasets"]:
        band = ", ".join(f"{q} +-{v:.1f} %" for q, v in registry.LOW_FIDELITY_ERROR["rms_pct"].items())
        return f"LOW FIDELITY (quasi-steady model '{surrogate}'; band per coefficient: {band}, its rms difference to NS)"
    return registry.describe(surrogate)


def driver_status(optima, key, drivers):
    """One line per study row: each driver converged or not (its message), the others' objective ``key``
    relative to the first driver's."""
    ref = optima[drivers[0]][key]
    parts = []
    for d in drivers:
        o = optima[d]
        text = f"{d} {'converged' if o['success'] else 'NOT converged (' + o['message'] + ')'}"
        if d != drivers[0]:
            text += f", objective {(o[key] - ref) / ref:+.1e} vs {drivers[0]}"
        parts.append(text)
    return "; ".join(parts)


def _kinematics_row(mass, key, objective, flexible, opt, refs, grid_cmp, drivers):
    """One table row of :func:`kinematics_optimisation_study`: the optimum of the first driver, its saving in
    power (``'<P*>'``, the problem's power) and gain in flight time over each reference, its binding limits."""
    from .design_limits import format_binding
    o = opt[drivers[0]]
    p_key = "P_flexible_specific_W_per_kg" if flexible else "P_specific_W_per_kg"
    t_key = "flight_time_flexible_min" if flexible else "flight_time_min"
    row = {"mass_kg": mass, "problem": key, "objective": objective, "flexible": flexible,
           **{k: o[k] for k in ("aspect_ratio", "reduced_frequency", "mach_max", "pitch_amplitude_deg", "delta",
                                "Re", "Phi_deg", "R_m", "f_Hz", "local_mach_max", "battery_fraction")},
           "P_specific_W_per_kg": o[p_key], "flight_time_min": o[t_key], "binding": format_binding(o["binding"]),
           "success": all(opt[d]["success"] for d in drivers), "grid_agrees": grid_cmp["agree"],
           "grid_relative_difference": grid_cmp["relative_difference"]}
    if len(drivers) > 1:
        row["drivers_relative_difference"] = (opt[drivers[1]][p_key] - o[p_key]) / o[p_key]
    row["driver_status"] = driver_status(opt, p_key, drivers)
    for name, ref in refs.items():
        row[f"P_specific_{name}_W_per_kg"] = ref[p_key]
        row[f"flight_time_{name}_min"] = ref[t_key]
        row[f"power_saving_vs_{name}_pct"] = 100.0 * (1.0 - o[p_key] / ref[p_key])
        row[f"flight_time_gain_vs_{name}_pct"] = 100.0 * (o[t_key] / ref[t_key] - 1.0)
        row[f"binding_{name}"] = format_binding(ref["binding"])
    return row


def kinematics_optimisation_study(masses=KINEMATICS_STUDY_MASSES, surrogate="quasi-steady-kinematics",
                                  payload_fraction=0.3, max_local_mach=0.3, span_factor=1.5, mach_max=0.1,
                                  drivers=("SLSQP", "IPOPT"), grid=(5, 3, 5, 5), problems=tuple(KINEMATICS_PROBLEMS),
                                  tol=1e-8, progress=True):
    """Issue 22, item 3: at each mass (kg) the problems of :data:`KINEMATICS_PROBLEMS` (minimum specific
    power, rigid wings; the same with the idealised flexible wing, eta = 1; maximum flight time, eq. 21,
    at the payload ``payload_fraction`` x m) over (AR, k, A, delta, M_tip), by each of ``drivers`` on
    analytic totals (:func:`~marsflap.explore.optimise.build_design_problem` with ``free_kinematics`` and
    ``free_mach``), against :data:`KINEMATICS_BASELINES` (the paper's kinematics with AR and k optimised,
    M_tip 0.1 and free), each optimum checked against a coarse AR x k x A x delta grid (``grid`` levels,
    the lowest feasible tip Mach number at each point: :func:`~marsflap.explore.grid_check.brute_force`).

    Constraints of every run: Re <= 10^4 and the training domain, Phi <= 90 deg, the cycle-maximum local
    Mach number <= ``max_local_mach``, the tip Mach number <= ``mach_max``, and the span R <= ``span_factor``
    x the span of the paper's design at that mass (paper kinematics, M_tip = ``mach_max``, rigid minimum
    power): without a span limit a free tip speed keeps slowing down to its numerical floor.

    Returns {'label': fidelity label, 'rows': one dict per mass and problem (:func:`_kinematics_row`),
    'runs': every summary, 'settings'}."""
    from .design_limits import MACH_MIN_DEFAULT
    drivers = tuple(drivers)
    bad = [p for p in problems if p not in KINEMATICS_PROBLEMS]
    if bad or not drivers or not (span_factor is None or span_factor > 0):
        raise ValueError(f"problems {bad} unknown (allowed: {', '.join(KINEMATICS_PROBLEMS)}), drivers = {drivers!r} "
                         f"must name one or more, span_factor = {span_factor!r} must be positive or None")
    n_ar, n_k, n_a, n_d = grid
    label = fidelity_label(surrogate)
    rows, runs = [], []
    common = dict(surrogate=surrogate, max_local_mach=max_local_mach, mach_max=mach_max, tol=tol)
    for m in masses:
        paper = run_design(build_design_problem(m, "specific_power", free_mach=False, **common))
        span = None if span_factor is None else span_factor * paper["R_m"]
        for key in problems:
            objective, flexible = KINEMATICS_PROBLEMS[key]
            payload = payload_fraction * m if objective == "flight_time" else None
            kw = dict(common, payload=payload, flexible=flexible, max_span=span)
            refs = {name: run_design(build_design_problem(m, objective, free_mach=free, **kw), restarts=2)
                    for name, free in KINEMATICS_BASELINES.items()}
            opt = {d: run_design(build_design_problem(m, objective, free_mach=True, free_kinematics=True, driver=d,
                                                      **kw), restarts=2) for d in drivers}
            best, _, grid_s = brute_force(m, objective, payload, n_ar=n_ar, n_k=n_k, flexible=flexible,
                                          surrogate=surrogate, max_local_mach=max_local_mach, max_span=span,
                                          mach_bounds=(MACH_MIN_DEFAULT, mach_max), n_pitch_amplitude=n_a, n_delta=n_d)
            cmp = compare_with_grid(opt[drivers[0]], best, objective, flexible)
            row = _kinematics_row(m, key, objective, flexible, opt, refs, cmp, drivers)
            row["max_span_m"], row["grid_wall_s"] = span, grid_s
            rows.append(row)
            runs.append({"mass_kg": m, "problem": key, "optima": opt, "references": refs, "grid_best": best,
                         "comparison_with_grid": cmp})
            if progress:
                print(f"[{label.split(' (')[0]}] m {m * 1e3:g} g {key:14s}: AR {row['aspect_ratio']:.3g} k "
                      f"{row['reduced_frequency']:.3g} M {row['mach_max']:.3g} A {row['pitch_amplitude_deg']:.3g} deg "
                      f"delta {row['delta']:.3g}: P* {row['P_specific_W_per_kg']:.4g} W/kg, saving "
                      f"{row['power_saving_vs_paper_mach_0.1_pct']:.1f} % (vs M 0.1) / "
                      f"{row['power_saving_vs_paper_free_tip_pct']:.1f} % (vs free tip); grid "
                      f"{'agrees' if cmp['agree'] else 'DISAGREES'}; binding: {row['binding']}", flush=True)
    settings = {"masses_kg": list(masses), "surrogate": surrogate, "payload_fraction": payload_fraction,
                "max_local_mach": max_local_mach, "span_factor": span_factor, "mach_max": mach_max,
                "mach_min": MACH_MIN_DEFAULT, "drivers": list(drivers), "grid_levels_AR_k_A_delta": list(grid),
                "re_max": RE_MAX_DEFAULT, "phi_max_deg": 90.0, "problems": list(problems)}
    return {"label": label, "rows": rows, "runs": runs, "settings": settings}


def write_kinematics_outputs(study, out):
    """Write a :func:`kinematics_optimisation_study` under the folder ``out``: summary.json (settings, label,
    rows, every run), table.csv and table.md (the rows, every number under the fidelity label) and
    kinematics_gains.png (:func:`~marsflap.explore.design_plots.plot_kinematics_gains`).  Returns the paths."""
    from pathlib import Path
    from ..campaign.run_outputs import write_csv, write_json
    from .design_plots import kinematics_table, plot_kinematics_gains
    out = Path(out)
    rows, label = study["rows"], study["label"]
    write_json(out / "summary.json", study)
    write_csv(out / "table.csv", {k: [r.get(k) for r in rows] for k in rows[0]} | {"fidelity": [label] * len(rows)})
    (out / "table.md").write_text(kinematics_table(rows, label) + "\n")
    plot_kinematics_gains(rows, out / "kinematics_gains.png", label)
    return [out / n for n in ("summary.json", "table.csv", "table.md", "kinematics_gains.png")]

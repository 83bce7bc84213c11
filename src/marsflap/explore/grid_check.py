"""The brute-force check of the design optimisation: the same vehicle model on an AR x k (x A x delta)
(x M_max) grid
in one vectorised solve (:func:`brute_force`), the lowest feasible tip Mach number of each grid point
in closed form (:func:`lowest_feasible_mach`), and the agreement of an optimum with the grid's best
(:func:`compare_with_grid`): the optimum must agree with it to within the grid spacing.
"""

import itertools
import time

import numpy as np

from ..problems import set_inputs
from .design_limits import (PHI_MAX_DEG_DEFAULT, RE_MAX_DEFAULT, _check_max_local_mach, _check_span_frequency,
                            kinematics_design_bounds, training_domain)
from .doe import vehicle_problem
from .optimise import _check, objective_value


def lowest_feasible_mach(grid, mach_bounds, max_span=None, frequency_range=None, max_local_mach=None):
    """The lowest tip Mach number in ``mach_bounds`` that meets the span, frequency and local-Mach limits
    at each point of a solved grid (``mach_max``, ``R_m``, ``f_Hz``, ``local_mach_max``); where none
    does, the upper bound (the point stays infeasible).

    At a fixed mass, AR and k the lift balance fixes Re and <CL> whatever the tip speed (L = mu^2 Re^2
    AR <CL> / (2 rho): U_ref cancels in eq. 1 with eq. 10-12) and Phi (eq. 13); the wing scales as
    c, R ~ 1/M (eq. 10-11), the frequency as f ~ M^2 (eq. 14 with c ~ 1/M) and the local Mach number as
    M, so each limit gives its Mach number in closed form.  Every power term rises with the tip speed
    (aerodynamic ~ rho U_ref^3 S ~ M, inertial ~ f^3 R^2 ~ M^4), so the lowest feasible M is the best."""
    M = np.asarray(grid["mach_max"], float)
    lo, hi = (float(v) for v in mach_bounds)
    need, cap = [np.full_like(M, lo)], [np.full_like(M, hi)]
    if max_span is not None:
        need.append(M * grid["R_m"] / max_span)
    if frequency_range is not None:
        f_lo, f_hi = frequency_range
        if f_lo is not None:
            need.append(M * np.sqrt(f_lo / grid["f_Hz"]))
        if f_hi is not None:
            cap.append(M * np.sqrt(f_hi / grid["f_Hz"]))
    if max_local_mach is not None:
        cap.append(M * max_local_mach / grid["local_mach_max"])
    best, top = np.max(need, axis=0), np.min(cap, axis=0)
    return np.where(best <= top * (1.0 + 1e-12), best, hi)


def brute_force(mass, objective="specific_power", payload=None, n_ar=41, n_k=41, mach_levels=(0.1,),
                flexible=False, re_max=RE_MAX_DEFAULT, phi_max_deg=PHI_MAX_DEG_DEFAULT, surrogate="default",
                k_convention="paper", max_local_mach=None, inertia="paper", max_span=None, frequency_range=None,
                mach_bounds=None, n_pitch_amplitude=None, n_delta=None):
    """Evaluate the same model on an AR x k (x A x delta) (x M_max) grid in one vectorised solve.

    ``n_pitch_amplitude``, ``n_delta`` (both or neither; issue 22): also that many levels of the pitch
    amplitude A (rad) and the rotation shape delta of eq. 4 over their design bounds
    (:func:`~marsflap.explore.design_limits.kinematics_design_bounds`: the table's ranges intersected with
    the training domain), the vehicle built with ``kinematics_inputs=True``; a three-input surrogate is
    refused as by ``build_design_problem(free_kinematics=True)``.

    ``mach_bounds`` (low, high) instead of ``mach_levels``: the tip Mach number of each (AR, k) point is
    the lowest feasible one in the bounds (:func:`lowest_feasible_mach`; a second vectorised solve), the
    exact best of a free M_max at that point, since the power rises with the tip speed.

    For ``'flight_time'`` the battery fraction is set to its best value, 1 - payload/m (t_f grows with
    mu, the power does not depend on it at a fixed vehicle mass).  Returns (best row, grid dict with a
    ``feasible`` mask, wall_s).  ``max_local_mach``, ``max_span`` (m) and ``frequency_range`` (Hz)
    (None: none) add their constraints to the feasibility, as in
    :func:`~marsflap.explore.optimise.build_design_problem`.  The best row's ``spacing`` has the grid
    spacing of AR, k and (several levels) M_max.
    """
    _check_max_local_mach(max_local_mach)
    _check_span_frequency(max_span, frequency_range)
    if mach_bounds is not None:
        _check(mass, objective, payload, re_max, phi_max_deg, tuple(mach_bounds))
    else:
        _check(mass, objective, payload, re_max, phi_max_deg, (min(mach_levels), max(mach_levels) + 1e-9)
               if len(mach_levels) > 1 else (0.5 * mach_levels[0], min(0.99, 1.5 * mach_levels[0])))
    free_kin = n_pitch_amplitude is not None or n_delta is not None
    if free_kin and not (n_pitch_amplitude is not None and n_delta is not None and min(n_pitch_amplitude, n_delta) >= 1):
        raise ValueError(f"n_pitch_amplitude = {n_pitch_amplitude!r} and n_delta = {n_delta!r} must both be positive "
                         "integers (or both None: the paper's A and delta)")
    kin = kinematics_design_bounds(surrogate) if free_kin else {}
    dom = training_domain(surrogate, k_convention)
    ars = np.linspace(*dom["aspect_ratio"], n_ar)
    ks = np.linspace(*dom["reduced_frequency"], n_k)
    amps = np.linspace(*kin["pitch_amplitude"], n_pitch_amplitude) if free_kin else np.array([np.nan])
    dels = np.linspace(*kin["delta"], n_delta) if free_kin else np.array([np.nan])
    levels = (max(mach_bounds),) if mach_bounds is not None else tuple(mach_levels)
    pts = np.array(list(itertools.product(ars, ks, levels, amps, dels)))
    n = len(pts)
    mu = 0.5 if objective == "specific_power" else 1.0 - payload / mass
    prob = vehicle_problem(n, model="vehicle", domain_check="ignore", surrogate=surrogate, k_convention=k_convention,
                           inertia=inertia, **({"kinematics_inputs": True} if free_kin else {}))
    t0 = time.perf_counter()
    prob.setup()

    def solve(mach):
        set_inputs(prob, {"mass": np.full(n, mass), "aspect_ratio": pts[:, 0], "reduced_frequency": pts[:, 1],
                          "mach_max": mach, "battery_fraction": np.full(n, mu),
                          **({"pitch_amplitude": pts[:, 3], "delta": pts[:, 4]} if free_kin else {})})
        prob.run_model()
        g = lambda k, u=None: np.real(prob.get_val(k, units=u) if u else prob.get_val(k)).copy()  # noqa: E731
        return {"aspect_ratio": pts[:, 0], "reduced_frequency": pts[:, 1], "mach_max": np.array(mach, float),
                "battery_fraction": np.full(n, mu), "Re": g("Re"), "CL": g("CL"), "Phi_deg": g("Phi", "deg"),
                "R_m": g("R", "m"), "f_Hz": g("f", "Hz"), "P_total_W": g("P_total", "W"),
                "P_specific_W_per_kg": g("P_specific", "W/kg"),
                "P_flexible_specific_W_per_kg": g("P_flexible_specific", "W/kg"),
                "flight_time_min": g("flight_time", "min"),
                "flight_time_flexible_min": g("flight_time_flexible", "min"),
                "payload_kg": g("payload", "kg"), "mass_kg": np.full(n, mass), "local_mach_max": g("local_mach_max"),
                "pitch_amplitude_deg": np.degrees(pts[:, 3]) if free_kin else np.full(n, 45.0),
                "delta": pts[:, 4] if free_kin else np.full(n, 2.0)}

    grid = solve(pts[:, 2])
    if mach_bounds is not None:
        grid = solve(lowest_feasible_mach(grid, mach_bounds, max_span, frequency_range, max_local_mach))
    wall = time.perf_counter() - t0
    # limits met to the solver's tolerance (a design on its span limit by construction has R = limit)
    slack = 1.0 + 1e-7
    feasible = ((grid["Re"] <= min(re_max, dom["Re"][1])) & (grid["Re"] >= dom["Re"][0])
                & (grid["Phi_deg"] <= phi_max_deg))
    if max_local_mach is not None:
        feasible &= grid["local_mach_max"] <= max_local_mach * slack
    if max_span is not None:
        feasible &= grid["R_m"] <= max_span * slack
    if frequency_range is not None:
        lo, hi = frequency_range
        feasible &= (grid["f_Hz"] * slack >= (lo or 0.0)) & (grid["f_Hz"] <= (hi or np.inf) * slack)
    grid["feasible"] = feasible
    if not feasible.any():
        lm = "" if max_local_mach is None else f", local_mach_max <= {max_local_mach:g}"
        lm += "" if max_span is None else f", R <= {max_span:g} m"
        lm += "" if frequency_range is None else f", f in {tuple(frequency_range)} Hz"
        raise ValueError(f"no feasible grid point for mass = {mass:g} kg (Re <= {re_max:g}, Phi <= {phi_max_deg:g} deg"
                         f"{lm})")
    obj = np.where(feasible, objective_value(grid, objective, flexible), np.inf)
    i = int(np.argmin(obj))
    best = {k: (float(v[i]) if k != "feasible" else bool(v[i])) for k, v in grid.items()}
    best["index"] = i
    best["spacing"] = {"aspect_ratio": float(ars[1] - ars[0]) if n_ar > 1 else 0.0,
                       "reduced_frequency": float(ks[1] - ks[0]) if n_k > 1 else 0.0,
                       "mach_max": float(np.max(np.diff(np.sort(levels)))) if len(levels) > 1 else 0.0,
                       "pitch_amplitude_deg": float(np.degrees(amps[1] - amps[0])) if len(amps) > 1 else 0.0,
                       "delta": float(dels[1] - dels[0]) if len(dels) > 1 else 0.0}
    return best, grid, wall


def compare_with_grid(opt, best, objective, flexible=False, cells=1.5):
    """Agreement of an optimum with the grid's best: the optimum is at least as good as the best grid
    point (to 1e-6 relative) and within ``cells`` grid spacings of it in AR, k, (a grid with several
    M_max levels) M_max and (a grid over the kinematics) A and delta.  Returns a dict with ``agree``."""
    fo, fg = objective_value(opt, objective, flexible), objective_value(best, objective, flexible)
    rel = (fo - fg) / abs(fg)
    dist = {k: abs(opt[k] - best[k]) / best["spacing"][k] if best["spacing"].get(k) else 0.0
            for k in ("aspect_ratio", "reduced_frequency", "mach_max", "pitch_amplitude_deg", "delta")}
    agree = rel <= 1e-6 and all(d <= cells for d in dist.values())
    return {"objective_optimum": fo, "objective_grid": fg, "relative_difference": rel,
            "distance_in_grid_cells": dist, "agree": bool(agree)}


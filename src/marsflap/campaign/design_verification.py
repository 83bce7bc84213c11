"""One sized design verified with Navier-Stokes inside one OpenMDAO problem (``runs/verify_design.py``):
the sizing loop and :class:`~marsflap.components.navier_stokes_verification.NavierStokesVerification`
connected (:func:`verification_problem`), and the record of its run (:func:`verification_record`)."""

import math

from ..cfd.integrity import finished_results
from ..components.navier_stokes_verification import NavierStokesVerification
from ..problems import build_problem
from ..surrogate import registry


def verification_problem(level, n_periods, n_procs, cases_dir, mass, AR, k, surrogate="default"):
    """A set-up Problem: HoverSizing (``surrogate``) of the design (mass kg, AR, k) and its NS check at
    ``level`` (``n_periods``, ``n_procs`` ranks, cases under ``cases_dir``)."""
    prob = build_problem("sizing", surrogate=surrogate)
    # quarter-period field writes for the mid-stroke flow picture (not part of the case identity)
    ns = NavierStokesVerification(level=level, n_periods=n_periods, n_procs=n_procs,
                                  cases_dir=str(cases_dir), wall_time_limit=3000.0,
                                  write_fraction=0.25)
    prob.model.add_subsystem("ns", ns, promotes_inputs=["mass"])
    for name in ("c", "R", "f", "Phi", "rho", "mu", "U_ref", "g", "CL"):
        prob.model.connect(name, f"ns.{name}")
    prob.model.set_input_defaults("mass", mass, units="kg")
    prob.setup()
    prob.set_val("mass", mass, units="kg")
    prob.set_val("aspect_ratio", AR)
    prob.set_val("reduced_frequency", k)
    return prob


def verification_record(prob, surrogate, level, n_periods, n_procs):
    """(record, case directory) of a run :func:`verification_problem`: the design, the surrogate's and
    the NS <CL>, 2<L>_NS/W, the NS power coefficients and the case's cost."""
    inputs = {k: prob.get_val(f"ns.{k}") for k in ("c", "R", "f", "Phi", "rho", "mu", "U_ref", "mass", "g")}
    case = prob.model.ns.case_dir(inputs, 0)
    res = finished_results(case)
    g = lambda n: float(prob.get_val(n)[0])  # noqa: E731
    row = {
        "mass_kg": g("mass"), "aspect_ratio": g("aspect_ratio"), "k": g("reduced_frequency"),
        "surrogate": surrogate, "surrogate_label": registry.describe(surrogate), "level": level,
        "n_periods": n_periods, "n_procs": n_procs,
        "Re": g("Re"), "c_m": g("c"), "R_m": g("R"), "f_Hz": g("f"),
        "Phi_deg": math.degrees(g("Phi")),
        "CL_surrogate": g("CL"), "CL_NS": g("ns.CL_NS"),
        "CL_NS_first_two_periods": res["CL_first_two_periods"],
        "CL_diff_pct_eq7": g("ns.CL_diff_pct"),
        "lift_to_weight_NS": g("ns.lift_to_weight_NS"),
        "L_NS_N": g("ns.L_NS"), "weight_N": g("mass") * g("g"),
        "CP_aero_flap_NS": g("ns.CP_aero_flap_NS"), "CP_aero_pitch_NS": g("ns.CP_aero_pitch_NS"),
        "CP_aero_NS": g("ns.CP_aero_NS"), "P_aero_NS_W_per_wing": g("ns.P_aero_NS"),
        "cycle_change_CL": g("ns.cycle_change_CL_NS"), "CL_per_period": res["CL_per_period"],
        "cells": res["cells"], "steps_per_period": res["steps_per_period"],
        "case_wall_s": res["wall_s"],
    }
    return row, case

"""How much the 36 designs of Pohly et al. (2021), Table 3, change between the two averaging windows
of the NS <CL>: periods 2..n (the periodic state; marsflap's shipped 'navier-stokes' model) and the
first two periods (the paper's eq. 2, start-up included; 'navier-stokes-first-two-periods').

Both designs come from the full vehicle model (HoverVehicle, mars-paper, the paper's eq. 13, battery
fraction 0.5, domain_check 'warn' as in runs/design_space_table.py).  The aerodynamic power
coefficients of both come from the periodic-state C_P networks ('navier-stokes'): the NS records
hold no first-two-period C_P, so the power differences below are those of the changed wing size and
frequency only.  ``L/W periodic`` is the lift-to-weight ratio, in the periodic state, of the design
sized with the first-two-period <CL>: <CL>_2..n(AR, k, Re_first-two) / <CL>_first-two -- how far a
design sized the paper's way sits from hover once the flow is periodic.

``runs/averaging_window_table3.py`` writes the table.
"""

from __future__ import annotations

import numpy as np

from marsflap.surrogate.registry import describe, load_ensemble

from .doe import solve_vectorised

PAPER_MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
PAPER_ASPECT_RATIOS = (2.0, 4.0, 6.0)
PAPER_REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
PERIODIC, FIRST_TWO = "navier-stokes", "navier-stokes-first-two-periods"
#: compared quantity -> (HoverVehicle output, scale to the CSV's units, CSV name)
QUANTITIES = {"Re": ("Re", 1.0, "Re"), "CL": ("CL", 1.0, "CL"), "R": ("R", 100.0, "R_cm"),
              "f": ("f", 1.0, "f_Hz"), "P_total": ("P_total", 1.0, "P_total_W"),
              "flight_time": ("flight_time", 1.0, "flight_time_min")}


def window_comparison(masses):
    """Columns of the comparison (dict of arrays) over masses x AR x k."""
    cases = [{"mass": m, "aspect_ratio": ar, "reduced_frequency": k}
             for m in masses for ar in PAPER_ASPECT_RATIOS for k in PAPER_REDUCED_FREQUENCIES]
    # both windows with the same power model, the C_P networks' upper bound (as the recorded table): the
    # comparison is of the <CL> window, and the first-two-period model has no phase networks
    per, _, _ = solve_vectorised(cases, domain_check="warn", surrogate=PERIODIC, power_model="upper-bound")
    two, _, _ = solve_vectorised(cases, domain_check="warn", surrogate=FIRST_TWO, power_surrogate=PERIODIC,
                                 power_model="upper-bound")
    cols = {"m_g": per["mass"] * 1e3, "AR": per["aspect_ratio"], "k": per["reduced_frequency"]}
    for name, (key, scale, csv_name) in QUANTITIES.items():
        a, b = per[key] * scale, two[key] * scale
        cols[f"{csv_name}_periodic"] = a
        cols[f"{csv_name}_first_two"] = b
        cols[f"d{name}_percent"] = (b / a - 1.0) * 100.0
    x = np.column_stack([two["aspect_ratio"], two["reduced_frequency"], two["Re"]])
    cl_periodic_at_design = load_ensemble(PERIODIC, "CL").predict(x)[0]
    cols["L_over_W_periodic"] = cl_periodic_at_design / two["CL"]
    cols["out_of_domain"] = np.maximum(per["out_of_domain"], two["out_of_domain"])
    return cols


def window_summary(cols):
    """Min / max / mean of each percent change (and of L/W periodic) over the cases."""
    keys = [k for k in cols if k.endswith("_percent")] + ["L_over_W_periodic"]
    return {k: (float(np.min(cols[k])), float(np.max(cols[k])), float(np.mean(cols[k]))) for k in keys}


def window_markdown(cols, stats):
    """The markdown table of :func:`window_comparison` and :func:`window_summary`."""
    n = len(cols["m_g"])
    lines = [f"# Table 3 designs under the two averaging windows of the NS <CL> ({n} cases)", "",
             f"Periodic state: {describe(PERIODIC)}.", "",
             f"Paper's window: {describe(FIRST_TWO)}.", "",
             "HoverVehicle, mars-paper, eq. 13 as in the paper, battery fraction 0.5; C_P of both from the "
             "periodic-state networks (no first-two-period C_P recorded).  Change = first-two / periodic - 1.  "
             "L/W periodic: lift/weight in the periodic state of the design sized with the first-two-period <CL>.",
             "", "| quantity | min | max | mean |", "|---|---|---|---|"]
    for k, (lo, hi, mean) in stats.items():
        unit = "" if k == "L_over_W_periodic" else " %"
        lines.append(f"| {k} | {lo:+.2f}{unit} | {hi:+.2f}{unit} | {mean:+.2f}{unit} |"
                     if unit else f"| {k} | {lo:.3f} | {hi:.3f} | {mean:.3f} |")
    head = ["m [g]", "AR", "k", "Re 2..n", "Re 1-2", "<CL> 2..n", "<CL> 1-2", "dR %", "df %", "dP %",
            "dt_f %", "L/W periodic"]
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in range(n):
        lines.append("| " + " | ".join([
            f"{cols['m_g'][i]:g}", f"{cols['AR'][i]:g}", f"{cols['k'][i]:g}", f"{cols['Re_periodic'][i]:.0f}",
            f"{cols['Re_first_two'][i]:.0f}", f"{cols['CL_periodic'][i]:.3f}", f"{cols['CL_first_two'][i]:.3f}",
            f"{cols['dR_percent'][i]:+.2f}", f"{cols['df_percent'][i]:+.2f}", f"{cols['dP_total_percent'][i]:+.2f}",
            f"{cols['dflight_time_percent'][i]:+.2f}", f"{cols['L_over_W_periodic'][i]:.3f}"]) + " |")
    return "\n".join(lines) + "\n"

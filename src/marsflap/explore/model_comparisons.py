"""The 36 designs of Table 3 (Pohly et al. 2021) sized twice and compared: with two sizing models
(:func:`design_moves`, ``runs/design_moves.py``) and with the power of eq. 16-18 against the four-term
upper bound (:func:`power_model_comparison`, ``runs/power_model_comparison.py``)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from marsflap.problems import solve_hover_vehicle

from .sizing import size_design

#: Table 3 of Pohly et al. 2021: m = 1, 10, 100, 1000 g; AR 2, 4, 6; k 0.2, 0.4, 0.6
MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIOS = (2.0, 4.0, 6.0)
REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
#: what :func:`design_moves` compares: size_design key -> label
MOVE_QUANTITIES = {"R": "R (m)", "f": "f (Hz)", "Re": "Re", "CL": "<CL>", "P_specific_W_per_kg": "P* (W/kg)",
                   "flight_time_min": "flight time (min)"}


def table3_cases():
    """(mass kg, AR, k) of the 36 designs of Table 3, mass slowest."""
    return list(itertools.product(MASSES_KG, ASPECT_RATIOS, REDUCED_FREQUENCIES))


def design_moves(model_from="navier-stokes", model_to="default", cases=None, power_from="upper-bound", power_to=None):
    """The same designs sized with two models: columns of the designs, each quantity under ``model_from`` (power model ``power_from``) and its change
    (%) under ``model_to`` (``power_to``, default ``power_from``)."""
    cases = np.array(cases if cases is not None else table3_cases(), dtype=float)
    m, ar, k = cases.T
    a = size_design(m, ar, k, surrogate=model_from, power=True, domain_check="warn", power_model=power_from)
    b = size_design(m, ar, k, surrogate=model_to, power=True, domain_check="warn",
                    power_model=power_to or power_from)
    cols = {"mass_g": m * 1e3, "aspect_ratio": ar, "k": k}
    for key in MOVE_QUANTITIES:
        cols[key] = np.asarray(a[key], dtype=float)
        cols[f"{key}_change_percent"] = (np.asarray(b[key], dtype=float) / cols[key] - 1.0) * 100.0
    return cols


def design_moves_markdown(cols, path, title):
    """The markdown table of :func:`design_moves`."""
    head = ["m (g)", "AR", "k"] + [f"{v} / change" for v in MOVE_QUANTITIES.values()]
    lines = [f"# {title}", "", "Written by `runs/design_moves.py`: each design's value with the first model, "
             "then the change (%) with the second.", ""]
    for key, label in MOVE_QUANTITIES.items():
        ch = cols[f"{key}_change_percent"]
        lines.append(f"- {label}: change {ch.min():+.1f} to {ch.max():+.1f} % (median {np.median(ch):+.1f} %)")
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in range(len(cols["mass_g"])):
        cells = [f"{cols['mass_g'][i]:g}", f"{cols['aspect_ratio'][i]:g}", f"{cols['k'][i]:g}"]
        cells += [f"{cols[key][i]:.4g} / {cols[key + '_change_percent'][i]:+.1f} %" for key in MOVE_QUANTITIES]
        lines.append("| " + " | ".join(cells) + " |")
    Path(path).write_text("\n".join(lines) + "\n")


def power_model_comparison(phase_surrogate="quasi-steady", surrogate="default", cases=None):
    """Columns (dict of arrays) of the comparison over ``cases`` ((m kg, AR, k) rows; Table 3 by default)."""
    cases = np.array(cases if cases is not None else table3_cases(), dtype=float)
    m, ar, k = cases.T
    eq = solve_hover_vehicle(m, ar, k, surrogate=surrogate, power_model="eq16-18", phase_surrogate=phase_surrogate)
    ub = solve_hover_vehicle(m, ar, k, surrogate=surrogate, power_model="upper-bound")
    g = lambda p, n: np.asarray(p.get_val(n, units="W")).copy()  # noqa: E731
    cols = {"mass_g": m * 1e3, "aspect_ratio": ar, "k": k, "Re": eq.get_val("Re").copy(),
            "P_eq18_W": g(eq, "P_total"), "P_upper_same_W": g(eq, "P_total_upper_bound"),
            "P_upper_default_W": g(ub, "P_total"),
            "P_flexible_histories_W": g(eq, "P_flexible"), "P_flexible_default_W": g(ub, "P_flexible"),
            "P_inertial_W": g(eq, "P_inertial")}
    cols["overstatement_same_percent"] = (cols["P_upper_same_W"] / cols["P_eq18_W"] - 1.0) * 100.0
    cols["default_over_eq18_percent"] = (cols["P_upper_default_W"] / cols["P_eq18_W"] - 1.0) * 100.0
    return cols


def power_comparison_markdown(cols, path, title):
    """The markdown table of :func:`power_model_comparison`."""
    keys = ("mass_g", "aspect_ratio", "k", "Re", "P_eq18_W", "P_upper_same_W", "overstatement_same_percent",
            "P_upper_default_W", "default_over_eq18_percent", "P_flexible_histories_W", "P_flexible_default_W")
    over = cols["overstatement_same_percent"]
    lines = [f"# {title}", "",
             "Written by `runs/power_model_comparison.py`.  P_eq18: eq. 15-18 on the summed axis power (positive "
             "part per axis of inertial + aerodynamic moment times rate); P_upper_same: the four positive parts "
             "summed on the same histories; P_upper_default: what `marsflap size --power-model upper-bound` reports "
             "(the former default) with the C_P networks.  Powers of the vehicle (two wings), W.", "",
             f"Over the {len(over)} designs the four-term sum overstates eq. 16-18 by {over.min():.1f} to "
             f"{over.max():.1f} % (mean {over.mean():.1f} %, median {np.median(over):.1f} %).", "",
             "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for i in range(len(over)):
        lines.append("| " + " | ".join(f"{cols[c][i]:.4g}" for c in keys) + " |")
    Path(path).write_text("\n".join(lines) + "\n")

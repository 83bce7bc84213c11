"""What the tip Mach limit M_tip = 0.1 (eq. 8 as an equality, Pohly et al. 2021) costs on Mars: per
mass, the paper's minimum-specific-power design against the optimum with a free tip speed under a span
limit, checked against a brute-force AR x k grid (``runs/tip_speed_cost.py`` writes and draws it)."""

from __future__ import annotations

from .design_limits import MACH_LIMIT_DEFAULT, MACH_MIN_DEFAULT, format_binding
from .grid_check import brute_force, compare_with_grid
from .optimise import build_design_problem, run_design

#: the quantities of each design in the table
KEYS = ("aspect_ratio", "reduced_frequency", "mach_max", "R_m", "f_Hz", "Phi_deg", "Re", "P_total_W",
        "P_specific_W_per_kg", "flight_time_min")


def compare(mass, span_factor, n_grid):
    """The paper's design (M = 0.1 fixed) and the free-tip-speed optimum under R <= span_factor x its span."""
    paper = run_design(build_design_problem(mass, "specific_power"))
    span = span_factor * paper["R_m"]
    free = run_design(build_design_problem(mass, "specific_power", free_mach=True, max_span=span))
    best, _, _ = brute_force(mass, "specific_power", n_ar=n_grid, n_k=max(3, n_grid // 2),
                             mach_bounds=(MACH_MIN_DEFAULT, MACH_LIMIT_DEFAULT), max_span=span)
    free["comparison_with_grid"] = compare_with_grid(free, best, "specific_power")
    return paper, free, span


def tip_speed_study(masses, span_factor, n_grid, sweep):
    """(rows, curves, agree): one table row per mass (the paper's and the free design, their power ratio,
    the binding constraints, the grid check), the free optimum at each span factor of ``sweep`` per
    mass, and whether every optimum converged and agrees with its grid."""
    rows, curves, agree = [], {}, True
    for mass in masses:
        paper, free, span = compare(mass, span_factor, n_grid)
        agree &= bool(free["success"] and paper["success"] and free["comparison_with_grid"]["agree"])
        row = {"mass_kg": mass, "span_limit_m": span}
        row.update({f"paper_{k}": paper[k] for k in KEYS})
        row.update({f"free_{k}": free[k] for k in KEYS})
        row["power_ratio_paper_over_free"] = paper["P_total_W"] / free["P_total_W"]
        row["binding"] = format_binding(free["binding"])
        row["grid_agree"] = free["comparison_with_grid"]["agree"]
        rows.append(row)
        curves[mass] = []
        for sf in sweep:
            r = run_design(build_design_problem(mass, "specific_power", free_mach=True, max_span=sf * paper["R_m"]))
            if r["success"]:
                curves[mass].append(r)
        print(f"{mass * 1e3:g} g: paper M 0.1 -> {paper['P_specific_W_per_kg']:.4g} W/kg, R {paper['R_m'] * 100:.4g} cm; "
              f"free M {free['mach_max']:.4g}, R <= {span * 100:.4g} cm -> {free['P_specific_W_per_kg']:.4g} W/kg "
              f"({row['power_ratio_paper_over_free']:.2f}x less power); binding: {row['binding']}; grid "
              f"{'agrees' if row['grid_agree'] else 'DISAGREES'}")
    return rows, curves, agree


def tip_speed_markdown(rows, span_factor, model):
    """The markdown table of :func:`tip_speed_study`'s rows."""
    lines = [f"Minimum specific power per mass on Mars (mars-paper atmosphere), <CL> and C_P from the surrogate "
             f"'{model}' (marsflap default), eq. 16-18 power, rigid wing, battery fraction 0.5. Paper: M_tip = 0.1 "
             f"held (eq. 8 as an equality); free: M_tip in [{MACH_MIN_DEFAULT:g}, 0.1] with the span "
             f"R <= {span_factor:g} x the paper design's span. Both SLSQP over AR, k in the training domain, "
             "Re <= 10 000, Phi <= 90 deg; the free optimum checked against a brute-force AR x k grid.", "",
             "| mass | design | M_tip | AR | k | span R | f | Phi | <P> | <P*> | flight time | binding (free) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        for tag, label in (("paper", "paper, M = 0.1"), ("free", f"free, R <= {r['span_limit_m'] * 100:.3g} cm")):
            lines.append(f"| {r['mass_kg'] * 1e3:g} g | {label} | {r[tag + '_mach_max']:.3g} | {r[tag + '_aspect_ratio']:.3g} | "
                         f"{r[tag + '_reduced_frequency']:.3g} | {r[tag + '_R_m'] * 100:.3g} cm | {r[tag + '_f_Hz']:.3g} Hz | "
                         f"{r[tag + '_Phi_deg']:.3g} deg | {r[tag + '_P_total_W']:.3g} W | "
                         f"{r[tag + '_P_specific_W_per_kg']:.3g} W/kg | {r[tag + '_flight_time_min']:.3g} min | "
                         + (r["binding"].replace("; ", "<br>") if tag == "free" else "") + " |")
    return "\n".join(lines) + "\n"

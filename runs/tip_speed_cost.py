"""What the paper's Mach-limited kinematics cost: per vehicle mass, the minimum-specific-power design with
the tip Mach number held at the paper's limit M_tip = 0.1 (eq. 8 as an equality) against the same
problem with the tip Mach number free in [0.02, 0.1] under a stated span limit (issue 20 item 2).

Both are :func:`marsflap.explore.optimise.build_design_problem` (SLSQP on analytic totals, AR and k in
the training domain, Re <= 10 000, Phi <= 90 deg), the free one checked against
:func:`~marsflap.explore.grid_check.brute_force` (an AR x k grid with the lowest feasible tip Mach number
at each point).  The span limit is stated per mass as a multiple of the span of the paper's design
(``--span-factor``, default 2: the wing may be twice as long as the M = 0.1 design's).  Flight times
at a battery fraction of 0.5 (eq. 21, S_b = 500 kJ/kg).

Usage: python runs/tip_speed_cost.py [--masses 1g,10g,100g,1kg] [--span-factor 2] [--out DIR] [--reduced]
Writes tip_speed_cost.md, tip_speed_cost.csv, tip_speed_cost.png and summary.json under OUT
(default runs/results/tip_speed_cost).  Exits 1 if an optimum disagrees with its grid.
"""

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.cli import parse_mass  # noqa: E402
from marsflap.explore.design_limits import MACH_LIMIT_DEFAULT, MACH_MIN_DEFAULT, format_binding  # noqa: E402
from marsflap.explore.grid_check import brute_force, compare_with_grid  # noqa: E402
from marsflap.explore.optimise import build_design_problem, run_design  # noqa: E402
from marsflap.surrogate.registry import describe  # noqa: E402
from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402

NAME = "tip_speed_cost"
KEYS = ("aspect_ratio", "reduced_frequency", "mach_max", "R_m", "f_Hz", "Phi_deg", "Re", "P_total_W",
        "P_specific_W_per_kg", "flight_time_min")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--masses", default="1g,10g,100g,1kg", help="comma-separated masses with units")
    p.add_argument("--span-factor", type=float, default=2.0,
                   help="span limit as a multiple of the span of the paper's M = 0.1 design (default 2)")
    p.add_argument("--sweep", default="1,1.25,1.5,2,3,4", help="span factors of the figure's curves")
    p.add_argument("--grid", type=int, default=17, help="AR levels of the brute-force check (k: half)")
    p.add_argument("--reduced", action="store_true", help="two masses, grid 5, short sweep (tests)")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    a.masses = [parse_mass(t) for t in a.masses.split(",")]
    a.sweep = [float(x) for x in a.sweep.split(",")]
    if a.reduced:
        a.masses, a.grid, a.sweep = a.masses[:2], 5, [1.0, 2.0]
    if not a.span_factor > 0:
        p.error(f"--span-factor = {a.span_factor:g} must be positive")
    return a


def compare(mass, span_factor, n_grid):
    """The paper's design (M = 0.1 fixed) and the free-tip-speed optimum under R <= span_factor x its span."""
    paper = run_design(build_design_problem(mass, "specific_power"))
    span = span_factor * paper["R_m"]
    free = run_design(build_design_problem(mass, "specific_power", free_mach=True, max_span=span))
    best, _, _ = brute_force(mass, "specific_power", n_ar=n_grid, n_k=max(3, n_grid // 2),
                             mach_bounds=(MACH_MIN_DEFAULT, MACH_LIMIT_DEFAULT), max_span=span)
    free["comparison_with_grid"] = compare_with_grid(free, best, "specific_power")
    return paper, free, span


def plot(curves, rows, path, model):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for i, (mass, pts) in enumerate(curves.items()):
        c = f"C{i}"
        x = [p["R_m"] * 100 for p in pts]
        ax.plot(x, [p["P_specific_W_per_kg"] for p in pts], "o-", color=c, ms=4,
                label=f"{mass * 1e3:g} g: free tip speed, R <= limit")
        r = rows[i]
        ax.plot(r["paper_R_m"] * 100, r["paper_P_specific_W_per_kg"], "s", color=c, mfc="none", ms=9,
                label=f"{mass * 1e3:g} g: paper, M_tip = 0.1" if i == 0 else None)
        ax.plot(r["free_R_m"] * 100, r["free_P_specific_W_per_kg"], "*", color=c, ms=12)
    ax.plot([], [], "ks", mfc="none", label="paper's design (M_tip = 0.1)")
    ax.plot([], [], "k*", label="table: span limit = 2 x the paper's span")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wing span R (one wing) = the span limit [cm]")
    ax.set_ylabel("minimum specific power <P*> [W/kg]")
    import textwrap
    ax.set_title("\n".join(textwrap.wrap(f"What M_tip = 0.1 costs on Mars; <CL>, C_P: {model}", 110)), fontsize=8)
    ax.grid(alpha=0.3, which="both")
    handles, labels = ax.get_legend_handles_labels()
    keep = [(h, lab) for h, lab in zip(handles, labels) if "free" in lab or lab.startswith(("paper", "table"))]
    ax.legend(*zip(*keep), fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    a = parse_args(argv)
    out = Path(a.out) if a.out else Path(__file__).resolve().parent / "results" / NAME
    out.mkdir(parents=True, exist_ok=True)
    model = describe().split(", trained")[0]
    rows, curves, agree = [], {}, True
    for mass in a.masses:
        paper, free, span = compare(mass, a.span_factor, a.grid)
        agree &= bool(free["success"] and paper["success"] and free["comparison_with_grid"]["agree"])
        row = {"mass_kg": mass, "span_limit_m": span}
        row.update({f"paper_{k}": paper[k] for k in KEYS})
        row.update({f"free_{k}": free[k] for k in KEYS})
        row["power_ratio_paper_over_free"] = paper["P_total_W"] / free["P_total_W"]
        row["binding"] = format_binding(free["binding"])
        row["grid_agree"] = free["comparison_with_grid"]["agree"]
        rows.append(row)
        curves[mass] = []
        for sf in a.sweep:
            r = run_design(build_design_problem(mass, "specific_power", free_mach=True, max_span=sf * paper["R_m"]))
            if r["success"]:
                curves[mass].append(r)
        print(f"{mass * 1e3:g} g: paper M 0.1 -> {paper['P_specific_W_per_kg']:.4g} W/kg, R {paper['R_m'] * 100:.4g} cm; "
              f"free M {free['mach_max']:.4g}, R <= {span * 100:.4g} cm -> {free['P_specific_W_per_kg']:.4g} W/kg "
              f"({row['power_ratio_paper_over_free']:.2f}x less power); binding: {row['binding']}; grid "
              f"{'agrees' if row['grid_agree'] else 'DISAGREES'}")
    write_csv(out / f"{NAME}.csv", {k: [r[k] for r in rows] for k in rows[0]})
    lines = [f"Minimum specific power per mass on Mars (mars-paper atmosphere), <CL> and C_P from the surrogate "
             f"'{model}' (marsflap default), eq. 16-18 power, rigid wing, battery fraction 0.5. Paper: M_tip = 0.1 "
             f"held (eq. 8 as an equality); free: M_tip in [{MACH_MIN_DEFAULT:g}, 0.1] with the span "
             f"R <= {a.span_factor:g} x the paper design's span. Both SLSQP over AR, k in the training domain, "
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
    (out / f"{NAME}.md").write_text("\n".join(lines) + "\n")
    plot(curves, rows, out / f"{NAME}.png", model)
    write_json(out / "summary.json", {"rows": rows, "span_factor": a.span_factor, "surrogate": describe(),
                                      "all_agree": bool(agree)})
    print(f"wrote {out}")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())

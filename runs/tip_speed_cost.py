"""What the paper's Mach-limited kinematics cost: per vehicle mass, the minimum-specific-power design with
the tip Mach number held at the paper's limit M_tip = 0.1 (eq. 8 as an equality) against the same
problem with the tip Mach number free in [0.02, 0.1] under a stated span limit (issue 20 item 2).

Both are :func:`marsflap.explore.optimise.build_design_problem` (SLSQP on analytic totals, AR and k in
the training domain, Re <= 10 000, Phi <= 90 deg), the free one checked against
:func:`~marsflap.explore.grid_check.brute_force` (an AR x k grid with the lowest feasible tip Mach number
at each point).  The span limit is stated per mass as a multiple of the span of the paper's design
(``--span-factor``, default 2: the wing may be twice as long as the M = 0.1 design's).  Flight times
at a battery fraction of 0.5 (eq. 21, S_b = 500 kJ/kg).

Writes tip_speed_cost.md, tip_speed_cost.csv, tip_speed_cost.png and summary.json under OUT
(default runs/results/tip_speed_cost).  Exits 1 if an optimum disagrees with its grid.
"""

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402
from marsflap.cli import parse_mass  # noqa: E402
from marsflap.explore.design_plots import plot_tip_speed_cost  # noqa: E402
from marsflap.explore.tip_speed_cost import tip_speed_markdown, tip_speed_study  # noqa: E402
from marsflap.surrogate.registry import describe  # noqa: E402

NAME = "tip_speed_cost"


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


def main(argv=None):
    a = parse_args(argv)
    out = Path(a.out) if a.out else Path(__file__).resolve().parent / "results" / NAME
    out.mkdir(parents=True, exist_ok=True)
    model = describe().split(", trained")[0]
    rows, curves, agree = tip_speed_study(a.masses, a.span_factor, a.grid, a.sweep)
    write_csv(out / f"{NAME}.csv", {k: [r[k] for r in rows] for k in rows[0]})
    (out / f"{NAME}.md").write_text(tip_speed_markdown(rows, a.span_factor, model))
    plot_tip_speed_cost(curves, rows, out / f"{NAME}.png", model)
    write_json(out / "summary.json", {"rows": rows, "span_factor": a.span_factor, "surrogate": describe(),
                                      "all_agree": bool(agree)})
    print(f"wrote {out}")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())

"""Power per eq. 16-18 against the four-term upper bound over the 36 designs of Table 3 (issue 13, item 6).

The designs are sized with the shipped model (m = 1, 10, 100, 1000 g; AR 2, 4, 6; k 0.2, 0.4, 0.6).
For each, with the phase-resolved aerodynamic moments of ``--phase-surrogate``:

* ``P_eq18``: eq. 15-18 on the summed axis power, <Xi(i_dot (M_in - M_aero))> per axis, both wings
  (``HoverVehicle(power_model='eq16-18')``, :mod:`marsflap.physics.axis_power`);
* ``P_upper_same``: the four positive parts summed on the SAME histories (the difference is the
  model alone);
* ``P_upper_default``: the shipped default (``power_model='upper-bound'`` with the C_P networks of
  the sizing model), the former default of ``marsflap size``;
* the flexible wing (aerodynamic part alone per axis) from the histories and from the C_P networks.

The phase model's fidelity is in the output's title (the quasi-steady one is LOW FIDELITY: its
histories are a blade-element model's, not NS).

Usage: python runs/power_model_comparison.py [--phase-surrogate quasi-steady] [--out runs/results/power_model]
Writes comparison_<phase>.csv and .md.
"""

import argparse
import itertools
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import write_csv  # noqa: E402
from marsflap.groups.hover_vehicle import solve_hover_vehicle  # noqa: E402
from marsflap.surrogate.phase_model import load_phase_model  # noqa: E402
from marsflap.surrogate.registry import describe  # noqa: E402

MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIOS = (2.0, 4.0, 6.0)
REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
HERE = Path(__file__).resolve().parent


def compare(phase_surrogate="quasi-steady", surrogate="default", cases=None):
    """Columns (dict of arrays) of the comparison over ``cases`` ((m kg, AR, k) rows; Table 3 by default)."""
    cases = np.array(cases if cases is not None else
                     list(itertools.product(MASSES_KG, ASPECT_RATIOS, REDUCED_FREQUENCIES)), dtype=float)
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


def write_markdown(cols, path, title):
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phase-surrogate", default="quasi-steady")
    ap.add_argument("--surrogate", default="default", help="model that sizes the designs")
    ap.add_argument("--out", default=str(HERE / "results" / "power_model"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cols = compare(args.phase_surrogate, args.surrogate)
    label = load_phase_model(args.phase_surrogate).manifest.get("label", args.phase_surrogate)
    name = Path(str(args.phase_surrogate)).name.replace("-", "_")
    title = (f"Power per eq. 16-18 vs the four-term upper bound, Table 3 designs sized with {describe(args.surrogate)}; "
             f"phase-resolved moments: {label}")
    write_csv(out / f"comparison_{name}.csv", cols)
    write_markdown(cols, out / f"comparison_{name}.md", title)
    over = cols["overstatement_same_percent"]
    print(f"{len(over)} designs: the upper bound overstates eq. 16-18 by {over.min():.1f}..{over.max():.1f} % "
          f"(mean {over.mean():.1f} %); written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

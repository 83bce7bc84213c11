"""Fig. 9 of Pohly et al. (2021): cycle-mean positive power components of the vehicle (two wings)
over the 36-case design space (Table 3: m = 1, 10, 100, 1000 g; AR = 2, 4, 6; k = 0.2, 0.4, 0.6).

One vectorised HoverVehicle run (36 designs): inertial flap / pitch power from the casadi kinematics
(eq. 15-17, wing mass 2.7 % of the vehicle), aerodynamic flap / pitch power from the phase-resolved
moments of the shipped default (navier-stokes-v3, power_model='eq16-18'; the title names the data).

Writes fig9_power_components.png and fig9_power_components.csv to OUT.
"""

import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args  # noqa: E402
from marsflap.explore.design_plots import plot_fig9  # noqa: E402
from marsflap.explore.paper_figures import COMPONENTS, fig9_components, write_fig9_csv  # noqa: E402

NAME = "fig9_power_components"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "8-case corner subset of the design space", argv)
    data = fig9_components((1e-3, 1e-1), (2.0, 6.0), (0.2, 0.6)) if args.quick else fig9_components()
    write_fig9_csv(out / f"{NAME}.csv", data)
    png = out / f"{NAME}.png"
    plot_fig9(png, data, DOCS if args.docs else None)
    ref = np.flatnonzero((data["mass_kg"] == 1e-2) & (data["aspect_ratio"] == 4.0) & (data["k"] == 0.2))
    if len(ref):
        i = ref[0]
        print("10 g, AR 4, k 0.2: " + ", ".join(f"{label} {data[name][i]:.4g} W" for name, label in COMPONENTS)
              + f"; total {data['P_total'][i]:.4g} W, specific {data['P_specific'][i]:.4g} W/kg")
    print(f"{len(data['mass_kg'])} designs; P_total from {data['P_total'].min():.3g} to {data['P_total'].max():.3g} W")
    print(f"wrote {png}, {out / (NAME + '.csv')}")
    return out


if __name__ == "__main__":
    main()

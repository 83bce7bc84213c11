"""Fig. 10 of Pohly et al. (2021): mean specific power <P*> = <P>/m (eq. 19) of the rigid-wing Mars
vehicles against vehicle mass, for AR = 2, 4, 6 and k = 0.2, 0.4, 0.6, with hovering animals on Earth as
reference points.

Model: HoverVehicle over a log-spaced mass sweep from 1 g to 1 kg for each (AR, k) (inertial power from
the casadi kinematics, aerodynamic power from the default's phase-resolved moments (navier-stokes-v3,
eq. 16-18); the title names the data).

Reference points (hovering animals on Earth, with their sources): ``REFERENCE_ANIMALS`` of
:mod:`marsflap.explore.design_plots`.

Writes fig10_specific_power.png, fig10_specific_power.csv and fig10_reference_animals.csv to OUT.
"""

import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args  # noqa: E402
from marsflap.explore.design_plots import REFERENCE_ANIMALS, write_fig10  # noqa: E402
from marsflap.explore.paper_figures import fig10_specific_power  # noqa: E402

NAME = "fig10_specific_power"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "3 masses and 2 x 2 (AR, k) (for the tests)", argv)
    if args.quick:
        data = fig10_specific_power(np.array([1e-3, 3e-2, 1.0]), (2.0, 6.0), (0.2, 0.6))
    else:
        data = fig10_specific_power(np.logspace(-3, 0, 13))

    png = write_fig10(out, data, DOCS if args.docs else None)
    lo = np.argmin(data["P_specific_W_per_kg"])
    hi = np.argmax(data["P_specific_W_per_kg"])
    print(f"specific power from {data['P_specific_W_per_kg'][lo]:.3g} W/kg (m = {data['mass_kg'][lo]:.3g} kg, "
          f"AR {data['aspect_ratio'][lo]:g}, k {data['k'][lo]:g}) to {data['P_specific_W_per_kg'][hi]:.3g} W/kg "
          f"(m = {data['mass_kg'][hi]:.3g} kg, AR {data['aspect_ratio'][hi]:g}, k {data['k'][hi]:g}); "
          f"insects ~ {REFERENCE_ANIMALS[0][2]:.3g} W/kg")
    print(f"wrote {png}, {out / (NAME + '.csv')}, {out / 'fig10_reference_animals.csv'}")
    return out


if __name__ == "__main__":
    main()

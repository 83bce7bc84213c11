"""Fig. 10 of Pohly et al. (2021): mean specific power <P*> = <P>/m (eq. 19) of the rigid-wing Mars
vehicles against vehicle mass, for AR = 2, 4, 6 and k = 0.2, 0.4, 0.6, with hovering animals on Earth as
reference points.

Model: HoverVehicle over a log-spaced mass sweep from 1 g to 1 kg for each (AR, k) (inertial power from
the casadi kinematics, aerodynamic power from the default's phase-resolved moments (navier-stokes-v3,
eq. 16-18); the title names the data).

Reference points (body-mass-specific mechanical power in hover, Earth):

* Drosophila virilis (fruit fly): 28.7 W/kg, computed from Navier-Stokes aerodynamic moments and
  analytic inertial torques.  Sun, M. & Tang, J. (2002) "Lift and power requirements of hovering flight
  in Drosophila virilis", J. Exp. Biol. 205, 2413-2427 (abstract).
* Drosophila (fruit fly): 24 cal g^-1 h^-1 = 27.9 W/kg total mechanical power (inertia term
  negligible).  Weis-Fogh, T. (1972) "Energetics of hovering flight in hummingbirds and in Drosophila",
  J. Exp. Biol. 56, 79-104 (summary, item 4).
* Hummingbird (Amazilia fimbriata): 39 cal g^-1 h^-1 = 45.3 W/kg total mechanical power, same source
  (Weis-Fogh 1972, summary item 4).  A bird, shown for scale.

1 cal g^-1 h^-1 = 4.184 J / (1e-3 kg 3600 s) = 1.1622 W/kg.  The sources give power per body mass;
the body masses plotted (2 mg for the Drosophila species, 5 g for the hummingbird) are typical values
for those species, not taken from the sources, and only place the points on the mass axis.

Usage: python runs/fig10_specific_power.py [--out out/fig10_specific_power] [--quick] [--docs]
Writes fig10_specific_power.png, fig10_specific_power.csv and fig10_reference_animals.csv to OUT.
"""

import csv
import textwrap
import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args, save_figure  # noqa: E402
from marsflap.explore.paper_figures import fig10_specific_power  # noqa: E402
from marsflap.surrogate.registry import model_label  # noqa: E402

NAME = "fig10_specific_power"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"
CAL_PER_G_H = 4.184 / (1e-3 * 3600.0)          # W/kg

#: (name, typical body mass kg (indicative), specific power W/kg, source)
REFERENCE_ANIMALS = (
    ("Drosophila virilis", 2e-6, 28.7, "Sun & Tang 2002, J. Exp. Biol. 205:2413 (CFD + inertia)"),
    ("Drosophila", 2e-6, 24.0 * CAL_PER_G_H, "Weis-Fogh 1972, J. Exp. Biol. 56:79 (24 cal/g/h)"),
    ("hummingbird (Amazilia)", 5e-3, 39.0 * CAL_PER_G_H, "Weis-Fogh 1972, J. Exp. Biol. 56:79 (39 cal/g/h)"),
)


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "3 masses and 2 x 2 (AR, k) (for the tests)", argv)
    if args.quick:
        data = fig10_specific_power(np.array([1e-3, 3e-2, 1.0]), (2.0, 6.0), (0.2, 0.6))
    else:
        data = fig10_specific_power(np.logspace(-3, 0, 13))

    keys = list(data)
    with open(out / f"{NAME}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(data[k] for k in keys)):
            w.writerow([f"{x:.6g}" for x in row])
    with open(out / "fig10_reference_animals.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["animal", "typical_body_mass_kg_indicative", "specific_power_W_per_kg", "source"])
        for name, m, p, src in REFERENCE_ANIMALS:
            w.writerow([name, f"{m:g}", f"{p:.4g}", src])

    fig, ax = plt.subplots(figsize=(9.0, 4.8))
    markers = {2.0: "o", 4.0: "s", 6.0: "^"}
    for (AR, k) in sorted(set(zip(data["aspect_ratio"], data["k"]))):
        sel = (data["aspect_ratio"] == AR) & (data["k"] == k)
        ax.loglog(data["mass_kg"][sel], data["P_specific_W_per_kg"][sel], marker=markers.get(AR, "o"),
                  ms=4, color={0.2: "C0", 0.4: "C1", 0.6: "C2"}.get(k, "C3"), lw=1,
                  label=f"Mars, AR {AR:g}, k {k:g}")
    for j, (name, m, p, src) in enumerate(REFERENCE_ANIMALS):
        ax.loglog([m], [p], marker="*Dp"[j % 3], ms=10 - 2 * j, ls="none", color=f"C{4 + j}", zorder=5 - j,
                  label=f"{name} (Earth), {src.split(',')[0]}")
    ax.set_xlabel("vehicle / body mass (kg)")
    ax.set_ylabel(r"mean specific power $\langle P^*\rangle$ (W/kg), rigid wings")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    ax.set_title(textwrap.fill("Fig. 10: specific power, eq. 16-18 (aero part: phase-resolved moments of "
                               f"{model_label('default', 'CL')})", 90), fontsize=8)
    png = save_figure(fig, out / f"{NAME}.png", DOCS if args.docs else None)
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

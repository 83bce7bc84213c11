"""Fig. 9 of Pohly et al. (2021): cycle-mean positive power components of the vehicle (two wings)
over the 36-case design space (Table 3: m = 1, 10, 100, 1000 g; AR = 2, 4, 6; k = 0.2, 0.4, 0.6).

One vectorised HoverVehicle run (36 designs): inertial flap / pitch power from the casadi kinematics
(eq. 15-17, wing mass 2.7 % of the vehicle), aerodynamic flap / pitch power from the phase-resolved
moments of the shipped default (navier-stokes-v3, power_model='eq16-18'; the title names the data).

Usage: python runs/fig9_power_components.py [--out out/fig9_power_components] [--quick] [--docs]
Writes fig9_power_components.png and fig9_power_components.csv to OUT.
"""

import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args, save_figure  # noqa: E402
from marsflap.explore.paper_figures import COMPONENTS, fig9_components, write_fig9_csv  # noqa: E402
from marsflap.surrogate.registry import model_label  # noqa: E402

NAME = "fig9_power_components"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"
def plot(path, data, docs_dir=None):
    masses = sorted(set(data["mass_kg"]))
    fig, axes = plt.subplots(1, len(masses), figsize=(3.4 * len(masses), 4.2), sharey=False, squeeze=False)
    for ax, m in zip(axes[0], masses):
        sel = np.flatnonzero(data["mass_kg"] == m)
        x = np.arange(len(sel))
        width = 0.8 / len(COMPONENTS)
        for j, (name, label) in enumerate(COMPONENTS):
            ax.bar(x + (j - 1.5) * width, data[name][sel], width, label=label, color=f"C{j}")
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xticklabels([f"AR{data['aspect_ratio'][i]:g}\nk{data['k'][i]:g}" for i in sel], fontsize=6)
        ax.set_title(f"m = {m * 1e3:g} g", fontsize=9)
        ax.grid(True, axis="y", which="both", lw=0.3)
    axes[0][0].set_ylabel("mean positive power, two wings (W)")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Fig. 9: positive power per term (inertial: casadi; aero: phase-resolved moments of the default,\n"
                 f"{model_label('default', 'CL')}; total by eq. 16-18)", fontsize=9)
    return save_figure(fig, path, docs_dir)


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "8-case corner subset of the design space", argv)
    data = fig9_components((1e-3, 1e-1), (2.0, 6.0), (0.2, 0.6)) if args.quick else fig9_components()
    write_fig9_csv(out / f"{NAME}.csv", data)
    png = out / f"{NAME}.png"
    plot(png, data, DOCS if args.docs else None)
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

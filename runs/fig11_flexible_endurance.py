"""Fig. 11 of Pohly et al. (2021): (a) specific power of rigid and idealised flexible wings against
vehicle mass for the least-power baseline AR = 2, k = 0.2; (b) hover flight time against payload as the
battery fraction mu = m_b/m goes from 0 to 1 (eq. 21, S_b = 500 kJ/kg, eps = 1), for m = 1, 10, 100,
1000 g with flexible wings (rigid wings dashed).

The idealised flexible wing has no inertial power (chordwise flexibility removes the inertial pitch
power, a resonant root spring the inertial flap power; section 3.4), so its power is the aerodynamic
power alone, here from the default's phase-resolved moments (navier-stokes-v3, eq. 16-18 per axis).  The paper's headline for these
cases: payloads approaching 1 kg (mu = 0) and flight times of the order of 100 min (mu = 1).

Writes fig11_flexible_endurance.png, fig11_specific_power.csv and fig11_flight_time_payload.csv to OUT.
"""

import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args  # noqa: E402
from marsflap.explore.design_plots import plot_fig11  # noqa: E402
from marsflap.explore.paper_figures import fig11_flexible_endurance, write_table  # noqa: E402

NAME = "fig11_flexible_endurance"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"
BASELINE_MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "few masses and battery fractions (for the tests)",
                                   argv)
    if args.quick:
        a, b = fig11_flexible_endurance(np.array([1e-3, 1e-1]), (1e-3, 1.0), 3)
    else:
        a, b = fig11_flexible_endurance(np.logspace(-3, 0, 13), BASELINE_MASSES_KG, 21)
    write_table(out / "fig11_specific_power.csv", a)
    write_table(out / "fig11_flight_time_payload.csv", b)
    png = out / f"{NAME}.png"
    plot_fig11(png, a, b, docs_dir=DOCS if args.docs else None)
    for m in sorted(set(b["mass_kg"])):
        sel = b["mass_kg"] == m
        t = b["flight_time_flexible_min"][sel]
        mu = b["battery_fraction"][sel]
        half = np.interp(0.5, mu, t)
        print(f"m = {m * 1e3:6g} g (AR 2, k 0.2): flexible t_f = {half:.1f} min at mu = 0.5, {t[-1]:.1f} min at mu = 1; "
              f"rigid {np.interp(0.5, mu, b['flight_time_rigid_min'][sel]):.1f} min at mu = 0.5")
    print(f"wrote {png}, {out / 'fig11_specific_power.csv'}, {out / 'fig11_flight_time_payload.csv'}")
    return out


if __name__ == "__main__":
    main()

"""Fig. 8 of Pohly et al. (2021): moments and power over the first two periods of one wing of the
10 g, AR 4, k 0.2 Mars vehicle.

The design comes from HoverVehicle (sizing loop + power).  Inertial moments I_phi phi_ddot,
I_alpha alpha_ddot and powers (eq. 15) come from the casadi kinematics
(:mod:`marsflap.physics.inertial_power`).  The aerodynamic moments and powers come from the phase
model of the sizing surrogate (``--phase-surrogate``, default the shipped navier-stokes-v3: the Fourier
series of C_M,flap(t), C_M,pitch(t) learned from the NS histories, :mod:`marsflap.surrogate.phase_model`;
'quasi-steady' gives the LOW FIDELITY blade-element histories), made dimensional with
M_ref = rho U_ref^2 S c / 2; the aerodynamic power of an axis is -rate x M_aero, as in eq. 15-17
(:mod:`marsflap.physics.axis_power`).  The CSV compares the means of these histories with HoverVehicle's
(eq. 16-18 from the same series) and names the data.  Moments are those the actuator applies:
I phi_ddot and -M_aero (air on wing).

Writes fig8_moments_power.png, fig8_time_history.csv and fig8_means.csv to OUT.
"""

import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args  # noqa: E402
from marsflap.explore.design_plots import write_fig8  # noqa: E402
from marsflap.explore.paper_figures import fig8_histories  # noqa: E402

NAME = "fig8_moments_power"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "coarse time grid (for the tests)", argv)
    v, h, aero = fig8_histories(samples_per_period=40 if args.quick else 400)
    v.update(mass_g=10.0, AR=4.0, k=0.2)
    png = write_fig8(out, v, h, aero, DOCS if args.docs else None)
    print(f"Fig. 8: f = {v['f']:.2f} Hz, Phi = {np.degrees(v['Phi']):.1f} deg, R = {v['R']:.4f} m; "
          f"per wing <P+> inertial flap {v['P_inertial_flap_wing']:.4g} W, pitch {v['P_inertial_pitch_wing']:.4g} W, "
          f"aero flap {v['P_aero_flap_wing']:.4g} W, pitch {v['P_aero_pitch_wing']:.4g} W")
    print(f"wrote {png}, {out / 'fig8_time_history.csv'}, {out / 'fig8_means.csv'}")
    return out


if __name__ == "__main__":
    main()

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

Usage: python runs/fig8_moments_power.py [--out out/fig8_moments_power] [--quick] [--docs]
Writes fig8_moments_power.png, fig8_time_history.csv and fig8_means.csv to OUT.
"""

import csv
import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import figure_script_args, save_figure  # noqa: E402
from marsflap.explore.paper_figures import fig8_histories  # noqa: E402
from marsflap.surrogate.registry import model_label  # noqa: E402

NAME = "fig8_moments_power"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"


def write(out, v, h, aero, docs_dir=None):
    cols = {
        "t_over_T": h["tau"], "t_s": h["t"], "phi_rad": h["phi"], "alpha_rad": h["alpha"],
        "M_inertial_flap_Nm": h["M_flap"], "M_inertial_pitch_Nm": h["M_pitch"],
        "M_aero_flap_Nm": aero["M_flap"], "M_aero_pitch_Nm": aero["M_pitch"],
        "p_inertial_flap_W": h["p_flap"], "p_inertial_pitch_W": h["p_pitch"],
        "p_aero_flap_W": aero["p_flap"], "p_aero_pitch_W": aero["p_pitch"],
    }
    with open(out / "fig8_time_history.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        w.writerows(zip(*(np.asarray(c) for c in cols.values())))
    means = [
        ("inertial flap", np.mean(np.maximum(h["p_flap"], 0)), v["P_inertial_flap_wing"]),
        ("inertial pitch", np.mean(np.maximum(h["p_pitch"], 0)), v["P_inertial_pitch_wing"]),
        ("aero flap", np.mean(np.maximum(aero["p_flap"], 0)), v["P_aero_flap_wing"]),
        ("aero pitch", np.mean(np.maximum(aero["p_pitch"], 0)), v["P_aero_pitch_wing"]),
    ]
    with open(out / "fig8_means.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["component", "mean_positive_power_from_this_history_W", "HoverVehicle_per_wing_W",
                    "HoverVehicle_source"])
        for name, hist, model in means:
            src = "casadi, 1000 samples/period" if name.startswith("inertial") else \
                f"eq. 16-18 from the phase model of {model_label('default', 'CL')} (1000 samples/period)"
            w.writerow([name, f"{hist:.6g}", f"{model:.6g}", src])

    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    t = h["tau"]
    ax = axes[0]
    ax.plot(t, h["M_flap"] * 1e3, "C0-", label=r"inertial flap $I_\phi\ddot\phi$")
    ax.plot(t, h["M_pitch"] * 1e3, "C1-", label=r"inertial pitch $I_\alpha\ddot\alpha$")
    ax.plot(t, aero["M_flap"] * 1e3, "C0--", label=r"aero flap $-M_\phi^{aero}$ (phase model)")
    ax.plot(t, aero["M_pitch"] * 1e3, "C1--", label=r"aero pitch $-M_\alpha^{aero}$ (phase model)")
    ax.set_ylabel("moment (mN m)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(f"one wing, m = {v.get('mass_g', 10):g} g, AR = {v.get('AR', 4):g}, k = {v.get('k', 0.2):g}: "
                 f"f = {v['f']:.1f} Hz, R = {v['R'] * 100:.1f} cm\naero: {aero['label']}", fontsize=8)
    ax = axes[1]
    for key, style, label in (("p_flap", "C0-", "inertial flap"), ("p_pitch", "C1-", "inertial pitch")):
        ax.plot(t, h[key], style, label=f"{label}, <P+> = {np.mean(np.maximum(h[key], 0)):.3g} W")
    for key, style, label in (("p_flap", "C0--", "aero flap"), ("p_pitch", "C1--", "aero pitch")):
        ax.plot(t, aero[key], style, label=f"{label}, <P+> = {np.mean(np.maximum(aero[key], 0)):.3g} W")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t / T")
    ax.set_ylabel("power (W), eq. 15")
    ax.legend(fontsize=7, ncol=2)
    return save_figure(fig, out / "fig8_moments_power.png", docs_dir)


def main(argv=None):
    args, out = figure_script_args(__doc__.splitlines()[0], NAME, "coarse time grid (for the tests)", argv)
    v, h, aero = fig8_histories(samples_per_period=40 if args.quick else 400)
    v.update(mass_g=10.0, AR=4.0, k=0.2)
    png = write(out, v, h, aero, DOCS if args.docs else None)
    print(f"Fig. 8: f = {v['f']:.2f} Hz, Phi = {np.degrees(v['Phi']):.1f} deg, R = {v['R']:.4f} m; "
          f"per wing <P+> inertial flap {v['P_inertial_flap_wing']:.4g} W, pitch {v['P_inertial_pitch_wing']:.4g} W, "
          f"aero flap {v['P_aero_flap_wing']:.4g} W, pitch {v['P_aero_pitch_wing']:.4g} W")
    print(f"wrote {png}, {out / 'fig8_time_history.csv'}, {out / 'fig8_means.csv'}")
    return out


if __name__ == "__main__":
    main()

"""The figures of the design studies the run scripts write: the family of solutions (Fig. 5), the design
optimisation's landscape and Pareto front, the tip-speed cost, and the paper's Figs. 9 and 11.  Each
takes the arrays its study computed (:mod:`marsflap.explore`) and writes one PNG."""

import csv
import textwrap

import numpy as np

from ..campaign.run_outputs import pyplot, save_figure
from ..surrogate.registry import model_label
from .design_limits import RE_MAX_DEFAULT
from .family import PHI_LIMIT_DEG, RE_LIMIT
from .paper_figures import COMPONENTS


def plot_family(fam, path):
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10, 8), sharex=True)
    panels = [("R", "R [m]", None), ("Re", "Re [-]", RE_LIMIT), ("f", "f [Hz]", None),
              ("Phi", r"$\Phi$ [deg]", PHI_LIMIT_DEG)]
    colours = {2.0: "tab:blue", 4.0: "tab:orange", 6.0: "tab:green"}
    styles = {0.2: "-", 0.6: "--"}
    ok = fam["success"]
    for ax, (key, label, limit) in zip(axes.ravel(), panels):
        for ar in np.unique(fam["aspect_ratio"]):
            for k in np.unique(fam["reduced_frequency"]):
                sel = ok & (fam["aspect_ratio"] == ar) & (fam["reduced_frequency"] == k)
                order = np.argsort(fam["mass"][sel])
                ax.plot(fam["mass"][sel][order] * 1e3, fam[key][sel][order], styles.get(k, ":"),
                        color=colours.get(ar, "k"), label=f"AR {ar:g}, k {k:g}")
        if limit is not None:
            ax.axhline(limit, color="k", lw=1.0, ls=":")
            ax.text(1.05, limit, f" {key} = {limit:g}", va="bottom", fontsize=8)
        ax.set_xscale("log")
        if key != "Phi":
            ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("vehicle mass m [g]")
    axes[0, 0].legend(fontsize=7)
    if (~ok).any():
        fig.text(0.5, 0.005, f"{int((~ok).sum())} failed case(s) omitted (see family.csv)", ha="center")
    fig.suptitle("Family of Mars hover solutions (cf. Pohly et al. 2021, Fig. 5)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_landscape(grid, optima, best, path, title):
    plt = pyplot()
    sel = grid["mach_max"] == best["mach_max"]
    ar, k = np.unique(grid["aspect_ratio"][sel]), np.unique(grid["reduced_frequency"][sel])
    P = grid["P_specific_W_per_kg"][sel].reshape(len(ar), len(k)).T
    Re = grid["Re"][sel].reshape(len(ar), len(k)).T
    fig, ax = plt.subplots(figsize=(6.5, 5))
    cs = ax.contourf(ar, k, np.log10(P), levels=20, cmap="viridis")
    fig.colorbar(cs, label=r"log$_{10}$ <P*> [W/kg]")
    ax.contour(ar, k, Re, levels=[RE_MAX_DEFAULT], colors="w", linestyles="--")
    ax.plot([], [], "w--", label="Re = 10 000")
    ax.plot(best["aspect_ratio"], best["reduced_frequency"], "s", mfc="none", mec="r", ms=12, label="grid best")
    for name, o in optima.items():
        ax.plot(o["aspect_ratio"], o["reduced_frequency"], "x" if "SLSQP" in name else "+", ms=10, mew=2,
                color="w" if "SLSQP" in name else "orange", label=name)
    ax.set_xlabel("aspect ratio AR")
    ax.set_ylabel("reduced frequency k")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_pareto(cloud_payload, cloud_tf, cloud_nd, front, path, title):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(cloud_tf, cloud_payload * 1e3, ".", color="0.8", ms=2, label="grid designs x battery fractions")
    ax.plot(cloud_tf[cloud_nd], cloud_payload[cloud_nd] * 1e3, ".", color="tab:blue", ms=4,
            label="non-dominated grid points")
    ok = [r for r in front if r["success"]]
    ax.plot([r["flight_time_min"] for r in ok], [r["payload_kg"] * 1e3 for r in ok], "o-", color="tab:red",
            label="optimiser: max t_f at required payload")
    ax.set_xlabel("hover flight time t_f [min]")
    ax.set_ylabel("payload [g]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_tip_speed_cost(curves, rows, path, model):
    plt = pyplot()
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


def plot_fig9(path, data, docs_dir=None):
    plt = pyplot()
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


def plot_fig11(path, a, b, AR=2.0, k=0.2, docs_dir=None):
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.3))
    ax1.loglog(a["mass_kg"], a["P_specific_rigid_W_per_kg"], "k-o", ms=3, label="rigid")
    ax1.loglog(a["mass_kg"], a["P_specific_flexible_W_per_kg"], "C2-s", ms=3, label="idealised flexible")
    ax1.set_xlabel("vehicle mass (kg)")
    ax1.set_ylabel(r"$\langle P^*\rangle$ (W/kg)")
    ax1.set_title(f"(a) specific power, AR = {AR:g}, k = {k:g}", fontsize=9)
    ax1.grid(True, which="both", lw=0.3)
    ax1.legend(fontsize=8)
    for j, m in enumerate(sorted(set(b["mass_kg"]))):
        sel = b["mass_kg"] == m
        ax2.plot(b["flight_time_flexible_min"][sel], b["payload_kg"][sel], f"C{j}-", marker=".",
                 label=f"{m * 1e3:g} g, flexible")
        ax2.plot(b["flight_time_rigid_min"][sel], b["payload_kg"][sel], f"C{j}--", lw=0.8,
                 label=f"{m * 1e3:g} g, rigid")
    ax2.set_yscale("log")
    ax2.set_xlabel("flight time (min), eq. 21, S_b = 500 kJ/kg, eps = 1")
    ax2.set_ylabel("payload (kg)")
    ax2.set_title(r"(b) payload vs flight time, $\mu = m_b/m$ from 0 to 1", fontsize=9)
    ax2.grid(True, which="both", lw=0.3)
    ax2.legend(fontsize=6, ncol=2)
    fig.suptitle(textwrap.fill("Fig. 11 (eq. 16-18; aerodynamic power from the phase-resolved moments of "
                               f"{model_label('default', 'CL')})", 120), fontsize=9)
    return save_figure(fig, path, docs_dir)


def write_fig8(out, v, h, aero, docs_dir=None):
    """Fig. 8 (one wing's moments and power over two periods, :func:`~marsflap.explore.paper_figures.fig8_histories`):
    fig8_time_history.csv, fig8_means.csv and fig8_moments_power.png in ``out``; returns the PNG."""
    plt = pyplot()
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


#: 1 cal g^-1 h^-1 in W/kg
CAL_PER_G_H = 4.184 / (1e-3 * 3600.0)

#: Reference points (body-mass-specific mechanical power in hover, Earth):
#:
#: * Drosophila virilis (fruit fly): 28.7 W/kg, computed from Navier-Stokes aerodynamic moments and
#:   analytic inertial torques.  Sun, M. & Tang, J. (2002) "Lift and power requirements of hovering flight
#:   in Drosophila virilis", J. Exp. Biol. 205, 2413-2427 (abstract).
#: * Drosophila (fruit fly): 24 cal g^-1 h^-1 = 27.9 W/kg total mechanical power (inertia term
#:   negligible).  Weis-Fogh, T. (1972) "Energetics of hovering flight in hummingbirds and in Drosophila",
#:   J. Exp. Biol. 56, 79-104 (summary, item 4).
#: * Hummingbird (Amazilia fimbriata): 39 cal g^-1 h^-1 = 45.3 W/kg total mechanical power, same source
#:   (Weis-Fogh 1972, summary item 4).  A bird, shown for scale.
#:
#: 1 cal g^-1 h^-1 = 4.184 J / (1e-3 kg 3600 s) = 1.1622 W/kg.  The sources give power per body mass;
#: the body masses plotted (2 mg for the Drosophila species, 5 g for the hummingbird) are typical values
#: for those species, not taken from the sources, and only place the points on the mass axis.
#:
#: Rows: (name, typical body mass kg (indicative), specific power W/kg, source)
REFERENCE_ANIMALS = (
    ("Drosophila virilis", 2e-6, 28.7, "Sun & Tang 2002, J. Exp. Biol. 205:2413 (CFD + inertia)"),
    ("Drosophila", 2e-6, 24.0 * CAL_PER_G_H, "Weis-Fogh 1972, J. Exp. Biol. 56:79 (24 cal/g/h)"),
    ("hummingbird (Amazilia)", 5e-3, 39.0 * CAL_PER_G_H, "Weis-Fogh 1972, J. Exp. Biol. 56:79 (39 cal/g/h)"),
)


def write_fig10(out, data, docs_dir=None):
    """Fig. 10 (:func:`~marsflap.explore.paper_figures.fig10_specific_power`): fig10_specific_power.csv,
    fig10_reference_animals.csv and fig10_specific_power.png in ``out``; returns the PNG."""
    plt = pyplot()
    keys = list(data)
    with open(out / "fig10_specific_power.csv", "w", newline="") as fh:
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
    return save_figure(fig, out / "fig10_specific_power.png", docs_dir)


def plot_kinematics_gains(rows, path, label):
    """Issue 22, item 3: the power saving (rigid and flexible wings) and the flight-time gain of the optimised
    kinematics over the paper's (A 45 deg, delta 2; M_tip 0.1 and free tip speed) against the mass, from the
    rows of :func:`marsflap.explore.optimisation_study.kinematics_optimisation_study`; ``label``: the
    fidelity label (in the title: a low-fidelity number says so)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    panels = ((axes[0], "power_saving", ("rigid_power", "flexible_power"), "specific power saving [%]"),
              (axes[1], "flight_time_gain", ("flight_time",), "flight-time gain [%]"))
    for ax, what, problems, ylabel in panels:
        for prob, marker in zip(problems, "os"):
            sel = [r for r in rows if r["problem"] == prob]
            if not sel:
                continue
            m = [r["mass_kg"] * 1e3 for r in sel]
            for ref, ls in (("paper_mach_0.1", "-"), ("paper_free_tip", "--")):
                ax.plot(m, [r[f"{what}_vs_{ref}_pct"] for r in sel], marker=marker, ls=ls,
                        label=f"{prob.replace('_', ' ')} vs paper kinematics, "
                              f"{'M_tip 0.1' if ref.endswith('0.1') else 'free tip speed'}")
        ax.set_xscale("log")
        ax.set_xlabel("vehicle mass [g]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
    fig.suptitle("\n".join(textwrap.wrap("Optimised kinematics (AR, k, A, delta, M_tip) on Mars: " + label, 130)),
                 fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def kinematics_table(rows, label):
    """The markdown table of :func:`plot_kinematics_gains`'s rows, every number under ``label``."""
    head = ("| mass | problem | AR | k | M_tip | A [deg] | delta | <P*> [W/kg] | saving vs M 0.1 | saving vs free tip "
            "| t_f gain vs M 0.1 | t_f gain vs free tip | binding at the optimum | grid check | drivers |")
    lines = [f"All numbers: {label}.", "", head, "|" + "---|" * 15]
    for r in rows:
        lines.append(f"| {r['mass_kg'] * 1e3:g} g | {r['problem']} | {r['aspect_ratio']:.3g} | "
                     f"{r['reduced_frequency']:.3g} | {r['mach_max']:.3g} | {r['pitch_amplitude_deg']:.3g} | "
                     f"{r['delta']:.3g} | {r['P_specific_W_per_kg']:.4g} | "
                     f"{r['power_saving_vs_paper_mach_0.1_pct']:.1f} % | {r['power_saving_vs_paper_free_tip_pct']:.1f} % | "
                     f"{r['flight_time_gain_vs_paper_mach_0.1_pct']:.1f} % | "
                     f"{r['flight_time_gain_vs_paper_free_tip_pct']:.1f} % | {r['binding']} | "
                     f"{'agrees' if r['grid_agrees'] else 'DISAGREES'} ({r['grid_relative_difference']:+.1e}) | "
                     f"{r.get('driver_status', '')} |")
    return "\n".join(lines)

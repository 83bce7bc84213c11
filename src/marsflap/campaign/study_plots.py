"""The figures of the NS studies the run scripts write: the resolution study, the box convergence, the
flapping-wing and revolving-wing validations, quasi-steady against NS, the NS DOE and the Fig. 7a lift
histories.  Each takes the rows its study computed (:mod:`marsflap.campaign`) and writes one PNG."""

import numpy as np

from . import ns_comparisons as nc
from . import validation_revolving as vr
from .lift_histories import ASPECT_RATIO, K
from .resolution_report import BOX_QUANTITIES as QUANTITIES
from .resolution_report import GCI_TARGET as TARGET
from .run_outputs import pyplot, save_figure


def plot_resolution_study(rows, mesh, tsteps, per, results):
    """resolution.png in ``results``: the means against cells per chord, time steps and periods."""
    plt = pyplot()

    from marsflap.cfd.reader import load_histories

    # a mesh-only check (one time step, no periods run) gets the history and mesh panels only
    tsteps = tsteps if len(tsteps) > 1 else []
    n_panels = 2 + bool(tsteps) + bool(per)
    fig, axes = plt.subplots(1, n_panels, figsize=(4.3 * n_panels, 4))
    ax = list(axes[1:])
    for r in mesh:
        try:
            h = load_histories(r["case"])
        except (KeyError, OSError, RuntimeError):
            continue
        axes[0].plot(h["t_over_T"], h["CL"], lw=0.8, label=f"{r['level']} ({r['cells'] / 1e3:.0f}k)")
    axes[0].set_ylim(-1, 4)
    axes[0].set_xlabel("t / T")
    axes[0].set_ylabel(r"$C_L(t)$")
    axes[0].set_title("lift history per mesh level (cf. paper Fig. A2)")
    axes[0].legend(fontsize=7)
    axes[0].grid(alpha=0.3)
    if mesh:
        ax[0].plot([r["cells"] / 1e3 for r in mesh], [r["CL_mean"] for r in mesh], "o-")
        for r in mesh:
            ax[0].annotate(r["level"], (r["cells"] / 1e3, r["CL_mean"]), fontsize=8)
    ax[0].set_xlabel("cells (thousands)")
    ax[0].set_ylabel(r"$\langle C_L\rangle$ (period 2)")
    ax[0].set_title("mesh (maxCo 1)")
    if tsteps:
        a = ax[1]
        a.plot([r["steps_per_period"] for r in tsteps], [r["CL_mean"] for r in tsteps], "s-")
        for r in tsteps:
            a.annotate(f"Co {r['max_courant']:g}", (r["steps_per_period"], r["CL_mean"]), fontsize=8)
        a.set_xlabel("time steps per period")
        a.set_title("time step")
    if per:
        a = ax[-1]
        cl = per[0]["CL_per_period"]
        a.plot(range(1, len(cl) + 1), cl, "d-")
        a.set_xlabel("period")
        a.set_ylabel(r"$\langle C_L\rangle$ of the period")
        a.set_title("periods")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(results / "resolution_study.png", dpi=120)
    plt.close(fig)


def plot_box_convergence(rows, root):
    """The box convergence figure under ``root``: the GCI of each quantity per study."""
    plt = pyplot()

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    studies = sorted({r["study"] for r in rows})
    colours = {s: plt.cm.tab10(i % 10) for i, s in enumerate(studies)}
    for ax, (q, label) in zip(axes, QUANTITIES.items()):
        for s in studies:
            pts = [r for r in rows if r["study"] == s and r["quantity"] == q and r["cell_steps"]]
            if not pts:
                continue
            x = [r["cell_steps"] for r in pts]
            y = [100 * r["GCI_fine"] for r in pts]
            ax.plot(x, y, "-", color=colours[s], lw=1, label=s)
            for xi, yi, r in zip(x, y, pts):
                ax.plot(xi, yi, "o", color=colours[s],
                        mfc=colours[s] if r["converges"] == "monotone" else "none")
        ax.axhline(100 * TARGET, color="k", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost of the finest level of the triple (cells x time steps)")
        ax.set_title(f"GCI of {label}")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("GCI of the finest level [%] (hollow: not monotone)")
    axes[-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(root / "box_gci.png", dpi=110)
    plt.close(fig)


def plot_flapping_validation(curves, cl_qs, ref, results):
    """The flapping-wing validation figure in ``results``: our C_L(t) per level against the reference."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for lv, (tt, cl) in curves.items():
        ax.plot(tt, cl, lw=0.9, label=f"$C_L$ OpenFOAM ({lv})")
    ax.axhline(cl_qs, color="0.5", ls=":", lw=1, label=f"translational quasi-steady ({cl_qs:.2f})")
    if ref is not None:
        ax.axhline(ref, color="k", lw=1, label=f"Wu & Sun 2004 ({ref:.2f})")
    ax.set_xlabel("t / T")
    ax.set_ylabel("$C_L$ (0.5 rho U² S)")
    ax.set_title("flapping quarter-elliptic wing, AR 3, Wu & Sun (2004) kinematics, Re 200", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(results / "flapping_wing.png", dpi=130)
    plt.close(fig)


def plot_revolving_validation(curves, results):
    cl_ref, cd_ref = vr.dickinson_1999(vr.ALPHA_DEG)
    AR, RE, WINDOW_CHORDS = vr.AR, vr.RE, vr.WINDOW_CHORDS
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for lv, (tr, CL, CD) in curves.items():
        ax.plot(tr, CL, label=f"$C_L$ OpenFOAM ({lv})")
        ax.plot(tr, CD, ls="--", label=f"$C_D$ OpenFOAM ({lv})")
    ax.axhline(cl_ref, color="k", lw=1, label=f"$C_L$ Dickinson et al. 1999 ({cl_ref:.2f})")
    ax.axhline(cd_ref, color="k", lw=1, ls=":", label=f"$C_D$ Dickinson et al. 1999 ({cd_ref:.2f})")
    ax.axvspan(*WINDOW_CHORDS, color="0.9")
    ax.set_ylim(0, 4)
    ax.set_xlabel("chords travelled at $R_2$")
    ax.set_ylabel("force coefficient")
    ax.set_title(f"revolving quarter-elliptic wing, AR {AR:g}, 45 deg, Re {RE:g}", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(results / "revolving_wing.png", dpi=130)
    plt.close(fig)


def plot_qs_ns(rows, summary, path):
    """Quasi-steady against NS, per design of the database."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    ar = np.array([r["aspect_ratio"] for r in rows])
    k = np.array([r["k"] for r in rows])
    re = np.array([r["Re"] for r in rows])
    markers = {0.2: "o", 0.3: "v", 0.4: "s", 0.5: "D", 0.6: "^"}
    ax = axes[0]
    for kv in sorted(set(k)):
        m = k == kv
        sc = ax.scatter(re[m], [r["CL_diff_pct"] for r, mm in zip(rows, m) if mm], c=ar[m],
                        cmap="viridis", vmin=2, vmax=6, marker=markers.get(round(kv, 2), "x"),
                        label=f"k {kv:g}")
    ax.axhspan(-nc.TOLERANCE_PCT, nc.TOLERANCE_PCT, color="tab:green", alpha=0.15)
    ax.set_xscale("log")
    ax.set_xlabel("Re")
    ax.set_ylabel(r"$\langle C_L\rangle$: (NS - QS)/NS [%]")
    ax.legend(fontsize=7)
    fig.colorbar(sc, ax=ax, label="AR")
    for ax, q, lab in ((axes[1], "CL", r"$\langle C_L\rangle$"),
                       (axes[2], "CP_aero_flap", r"$C_{P,flap}$")):
        x = np.array([r[f"{q}_QS"] for r in rows])
        y = np.array([r[f"{q}_NS"] for r in rows])
        ax.scatter(x, y, c=ar, cmap="viridis", vmin=2, vmax=6, s=18)
        lim = [0, 1.05 * max(x.max(), y.max())]
        ax.plot(lim, lim, "k-", lw=0.8)
        ax.plot(lim, [v * 1.1 for v in lim], "k:", lw=0.6)
        ax.plot(lim, [v * 0.9 for v in lim], "k:", lw=0.6)
        ax.set_xlabel(f"{lab} quasi-steady")
        ax.set_ylabel(f"{lab} Navier-Stokes")
    fig.suptitle(f"Quasi-steady vs NS, {summary['n_cases']} of {summary['n_grid']} grid cases "
                 f"({summary['ns_source']})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_ns_doe(rows, path):
    """The NS DOE: 2<L>_NS/W against mass."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.axhspan(0.9, 1.1, color="tab:green", alpha=0.2, label="+-10 %")
    ax.axhline(1.0, color="k", lw=0.8)
    ok = [r for r in rows if r["ok"]]
    ax.plot([r["mass_g"] for r in ok], [r["lift_to_weight_NS"] for r in ok], "o", label="NS")
    ax.set_xscale("log")
    ax.set_xlabel("vehicle mass m [g]")
    ax.set_ylabel(r"$2\langle L\rangle_{NS}/W$")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_lift_histories(rows, label, path, docs_dir=None, ns_label="medium mesh"):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, col in zip(rows, colours):
        ax.plot(row["tau"], row["CL_surrogate"], color=col, label=f"{row['mass_g']:g} g, surrogate")
        if row["ns"] is not None:
            ax.plot(row["ns"]["phase"], row["ns"]["CL"], "o", ms=3, color=col,
                    label=f"{row['mass_g']:g} g, NS ({ns_label})")
    ax.set_xlabel("t / T")
    ax.set_ylabel("C_L (one wing, on 0.5 rho U_ref^2 S)")
    pending = [f"{r['mass_g']:g} g" for r in rows if r["ns"] is None]
    ax.set_title(f"C_L over a cycle, AR {ASPECT_RATIO:g}, k {K:g}\nsurrogate: {label}"
                 + (f"\nNS pending for {', '.join(pending)}" if pending else ""), fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    save_figure(fig, path, docs_dir)

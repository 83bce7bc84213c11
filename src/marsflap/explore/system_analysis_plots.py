"""The figure of the system analysis at scale (``runs/system_analysis.py``): (a) every sampled design's
flight time and payload with the Pareto front of each input set, (b) the fronts at the paper's tip Mach
against Dunne et al. 2020 and the idealised bracket."""

import numpy as np

from . import system_analysis as sa
from .system_analysis_report import DUNNE, MIN_FLIGHT_MIN, front_indices


COLORS = {"sourced": "tab:gray", "what-if": "tab:orange", "ideal": "tab:blue"}


def plot(main, dunne, bracket, path, title, n_dunne):
    """system_analysis.png: ``main`` {input set: run} and ``dunne`` {(input set, wing): run} of
    :func:`marsflap.explore.system_analysis.run_system_analysis`; ``bracket``: the idealised bracket
    {(wing, quantity): value} or None."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(14, 6.4))
    fig.subplots_adjust(left=0.06, right=0.99, top=0.8, bottom=0.09, wspace=0.15)
    rng = np.random.default_rng(0)
    ax = axes[0]
    for name, r in main.items():
        ok = np.flatnonzero(sa.feasible(r))
        n = len(r["status"])
        lab = f"{name}: {ok.size} of {n} designs close"
        if ok.size:
            pick = rng.choice(ok, min(ok.size, 6000), replace=False)
            ax.scatter(r["results"]["flight_time_s"][pick] / 60, np.maximum(r["results"]["payload_kg"][pick] * 1e3, 1e-3),
                       s=2, alpha=0.25, color=COLORS[name], rasterized=True)
            f = front_indices(r)
            if ok.size < 20:               # a few closed designs: mark each one
                ax.plot(r["results"]["flight_time_s"][ok] / 60, r["results"]["payload_kg"][ok] * 1e3, "X",
                        color="k", ms=9, label=lab + " (marked X)")
                continue
            ax.step(r["results"]["flight_time_s"][f] / 60, r["results"]["payload_kg"][f] * 1e3, where="pre",
                    color=COLORS[name], lw=2, label=lab + ", Pareto front")
        else:
            ax.plot([], [], color=COLORS[name], lw=2, label=lab + " (no front)")
    ax.set_title("(a) all sampled designs: mass 1-100 g, AR 2-6, k 0.2-0.6, tip Mach 0.03-0.1, eta 0-1,\n"
                 "battery fraction 0-1; Pareto front (non-dominated in flight time and payload) over all of them",
                 fontsize=8.5)
    ax = axes[1]
    styles = {"rigid": "--", "flexible": "-"}
    for (name, wing), r in dunne.items():
        f = front_indices(r)
        if f.size:
            ax.step(r["results"]["flight_time_s"][f] / 60, r["results"]["payload_kg"][f] * 1e3, where="pre",
                    color=COLORS[name], ls=styles[wing], lw=2, label=f"{name}, {wing} (eta = {0 if wing == 'rigid' else 1})")
        else:
            ax.plot([], [], color=COLORS[name], ls=styles[wing], label=f"{name}, {wing}: no design closes")
    for wing, mk in (("rigid", "v"), ("flexible", "^")):
        d = DUNNE[wing]
        ax.plot([d["flight_time_min"]], [0.3], mk, color="k", ms=10,
                label=f"Dunne et al. 2020 {wing}: max {d['flight_time_min']:g} min / max {d['payload_g']:g} g")
        ax.plot([MIN_FLIGHT_MIN], [d["payload_g"]], mk, color="k", ms=10)
        if bracket:
            ax.plot([bracket[(wing, "flight_time_min")]], [0.3], mk, mfc="none", mec="tab:blue", ms=12, mew=1.5)
            ax.plot([MIN_FLIGHT_MIN], [bracket[(wing, "payload_g")]], mk, mfc="none", mec="tab:blue", ms=12, mew=1.5,
                    label=(f"existing idealised bracket, {wing} (AR x k grid optimum, <= 100 g)"))
    ax.set_title(f"(b) against Dunne et al. 2020: tip Mach 0.1 (the paper's M_max), eta 0 or 1, {n_dunne} designs each;\n"
                 f"markers: max flight time (at 0.3 g) and max payload (at {MIN_FLIGHT_MIN:g} min)", fontsize=8.5)
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(0.1, 1000)
        ax.set_ylim(0.1, 150)
        ax.set_xlabel("flight time (min)")
        ax.set_ylabel("payload (g)")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left", framealpha=0.9)
    fig.suptitle(title, fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)

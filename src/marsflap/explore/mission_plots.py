"""The figures of the mission studies the run scripts write: the feasibility maps (payload x flight
time) and the technology study's map and tornado chart (``runs/mission_feasibility.py``,
``runs/mission_technology.py``)."""

import numpy as np

from ..campaign.run_outputs import pyplot
from ..physics import mass_budget as mb
from .mission_feasibility import CASE_LABELS, DESIGN
from .technology_study import EFFICIENCIES, LABELS, WHAT_IF


def _edges(c):
    """Cell edges of log-spaced centres (geometric midpoints)."""
    mid = np.sqrt(c[1:] * c[:-1])
    return np.concatenate([[c[0] ** 2 / mid[0]], mid, [c[-1] ** 2 / mid[-1]]])


def plot_feasibility(all_maps, payloads, times, path):
    plt = pyplot()
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Rectangle
    fig, axes = plt.subplots(len(all_maps), 3, figsize=(15, 4.2 * len(all_maps)), sharey=True, squeeze=False)
    fig.subplots_adjust(left=0.06, right=0.9, bottom=0.08, top=0.88, wspace=0.08, hspace=0.32)
    finite = np.concatenate([M[np.isfinite(M)] for maps in all_maps.values() for M in maps.values()])
    finite = finite if finite.size else np.array([1e-3, 1.0])
    levels = np.geomspace(max(finite.min() * 1e3, 1.0), finite.max() * 1e3, 15)
    norm = LogNorm(vmin=levels[0], vmax=levels[-1])
    T, P = np.meshgrid(times / 60, payloads * 1e3)
    te, pe = _edges(times / 60), _edges(payloads * 1e3)
    cells = [(ax, case, label, M) for row, (case, maps) in zip(axes, all_maps.items())
             for ax, (label, M) in zip(row, maps.items())]
    for ax, case, label, M in cells:
        bad = ~np.isfinite(M)
        # infeasible: a hatched grey background that the feasible cells cover
        ax.add_patch(Rectangle((te[0], pe[0]), te[-1] - te[0], pe[-1] - pe[0], facecolor="#d0d0d0",
                               hatch="///", edgecolor="#808080", zorder=0))
        if np.any(~bad):
            G = np.ma.masked_invalid(M * 1e3)
            ax.pcolormesh(te, pe, G, norm=norm, cmap="viridis", zorder=1)
            cs = ax.contour(T, P, G, levels=[5, 10, 20, 50, 100, 200, 500, 1000], colors="w", linewidths=0.8,
                            zorder=2)
            ax.clabel(cs, fmt="%g g", fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(te[0], te[-1])
        ax.set_ylim(pe[0], pe[-1])
        ax.set_title(f"{CASE_LABELS[case]}\n{label}: feasible {np.mean(~bad):.0%} of the map", fontsize=9)
        ax.set_xlabel("required flight time (min)")
    for row in axes:
        row[0].set_ylabel("payload (g)")
    cax = fig.add_axes([0.915, 0.08, 0.012, 0.8])
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="viridis"), cax=cax, label="gross mass (g)")
    fig.suptitle(f"Mars hover missions: lightest closed vehicle, AR = {DESIGN[0]:g}, k = {DESIGN[1]:g}, brushless DC + "
                 f"gearbox actuators (top: data-sheet values; bottom: the former unsourced placeholders)\n"
                 f"hatched grey: infeasible (no fixed point of the mass spiral)", fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


#: label offsets (points) of the actuator classes in the map
OFFSETS = {"brushed-dc-gearmotor": (-6, 6), "bldc-gearbox": (-6, -14), "em-resonant": (6, -12)}


def plot_map(M, sps, tds, boundaries, path, title):
    plt = pyplot()
    from matplotlib.colors import LogNorm
    fig, ax = plt.subplots(figsize=(10, 7))
    fig.subplots_adjust(left=0.09, right=0.87, top=0.86, bottom=0.09)
    ax.set_facecolor("#d9d9d9")
    G = np.ma.masked_invalid(M.T * 1e3)
    if G.count():
        norm = LogNorm(vmin=max(G.min(), 1.0), vmax=G.max())
        pc = ax.pcolormesh(sps, tds, G, norm=norm, cmap="viridis", shading="nearest")
        cax = fig.add_axes([0.89, 0.09, 0.018, 0.77])
        fig.colorbar(pc, cax=cax, label=f"lightest closed gross mass (g), efficiency {EFFICIENCIES[0]:.3g}")
    styles = ("-", "--", "-.", ":")
    for (eff, sp_line), ls in zip(boundaries.items(), styles):
        ax.plot(sp_line, tds, color="k" if eff == EFFICIENCIES[0] else "tab:red", ls=ls, lw=1.6,
                label=f"least specific power that closes, efficiency {eff:.3g}")
    for name, cls in mb.ACTUATOR_CLASSES.items():
        ax.plot(cls["specific_power"], cls["torque_density"], "o", mfc="w", mec="k", ms=7)
        ax.annotate(f"{name} (eff. {cls['efficiency']:.2g})", (cls["specific_power"], cls["torque_density"]),
                    textcoords="offset points", xytext=OFFSETS.get(name, (6, 4)), fontsize=8,
                    ha="right" if OFFSETS.get(name, (6, 4))[0] < 0 else "left")
    ax.plot(WHAT_IF["specific_power"], mb.ACTUATOR_CLASSES["bldc-gearbox"]["torque_density"], "s", mfc="w",
            mec="tab:red", ms=7)
    ax.annotate("what-if (eff. 0.63)", (WHAT_IF["specific_power"], 10.0), textcoords="offset points",
                xytext=(8, -3), fontsize=8, color="tab:red")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(sps[0], sps[-1])
    ax.set_ylim(tds[0], tds[-1])
    ax.set_xlabel("actuator specific power (peak W per kg of actuator)")
    ax.set_ylabel("actuator torque density at the wing root (N m/kg)")
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    fig.suptitle(title, fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_tornado(base, bars, path, title):
    plt = pyplot()
    height = 1.9 + 0.7 * len(bars)
    fig, ax = plt.subplots(figsize=(10, height))
    fig.subplots_adjust(left=0.2, right=0.97, top=1 - 0.95 / height, bottom=0.6 / height)
    finite = [v * 1e3 for b in bars for v in (b["mass_low_kg"], b["mass_high_kg"]) if np.isfinite(v)] + [base * 1e3]
    lo_x, hi_x = min(finite), max(finite)
    span = hi_x - lo_x
    edge_r = hi_x + 0.25 * span
    for y, b in enumerate(reversed(bars)):
        for end, color in (("low", "tab:blue"), ("high", "tab:orange")):
            m = b[f"mass_{end}_kg"] * 1e3
            x = m if np.isfinite(m) else edge_r
            ax.barh(y, x - base * 1e3, left=base * 1e3, color=color, alpha=0.8, height=0.6,
                    hatch=None if np.isfinite(m) else "//", edgecolor="k" if not np.isfinite(m) else None)
            txt = f"{b[end]:g}: " + (f"{m:.4g} g" if np.isfinite(m) else "infeasible")
            right = x > base * 1e3 or (x == base * 1e3 and end == "high")
            ax.text(x + (0.01 if right else -0.01) * span, y + (0.0 if x != base * 1e3 else (0.2 if right else -0.2)),
                    txt, fontsize=7.5, ha="left" if right else "right", va="center")
    ax.axvline(base * 1e3, color="k", lw=1)
    ax.set_yticks(range(len(bars)), [LABELS.get(b["name"], b["name"]) for b in reversed(bars)])
    ax.set_ylim(-0.6, len(bars) - 0.1)
    ax.set_xlim(lo_x - 0.15 * span, edge_r + 0.15 * span)
    ax.set_xlabel(f"closed gross mass (g); baseline {base * 1e3:.4g} g (black line); blue: low end, orange: high end, "
                  "hatched: infeasible", fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)

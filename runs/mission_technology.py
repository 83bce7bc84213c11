"""What a mission needs from its actuators (issue 20 item 4): the feasibility map of a mission in the
technology plane (actuator specific power x torque density, at stated efficiencies), the least specific
power and torque density that close a set of missions, and a tornado of the gross mass over the mass
budget's unsourced inputs.

Logic: :mod:`marsflap.explore.technology_study` and :mod:`marsflap.explore.mission_technology` (one open-loop MissionBudget run over a design grid x
gross masses, then the budget's own functions for every technology point; closed-loop re-solves for the
tornado and for checks of the map).

Usage: python runs/mission_technology.py [--out runs/results/mission_technology] [--quick]
Writes technology_map.png, tornado.png, technology_map.csv, least_technology.csv, map_checks.csv,
tornado.csv, summary.json and summary.md to OUT.
"""

import argparse
import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402
from marsflap.explore.technology_study import EFFICIENCIES, LABELS, WHAT_IF, technology_study  # noqa: E402
from marsflap.physics import mass_budget as mb  # noqa: E402

NAME = "mission_technology"
#: label offsets (points) of the actuator classes in the map
OFFSETS = {"brushed-dc-gearmotor": (-6, 6), "bldc-gearbox": (-6, -14), "em-resonant": (6, -12)}

def plot_map(M, sps, tds, boundaries, path, title):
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=f"runs/results/{NAME}")
    ap.add_argument("--quick", action="store_true", help="small grids (tests)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tables, plots, summary, md = technology_study(args.quick)
    for name, columns in tables.items():
        write_csv(out / name, columns)
    plot_map(*plots["map"][:4], out / "technology_map.png", plots["map"][4])
    plot_tornado(*plots["tornado"][:2], out / "tornado.png", plots["tornado"][2])
    from _common import run_context
    summary["context"] = run_context()
    write_json(out / "summary.json", summary)
    (out / "summary.md").write_text(md)
    print(f"wrote {out} in {summary['runtime_s']:.0f} s")
    return summary


if __name__ == "__main__":
    main()

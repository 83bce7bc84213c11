"""Mission feasibility: which payload x flight-time missions close a mass budget on Mars, for rigid,
partially elastic and flexible wings; the minimum-mass design of one mission checked against a grid;
the actuator class as a discrete choice; sanity numbers against Dunne et al. 2020 and Ingenuity.

The study and its input sets are ``marsflap.explore.mission_feasibility``; this script writes its
tables and draws the figure.

Usage: python runs/mission_feasibility.py [--out runs/results/mission_feasibility] [--quick]
Writes mission_feasibility.png, feasibility_map.csv, verification.csv, optimum.csv, optimum_grid.csv,
actuator_doe.csv, required_specific_power.csv, comparison.csv and summary.json to OUT.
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
from matplotlib.patches import Rectangle  # noqa: E402

from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402
from marsflap.explore.mission_feasibility import CASE_LABELS, DESIGN, feasibility_study  # noqa: E402

NAME = "mission_feasibility"


def _edges(c):
    """Cell edges of log-spaced centres (geometric midpoints)."""
    mid = np.sqrt(c[1:] * c[:-1])
    return np.concatenate([[c[0] ** 2 / mid[0]], mid, [c[-1] ** 2 / mid[-1]]])


def plot(all_maps, payloads, times, path):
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=f"runs/results/{NAME}")
    ap.add_argument("--quick", action="store_true", help="small maps and grids (tests)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tables, messages, maps, summary = feasibility_study(args.quick)
    for name, columns in tables.items():
        write_csv(out / name, columns)
    (out / "actuator_doe_messages.txt").write_text(messages)
    plot(maps["maps"], maps["payloads"], maps["times"], out / f"{NAME}.png")
    write_json(out / "summary.json", summary)
    print(f"wrote {out} in {summary['runtime_s']:.0f} s")
    return summary


if __name__ == "__main__":
    main()

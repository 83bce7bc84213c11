"""The figures of the mesh correction (``runs/mesh_correction.py``): the ratio r at the study points with
the fitted model across k (:func:`plot`), and the error of the corrected data against the cost of a case
(:func:`plot_cost_curve`)."""

import math

import numpy as np

from . import mesh_ladders as ml


#: Re of the model lines in the figure (the database grid's lowest, middle and highest)
FIGURE_RE = (100.0, 1224.744871391589, 15000.0)


FIGURE_AR = (2.0, 4.0, 6.0)


def plot(result, path):
    """correction.png: r at the points and the fitted model across k, per quantity and AR."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    qs = list(result["quantities"])
    fig, axes = plt.subplots(len(qs), len(FIGURE_AR), figsize=(13, 3.3 * len(qs)), sharex=True, squeeze=False)
    lo, hi = math.log(100.0), math.log(15000.0)
    cmap = plt.cm.viridis
    col = lambda re: cmap(0.85 * min(max((math.log(re) - lo) / (hi - lo), 0.0), 1.0))  # noqa: E731
    for i, q in enumerate(qs):
        res = result["quantities"][q]
        m = res["model"]
        kk = np.linspace(m.box["k"][0], m.box["k"][1], 60)
        for j, ar in enumerate(FIGURE_AR):
            ax = axes[i, j]
            if m.box["aspect_ratio"][0] - 1e-9 <= ar <= m.box["aspect_ratio"][1] + 1e-9:
                for re in FIGURE_RE:
                    if m.box["Re"][0] * (1 - 1e-9) <= re <= m.box["Re"][1] * (1 + 1e-9):
                        r, _ = m.evaluate(ar, kk, re)
                        ax.plot(kk, r, "-", color=col(re), lw=1.5, label=f"model, Re {re:.0f}")
            for p in res["points"]:
                near = min(FIGURE_AR, key=lambda a: abs(a - p["aspect_ratio"]))
                if near != ar:
                    continue
                exact = abs(p["aspect_ratio"] - ar) < 1e-9
                mk = "o" if p["method"] == "richardson" else "s"
                ax.errorbar(p["k"], p["r"], yerr=p["u_r"], fmt=mk, color=col(p["Re"]),
                            mfc=col(p["Re"]) if exact else "none", capsize=3, ms=6,
                            label=f"{p['study']} ({p['method']})")
            ax.axhline(1.0, color="k", lw=0.6, ls=":")
            ax.set_title(f"{ml.QUANTITIES[q]}, AR {ar:g}  (model: {res['chosen']})", fontsize=9)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel("r = converged / medium")
            if i == len(qs) - 1:
                ax.set_xlabel("k")
            ax.legend(fontsize=6, loc="best")
    fig.suptitle("Mesh correction ratio: points (circle: Richardson target, square: finest level; bars: U) "
                 "and the fitted model; colour = Re", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_cost_curve(curve, floor, path):
    """cost_curve.png: error against the cost of one case, per quantity, with the floor."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    qs = list(ml.QUANTITIES)
    fig, axes = plt.subplots(1, len(qs), figsize=(13, 3.8), sharey=True)
    for ax, q in zip(axes, qs):
        rows = [r for r in curve["levels"] if r["cost"] and "error" not in r["quantities"][q]]
        x = [r["cost"]["cell_steps_per_period"] for r in rows]
        for key, style, label in (("uncorrected_rms", "o--", "data at the level, uncorrected (rms)"),
                                  ("loo_rms", "s-", "corrected, leave-one-out (rms)"),
                                  ("combined_error", "D-", "corrected, combined error (stated)")):
            ax.plot(x, [100 * r["quantities"][q][key] for r in rows], style, label=label)
        for r, xi in zip(rows, x):
            ax.annotate(r["level"], (xi, 100 * r["quantities"][q]["combined_error"]), fontsize=7,
                        textcoords="offset points", xytext=(3, 4))
        fr = [r for r in floor["rows"] if r["cost"] and r["u_target_rms"].get(q) is not None]
        ax.plot([r["cost"]["cell_steps_per_period"] for r in fr], [100 * r["u_target_rms"][q] for r in fr],
                "k^:", label=f"floor: target uncertainty vs finest level ({floor['n_ladders']} ladders)")
        for r in fr:
            ax.annotate(f"finest {r['finest']}", (r["cost"]["cell_steps_per_period"], 100 * r["u_target_rms"][q]),
                        fontsize=7, textcoords="offset points", xytext=(3, -10))
        ax.axhline(5.0 if q == "CL" else 7.0, color="r", lw=0.8, ls=":", label="issue 19 goal")
        ax.set_xscale("log")
        ax.set_title(ml.QUANTITIES[q], fontsize=10)
        ax.set_xlabel("cost of one case: cells x time steps per period")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("relative error (%)")
    axes[-1].legend(fontsize=7, loc="upper right")
    fig.suptitle("Mesh-corrected NS data: error against the cost of a case (precision against marsflap's "
                 "own finer meshes)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)

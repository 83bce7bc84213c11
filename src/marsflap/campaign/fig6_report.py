"""The report of the paper's Fig. 6 with marsflap's own Navier-Stokes solver (``runs/fig6_ns_verification.py``):
the 36 designs of Table 3 sized with a surrogate (:func:`size`), the table of 2<L>_NS/W per design with the
reason a design lies outside the paper's +-10 % band (:func:`rows_of`, :func:`why_outside`), its spread,
what closing the loop changed (:func:`loop_changes`), the table files and the figure (:func:`plot`)."""

import csv
import itertools
import json
import math
from pathlib import Path

import numpy as np

from marsflap.campaign.fig6 import was_not_run
from marsflap.explore.sizing import size_design
from marsflap.surrogate.grid import TRAINING_DOMAIN


MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)


ASPECT_RATIOS = (2.0, 4.0, 6.0)


REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)


BAND = 0.10          # the paper's +-10 % (section 3.2)


def case_list(quick=False):
    """The (mass kg, AR, k) of Table 3, or two designs (``quick``: the fewest time steps)."""
    if quick:
        return [(1e-2, 2.0, 0.6), (1e-3, 2.0, 0.6)]       # k 0.6: fewest time steps
    return list(itertools.product(MASSES_KG, ASPECT_RATIOS, REDUCED_FREQUENCIES))


def size(cases, surrogate):
    """Size the (mass, AR, k) cases with HoverSizing (``marsflap.api.size_design``); returns the
    design dicts that ``verify_designs`` takes (SI units) plus AR, k, Re and the domain flag."""
    m, ar, k = (np.array(x, float) for x in zip(*cases))
    r = size_design(m, ar, k, surrogate=surrogate, domain_check="warn")
    out = []
    for i in range(len(cases)):
        out.append({"mass": float(m[i]), "aspect_ratio": float(ar[i]), "reduced_frequency": float(k[i]),
                    "Re": float(r["Re"][i]), "CL": float(r["CL"][i]), "c": float(r["c"][i]),
                    "R": float(r["R"][i]), "f": float(r["f"][i]),
                    "Phi": math.radians(float(r["Phi"][i])),          # size_design gives degrees
                    "rho": float(r["rho"][i]), "mu": float(r["mu"][i]),
                    "U_ref": float(r["U_ref"][i]), "g": float(r["g"][i]),
                    "out_of_domain": bool(r["out_of_domain"][i])})
    return out


def why_outside(d, rec, fidelity):
    """The reason a design's 2<L>_NS/W is outside the band (or '')."""
    if not rec.get("ok"):
        if was_not_run(rec):
            return "not verified yet (stopped before its NS case started; a rerun resumes)"
        return "NS case failed: " + rec.get("error", "?")[:200]
    lw = rec["lift_to_weight_NS"]
    if abs(lw - 1.0) <= BAND:
        return ""
    why = [f"surrogate <CL> {d['CL']:.3f} vs NS {rec['CL_NS']:.3f} (eq. 7: {rec['CL_diff_pct']:+.1f} %)"]
    lo, hi = TRAINING_DOMAIN["Re"]
    if d["Re"] > hi:
        why.append(f"Re {d['Re']:.0f} above the training grid ({hi:g})")
    if d["out_of_domain"]:
        why.append("outside the surrogate's training domain")
    if fidelity != "high":
        why.append(f"surrogate fidelity '{fidelity}'")
    return "; ".join(why)


def spread(records):
    """max, mean, std ... of 2<L>_NS/W over the verified records, and how many are within 10 % / 5 %."""
    lw = np.array([r["lift_to_weight_NS"] for r in records if r.get("ok")])
    if lw.size == 0:
        return {"n": 0}
    return {"n": int(lw.size), "max_abs_dev": float(np.max(np.abs(lw - 1))),
            "mean_abs_dev": float(np.mean(np.abs(lw - 1))), "std": float(np.std(lw)),
            "min": float(lw.min()), "max": float(lw.max()),
            "n_within_10pct": int(np.sum(np.abs(lw - 1) <= BAND)),
            "n_within_5pct": int(np.sum(np.abs(lw - 1) <= 0.05))}


def rows_of(designs, records, fidelity, round_name):
    """One table row per design of a round."""
    rows = []
    for d, r in zip(designs, records):
        rows.append({"round": round_name, "mass_g": d["mass"] * 1e3, "aspect_ratio": d["aspect_ratio"],
                     "k": d["reduced_frequency"], "Re": d["Re"], "Phi_deg": math.degrees(d["Phi"]),
                     "f_Hz": d["f"], "CL_surrogate": d["CL"], "ok": r.get("ok", False),
                     "CL_NS": r.get("CL_NS", math.nan),
                     "lift_to_weight_NS": r.get("lift_to_weight_NS", math.nan),
                     "CL_diff_pct_eq7": r.get("CL_diff_pct", math.nan),
                     "cycle_change_CL": r.get("cycle_change_CL", math.nan),
                     "case_wall_s": r.get("wall_s", math.nan),
                     "out_of_domain": d["out_of_domain"], "why_outside_band": why_outside(d, r, fidelity),
                     "case_dir": r.get("case_dir", "")})       # the case's name (under <out>/cases/)
    return rows


def loop_changes(rows1, rows2):
    """Design by design, what closing the loop changed: the re-sized Re, the surrogate's <CL> and
    the NS <CL> (percent), and |2<L>_NS/W - 1| before and after.  Where the NS <CL> moves by about
    as much as the surrogate's, the remaining deviation is the NS data's own scatter (cycle-to-cycle
    change, mesh), which retraining cannot remove."""
    per, d_ns, d_sur = [], [], []
    for a, b in zip(rows1, rows2):
        if not (a["ok"] and b["ok"]):
            continue
        c = {"mass_g": a["mass_g"], "aspect_ratio": a["aspect_ratio"], "k": a["k"],
             "Re_change_pct": 100 * (b["Re"] / a["Re"] - 1),
             "CL_surrogate_change_pct": 100 * (b["CL_surrogate"] / a["CL_surrogate"] - 1),
             "CL_NS_change_pct": 100 * (b["CL_NS"] / a["CL_NS"] - 1),
             "abs_dev_before": abs(a["lift_to_weight_NS"] - 1), "abs_dev_after": abs(b["lift_to_weight_NS"] - 1)}
        per.append(c)
        d_ns.append(abs(c["CL_NS_change_pct"]))
        d_sur.append(abs(c["CL_surrogate_change_pct"]))
    if not per:
        return {"n": 0}
    return {"n": len(per), "n_closer_to_1": sum(c["abs_dev_after"] < c["abs_dev_before"] for c in per),
            "mean_abs_CL_NS_change_pct": float(np.mean(d_ns)), "max_abs_CL_NS_change_pct": float(np.max(d_ns)),
            "mean_abs_CL_surrogate_change_pct": float(np.mean(d_sur)),
            "max_abs_CL_surrogate_change_pct": float(np.max(d_sur)), "per_design": per}


def write_table(rows, path_csv, path_md, title):
    """rows as CSV and as a markdown table (every column but the case directory)."""
    keys = list(rows[0])
    with open(path_csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, keys)
        w.writeheader()
        w.writerows(rows)
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    md = [f"# {title}", "", "| " + " | ".join(keys[:-1]) + " |", "|" + "---|" * (len(keys) - 1)]
    md += ["| " + " | ".join(fmt(r[k]) for k in keys[:-1]) + " |" for r in rows]
    Path(path_md).write_text("\n".join(md) + "\n")


def plot(rounds, path, title):
    """Left: the paper's view (Fig. 6, +-10 % band); right: the same points zoomed to their range."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    markers = {2.0: "o", 4.0: "s", 6.0: "^"}
    colors = {0.2: "tab:blue", 0.4: "tab:orange", 0.6: "tab:red"}
    values = []
    for ax in axes:
        ax.axhspan(1 - BAND, 1 + BAND, color="tab:green", alpha=0.15, label="$\\pm$10 % (paper)")
        ax.axhline(1.0, color="k", lw=0.8)
        for j, (name, rows) in enumerate(rounds):
            for r in rows:
                if not r["ok"]:
                    continue
                values.append(r["lift_to_weight_NS"])
                # small horizontal offsets separate AR, k and the rounds at one mass
                off = 1.0 + 0.06 * (r["aspect_ratio"] - 4.0) / 2 + 0.02 * (r["k"] - 0.4) / 0.2
                ax.plot(r["mass_g"] * off, r["lift_to_weight_NS"], markers.get(r["aspect_ratio"], "x"),
                        color=colors.get(r["k"], "gray"), mfc="none" if j else colors.get(r["k"], "gray"),
                        ms=6)
        ax.set_xscale("log")
        ax.set_xlabel("vehicle mass m [g]")
        ax.set_ylabel(r"$2\langle L\rangle_{NS}/W$")
        ax.grid(alpha=0.3)
    for ar, mk in markers.items():
        axes[0].plot([], [], mk, color="gray", label=f"AR {ar:g}")
    for k, c in colors.items():
        axes[0].plot([], [], "-", color=c, label=f"k {k:g}")
    if len(rounds) > 1:
        axes[0].plot([], [], "o", mfc="none", color="gray", label="after closing the loop")
    axes[0].set_ylim(1 - 1.2 * BAND, 1 + 1.2 * BAND)
    axes[0].set_title("as the paper's Fig. 6", fontsize=9)
    axes[0].legend(fontsize=7, ncol=2)
    if values:
        half = max(0.01, 1.15 * max(abs(v - 1) for v in values))
        axes[1].set_ylim(1 - half, 1 + half)
        axes[1].set_title(f"zoom: filled first round, open after closing the loop "
                          f"(max |dev| {max(abs(v - 1) for v in values) * 100:.1f} %)", fontsize=9)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def report_lines(rows, summary):
    """What the script prints at the end: one line per row (with why it is outside the band), the
    spread and, after closing the loop, its spread and what it changed."""
    lines = [f"[{r['round']}] m {r['mass_g']:g} g AR {r['aspect_ratio']:g} k {r['k']:g}: Re {r['Re']:.0f}, "
             f"2<L>_NS/W = {r['lift_to_weight_NS']:.3f}" + (f"  ({r['why_outside_band']})"
                                                            if r["why_outside_band"] else "") for r in rows]
    lines.append("spread: " + json.dumps(summary["spread"]))
    loop = summary.get("closed_loop") or {}
    if "spread" in loop:
        lines.append("after closing the loop: " + json.dumps(loop["spread"]))
        ch = loop["changes"]
        if ch["n"]:
            lines.append(f"closing the loop moved 2<L>_NS/W closer to 1 for {ch['n_closer_to_1']}/{ch['n']} designs; "
                         f"|change| of the surrogate <CL> mean {ch['mean_abs_CL_surrogate_change_pct']:.2f} %, "
                         f"of the NS <CL> mean {ch['mean_abs_CL_NS_change_pct']:.2f} %")
    return lines


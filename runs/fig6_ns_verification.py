"""The paper's Fig. 6 with marsflap's own Navier-Stokes solver: size the 36 designs of Table 3
(m = 1, 10, 100, 1000 g; AR 2, 4, 6; k 0.2, 0.4, 0.6) with a surrogate, verify each with OpenFOAM
(``marsflap.campaign.fig6.verify_designs``: the one NS batch runner, marsflap.campaign.batch) and
plot 2<L>_NS/W against m with the +-10 % band (Pohly et al. 2021, section 3.2, Fig. 6).

Since the sizing balances 2<L> = W with the surrogate's <CL>, 2<L>_NS/W = <CL>_NS/<CL>_surrogate:
a design outside the band is one where the surrogate misses NS by more than 10 % (eq. 7); the
table says why where the reason is known (outside the training domain, Re above the grid, a
low-fidelity or partial surrogate, a failed NS case).

``--close-loop`` (issue item 5): append the verified designs to the training set (``--train-dataset``,
default the NS database), retrain, re-size the 36 designs with the new model, verify them again and
report whether the spread max|2<L>_NS/W - 1| shrinks.

``--mesh-correction FILE``: the NS <CL> of each design times the mesh correction r_CL(AR, k, Re)
(``runs/mesh_correction.py``), the v2 settings (Fig. 6 at the new settings, issue 13 item 7); a design
outside the correction's fitted box is reported as not verified, never extrapolated.

``--quick``: two designs (10 g and 1 g, AR 2, k 0.6) on the 'tiny' mesh, 2 periods, 1 rank, a
one-member network with few steps: the whole chain in seconds, for tests.

Resumable: each design's NS record is written to ``<record>/cases/<case>.json`` (or
``<out>/records``) as it lands, ``--commit`` commits it, and a rerun takes recorded designs from
there instead of solving them again; ``--stop-at HH:MM`` starts no new case after that time (the
closing-the-loop round then waits for a rerun).

Usage: python runs/fig6_ns_verification.py [--surrogate default] [--level medium] [--n-periods 4]
          [--n-procs 2] [--close-loop] [--train-dataset CSV] [--quick] [--out out/fig6_ns]
          [--record runs/results/fig6_ns] [--commit] [--stop-at HH:MM] [--retry-failed]
"""

import argparse
import itertools
import json
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.api import size_design  # noqa: E402
from _common import git_commit  # noqa: E402
from marsflap.campaign.batch import parse_stop_at  # noqa: E402
from marsflap.campaign.run_outputs import relative_path  # noqa: E402
from marsflap.cfd.settings import LEVELS  # noqa: E402
from marsflap.surrogate import registry  # noqa: E402
from marsflap.surrogate.build import train_model  # noqa: E402
from marsflap.surrogate.dataset import Dataset  # noqa: E402
from marsflap.surrogate.grid import TRAINING_DOMAIN  # noqa: E402
from marsflap.campaign.fig6 import apply_mesh_correction, dataset_from_verified, verify_designs, was_not_run  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
NS_DATASET = HERE / "results" / "ns_database" / "navier_stokes.csv"
MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIOS = (2.0, 4.0, 6.0)
REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
BAND = 0.10          # the paper's +-10 % (section 3.2)


def case_list(quick=False):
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
    lw = np.array([r["lift_to_weight_NS"] for r in records if r.get("ok")])
    if lw.size == 0:
        return {"n": 0}
    return {"n": int(lw.size), "max_abs_dev": float(np.max(np.abs(lw - 1))),
            "mean_abs_dev": float(np.mean(np.abs(lw - 1))), "std": float(np.std(lw)),
            "min": float(lw.min()), "max": float(lw.max()),
            "n_within_10pct": int(np.sum(np.abs(lw - 1) <= BAND)),
            "n_within_5pct": int(np.sum(np.abs(lw - 1) <= 0.05))}


def rows_of(designs, records, fidelity, round_name):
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
    import csv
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


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--surrogate", default="default", help="model name or path that sizes the designs")
    p.add_argument("--level", choices=list(LEVELS), default="medium")
    p.add_argument("--n-periods", type=int, default=4)
    p.add_argument("--n-procs", type=int, default=2)
    p.add_argument("--close-loop", action="store_true", help="append, retrain, re-size, re-verify")
    p.add_argument("--train-dataset", default=None,
                   help="training set the verified designs are appended to (default: the NS database; "
                        "--quick: the shipped quasi-steady set)")
    p.add_argument("--members", type=int, default=5)
    p.add_argument("--adam-steps", type=int, default=1500)
    p.add_argument("--lbfgs-steps", type=int, default=300)
    p.add_argument("--quick", action="store_true", help="2 designs, tiny mesh, 2 periods (tests)")
    p.add_argument("--out", default="out/fig6_ns", help="cases, models, and the outputs")
    p.add_argument("--record", default=None, help="also copy table/plot/summary here (runs/results/fig6_ns)")
    p.add_argument("--commit", action="store_true",
                   help="git-commit each design's NS record as it lands (needs --record)")
    p.add_argument("--stop-at", default=None, help="HH:MM UTC after which no new NS case starts")
    p.add_argument("--retry-failed", action="store_true", help="rerun designs recorded as failed")
    p.add_argument("--mesh-correction", default=None,
                   help="correction.json of runs/mesh_correction.py: scale the NS <CL> by r_CL(AR, k, Re) "
                        "(the v2 settings: medium level, corrected)")
    p.add_argument("--run-first", default=None, metavar="AR,K",
                   help="start the designs with this aspect ratio and reduced frequency first, e.g. '4,0.2' "
                        "(the Fig. 7a designs), so that a batch stopped early has them")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    if a.run_first is not None:
        try:
            ar, k = (float(v) for v in a.run_first.split(","))
        except ValueError:
            p.error(f"--run-first = {a.run_first!r}: give the aspect ratio and reduced frequency as 'AR,K', "
                    "e.g. '4,0.2'")
        a.run_first = (ar, k)
    if a.commit and not a.record:
        p.error("--commit needs --record (the records are committed from there)")
    try:
        parse_stop_at(a.stop_at)
    except ValueError as exc:
        p.error(str(exc))
    if a.quick:
        a.level, a.n_periods, a.n_procs = "tiny", 2, 1
        a.members, a.adam_steps, a.lbfgs_steps = 1, 100, 30
        if a.train_dataset is None:
            a.train_dataset = str(registry.MODELS["quasi-steady"] / "quasi_steady.csv")
    if a.train_dataset is None:
        a.train_dataset = str(NS_DATASET)
    return a


def main(argv=None):
    a = parse_args(argv)
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    cases = case_list(a.quick)
    fidelity = registry.load_ensemble(a.surrogate, "CL").manifest.get("fidelity", "unknown")
    print(f"Fig. 6: {len(cases)} designs sized with surrogate {registry.describe(a.surrogate)}; "
          f"NS at level {a.level}, {a.n_periods} periods; outputs in {out}", flush=True)
    records_dir = (Path(a.record) if a.record else out / "records").resolve() / "cases"

    def on_case(round_name, designs):
        def commit(index, rec):
            d = designs[index]
            msg = (f"Fig. 6 NS ({round_name}): m {d['mass'] * 1e3:g} g AR {d['aspect_ratio']:g} "
                   f"k {d['reduced_frequency']:g}: " + (f"2<L>_NS/W {rec['lift_to_weight_NS']:.3f} (this level, "
                                                        f"before any mesh correction), "
                                                        f"{rec['wall_s']:.0f} s" if rec["ok"] else "FAILED"))
            print(msg, flush=True)
            if a.commit:
                try:
                    git_commit([records_dir], msg, cwd=ROOT)
                except (RuntimeError, OSError) as exc:     # a failed commit must not stop the DOE
                    print(f"WARNING: {exc}; the record stays in {records_dir}", flush=True)
        return commit

    kw = dict(level=a.level, n_periods=a.n_periods, n_procs=a.n_procs, progress=not a.no_progress,
              results_dir=records_dir, retry_failed=a.retry_failed, stop_at=parse_stop_at(a.stop_at))
    designs = size(cases, a.surrogate)
    first = [i for i, (_, ar, k) in enumerate(cases) if a.run_first and (ar, k) == a.run_first]
    recs = verify_designs(designs, out / "cases", on_case=on_case("sized", designs), run_first=first, **kw)
    if a.mesh_correction:
        recs = apply_mesh_correction(designs, recs, a.mesh_correction)
    rows = rows_of(designs, recs, fidelity, "sized")
    rounds = [("sized", rows)]
    summary = {"surrogate": a.surrogate, "surrogate_label": registry.describe(a.surrogate),
               "level": a.level, "n_periods": a.n_periods, "n_designs": len(cases),
               "spread": spread(recs)}
    n_not_run = sum(map(was_not_run, recs))
    summary["n_not_run"] = n_not_run
    if a.close_loop and n_not_run:
        print(f"{n_not_run} designs not verified yet (stopped at {a.stop_at}): the closing-the-loop "
              f"round waits for a rerun", flush=True)
        summary["closed_loop"] = {"pending": f"{n_not_run} first-round designs not verified yet"}
    elif a.close_loop:
        base = Dataset.load(a.train_dataset)
        new = dataset_from_verified(designs, recs)
        new.outputs = {o: new.outputs[o] for o in base.outputs if o in new.outputs} | {
            o: np.full(new.n_cases, np.nan) for o in base.outputs if o not in new.outputs}
        merged = base.append(new)
        merged.name = base.name + "_plus_verified"
        merged.split = dict(base.split)           # verified designs train; held-out cases stay
        merged.source = {**base.source, "appended": f"{new.n_cases} NS-verified Fig. 6 designs"}
        model_dir = out / "model_closed_loop"
        metrics = train_model(merged, model_dir, outputs=("CL", "CP_aero_flap", "CP_aero_pitch"),
                              n_members=a.members, progress=not a.no_progress,
                              adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps)
        designs2 = size(cases, str(model_dir))
        recs2 = verify_designs(designs2, out / "cases", on_case=on_case("closed loop", designs2), **kw)
        if a.mesh_correction:
            recs2 = apply_mesh_correction(designs2, recs2, a.mesh_correction)
        rows2 = rows_of(designs2, recs2, fidelity, "closed loop")
        rounds.append(("closed loop", rows2))
        rows = rows + rows2
        summary["closed_loop"] = {"train_dataset": relative_path(a.train_dataset, ROOT), "n_base": base.n_cases,
                                  "n_appended": new.n_cases, "model_dir": relative_path(model_dir, ROOT),
                                  "metrics": metrics, "spread": spread(recs2),
                                  "n_not_run": sum(map(was_not_run, recs2))}
        summary["closed_loop"]["changes"] = loop_changes(rows[:len(cases)], rows2)
        s0, s1 = summary["spread"], summary["closed_loop"]["spread"]
        if s0.get("n") and s1.get("n"):
            summary["closed_loop"]["spread_shrinks"] = s1["max_abs_dev"] < s0["max_abs_dev"]
    title = (f"2<L>_NS/W of {len(cases)} designs, sized with {a.surrogate} "
             f"({fidelity} fidelity), NS {a.level} mesh" + (" x mesh correction" if a.mesh_correction else ""))
    summary["mesh_correction"] = a.mesh_correction
    write_table(rows, out / "fig6.csv", out / "fig6.md", title)
    plot(rounds, out / "fig6.png", title)
    summary["rows"] = rows
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    if a.record:
        rec = Path(a.record)
        rec.mkdir(parents=True, exist_ok=True)
        for n in ("fig6.csv", "fig6.md", "fig6.png", "summary.json"):
            (rec / n).write_bytes((out / n).read_bytes())
    for r in rows:
        print(f"[{r['round']}] m {r['mass_g']:g} g AR {r['aspect_ratio']:g} k {r['k']:g}: Re {r['Re']:.0f}, "
              f"2<L>_NS/W = {r['lift_to_weight_NS']:.3f}" + (f"  ({r['why_outside_band']})"
                                                             if r["why_outside_band"] else ""))
    print("spread:", json.dumps(summary["spread"]))
    if a.close_loop and "spread" in summary["closed_loop"]:
        print("after closing the loop:", json.dumps(summary["closed_loop"]["spread"]))
        ch = summary["closed_loop"]["changes"]
        if ch["n"]:
            print(f"closing the loop moved 2<L>_NS/W closer to 1 for {ch['n_closer_to_1']}/{ch['n']} designs; "
                  f"|change| of the surrogate <CL> mean {ch['mean_abs_CL_surrogate_change_pct']:.2f} %, "
                  f"of the NS <CL> mean {ch['mean_abs_CL_NS_change_pct']:.2f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())

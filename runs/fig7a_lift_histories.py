"""A Fig. 7a analogue (Pohly et al. 2021, section 3.3): C_L(t) over a cycle for the 1, 10, 100 and
1000 g vehicles at AR 4, k 0.2, the phase-resolved surrogate against Navier-Stokes.

Each design is sized with ``--surrogate`` (the shipped model by default); its lift history over one
period comes from the phase model of ``--phase-surrogate`` (:mod:`marsflap.surrogate.phase_model`:
Fourier series of C_L(tau); the title names its data and fidelity) and, where a record of the same
design with phase-binned histories exists under ``--records`` (the v2 Table 3 runs,
``runs/results/fig6_ns_v2/cases``), the NS phase-bin means over the averaged periods.  The table
gives <CL> of both and the rms difference of the histories (bin means of the series against the NS
bins) over the amplitude of the NS history.

Usage: python runs/fig7a_lift_histories.py [--phase-surrogate default] [--records DIR]
          [--mesh-correction runs/results/mesh_correction/correction.json]
          [--out out/fig7a_lift_histories] [--docs]
Writes fig7a_lift_histories.png, .csv and .md to OUT (and the PNG to docs/figures with --docs).
"""

import argparse
import json
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import save_figure, write_csv  # noqa: E402
from marsflap.api import size_design  # noqa: E402
from marsflap.physics import moment_harmonics as mh  # noqa: E402
from marsflap.surrogate.phase_model import load_phase_model  # noqa: E402

HERE = Path(__file__).resolve().parent
MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIO, K = 4.0, 0.2
RECORDS = HERE / "results" / "fig6_ns_v2" / "cases"
DOCS = HERE.parent / "docs" / "figures"


def _design_of(record):
    """(mass kg, AR, paper k) of a Fig. 6 record's sized design (point: mass, R, c, Phi)."""
    p = record.get("point") or {}
    if not all(k in p for k in ("mass", "R", "c", "Phi")):
        return None
    ar = p["R"] / p["c"]
    return p["mass"], ar, 1.0 / (2.0 * p["Phi"] * ar)        # eq. 13 as printed: Phi = 1/(2 k AR)


def find_ns_history(records_dir, mass, aspect_ratio, k):
    """The phase-binned histories of the finished record of that design, or None."""
    for path in sorted(Path(records_dir).glob("*.json")):
        try:
            rec = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        d = _design_of(rec)
        binned = (rec.get("histories") or {}).get("phase_binned")
        if (rec.get("status") == "done" and d and binned and math.isclose(d[0], mass, rel_tol=1e-6)
                and math.isclose(d[1], aspect_ratio, rel_tol=1e-6) and math.isclose(d[2], k, rel_tol=1e-6)):
            return binned, path.name
    return None


def histories(phase_surrogate="default", records_dir=RECORDS, surrogate="default", masses=MASSES_KG,
              n_tau=200, mesh_correction=None):
    """Rows per design: mass, Re, the surrogate's C_L(tau) and <CL>, the NS bins (or None) and <CL>.
    ``mesh_correction`` (a correction.json): the NS bins are multiplied by r_CL(AR, k, Re) of the design,
    as the v2 model's training histories were (uniformly: the level, not the shape)."""
    model = load_phase_model(phase_surrogate)
    r_cl = None
    if mesh_correction:
        from marsflap.campaign.mesh_correction import load_correction
        r_cl = load_correction(mesh_correction)[0]["CL"]
    sized = size_design(np.array(masses), ASPECT_RATIO, K, surrogate=surrogate)
    tau = np.arange(n_tau) / n_tau
    rows = []
    for i, m in enumerate(masses):
        Re = float(sized["Re"][i])
        x = np.array([[ASPECT_RATIO, K * _k_factor(model), Re]])
        coeffs, _ = model.predict(x)
        cl = coeffs[0, 0]
        row = {"mass_g": m * 1e3, "Re": Re, "tau": tau, "CL_surrogate": mh.evaluate(cl, tau),
               "CL_mean_surrogate": float(cl[0]), "ns": None, "CL_mean_ns": None, "rms_over_amplitude": None}
        found = find_ns_history(records_dir, m, ASPECT_RATIO, K)
        if found:
            binned, name = found
            ns = np.asarray(binned["CL"])
            if r_cl is not None:
                ns = ns * float(np.asarray(r_cl.evaluate(ASPECT_RATIO, K, Re)).ravel()[0])
            row.update(ns={"phase": np.asarray(binned["phase"]), "CL": ns, "record": name},
                       CL_mean_ns=float(ns.mean()))
            amp = 0.5 * (ns.max() - ns.min())
            row["rms_over_amplitude"] = float(np.sqrt(np.mean((mh.bin_means_of(cl, ns.size) - ns) ** 2)) / amp)
        rows.append(row)
    return rows, model.manifest.get("label", phase_surrogate)


def _k_factor(model):
    from marsflap.physics.wing import k_convention_factor
    return k_convention_factor("paper", model.k_convention)


def plot(rows, label, path, docs_dir=None, ns_label="medium mesh"):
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


def write_tables(rows, label, out, ns_label="medium mesh"):
    cols = {"mass_g": [r["mass_g"] for r in rows], "Re": [r["Re"] for r in rows],
            "CL_mean_surrogate": [r["CL_mean_surrogate"] for r in rows],
            "CL_mean_ns": [r["CL_mean_ns"] if r["CL_mean_ns"] is not None else float("nan") for r in rows],
            "history_rms_over_amplitude": [r["rms_over_amplitude"] if r["rms_over_amplitude"] is not None
                                           else float("nan") for r in rows]}
    write_csv(out / "fig7a_lift_histories.csv", cols)
    lines = [f"# C_L over a cycle, AR {ASPECT_RATIO:g}, k {K:g} (Fig. 7a analogue)", "",
             f"Surrogate: phase model of {label}.  NS: phase-bin means of the v2 Table 3 records "
             f"({ns_label}).", "",
             "| m (g) | Re | <CL> surrogate | <CL> NS | history rms / amplitude |", "|---|---|---|---|---|"]
    for r in rows:
        ns = f"{r['CL_mean_ns']:.4f}" if r["CL_mean_ns"] is not None else "pending"
        err = f"{r['rms_over_amplitude']:.3f}" if r["rms_over_amplitude"] is not None else "-"
        lines.append(f"| {r['mass_g']:g} | {r['Re']:.0f} | {r['CL_mean_surrogate']:.4f} | {ns} | {err} |")
    (out / "fig7a_lift_histories.md").write_text("\n".join(lines) + "\n")


def main(argv=None):
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument("--phase-surrogate", default="default")
    ap_.add_argument("--mesh-correction", default=None,
                     help="correction.json: scale the NS histories by r_CL (compare with a corrected model)")
    ap_.add_argument("--surrogate", default="default")
    ap_.add_argument("--records", default=str(RECORDS))
    ap_.add_argument("--out", default="out/fig7a_lift_histories")
    ap_.add_argument("--docs", action="store_true", help="also write the PNG to docs/figures")
    args = ap_.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, label = histories(args.phase_surrogate, args.records, args.surrogate,
                            mesh_correction=args.mesh_correction)
    ns_label = "medium mesh x mesh correction" if args.mesh_correction else "medium mesh"
    plot(rows, label, out / "fig7a_lift_histories.png", DOCS if args.docs else None, ns_label)
    write_tables(rows, label, out, ns_label)
    print((out / "fig7a_lift_histories.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())

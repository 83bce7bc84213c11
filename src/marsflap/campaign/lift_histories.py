"""A Fig. 7a analogue (Pohly et al. 2021, section 3.3): C_L(t) over a cycle for the 1, 10, 100 and
1000 g vehicles at AR 4, k 0.2, the phase-resolved surrogate against Navier-Stokes
(``runs/fig7a_lift_histories.py`` draws it).

Each design is sized with the given surrogate; its lift history over one period comes from a phase
model (:mod:`marsflap.surrogate.phase_model`: Fourier series of C_L(tau)) and, where a record of the
same design with phase-binned histories exists in the records folder (the Table 3 runs), the NS
phase-bin means over the averaged periods.  The table gives <CL> of both and the rms difference of the
histories (bin means of the series against the NS bins) over the amplitude of the NS history.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from marsflap.explore.sizing import size_design
from marsflap.physics import moment_harmonics as mh
from marsflap.surrogate.phase_model import load_phase_model

from .run_outputs import write_csv

MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIO, K = 4.0, 0.2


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


def histories(phase_surrogate="default", records_dir=".", surrogate="default", masses=MASSES_KG,
              n_tau=200, mesh_correction=None):
    """Rows per design: mass, Re, the surrogate's C_L(tau) and <CL>, the NS bins (or None) and <CL>.
    ``mesh_correction`` (a correction.json): the NS bins are multiplied by r_CL(AR, k, Re) of the design,
    as the v2 model's training histories were (uniformly: the level, not the shape)."""
    model = load_phase_model(phase_surrogate)
    r_cl = None
    if mesh_correction:
        from .mesh_correction import load_correction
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


def write_tables(rows, label, out, ns_label="medium mesh"):
    """fig7a_lift_histories.csv and .md in ``out``."""
    out = Path(out)
    cols = {"mass_g": [r["mass_g"] for r in rows], "Re": [r["Re"] for r in rows],
            "CL_mean_surrogate": [r["CL_mean_surrogate"] for r in rows],
            "CL_mean_ns": [r["CL_mean_ns"] if r["CL_mean_ns"] is not None else float("nan") for r in rows],
            "history_rms_over_amplitude": [r["rms_over_amplitude"] if r["rms_over_amplitude"] is not None
                                           else float("nan") for r in rows]}
    write_csv(out / "fig7a_lift_histories.csv", cols)
    lines = [f"# C_L over a cycle, AR {ASPECT_RATIO:g}, k {K:g} (Fig. 7a analogue)", "",
             f"Surrogate: phase model of {label}.  NS: phase-bin means of the Table 3 records "
             f"({ns_label}).", "",
             "| m (g) | Re | <CL> surrogate | <CL> NS | history rms / amplitude |", "|---|---|---|---|---|"]
    for r in rows:
        ns = f"{r['CL_mean_ns']:.4f}" if r["CL_mean_ns"] is not None else "pending"
        err = f"{r['rms_over_amplitude']:.3f}" if r["rms_over_amplitude"] is not None else "-"
        lines.append(f"| {r['mass_g']:g} | {r['Re']:.0f} | {r['CL_mean_surrogate']:.4f} | {ns} | {err} |")
    (out / "fig7a_lift_histories.md").write_text("\n".join(lines) + "\n")

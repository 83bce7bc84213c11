"""The validation of the NS set-up against Li & Nabawy (2022) (issue 19): their reference numbers
(each with where it is from), their dimensional case as a :class:`~marsflap.cfd.design.FlappingDesign`,
the set-up variants that test one difference at a time, the read-back of their plotted histories, and
the rows and GCI of the comparison, and its outputs (:func:`write_outputs`).
``runs/validate_li_nabawy.py`` runs the cases (through :func:`marsflap.campaign.batch.run_batch`).

Publication (not produced here): G. Li and M. R. A. Nabawy (2022), "Wing planform effect on the
aerodynamics of insect wings", Insects 13(5):459.  OpenFOAM-7 pimpleFoam, laminar, one wing, no
body; their case files, kinematics generator and results are public (issue 19):

* lhooz/threeD_insectWings: ``templates/case_template`` (overset-free AMI sphere: ``blockMeshDict``
  scale 2.2, outer radius 2.42 m, snappyHexMesh wing region), ``controlDict`` (deltaT 1e-3 s,
  fixed; endTime 5.0 s: 5 cycles at f = 1 Hz), ``FOforceCoefficients`` (liftDir (1 0 0), Aref, magUInf
  from the kinematics generator), ``wing_geometry/ar3.0_ofs0.0_r1h0.5.STL`` (R = 180 mm, mean chord
  60 mm, 3 mm = 5 % thick, leading edge 0.25 c(r) ahead of the pitch axis);
* lhooz/flapping_wing_motion_scripts: ``kinematic_functions.py`` and
  ``flapping_benchmark_3d_wing_motions.py`` (the stroke and pitch functions, see
  ``marsflap.cfd.wing_kinematics.LiNabawyKinematics``), ``wplanform_data_re100.csv`` (R, f = 1 Hz,
  nu, S,
  U = 2 Phi f r2 R, r1_hat, r2_hat per AR), ``3dbm_kinematic_cases_re100/*.dat`` (the motion tables,
  which ``LiNabawyKinematics`` reproduces to 0.004 deg in stroke and 2e-7 deg in pitch);
* lhooz/0_plotting_scripts, ``geometry_effect_fw_figures/``: their cycle means (mean over
  t in [4, 5] s, the 5th cycle, of a spline of the history), ``figure_convergence/
  meancf_convergence.dat`` (3 and 6 million cells, dt 1e-3 and 5e-4), ``figure_transient_AR/
  meancf_transient_AR.dat`` (AR 1.5-7.5 at Re 100), ``figure_transient_Re/meancf_RE.dat`` (Re 100,
  1000, 8000 at AR 3), and the plotted C_L(t), C_D(t) of the 5th cycle as vector paths in
  ``figure_transient_AR/transient_AR.svg`` (their raw histories, geometry_effect_fw_data/, are not
  in the repository): :func:`svg_histories` reads them back (the cycle means of the read-back
  curves are within 0.2 % of their .dat values), stored in ``li_nabawy_reference.json``.

Experimental anchor: their Robofly comparison (``figure_validations/mcf_*.dat``, cases
``FF_validation_cases/`` after Dickinson et al. 1999) is NOT usable: the experimental series are not
in the repositories (``3_validation_data`` is not stored), the plotting script rescales them by an
unexplained factor (``vplotting_functions.py``: experiment / 1.1, Sun & Tang / 3.1), and the "mcf"
means carry no stated normalisation (their CFD: magUInf 16.09, Aref 1.5578, not tied to the
experiment's); their own CFD differs from the rescaled experiment by 18-28 %.
"""

import json
import math
import re
from pathlib import Path

import numpy as np

from ..cfd.case import read_case_meta
from ..cfd.design import BetaPlanform, FlappingDesign
from ..cfd.settings import LEVELS
from ..cfd.wing_kinematics import LiNabawyKinematics
from .grid_convergence import observed_order


_PLOT = "lhooz/0_plotting_scripts geometry_effect_fw_figures/"
#: the reference; every number says where it is from ('file': their repositories, 'paper': its text
#: as quoted in issue 19)
REFERENCE = {
    "source": "Li, G. & Nabawy, M. R. A. (2022). Wing planform effect on the aerodynamics of insect "
              "wings. Insects 13(5):459",
    "kind": "computed (3D Navier-Stokes, OpenFOAM-7 pimpleFoam, laminar)",
    "stroke_amplitude_deg": 160.0,          # file: wplanform_data_re100.csv header; paper
    "stroke_ramp_fraction": 0.25,           # file: flapping_benchmark_3d_wing_motions.py
    "alpha_m_deg": 45.0,                    # file: pitch rate 360 f / (2 * 0.25), 90 deg per flip
    "rotation_fraction": 0.25,              # file: pitching_wave_form [0.25]; paper: 25 % of the cycle
    "f_Hz": 1.0,                            # file: wplanform_data_re100.csv
    "mean_chord_m": 0.06,                   # file: R / AR = 180 mm / 3 (S 0.0107974 m^2, R^2/S = 3.0006)
    "r1_hat": 0.5,                          # file and paper
    "r2_hat": 0.5592807586230594,           # file: wplanform_data_re100.csv (paper: 0.559)
    "thickness_over_c": 0.05,               # file: csv header t/c 0.05, STL 3 mm; paper 5 %
    "pitch_axis_fraction": 0.25,            # file: the STL (leading edge at 0.25 c(r) ahead of the axis)
    "time_step_over_T": 1e-3,               # file: templates/case_template/backGround/system/controlDict
    "n_cycles": 5,                          # file: controlDict endTime 5.0 at f = 1 Hz
    "domain_radius_over_R": 2.42 / 0.18,    # file: backGround blockMeshDict (scale 2.2, radius 1.1)
    "averaging": "mean over the 5th cycle, t/T in [4, 5] (file: cplotting_functions.py, spline integral)",
    "normalisation": "0.5 rho U^2 S, U = 2 Phi f r2 R (Phi peak to peak, rad), S one wing, Re = U c / nu "
                     "with c = S/R (file: FOforceCoefficients Aref = S, magUInf = U; .nu files)",
    "points": {
        "AR3_Re100": {"aspect_ratio": 3.0, "Re": 100.0,
                      "CL_mean": 1.4604713, "CL_mean_fine": 1.4705917, "CD_mean": 2.0463542,
                      "CD_mean_fine": 2.0524993,
                      "cells": {"CL_mean": 3e6, "CL_mean_fine": 6e6},
                      "where": _PLOT + "figure_convergence/meancf_convergence.dat (3 and 6 million cells, "
                               "dt 1e-3; dt 5e-4: 1.4597931 / 1.4700657); paper: 1.460 / 1.471, <CD> 2.05; "
                               "figure_transient_AR/meancf_transient_AR.dat gives CD 2.0537677 for the "
                               "same 3 M case"},
        "AR1.5_Re100": {"aspect_ratio": 1.5, "Re": 100.0, "CL_mean": 1.2132503, "CD_mean": 2.4590442,
                        "where": _PLOT + "figure_transient_AR/meancf_transient_AR.dat (3 M-cell set-up)"},
        "AR4.5_Re100": {"aspect_ratio": 4.5, "Re": 100.0, "CL_mean": 1.5598243, "CD_mean": 1.9790354,
                        "where": _PLOT + "figure_transient_AR/meancf_transient_AR.dat"},
        "AR6_Re100": {"aspect_ratio": 6.0, "Re": 100.0, "CL_mean": 1.5612736, "CD_mean": 1.9268338,
                      "where": _PLOT + "figure_transient_AR/meancf_transient_AR.dat"},
        "AR7.5_Re100": {"aspect_ratio": 7.5, "Re": 100.0, "CL_mean": 1.4763028, "CD_mean": 1.8364727,
                        "where": _PLOT + "figure_transient_AR/meancf_transient_AR.dat"},
        "AR3_Re1000": {"aspect_ratio": 3.0, "Re": 1000.0, "CL_mean": 1.7683933, "CD_mean": 1.9559486,
                       "where": _PLOT + "figure_transient_Re/meancf_RE.dat (its C_L(t) only as a PNG)"},
    },
    "experimental_anchor": None,
    "experimental_anchor_status": "NOT usable: see the module docstring (Robofly series not stored, rescaled "
                                  "by unexplained factors, no stated normalisation)",
}
MAIN_POINT = "AR3_Re100"
TARGET_PCT = 5.0
#: sensitivity variants of the set-up (``--variant``): RunSettings changes run at the same levels,
#: recorded as the point "<point>+<variant>"; each names the difference from theirs it tests
VARIANTS = {
    "domain2": ({"domain_scale": 2.0}, "far field twice as far (16 c beyond the wing; theirs 40 c)"),
    "dt1000": ({"steps_per_period": 1000}, "fixed time step T/1000 as theirs (ours: maxCo 1)"),
    "schemes": ({"schemes": "li-nabawy"}, "their discretisation schemes (cellLimited gradients, "
                "limitedLinearV 1 convection; ours: linear gradients, linearUpwind)"),
    "outer3": ({"n_outer_correctors": 3, "n_correctors": 4},
               "3 PIMPLE outer / 4 pressure correctors with their residual control (theirs: up to 10 / 4; "
               "ours: 1 / 2)"),
}


def base_point(key):
    """The sweep point of a summary key: 'AR3_Re100+domain2' -> 'AR3_Re100'."""
    return key.split("+")[0]


def design(point=MAIN_POINT, reference=REFERENCE):
    """Their dimensional case: c = 60 mm, R = c AR, f = 1 Hz, rho = 1, nu = U c / Re with
    U = 2 Phi f r2 R (``wplanform_data_re100.csv``); beta planform, pitch axis at 0.25 c."""
    p = reference["points"][point]
    c, rho = reference["mean_chord_m"], 1.0
    R = p["aspect_ratio"] * c
    kin = LiNabawyKinematics(f=reference["f_Hz"], Phi=math.radians(reference["stroke_amplitude_deg"]),
                             alpha_m=math.radians(reference["alpha_m_deg"]),
                             rotation_fraction=reference["rotation_fraction"],
                             stroke_ramp_fraction=reference["stroke_ramp_fraction"])
    pl = BetaPlanform(r1_hat=reference["r1_hat"], r2_hat=reference["r2_hat"],
                      pitch_axis_fraction=reference["pitch_axis_fraction"])
    u = kin.reference_speed(pl.r2_hat * R)
    return FlappingDesign(c=c, R=R, rho=rho, mu=rho * u * c / p["Re"], U_ref=u, kinematics=kin,
                          planform=pl, label=f"Li & Nabawy 2022 validation, {point}")


def distance_pct(value, ref):
    return None if ref is None or value is None else 100.0 * (value - ref) / ref


# ------------------------------------------------------------------------------------------
# their plotted histories
# ------------------------------------------------------------------------------------------
def svg_histories(svg_text, t_range=(4.0, 5.0), ylims=((-1.5, 4.5), (-1.5, 4.5)), n_curves=5):
    """The data curves of a two-panel matplotlib SVG (their ``transient_AR.svg``: C_L left, C_D
    right, one curve per AR, plotted with ``set_xlim(t_range)`` and ``set_ylim(ylims[i])``) as
    [{'t': [...], 'y': [...], 'color': '#...'} per curve] per panel.  Axes boxes come from the
    ``axes_N`` background patches; curves are the ``line2d`` paths with a clip path (the data lines),
    in drawing order; points are kept inside t_range."""
    panels = []
    for m in re.finditer(r'<g id="axes_\d+">\s*<g id="patch_\d+">\s*<path d="M ([\d.]+) ([\d.]+)\s*'
                         r'L ([\d.]+) [\d.]+\s*L [\d.]+ ([\d.]+)', svg_text):
        x0, y0, x1, y1 = (float(m.group(i)) for i in (1, 2, 3, 4))   # y0 bottom, y1 top (px)
        panels.append((m.end(), x0, x1, y0, y1))
    if len(panels) != len(ylims):
        raise ValueError(f"expected {len(ylims)} axes in the SVG, found {len(panels)}")
    out = []
    for i, (start, x0, x1, yb, yt) in enumerate(panels):
        end = panels[i + 1][0] if i + 1 < len(panels) else len(svg_text)
        seg = svg_text[start:end]
        lo, hi = ylims[i]
        curves = []
        for c in re.finditer(r'<path clip-path="[^"]*" d="([^"]*)"[^>]*style="([^"]*)"', seg):
            pts = np.array(re.findall(r"[ML] ([-\d.]+) ([-\d.]+)", c.group(1)), float)
            t = t_range[0] + (pts[:, 0] - x0) / (x1 - x0) * (t_range[1] - t_range[0])
            y = lo + (yb - pts[:, 1]) / (yb - yt) * (hi - lo)
            keep = (t >= t_range[0] - 1e-3) & (t <= t_range[1] + 1e-3)
            colour = re.search(r"stroke:(#[0-9a-fA-F]+)", c.group(2))
            curves.append({"t": np.clip(t[keep], *t_range).tolist(), "y": y[keep].tolist(),
                           "color": colour.group(1) if colour else None})
        out.append(curves[:n_curves])
    return out


def cycle_mean(t, y):
    t, y = np.asarray(t, float), np.asarray(y, float)
    return float(np.trapezoid(y, t) / (t[-1] - t[0]))


def reference_histories(path):
    """The stored read-back of their plotted 5th-cycle C_L(t), C_D(t), or None."""
    p = Path(path)
    return json.loads(p.read_text()) if p.exists() else None


# ------------------------------------------------------------------------------------------
# per-case extras: the 5th-cycle means and history (kept in the case record)
# ------------------------------------------------------------------------------------------
def period_extras(case):
    """C_D per period and the phase-binned C_L, C_D of the last period, from the case's forces."""
    from marsflap.cfd.reader import (_interval_mean, coefficient_histories, phase_binned,
                                     read_force_history)
    meta = read_case_meta(case)
    d = FlappingDesign.from_dict(meta["design"])
    n = int(meta["settings"]["n_periods"])
    t, F, M = read_force_history(case)
    h = coefficient_histories(d, t, F, M)
    T = d.period
    cd = [_interval_mean(t, h["CD"], i * T, (i + 1) * T) for i in range(n)]
    last = phase_binned(t, {"CL": h["CL"], "CD": h["CD"]}, T, (n - 1) * T, n * T)
    return {"CD_per_period": cd, "last_period_histories": last}


def row_of(point, lv, res, ref):
    cl5, cd5 = res["CL_per_period"][-1], (res.get("CD_per_period") or [None])[-1]
    return {"point": point, "level": lv, "cells_per_chord": LEVELS[lv].cells_per_chord, "cells": res["cells"],
            "steps_per_period": res["steps_per_period"], "n_periods": res["n_periods"],
            "wall_s": res["wall_s"], "n_procs": res["n_procs"],
            "CL_last_period": cl5, "CD_last_period": cd5, "CL_per_period": res["CL_per_period"],
            "CD_per_period": res.get("CD_per_period"), "CL_periods_2_to_n": res["CL_mean"],
            "meshed_area_over_S": res.get("meshed_area_over_S"),
            "CL_diff_pct": distance_pct(cl5, ref["CL_mean"]),
            "CL_diff_pct_to_fine": distance_pct(cl5, ref.get("CL_mean_fine")),
            "CD_diff_pct": distance_pct(cd5, ref["CD_mean"]),
            "last_period_histories": res.get("last_period_histories")}


def gci(rows):
    """GCI (Celik et al. 2008, ``marsflap.campaign.grid_convergence``) of the last-period <CL>, <CD>
    on the three finest levels run (h = 1/cells per chord)."""
    rows = sorted(rows, key=lambda r: r["cells_per_chord"])[-3:]
    if len(rows) < 3:
        return None
    fine = list(reversed(rows))
    h = [1.0 / r["cells_per_chord"] for r in fine]
    out = {"levels": [r["level"] for r in fine]}
    for q in ("CL_last_period", "CD_last_period"):
        vals = [r[q] for r in fine]
        if all(v is not None for v in vals):
            out[q] = observed_order(h, vals)
    return out


DIFFERENCES = [
    "thickness: ours zero thickness (a staircase baffle in the plane z = 0); theirs 5 % of the mean chord "
    "(3 mm, flat plate with a snappyHexMesh surface and 6 prism layers)",
    "planform: ours the beta distribution (r1 0.5, r2 0.5593) as a staircase of cells of the finest size, "
    "strip areas kept, leading edge snapped to the grid at 0.25 c(r) ahead of the axis; theirs the smooth "
    "STL of the same distribution",
    "mesh: ours a Cartesian block with three nested refinement boxes moving rigidly with the wing, "
    "10^4-10^5 cells; theirs an AMI sphere (rotating inner region) refined by snappyHexMesh to level 6 at "
    "the wing, 3 and 6 million cells",
    "domain: ours a box 8 c beyond the wing (13 R / 40 c for theirs: a sphere of radius 2.42 m at R = 0.18 m)",
    "motion: the same functions (their kinematic_functions.py, reproduced to 0.004 deg); ours sampled "
    "400 times per period and a Courant-limited time step (maxCo 1), theirs 1500 table points and a "
    "fixed dt = T/1000",
    "solver: ours pimpleFoam v1912, 1 outer / 2 pressure correctors, linearUpwind; theirs OpenFOAM-7, "
    "up to 10 outer / 4 correctors with residual control, cellLimited gradients",
    "averaging: both the mean over the 5th cycle (ours a trapezoid of the force history over [4T, 5T], "
    "theirs a spline integral); per-period means recorded",
]


def write_outputs(rows_by_point, results, reference=REFERENCE, hist=None):
    """li_nabawy.{json,md,png} in ``results``: per point our rows against theirs, the grid convergence and
    the verdict; ``hist``: their read-back histories (:func:`reference_histories`) for the figure."""
    results = Path(results)
    results.mkdir(parents=True, exist_ok=True)
    points = {}
    for point, rows in rows_by_point.items():
        ref = reference["points"][base_point(point)]
        g = gci(rows)
        finest = max(rows, key=lambda r: r["cells_per_chord"]) if rows else None
        points[point] = {
            "reference": ref, "rows": rows, "grid_convergence": g,
            "verdict": None if finest is None else {
                "level": finest["level"], "CL_diff_pct": finest["CL_diff_pct"],
                "within_target": abs(finest["CL_diff_pct"]) <= TARGET_PCT}}
    summary = {"reference": {k: v for k, v in reference.items() if k != "points"},
               "target": f"last-period <CL> within {TARGET_PCT:g} % of theirs (issue 19)",
               "differences": DIFFERENCES, "points": points}
    (results / "li_nabawy.json").write_text(json.dumps(summary, indent=1, default=float))
    md = ["# Validation: beta-planform flapping wing against Li & Nabawy (2022)", "",
          reference["source"] + f", {reference['kind']}. Written by `runs/validate_li_nabawy.py`.", "",
          f"Kinematics from their generator: {reference['stroke_amplitude_deg']:g} deg stroke, trapezoidal speed "
          f"with sine ramps over {100 * reference['stroke_ramp_fraction']:g} % of the cycle, pitch +-45 deg with "
          f"raised-cosine flips over {100 * reference['rotation_fraction']:g} % of the cycle centred on reversal; "
          f"{reference['normalisation']}; {reference['averaging']}.", ""]
    for point, s in points.items():
        ref = s["reference"]
        variant = point.partition("+")[2]
        md += [f"## {point}: AR {ref['aspect_ratio']:g}, Re {ref['Re']:g}"
               + (f", sensitivity: {VARIANTS[variant][1]}" if variant else ""), "",
               f"Theirs: <CL> {ref['CL_mean']:.4f}" + (f" (3 M cells), {ref['CL_mean_fine']:.4f} (6 M)"
                                                       if "CL_mean_fine" in ref else "")
               + f", <CD> {ref['CD_mean']:.4f}; from {ref['where']}.", "",
               "| level | cells | steps/period | <CL> period 5 | vs theirs | vs 6 M | <CD> period 5 | vs theirs "
               "| <CL> per period | wall s |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in s["rows"]:
            f = (lambda v: "–" if v is None else f"{v:+.1f} %")
            cd = "–" if r["CD_last_period"] is None else f"{r['CD_last_period']:.3f}"
            md.append(f"| {r['level']} | {r['cells']} | {r['steps_per_period']:.0f} | {r['CL_last_period']:.3f} | "
                      f"{f(r['CL_diff_pct'])} | {f(r['CL_diff_pct_to_fine'])} | {cd} | {f(r['CD_diff_pct'])} | "
                      f"{', '.join(f'{x:.3f}' for x in r['CL_per_period'])} | {r['wall_s']:.0f} |")
        g = s["grid_convergence"]
        if g and "CL_last_period" in g:
            c = g["CL_last_period"]
            md += ["", f"GCI of <CL> ({', '.join(g['levels'])}): {100 * c['GCI_fine']:.1f} %, observed order "
                       f"{c['p_observed'] or 0:.2f} ({c['converges']}), extrapolated {c['phi_ext']:.3f}."]
        md.append("")
    md += ["How the set-ups differ:", ""] + [f"* {x}" for x in DIFFERENCES] + [
        "", f"Experimental anchor: {reference['experimental_anchor_status']}.", ""]
    (results / "li_nabawy.md").write_text("\n".join(md))
    _plot(points, hist, results)
    return summary


def _plot(points, hist, results):
    """li_nabawy.png: our last-period C_L(t), C_D(t) against theirs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for point, s in points.items():
        for r in s["rows"]:
            lh = r.get("last_period_histories")
            if lh:
                ax[0].plot(lh["phase"], lh["CL"], lw=1, label=f"ours {point} {r['level']}")
                ax[1].plot(lh["phase"], lh["CD"], lw=1, label=f"ours {point} {r['level']}")
        ref = (hist or {}).get("curves", {}).get(point)     # variants: their curve is drawn once
        if ref:
            for a, q in zip(ax, ("CL", "CD")):
                a.plot(np.array(ref["t"][q]) - 4.0, ref[q], "k--", lw=1.2, label=f"Li & Nabawy {point}")
    for a, q in zip(ax, ("$C_L$", "$C_D$")):
        a.set_xlabel("t/T in the 5th cycle")
        a.set_ylabel(q + " (0.5 rho U² S)")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=6)
    fig.suptitle("Li & Nabawy (2022) beta-planform wing: ours (OpenFOAM v1912) against theirs", fontsize=9)
    fig.tight_layout()
    fig.savefig(results / "li_nabawy.png", dpi=130)
    plt.close(fig)

"""Validation of the OpenFOAM set-up on a hovering flapping wing: the model fruit-fly wing of Wu & Sun
(2004), as a study run by :func:`marsflap.campaign.batch.run_batch` (``runs/validate_flapping_wing.py``).
Publication (not produced here): J. H. Wu and M. Sun (2004), "Unsteady aerodynamic forces of a
flapping wing", J. Exp. Biol. 207:1137-1150.  A model fruit-fly wing in hovering flapping
motion, computed by numerically solving the Navier-Stokes equations.  Their Summary states the
kinematics of their "typical case" in full:
    * translation with the simple harmonic function (SHF) at the radius of the second moment of
      area, stroke amplitude Phi = 150 deg (peak to peak), horizontal stroke plane;
    * mid-stroke angle of attack alpha_m = 40 deg, constant between the flips;
    * wing rotation over a duration dtau_r of 20 % of the wingbeat period, symmetrical
      (centred on stroke reversal), angular velocity 0.5 omega0 (1 - cos 2 pi (tau - tau_r)/dtau_r);
    * Re = 200 on the mean chord c and the reference velocity U, the mean translation velocity
      at r2 (U = 2 Phi n r2), mean chord c as reference length and c/U as reference time;
      coefficients on 0.5 rho U^2 S with S the area of one wing; lift: the vertical force
      (horizontal stroke plane), as ours.
Their cycle-mean lift coefficient of that case is ``REFERENCE["CL_mean"]`` below.  It is
``None``: the number is NOT verified.  A search of the stored sources (session 5, issue 13
item 4: the pages, docs, code and issues corpora and exact-string look-ups; the queries are in
``REFERENCE["CL_mean_search"]``) found the Summary of Wu & Sun (2004) (TREC Genomics 2006 copy
of J. Exp. Biol., dmice.ohsu.edu/trec-gen/data/2006/documents/jexpbio.zip), which gives the
kinematics above and, in words, that "for a wing of given geometry with ut varying as the SHF,
the aerodynamic force coefficients depended only on five non-dimensional parameters, i.e.
Reynolds number (Re), stroke amplitude (Phi), mid-stroke angle of attack (alpha_m),
non-dimensional duration of wing rotation (dtau_r) and rotation timing", and that "when Re was
above ~100, the lift (L) and drag (D) coefficients were large and varied only slightly with Re";
no stored text gives the typical case's <C_L> (the value is in their Results, which no stored
copy reaches).  Nor did the other candidates give a readable <C_L> with its kinematics: Sun &
Tang (2002) J. Exp. Biol. 205:55 (abstract only: symmetrical rotation "still 80 % larger than
the quasi-steady value", no number), Sun & Tang (2002) J. Exp. Biol. 205:2413 (Summary: alpha_m
about 37 deg balances the weight, no coefficient), Sane & Dickinson (2001) J. Exp. Biol.
204:2607 (robotic wing; abstract and Fig. 6 caption, no mean values), Wang, Birch & Dickinson
(2004) J. Exp. Biol. 207:449 (Summary only).  Copy the value, with its figure or table number,
from the paper into REFERENCE, or for one run give ``--reference-cl X --reference-where
'Fig. N'`` (a finished run is then only read back).  Until then the script records our <C_L>
and the translational quasi-steady estimate from the Dickinson et al. (1999) fits (the same
fits the revolving-wing validation uses) and says that the 10 % target is not yet judged.

How this set-up differs from the publication's (also written into the record):
* planform: this project's quarter ellipse with a straight leading edge at AR = R/c = 3 and
  R2 = R/2 (``marsflap.physics.wing``), zero thickness, root on the flap axis, pitch axis at the
  leading edge (the project's axis); Wu & Sun used a model fruit-fly (Drosophila) wing outline.
  Their aspect ratio, r2, section thickness, pitch-axis position and grid are NOT in the stored
  Summary (NOT verified): read them from their Materials and methods before judging the
  distance (ours are listed in the record).  Their Summary's statement that the coefficients
  depend on five parameters holds "for a wing of given geometry", so the planform difference is
  not covered by matching Re and the kinematics; for scale only, another study's model
  D. melanogaster wing has AR 3.06 (Aono, Liang & Liu 2008, J. Exp. Biol. 211:239, Fig. 1
  caption: wing length 2.39 mm, mean chord 0.78 mm), close to our 3;
* Reynolds number: Re = 200 on c and U as theirs; their Summary puts it in the range (Re above
  ~100) where the coefficients vary only slightly with Re, so a small Re mismatch would not
  matter;
* grid and solver: a Cartesian block mesh with nested refinement boxes moving rigidly with the
  wing, staircase planform, laminar pimpleFoam (``marsflap.cfd.case``);
* averaging: periods 2..n of an impulsively started run (n = ``--n-periods``).

Every case keeps a schema-2 record ``<results>/cases/flapping_<level>_Co.._P...json`` (a new clone
resumes from the records).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.cfd.wing_kinematics import InsectKinematics
from marsflap.physics.quasi_steady import cl_translational_dls

from .resolution_study import study_cases

STUDY = "flapping"

REFERENCE = {
    "source": "Wu, J. H. & Sun, M. (2004). Unsteady aerodynamic forces of a flapping wing. "
              "J. Exp. Biol. 207:1137-1150 (typical case of their Summary)",
    "kind": "computed (3D Navier-Stokes)",
    "Re": 200.0,
    "stroke_amplitude_deg": 150.0,
    "midstroke_angle_of_attack_deg": 40.0,
    "rotation_duration_fraction_of_period": 0.2,
    "rotation_timing": "symmetrical (centred on stroke reversal)",
    "translation": "simple harmonic function at r2",
    "normalisation": "0.5 rho U^2 S, U = 2 Phi n r2 (mean speed at r2), c mean chord, S one wing",
    #: the publication's cycle-mean C_L of this case: not in the stored sources searched; to be
    #: copied from the paper together with its figure/table number (see the module docstring)
    "CL_mean": None,
    "CL_mean_where": None,
    #: why CL_mean is None: what was searched, so that nobody fills it from memory
    "CL_mean_status": "NOT verified: not readable in the stored sources (see the module docstring)",
    "CL_mean_search": [
        "pages: 'mean lift coefficient model fruit fly wing flapping Re 200'",
        "pages: 'Wu Sun 2004 unsteady aerodynamic forces of a flapping wing mean lift coefficient'",
        "pages: 'typical case stroke amplitude 150 midstroke angle of attack 40 rotation 20% Re=200 SHF'",
        "pages: 'force coefficients of the typical case: mean lift and drag coefficient values'",
        "pages: 'Unsteady aerodynamic force generation by a model fruit fly wing ... mean lift coefficient'",
        "pages: 'Drosophila virilis hovering mean lift coefficient midstroke angle of attack'",
        "pages: 'robofly mean lift coefficient Sane Dickinson 2001'",
        "pages: 'Wang Birch Dickinson 2004 time-averaged lift and drag coefficients table'",
        "pages: 'Ramamurti Sandberg ... Drosophila wing lift coefficient'; 'Aono Liang Liu 2008'",
        "docs, code, issues: Wu & Sun 2004 / Sun & Tang 2002 / robofly mean lift coefficient",
        "find_string: 'Sun and Tang (2002)', 'Wu and Sun (2004)', 'Sun & Tang', 'Sun and Tang'",
        # session 6 (2026-12-17): the pages corpus stores about the first 2000 characters of a page, so
        # results, tables and appendices of long papers are out of reach (checked on Pohly et al. 2021's
        # own Table A1, which does not come back)
        "pages: Pohly et al. 2021 appendix 2 validation (readkong copy: abstract only); PMC8780971 (abstract)",
        "pages: Bluman et al. 2018 'via wing scaling'; Kang et al. 2011 JFM; Aono et al. AIAA 2010-5082",
        "pages: Shyy et al. 2010 'recent progress in flapping wing aerodynamics' (scribd: page 1 only)",
        "pages: 'our computed mean lift coefficient agrees well with that of Sun and Tang'; 'Re=136'",
        "pages: FluSI (Engels et al., arXiv 1506.06513) validation: text not reachable",
        "pages: Sane & Dickinson 2001 Fig. 6 caption (kinematics, no mean value); Fry et al. 2005 Table 1",
        "code: FLUSI and WABBIT tests (the codes' own regression outputs, not published data); "
        "mesnardo/petibm-flapping (2-D, digitised files not stored)",
        "find_string: 'robofly', 'time-averaged lift coefficient', 'stroke-averaged lift coefficient', "
        "'Sane and Dickinson (2001)', 'mean lift coefficient of 1.'",
        # one third-party code comment of unknown repository quotes Sane & Dickinson (2001) Fig. 3C/D and
        # p. 2615 (mean C_L about 1.9 at 180 deg / 45 deg, symmetric fast flip); second-hand and of
        # unknown authorship, so NOT used: a pointer for whoever reads the paper
    ],
}

AR = 3.0


def design(reference=REFERENCE):
    """The dimensional case: c = 0.1 m, U = 1 m/s, rho = 1 (only Re and the kinematics matter)."""
    c, rho, u = 0.1, 1.0, 1.0
    R = AR * c
    R2 = 0.5 * R
    Phi = math.radians(reference["stroke_amplitude_deg"])
    f = u / (2.0 * Phi * R2)                          # U = 2 Phi f R2
    kin = InsectKinematics(f=f, Phi=Phi, alpha_m=math.radians(reference["midstroke_angle_of_attack_deg"]),
                           rotation_fraction=reference["rotation_duration_fraction_of_period"])
    return FlappingDesign(c=c, R=R, rho=rho, mu=rho * u * c / reference["Re"], U_ref=u, kinematics=kin,
                          label="model fruit-fly wing, Wu & Sun 2004 validation")


def quasi_steady_cl(d, n=4000):
    """Translational quasi-steady <C_L> of the kinematics: the Dickinson et al. (1999) fit
    C_L(a) at the instantaneous angle of attack a = 90 deg - |alpha|, times (u(R2)/U)^2, averaged
    over a period (no rotational or added-mass term; on U at R2 like the fit)."""
    kin = d.kinematics
    t = np.linspace(0.0, kin.period, n + 1)
    _, dphi, alpha, _ = kin.angles(t)
    a = 90.0 - np.degrees(np.abs(alpha))
    cl = cl_translational_dls(np.radians(a)) * (dphi * d.R2 / d.U_ref) ** 2
    return float(np.trapezoid(cl, t) / kin.period)


def distance_pct(cl, reference_cl):
    """100 (cl - ref)/ref, or None while the reference value is not entered."""
    if reference_cl is None:
        return None
    return 100.0 * (cl - reference_cl) / reference_cl


def estimate_comparison(d, reference=REFERENCE):
    """One line for ``--estimate-only``: the translational quasi-steady <C_L> of the case
    (:func:`quasi_steady_cl`) against the publication's <C_L> and their distance
    (:func:`distance_pct`), or a plain statement that the published value is not entered."""
    cl_qs = quasi_steady_cl(d)
    ref = reference["CL_mean"]
    head = (f"translational quasi-steady <CL> (Dickinson et al. 1999 fits, no rotational term): "
            f"{cl_qs:.3f} on 0.5 rho U^2 S, U = 2 Phi f R2, S one wing")
    if ref is None:
        return (f"{head}; published <CL> of {reference['source']}: not entered "
                f"({reference.get('CL_mean_status', 'NOT verified')}), so no comparison")
    return (f"{head}; published <CL> {ref:g} ({reference['CL_mean_where']}); quasi-steady "
            f"{distance_pct(cl_qs, ref):+.1f} % from it (context: the NS run is what is judged)")


def write_outputs(rows, d, cl_qs, results, reference=REFERENCE):
    """flapping_wing.json and .md in ``results`` from the rows of the levels run (:func:`row_of`);
    returns the summary (the figure is the script's)."""
    results = Path(results)
    results.mkdir(parents=True, exist_ok=True)
    ref = reference["CL_mean"]
    summary = {
        "reference": reference,
        "this_setup": {
            "planform": "quarter ellipse, straight leading edge (not the Drosophila outline)",
            "aspect_ratio": AR, "R2_over_R": 0.5, "thickness": "zero", "pitch_axis": "leading edge",
            "Re_on_c_and_U": d.Re, "period_in_chords": d.period * d.U_ref / d.c,
            "reduced_frequency_pi_f_c_over_U": d.reduced_frequency_actual,
            "averaging": "periods 2..n", "kinematics": d.to_dict()["kinematics"],
        },
        "differences": [
            "planform: ours a quarter ellipse, AR 3, r2 = 0.5 R, zero thickness; theirs a model "
            "fruit-fly (Drosophila) outline (its AR, r2 and section are NOT in the stored Summary: to "
            "be read from the paper; their five-parameter similarity holds for a wing of given geometry)",
            "pitch axis: ours at the leading edge; theirs NOT in the stored Summary, to be read from the paper",
            "Re: 200 on c and U as theirs; their Summary: above Re ~100 the coefficients vary only slightly "
            "with Re",
            "grid: ours Cartesian with nested refinement boxes and a staircase planform, moving "
            "rigidly with the wing, laminar pimpleFoam; theirs a Navier-Stokes solver of their own",
            "averaging: ours periods 2..n of an impulsive start",
        ],
        "quasi_steady_CL": cl_qs,
        "quasi_steady_note": "translational quasi-steady <C_L> from the Dickinson et al. (1999) fits "
                             "on these kinematics: context, not the reference",
        "rows": rows,
        "target": "within 10 % of the publication's <C_L>",
        "verdict": ("reference value not entered: the 10 % target is not judged" if ref is None else
                    {r["level"]: abs(r["CL_diff_pct"]) <= 10.0 for r in rows}),
    }
    (results / "flapping_wing.json").write_text(json.dumps(summary, indent=1, default=float))
    published = ("not entered (see the script docstring)" if ref is None
                 else f"{ref:g} ({reference['CL_mean_where']})")
    md = ["# Validation: flapping model fruit-fly wing against Wu & Sun (2004)", "",
          reference["source"] + f", {reference['kind']}.", "",
          f"Kinematics as published: SHF stroke of {reference['stroke_amplitude_deg']:g} deg, mid-stroke "
          f"angle of attack {reference['midstroke_angle_of_attack_deg']:g} deg, symmetrical flips over "
          f"{100 * reference['rotation_duration_fraction_of_period']:g} % of the period, Re {reference['Re']:g} "
          f"on c and U = 2 Phi n r2; coefficients on 0.5 rho U^2 S (one wing), lift vertical. "
          f"Period {summary['this_setup']['period_in_chords']:.2f} chords of travel at R2. "
          f"Written by `runs/validate_flapping_wing.py`.", "",
          f"Published <CL>: {published}. "
          f"Translational quasi-steady estimate (Dickinson et al. 1999 fits, context only): {cl_qs:.3f}.", "",
          "| level | cells | steps/period | <CL> (periods 2..n) | per period | diff to published | wall s |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        diff = "–" if r["CL_diff_pct"] is None else f"{r['CL_diff_pct']:+.1f} %"
        md.append(f"| {r['level']} | {r['cells']} | {r['steps_per_period']:.0f} | {r['CL']:.3f} | "
                  f"{', '.join(f'{x:.3f}' for x in r['CL_per_period'])} | {diff} | {r['wall_s']:.0f} |")
    md += ["", "How the set-ups differ:", ""] + [f"* {x}" for x in summary["differences"]] + [""]
    (results / "flapping_wing.md").write_text("\n".join(md))
    return summary


def plan(levels, n_periods):
    """(study, settings) of the levels run: maxCo 1, no field output."""
    return [(STUDY, RunSettings(level=lv, n_periods=n_periods, max_courant=1.0, write_fields=False))
            for lv in levels]


def cases(levels, n_periods, reference=REFERENCE):
    """The batch of the validation (record names as :func:`.resolution_study.record_name`)."""
    return study_cases(design(reference), plan(levels, n_periods))


def row_of(level, res, cl_qs, reference=REFERENCE):
    """The comparison row of a finished level from its flat results."""
    return {"level": level, "cells_per_chord": LEVELS[level].cells_per_chord, "cells": res["cells"],
            "steps_per_period": res["steps_per_period"], "n_periods": res["n_periods"],
            "wall_s": res["wall_s"], "n_procs": res["n_procs"], "CL": res["CL_mean"],
            "CL_per_period": res["CL_per_period"], "cycle_change_CL": res["cycle_change_CL"],
            "CL_ref": reference["CL_mean"],
            "CL_diff_pct": distance_pct(res["CL_mean"], reference["CL_mean"]),
            "CL_over_quasi_steady": res["CL_mean"] / cl_qs}

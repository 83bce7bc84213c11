"""Validation of the OpenFOAM set-up against a published measurement: a wing revolving at 45 deg.

Measurement (not produced here): Dickinson, Lehmann & Sane (1999), "Wing rotation and the
aerodynamic basis of insect flight", Science 284:1954-1960.  A dynamically scaled robotic
Drosophila wing ("Robofly", in mineral oil, Re ~ 136) revolved at constant angular velocity and
fixed angle of attack; their fits to the measured translational coefficients are
    C_L(a) = 0.225 + 1.58 sin(2.13 a - 7.20 deg),   C_D(a) = 1.92 - 1.55 cos(2.04 a - 9.82 deg)
(a in degrees), so at a = 45 deg C_L = 1.805 and C_D = 1.704.  The coefficients are normalised
with the speed at the radius of the second moment of area (Sane & Dickinson 2001, J. Exp. Biol.
204:2607), i.e. exactly this project's U_ref at R2.

What this run reproduces and what it does not:
* kinematics: the wing is pitched in place to 45 deg over one chord time c/U (the motion table
  must start at the identity), then starts from rest with a smooth (1 - cos) acceleration over 2
  chords of travel at R2, then
  constant angular velocity at a fixed 45 deg angle of attack, 270 deg of sweep.  <C_L>, <C_D> are
  averaged while the wing travels from 3 to 7 chords at R2 (the steady "translational" phase;
  the robot swept 180 deg, the measured fits are its mid-stroke values);
* Reynolds number 136 on the mean chord and the speed at R2;
* planform: this project's quarter ellipse with a straight leading edge at AR = R/c = 3, not the
  Drosophila outline (AR of order 3, rounded tip), zero thickness (the robot wing was a 2.3 mm
  plate), the wing root on the rotation axis (the robot's root was offset by the wing mount);
* the whole mesh rotates with the wing in unbounded fluid (the robot ran in a 1 m x 1 m x 2 m tank).

The cases run through :func:`marsflap.campaign.batch.run_batch` (``runs/validate_revolving_wing.py``):
each keeps a schema-2 record ``<results>/cases/revolving_<level>_Co1_P1.json`` with the window means
(:func:`window_coefficients`, kept in the record's ``extra``), so a new clone resumes from the records.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.reader import load_histories, read_force_history
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.cfd.wing_kinematics import RevolvingKinematics
from marsflap.physics.quasi_steady import cd_translational_dls, cl_translational_dls

from .resolution_study import study_cases

STUDY = "revolving"
ALPHA_DEG = 45.0
RE = 136.0
AR = 3.0
ACC_CHORDS, WINDOW_CHORDS, SWEEP_DEG = 2.0, (3.0, 7.0), 270.0


def dickinson_1999(a_deg):
    """Fits of Dickinson, Lehmann & Sane (1999) to the measured translational coefficients
    (``marsflap.physics.quasi_steady``, the same fits the quasi-steady model uses) at a_deg (deg)."""
    a = np.radians(a_deg)
    return float(cl_translational_dls(a)), float(cd_translational_dls(a))


def design():
    """The dimensional case: c = 0.1 m, U(R2) = 1 m/s, rho = 1 (only Re and the kinematics matter)."""
    c, rho, u = 0.1, 1.0, 1.0                       # m, kg/m^3, m/s: only Re matters
    R = AR * c
    R2 = 0.5 * R
    omega = u / R2
    t_acc = 2.0 * ACC_CHORDS * c / u                # travel during the ramp = u t_acc / 2
    kin = RevolvingKinematics(omega=omega, alpha=-math.radians(90.0 - ALPHA_DEG), t_acc=t_acc,
                              sweep=math.radians(SWEEP_DEG), t_pitch=c / u)
    return FlappingDesign(c=c, R=R, rho=rho, mu=rho * u * c / RE, U_ref=u, kinematics=kin,
                          label="revolving wing, Dickinson et al. 1999 validation")


def coefficients(case, d):
    """<C_L>, <C_D> over the window and their histories (travel in chords at R2)."""
    h = load_histories(case)
    t = h["t"]
    phi, _, _, _ = d.kinematics.angles(t)
    travel = phi * d.R2 / d.c
    # lift: +x (vertical); drag: against the motion e_motion = (0, -sin phi, cos phi)
    _, F, _ = read_force_history(case)
    q = 0.5 * d.rho * d.U_ref ** 2 * d.S
    CL = F[:, 0] / q
    CD = -(-np.sin(phi) * F[:, 1] + np.cos(phi) * F[:, 2]) / q
    w = (travel >= WINDOW_CHORDS[0]) & (travel <= WINDOW_CHORDS[1])
    mean = lambda y: float(np.trapezoid(y[w], t[w]) / (t[w][-1] - t[w][0]))  # noqa: E731
    return mean(CL), mean(CD), travel, CL, CD


def window_coefficients(case_dir):
    """{'CL_window', 'CD_window'}: :func:`coefficients` of a finished case (the batch's ``extras``)."""
    from marsflap.cfd.case import read_case_meta
    d = FlappingDesign.from_dict(read_case_meta(case_dir)["design"])
    cl, cd, *_ = coefficients(case_dir, d)
    return {"CL_window": cl, "CD_window": cd}


def cases(levels):
    """The batch of the validation: one period of the revolving motion per level, maxCo 1."""
    return study_cases(design(), [(STUDY, RunSettings(level=lv, n_periods=1, max_courant=1.0,
                                                      write_fields=False)) for lv in levels])


def row_of(level, res):
    """The comparison row of a finished level from its flat results (window means in ``extra``)."""
    cl_ref, cd_ref = dickinson_1999(ALPHA_DEG)
    cl, cd = res["CL_window"], res["CD_window"]
    return {"level": level, "cells_per_chord": LEVELS[level].cells_per_chord,
            "cells": res["cells"], "steps": res["n_steps"], "wall_s": res["wall_s"],
            "CL": cl, "CD": cd, "CL_ref": cl_ref, "CD_ref": cd_ref,
            "CL_diff_pct": 100 * (cl - cl_ref) / cl_ref, "CD_diff_pct": 100 * (cd - cd_ref) / cd_ref,
            "L_over_D": cl / cd, "L_over_D_ref": cl_ref / cd_ref}


def write_outputs(rows, results):
    """revolving_wing.json and .md in ``results``; returns the summary (the figure is the script's)."""
    results = Path(results)
    results.mkdir(parents=True, exist_ok=True)
    summary = {
        "source": "Dickinson, Lehmann & Sane (1999), Science 284:1954-1960, fits to the measured "
                  "translational coefficients of a revolving robotic Drosophila wing, Re ~ 136",
        "alpha_deg": ALPHA_DEG, "Re_on_c_and_U_at_R2": RE, "aspect_ratio": AR,
        "planform": "quarter ellipse, straight leading edge (not the Drosophila outline)",
        "averaging_window_chords_at_R2": WINDOW_CHORDS, "sweep_deg": SWEEP_DEG,
        "acceleration_chords": ACC_CHORDS, "rows": rows,
    }
    (results / "revolving_wing.json").write_text(json.dumps(summary, indent=1, default=float))
    md = ["# Validation: revolving wing at 45 deg against Dickinson, Lehmann & Sane (1999)", "",
          summary["source"] + ".", "",
          f"Set-up: {summary['planform']}, AR {AR:g}, Re {RE:g} on the mean chord and the speed "
          f"at R2, pitched to 45 deg in place, accelerated over {ACC_CHORDS:g} chords, then "
          f"revolved at constant rate; means over {WINDOW_CHORDS[0]:g}-{WINDOW_CHORDS[1]:g} chords "
          f"of travel at R2. Coefficients on 0.5 rho U(R2)^2 S, as the fits. Written by "
          f"`runs/validate_revolving_wing.py`.", "",
          "| level | cells | <CL> | fit CL | diff | <CD> | fit CD | diff | L/D | fit L/D | wall s |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    md += [f"| {r['level']} | {r['cells']} | {r['CL']:.3f} | {r['CL_ref']:.3f} | "
           f"{r['CL_diff_pct']:+.1f} % | {r['CD']:.3f} | {r['CD_ref']:.3f} | "
           f"{r['CD_diff_pct']:+.1f} % | {r['L_over_D']:.3f} | {r['L_over_D_ref']:.3f} | "
           f"{r['wall_s']:.0f} |" for r in rows]
    md += ["", "The planform (quarter ellipse vs the Drosophila outline), the root offset, the tank "
           "walls and the fit itself (a smooth curve through measurements at many angles) all "
           "separate the two; the difference is what this set-up gives against the measurement, "
           "not an error bar of the solver alone.", ""]
    (results / "revolving_wing.md").write_text("\n".join(md))
    return summary

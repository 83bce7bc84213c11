"""A stand-in NS solver for the five-input campaign tests: ``fake_ns_case_task`` replaces
``marsflap.campaign.batch.ns_case_task`` (same signature and return value) and gives smooth, known
coefficients of (AR, k, Re, A, delta) read back from the design it is handed, so the campaign's plan,
records, data set, fit and ladders are exercised without OpenFOAM."""

import math
import os
import time

from marsflap.cfd.design import FlappingDesign

#: mesh-level factor of the fake coefficients (a converging ladder: medium < baseline < fine)
LEVEL_FACTOR = {"tiny": 0.9, "coarse": 0.95, "medium": 1.0, "baseline": 1.03, "fine": 1.045, "extra-fine": 1.055}


def fake_coefficients(ar, k, re, a_deg, delta, level="medium"):
    """(CL, CP_aero_flap, CP_aero_pitch) of the fake solver."""
    shape = math.tanh(delta) / delta
    cl = (0.6 + 0.05 * ar + 1.8 * k + 0.05 * math.log10(re)) * math.sin(math.radians(2.0 * a_deg)) ** 0.5
    cl *= 1.0 - 0.1 * shape
    cpf = (1.0 + 2.0 * k ** 2 + 0.02 * ar) * (1.0 + 0.3 * math.cos(math.radians(a_deg)))
    cpp = 0.2 * k ** 2 * (a_deg / 45.0) ** 2 / shape
    f = LEVEL_FACTOR[level]
    return cl * f, cpf * f, cpp * (2.0 - f)


def fake_phase_histories(cl, cpf, cpp, a_deg, delta, n_bins=64):
    """Smooth phase-binned histories (the record's ``histories.phase_binned``) whose shapes vary with A and
    delta and whose levels follow the fake means: C_L at twice the flap frequency, the moments at it."""
    phase = [(b + 0.5) / n_bins for b in range(n_bins)]
    sharp = math.tanh(delta) / delta
    w = [2.0 * math.pi * t for t in phase]
    return {"n_bins": n_bins, "phase": phase, "window_s": [0.0, 1.0],
            "CL": [cl * (1.0 - (0.8 - 0.2 * sharp) * math.cos(2.0 * x)) for x in w],
            "CD": [cl * abs(math.sin(x)) for x in w],
            "CM_flap": [-cpf * math.sin(x) * (1.0 + 0.1 * a_deg / 45.0 * math.cos(2.0 * x)) for x in w],
            "CM_pitch": [-cpp * (math.cos(x) + 0.2 * sharp * math.cos(3.0 * x)) for x in w]}


def fake_ns_case_task(design_dict, settings_dict, case_dir, n_procs=1, wall_time_limit=3600.0, extras=None):
    d = FlappingDesign.from_dict(design_dict)
    kin = d.kinematics
    k = d.reduced_frequency_actual / 2.0               # paper eq. 13: k_actual = 2 k
    cl, cpf, cpp = fake_coefficients(d.aspect_ratio, k, d.Re, math.degrees(kin.A), kin.delta, settings_dict["level"])
    now = time.time()
    results = {"CL_mean": cl, "CP_aero_flap": cpf, "CP_aero_pitch": cpp, "CL_first_two_periods": 0.95 * cl,
               "aspect_ratio": d.aspect_ratio, "Re": d.Re, "n_periods": settings_dict["n_periods"],
               "reduced_frequency_actual": d.reduced_frequency_actual, "wall_s": 60.0, "cells": 1000,
               "n_steps": 100, "steps_per_period": 25.0, "n_procs": n_procs, "cycle_change_CL": 0.001}
    results["phase_histories"] = fake_phase_histories(cl, cpf, cpp, math.degrees(kin.A), kin.delta)
    return {"results": results, "error": None, "solver_version": "fake", "start": now, "end": now,
            "worker_pid": os.getpid()}

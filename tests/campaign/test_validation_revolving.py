"""The revolving-wing validation against Dickinson, Lehmann & Sane (1999)
(``marsflap.campaign.validation_revolving``): the case it builds, the reference values of the fits,
the plan's record names and the recorded comparison; no OpenFOAM."""

import json
import math

import numpy as np
import pytest

from marsflap.campaign import validation_revolving as vr


def test_case_has_the_measurement_parameters():
    d = vr.design()
    assert d.Re == pytest.approx(vr.RE) == pytest.approx(136.0)
    assert d.aspect_ratio == pytest.approx(vr.AR)
    # constant angular velocity after the ramp: the speed at R2 is U_ref
    kin = d.kinematics
    t = np.array([kin.t_acc + 0.5 * kin.t_pitch + 1.0, kin.t_acc + 0.5 * kin.t_pitch + 2.0])
    _, dphi, alpha, _ = kin.angles(t)
    assert np.allclose(dphi * d.R2, d.U_ref, rtol=1e-9)
    assert np.allclose(np.degrees(np.abs(alpha)), 90.0 - vr.ALPHA_DEG, rtol=1e-9)


def test_reference_values_are_the_fits_at_45_degrees():
    cl, cd = vr.dickinson_1999(45.0)
    # C_L = 0.225 + 1.58 sin(2.13 a - 7.20), C_D = 1.92 - 1.55 cos(2.04 a - 9.82), a in degrees
    assert cl == pytest.approx(0.225 + 1.58 * math.sin(math.radians(2.13 * 45 - 7.20)), rel=1e-9)
    assert cd == pytest.approx(1.92 - 1.55 * math.cos(math.radians(2.04 * 45 - 9.82)), rel=1e-9)


def test_plan_and_recorded_comparison(tmp_path):
    cases = vr.cases(["tiny", "medium"])
    assert [c.case_id for c in cases] == ["revolving_tiny_Co1_P1", "revolving_medium_Co1_P1"]
    assert {c.settings.n_periods for c in cases} == {1} and {c.settings.write_fields for c in cases} == {False}
    cl_ref, cd_ref = vr.dickinson_1999(45.0)
    res = {"CL_window": 1.1 * cl_ref, "CD_window": cd_ref, "cells": 1000, "n_steps": 10, "wall_s": 1.0}
    row = vr.row_of("medium", res)
    assert row["CL_diff_pct"] == pytest.approx(10.0) and row["CD_diff_pct"] == pytest.approx(0.0, abs=1e-12)
    assert row["L_over_D"] == pytest.approx(1.1 * row["L_over_D_ref"])
    summary = vr.write_outputs([row], tmp_path)
    assert json.loads((tmp_path / "revolving_wing.json").read_text())["rows"][0]["level"] == "medium"
    assert "| medium | 1000 |" in (tmp_path / "revolving_wing.md").read_text()
    assert summary["alpha_deg"] == 45.0

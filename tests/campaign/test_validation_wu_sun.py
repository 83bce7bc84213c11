"""The Wu & Sun (2004) flapping-wing validation (``marsflap.campaign.validation_wu_sun``) and the NS
case cost model (``marsflap.campaign.case_cost``): the case it builds, its quasi-steady context value,
the cost model against the recorded study, the reference's provenance and the recorded comparison."""

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from marsflap.campaign import case_cost
from marsflap.campaign import validation_wu_sun as mod
from marsflap.campaign.designs import sized_design
from marsflap.physics.quasi_steady import cl_translational_dls

STUDY_RESULTS = Path(__file__).resolve().parents[2] / "runs/results/resolution_study/results.csv"

def test_case_has_the_published_parameters():
    d = mod.design()
    kin = d.kinematics
    ref = mod.REFERENCE
    assert d.Re == pytest.approx(ref["Re"]) == pytest.approx(200.0)
    assert math.degrees(kin.Phi) == pytest.approx(150.0) and math.degrees(kin.alpha_m) == pytest.approx(40.0)
    assert kin.rotation_fraction == 0.2
    # normalised as the publication: U_ref is the mean speed at R2 over a stroke, U = 2 Phi f R2
    t = np.linspace(0, kin.period, 20001)
    mean_speed = np.trapezoid(np.abs(kin.angles(t)[1]), t) / kin.period * d.R2
    assert d.U_ref == pytest.approx(mean_speed, rel=1e-6)
    # a published value is never entered without saying where in the paper it is
    assert (ref["CL_mean"] is None) == (ref["CL_mean_where"] is None)


def test_quasi_steady_context_value():
    """With instant flips the quasi-steady <CL> tends to C_L,fit(40 deg) <(u/U)^2> = C_L,fit pi^2/8
    (SHF); finite flips lower it."""
    d = mod.design()
    cl40 = float(cl_translational_dls(math.radians(40.0)))
    fast = dataclasses.replace(d, kinematics=dataclasses.replace(d.kinematics, rotation_fraction=1e-4))
    assert mod.quasi_steady_cl(fast, n=200000) == pytest.approx(cl40 * math.pi ** 2 / 8, rel=1e-3)
    assert mod.quasi_steady_cl(d) < mod.quasi_steady_cl(fast, n=200000)


def test_distance():
    assert mod.distance_pct(1.1, 1.0) == pytest.approx(10.0)
    assert mod.distance_pct(1.1, None) is None


def test_cost_model_reproduces_the_recorded_cells():
    """The cell count formula gives checkMesh's counts of the recorded resolution study exactly,
    and the estimate grows with the level."""
    ref, _ = sized_design(0.01, 4.0, 0.2, fixed_cl=1.0)
    with open(STUDY_RESULTS, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["study"] == "mesh" and r["status"] == "done"]
    assert rows
    for r in rows:
        assert case_cost.estimated_cells(ref, r["level"]) == int(r["cells"])
    est = case_cost.cost_estimate(mod.design(), ["coarse", "medium", "baseline", "fine"], 4, STUDY_RESULTS, 2)
    assert [e["level"] for e in est] == ["coarse", "medium", "baseline", "fine"]
    for a, b in zip(est[:-1], est[1:]):
        assert b["cells"] > a["cells"] and b["steps_per_period"] > a["steps_per_period"]
        assert b["seconds"] > a["seconds"]
    with pytest.raises(ValueError, match="level 'extra-fine': no recorded resolution-study case"):
        case_cost.cost_estimate(mod.design(), ["extra-fine"], 4, STUDY_RESULTS, 2)


def test_reference_names_its_source():
    """The reference names the publication and its case; a value is either entered with where it
    was read, or absent with the reason and the searches that did not find it (never a guess)."""
    ref = mod.REFERENCE
    assert "Wu, J. H. & Sun, M. (2004)" in ref["source"] and "J. Exp. Biol. 207:1137" in ref["source"]
    assert "U = 2 Phi n r2" in ref["normalisation"] and "S one wing" in ref["normalisation"]
    if ref["CL_mean"] is None:
        assert ref["CL_mean_where"] is None
        assert ref["CL_mean_status"].startswith("NOT verified")
        assert len(ref["CL_mean_search"]) >= 5 and all(isinstance(q, str) and q for q in ref["CL_mean_search"])
    else:
        assert math.isfinite(ref["CL_mean"]) and ref["CL_mean"] > 0
        assert isinstance(ref["CL_mean_where"], str) and ref["CL_mean_where"].strip()


def test_recorded_comparison_with_a_reference(tmp_path):
    """With a published value the record gives the distance and the 10 % verdict per level."""
    d = mod.design()
    ref = {**mod.REFERENCE, "CL_mean": 2.0, "CL_mean_where": "test value"}
    rows = [{"level": "medium", "cells": 1, "steps_per_period": 300.0, "CL": 2.3, "CL_per_period": [2.4, 2.3],
             "CL_diff_pct": mod.distance_pct(2.3, 2.0), "wall_s": 1.0}]
    s = mod.write_outputs(rows, d, 2.18, tmp_path, ref)
    assert s["verdict"] == {"medium": False}           # 15 % off
    assert "+15.0 %" in (tmp_path / "flapping_wing.md").read_text()
    assert "2 (test value)" in (tmp_path / "flapping_wing.md").read_text()


def test_plan_names_the_records_as_before():
    """The record names of the committed layout: flapping_<level>_Co1_P<n>.json."""
    assert [c.case_id for c in mod.cases(["tiny", "medium"], 4)] == ["flapping_tiny_Co1_P4", "flapping_medium_Co1_P4"]
    assert {c.settings.write_fields for c in mod.cases(["tiny"], 2)} == {False}

"""The flapping-wing validation script (Wu & Sun 2004 model fruit-fly kinematics): the case it
builds, its quasi-steady context value, its cost model, bad arguments, and the whole chain on the
tiny mesh (coefficient of the right size, records written and read back)."""

import csv
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from marsflap.cfd.testing import require_openfoam
from marsflap.physics.quasi_steady import cl_translational_dls

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from script_loader import load_script  # noqa: E402


@pytest.fixture(scope="module")
def mod():
    return load_script("validate_flapping_wing")


def test_case_has_the_published_parameters(mod):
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


def test_quasi_steady_context_value(mod):
    """With instant flips the quasi-steady <CL> tends to C_L,fit(40 deg) <(u/U)^2> = C_L,fit pi^2/8
    (SHF); finite flips lower it."""
    d = mod.design()
    cl40 = float(cl_translational_dls(math.radians(40.0)))
    fast = dataclasses.replace(d, kinematics=dataclasses.replace(d.kinematics, rotation_fraction=1e-4))
    assert mod.quasi_steady_cl(fast, n=200000) == pytest.approx(cl40 * math.pi ** 2 / 8, rel=1e-3)
    assert mod.quasi_steady_cl(d) < mod.quasi_steady_cl(fast, n=200000)


def test_distance(mod):
    assert mod.distance_pct(1.1, 1.0) == pytest.approx(10.0)
    assert mod.distance_pct(1.1, None) is None


def test_cost_model_reproduces_the_recorded_cells(mod):
    """The cell count formula gives checkMesh's counts of the recorded resolution study exactly,
    and the estimate grows with the level."""
    sys.path.insert(0, str(Path(mod.__file__).parent))
    from _common import sized_design
    ref, _ = sized_design(0.01, 4.0, 0.2, fixed_cl=1.0)
    with open(mod.STUDY_RESULTS, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["study"] == "mesh" and r["status"] == "done"]
    assert rows
    for r in rows:
        assert mod.estimated_cells(ref, r["level"]) == int(r["cells"])
    est = mod.cost_estimate(mod.design(), ["coarse", "medium", "baseline", "fine"], 4, 2)
    assert [e["level"] for e in est] == ["coarse", "medium", "baseline", "fine"]
    for a, b in zip(est[:-1], est[1:]):
        assert b["cells"] > a["cells"] and b["steps_per_period"] > a["steps_per_period"]
        assert b["seconds"] > a["seconds"]
    with pytest.raises(ValueError, match="level 'extra-fine': no recorded resolution-study case"):
        mod.cost_estimate(mod.design(), ["extra-fine"], 4, 2)


def test_bad_arguments(mod, capsys):
    with pytest.raises(SystemExit):
        mod.main(["--levels", "medium,huge"])
    assert "'huge' is not a mesh level" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--n-periods", "1"])
    assert "--n-periods = 1 must be in [2, 50]" in capsys.readouterr().err


def test_estimate_only_prints_the_cost(mod, capsys):
    assert mod.main(["--estimate-only", "--levels", "medium,baseline", "--n-periods", "4"]) == 0
    out = capsys.readouterr().out
    assert "medium" in out and "baseline" in out and "total ~" in out


def test_reference_names_its_source(mod):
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


def test_estimate_only_compares_the_quasi_steady_value(mod, capsys):
    """--estimate-only runs no case and states the quasi-steady <CL> against the reference: the
    distance when a value is given, a plain 'not entered' while none is."""
    cl_qs = mod.quasi_steady_cl(mod.design())
    assert mod.main(["--estimate-only", "--levels", "medium"]) == 0
    out = capsys.readouterr().out
    assert f"translational quasi-steady <CL> (Dickinson et al. 1999 fits, no rotational term): {cl_qs:.3f}" in out
    if mod.REFERENCE["CL_mean"] is None:
        assert "not entered" in out and "so no comparison" in out
    else:
        assert f"{mod.distance_pct(cl_qs, mod.REFERENCE['CL_mean']):+.1f} % from it" in out
    assert mod.main(["--estimate-only", "--levels", "medium", "--reference-cl", "1.75",
                     "--reference-where", "test value"]) == 0
    out = capsys.readouterr().out
    assert "published <CL> 1.75 (test value)" in out
    assert f"quasi-steady {100.0 * (cl_qs - 1.75) / 1.75:+.1f} % from it" in out


@pytest.mark.openfoam
def test_tiny_mesh_chain_runs_records_and_resumes(mod, tmp_path, capsys):
    require_openfoam()
    rec = tmp_path / "rec"
    args = ["--levels", "tiny", "--n-procs", "1", "--n-periods", "2", "--out", str(tmp_path / "o"),
            "--results", str(rec)]
    assert mod.main(args) == 0
    s = json.loads((rec / "flapping_wing.json").read_text())
    row = s["rows"][0]
    assert row["level"] == "tiny" and row["cells"] == mod.estimated_cells(mod.design(), "tiny")
    # tiny mesh: coarse, but the right size (the translational quasi-steady value is 2.2)
    assert 0.5 * s["quasi_steady_CL"] < row["CL"] < 1.5 * s["quasi_steady_CL"]
    assert len(row["CL_per_period"]) == 2
    assert (rec / "flapping_wing.md").exists() and (rec / "flapping_wing.png").exists()
    assert (rec / "cases" / "flapping_tiny_Co1_P2.json").exists()
    # a new clone without the case directories resumes from the records
    capsys.readouterr()
    assert mod.main(args[:-3] + [str(tmp_path / "elsewhere"), "--results", str(rec)]) == 0
    assert "read back from its record" in capsys.readouterr().out
    again = json.loads((rec / "flapping_wing.json").read_text())
    assert again["rows"][0]["CL"] == pytest.approx(row["CL"])


def test_reference_value_needs_its_source(mod, capsys):
    with pytest.raises(SystemExit):
        mod.main(["--reference-cl", "1.5"])
    assert "--reference-cl and --reference-where go together" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--reference-cl", "-1", "--reference-where", "Fig. 1"])
    assert "--reference-cl = -1.0 must be a positive finite lift coefficient" in capsys.readouterr().err


def test_recorded_comparison_with_a_reference(mod, tmp_path):
    """With a published value the record gives the distance and the 10 % verdict per level."""
    d = mod.design()
    ref = {**mod.REFERENCE, "CL_mean": 2.0, "CL_mean_where": "test value"}
    rows = [{"level": "medium", "cells": 1, "steps_per_period": 300.0, "CL": 2.3, "CL_per_period": [2.4, 2.3],
             "CL_diff_pct": mod.distance_pct(2.3, 2.0), "wall_s": 1.0}]
    s = mod.write_outputs(rows, d, 2.18, tmp_path, {}, ref)
    assert s["verdict"] == {"medium": False}           # 15 % off
    assert "+15.0 %" in (tmp_path / "flapping_wing.md").read_text()
    assert "2 (test value)" in (tmp_path / "flapping_wing.md").read_text()

"""The flapping-wing validation script (``runs/validate_flapping_wing.py``): bad arguments, the cost
printed by --estimate-only, and the whole chain on the tiny mesh (coefficient of the right size,
records written and read back).  The library it runs is tested in tests/campaign/test_validation_wu_sun.py."""

import json

import pytest

from marsflap.campaign import validation_wu_sun as ws
from marsflap.campaign.case_cost import estimated_cells
from marsflap.cfd.testing import require_openfoam

from script_loader import load_script


@pytest.fixture(scope="module")
def mod():
    return load_script("validate_flapping_wing")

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


def test_estimate_only_compares_the_quasi_steady_value(mod, capsys):
    """--estimate-only runs no case and states the quasi-steady <CL> against the reference: the
    distance when a value is given, a plain 'not entered' while none is."""
    cl_qs = ws.quasi_steady_cl(ws.design())
    assert mod.main(["--estimate-only", "--levels", "medium"]) == 0
    out = capsys.readouterr().out
    assert f"translational quasi-steady <CL> (Dickinson et al. 1999 fits, no rotational term): {cl_qs:.3f}" in out
    if ws.REFERENCE["CL_mean"] is None:
        assert "not entered" in out and "so no comparison" in out
    else:
        assert f"{ws.distance_pct(cl_qs, ws.REFERENCE['CL_mean']):+.1f} % from it" in out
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
    assert row["level"] == "tiny" and row["cells"] == estimated_cells(ws.design(), "tiny")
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

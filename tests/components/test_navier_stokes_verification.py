"""NavierStokesVerification: smoke test of the full chain (write, mesh, run, read, outputs) on
the tiny mesh, read-back of a finished design, and a failed design raising AnalysisError."""

import math
import os
import time

import numpy as np
import openmdao.api as om
import pytest

from marsflap.components.navier_stokes_verification import NavierStokesVerification
from marsflap.cfd.integrity import RESULTS_FILE
from marsflap.cfd.testing import require_openfoam

os.environ.setdefault("OPENMDAO_REPORTS", "0")

RHO, MU, U_REF, G, MASS = 0.017395, 1.4852e-5, 12.25, 3.7265, 0.01


def design(Re=857.0, AR=4.0, k=0.2):
    c = MU * Re / (RHO * U_REF)
    R = AR * c
    Phi = 1.0 / (2 * k * AR)                      # eq. 13 (paper convention)
    f = U_REF / (2 * math.pi * Phi * 0.5 * R)     # eq. 14
    return {"c": c, "R": R, "f": f, "Phi": Phi, "rho": RHO, "mu": MU, "U_ref": U_REF,
            "mass": MASS, "g": G, "CL": 1.0}


def make_problem(tmp_path, num_nodes=1, **opts):
    prob = om.Problem(reports=False)
    kw = dict(num_nodes=num_nodes, level="tiny", n_periods=2, cases_dir=str(tmp_path / "cases"),
              wall_time_limit=120.0)
    kw.update(opts)
    prob.model.add_subsystem("ns", NavierStokesVerification(**kw), promotes=["*"])
    prob.setup()
    return prob


def set_design(prob, d, i=None):
    for k, v in d.items():
        if i is None:
            prob.set_val(k, v)
        else:
            prob[k][i] = v


def test_smoke_full_chain(tmp_path, monkeypatch):
    require_openfoam()
    monkeypatch.chdir(tmp_path)
    prob = make_problem(tmp_path)
    d = design()
    set_design(prob, d)
    t0 = time.monotonic()
    prob.run_model()
    wall = time.monotonic() - t0
    assert wall < 60
    cl = prob.get_val("CL_NS")[0]
    assert 0.5 < cl < 2.0
    S = d["c"] * d["R"]
    L = prob.get_val("L_NS")[0]
    assert L == pytest.approx(cl * 0.5 * RHO * U_REF ** 2 * S, rel=1e-9)
    assert prob.get_val("lift_to_weight_NS")[0] == pytest.approx(2 * L / (MASS * G), rel=1e-9)
    assert prob.get_val("CP_aero_NS")[0] == pytest.approx(
        prob.get_val("CP_aero_flap_NS")[0] + prob.get_val("CP_aero_pitch_NS")[0])
    assert prob.get_val("P_aero_NS")[0] == pytest.approx(
        prob.get_val("CP_aero_NS")[0] * 0.5 * RHO * U_REF ** 3 * S, rel=1e-9)
    assert 0 <= prob.get_val("cycle_change_CL_NS")[0] < 1
    assert prob.get_val("CL_diff_pct")[0] == pytest.approx((cl - 1.0) / cl * 100)
    case = prob.model.ns.case_dir(prob.model.ns._inputs, 0)
    assert case.name.startswith("AR4.00_Re857.0_Phi35.81")
    assert (case / RESULTS_FILE).is_file() and (case / "log.pimpleFoam").is_file()
    assert not (tmp_path / "external_code_comp_error.out").exists()

    # the same design again: read back, not rerun
    t0 = time.monotonic()
    prob.run_model()
    assert time.monotonic() - t0 < 2.0
    assert prob.get_val("CL_NS")[0] == cl


def test_unsupported_design_raises_analysis_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    prob = make_problem(tmp_path)
    set_design(prob, design(AR=10.0))
    with pytest.raises(om.AnalysisError, match=r"aspect_ratio .* = 10 .*\[1.5, 8\]") as info:
        prob.run_model()
    assert str(tmp_path / "cases") in str(info.value)


def test_failed_run_raises_analysis_error_with_log(tmp_path, monkeypatch):
    require_openfoam()
    monkeypatch.chdir(tmp_path)
    prob = make_problem(tmp_path, wall_time_limit=2.0)
    set_design(prob, design(Re=700.0))
    with pytest.raises(om.AnalysisError, match="wall-time limit") as info:
        prob.run_model()
    msg = str(info.value)
    assert "case " in msg and "log" in msg and str(tmp_path / "cases") in msg


def test_doe_records_a_failed_design_and_goes_on(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("ns", NavierStokesVerification(
        level="tiny", n_periods=2, cases_dir=str(tmp_path / "cases")), promotes=["*"])
    prob.model.add_design_var("R", lower=0.01, upper=1.0)
    prob.model.add_objective("CL_NS")
    c = design()["c"]
    cases = [[("R", np.array([c * 20.0]))], [("R", np.array([c * 0.5]))]]  # AR 20 and 0.5
    prob.driver = om.DOEDriver(om.ListGenerator(cases))
    prob.driver.add_recorder(om.SqliteRecorder(str(tmp_path / "doe.sql")))
    prob.setup()
    set_design(prob, {k: v for k, v in design().items() if k != "R"})
    failures = []
    orig = prob.driver._run_case

    def run_case_and_keep_status(case):
        orig(case)
        failures.append(prob.driver._metadata)

    prob.driver._run_case = run_case_and_keep_status
    prob.run_driver()                      # does not raise: the DOE goes on past both designs
    prob.cleanup()
    assert [m["success"] for m in failures] == [0, 0]
    assert "aspect_ratio (R/c) = 20" in failures[0]["msg"]
    assert "aspect_ratio (R/c) = 0.5" in failures[1]["msg"]
    cr = om.CaseReader(str(tmp_path / "doe.sql"))
    assert len(cr.list_cases("driver", out_stream=None)) == 2


def test_variables_have_units_and_desc():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("ns", NavierStokesVerification(num_nodes=2))
    prob.setup()
    meta = prob.model.ns.get_io_metadata(metadata_keys=["units", "desc", "shape"],
                                         return_rel_names=False)
    assert len(meta) == 19
    for name, m in meta.items():
        assert m["desc"], name
        assert m["shape"] == (2,), name
    assert meta["ns.L_NS"]["units"] == "N" and meta["ns.P_aero_NS"]["units"] == "W"

"""Issue 22, item 3: the pitch amplitude A and the rotation shape delta of eq. 4 as design variables of the
design optimisation (five-input surrogate; the low-fidelity quasi-steady one is the only one so far): exact
totals, the refusal of a three-input model, the grid check over A and delta, the binding report, the study
on one mass."""

import json
import math

import numpy as np
import pytest
from openmdao.utils.assert_utils import assert_check_totals

from marsflap.cli import main
from marsflap.explore.design_limits import active_constraints, kinematics_design_bounds
from marsflap.explore.grid_check import brute_force, compare_with_grid
from marsflap.explore.optimisation_study import kinematics_optimisation_study, write_kinematics_outputs
from marsflap.explore.optimise import build_design_problem, run_design

QS5 = "quasi-steady-kinematics"


def test_bounds_are_the_table_range_within_the_training_domain():
    b = kinematics_design_bounds(QS5)
    assert b["pitch_amplitude"] == pytest.approx((math.radians(25.0), math.radians(65.0)))
    assert b["delta"] == pytest.approx((0.5, 5.0))


def test_check_totals_with_pitch_amplitude_and_delta_as_design_variables():
    design = build_design_problem(0.01, "flight_time", payload=0.003, free_mach=True, free_kinematics=True,
                                  surrogate=QS5, max_span=0.3, max_local_mach=0.3,
                                  x0={"aspect_ratio": 3.3, "reduced_frequency": 0.31, "mach_max": 0.07,
                                      "pitch_amplitude": math.radians(52.0), "delta": 2.7})
    prob = design.problem
    prob.run_model()
    data = prob.check_totals(method="fd", form="central", step=1e-6, out_stream=None)
    for of in ("flight_time", "local_mach_max", "Re", "R"):
        assert (of, "pitch_amplitude") in data and (of, "delta") in data
    # A and delta move the objective (the power) and the local Mach number, not only by round-off
    J = prob.compute_totals(of=["flight_time", "local_mach_max"], wrt=["pitch_amplitude", "delta"])
    assert all(abs(float(v[0, 0])) > 1e-6 for v in J.values())
    assert_check_totals(data, atol=1e-6, rtol=1e-5)


def test_a_three_input_surrogate_is_refused_naming_the_five_input_models(capsys):
    with pytest.raises(ValueError, match=r"takes only \(AR, k, Re\).*'quasi-steady-kinematics' \(LOW FIDELITY"):
        build_design_problem(0.01, free_kinematics=True, surrogate="quasi-steady")
    with pytest.raises(ValueError, match=r"five-input model"):
        brute_force(0.01, n_ar=3, n_k=3, n_pitch_amplitude=3, n_delta=3, surrogate="quasi-steady")
    assert main(["optimise", "--mass", "10g", "--free-kinematics", "--surrogate", "quasi-steady"]) == 2
    assert "quasi-steady-kinematics" in capsys.readouterr().err


@pytest.fixture(scope="module")
def optimum():
    design = build_design_problem(0.01, "specific_power", free_mach=False, free_kinematics=True, surrogate=QS5,
                                  max_local_mach=0.3)
    return design, run_design(design)


def test_optimum_agrees_with_a_grid_over_a_and_delta(optimum):
    _, res = optimum
    assert res["success"]
    best, grid, _ = brute_force(0.01, "specific_power", n_ar=5, n_k=3, n_pitch_amplitude=5, n_delta=5,
                                surrogate=QS5, max_local_mach=0.3)
    assert len(grid["Re"]) == 5 * 3 * 5 * 5 and len(np.unique(grid["delta"])) == 5
    cmp = compare_with_grid(res, best, "specific_power")
    assert cmp["agree"], cmp
    assert set(cmp["distance_in_grid_cells"]) >= {"pitch_amplitude_deg", "delta"}
    # away from the paper's kinematics, and no feasible grid point beats it
    assert (res["pitch_amplitude_deg"], res["delta"]) != pytest.approx((45.0, 2.0), abs=1e-3)
    assert np.all(grid["P_specific_W_per_kg"][grid["feasible"]] >= res["P_specific_W_per_kg"] * (1 - 1e-9))


def test_binding_report_names_the_kinematic_bounds(optimum):
    design, res = optimum
    names = {(b["name"], b["side"]) for b in res["binding"]}
    assert ("reduced_frequency", "lower") in names          # k at its lowest, as with the paper's kinematics
    prob = design.problem
    prob.set_val("pitch_amplitude", design.bounds["pitch_amplitude"][1])
    prob.set_val("delta", design.bounds["delta"][0])
    prob.run_model()
    got = {(b["name"], b["side"]): b["description"] for b in active_constraints(design)}
    assert "pitch amplitude A at its upper bound" in got[("pitch_amplitude", "upper")]
    assert "rotation shape delta at its lower bound" in got[("delta", "lower")]


def test_cli_free_kinematics_table_and_json(capsys):
    assert main(["optimise", "--mass", "10g", "--free-kinematics", "--fixed-mach", "--surrogate", QS5,
                 "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["success"] and rec["kinematics"].startswith("free")
    lo, hi = rec["design_variable_bounds"]["delta"]
    assert lo <= rec["delta"] <= hi and 25.0 <= rec["pitch_amplitude_deg"] <= 65.0
    assert "low fidelity" in rec["surrogate"].lower()


def test_study_on_one_mass(tmp_path):
    study = kinematics_optimisation_study([0.01], problems=("rigid_power",), drivers=("SLSQP",), grid=(3, 3, 3, 3),
                                          progress=False)
    assert study["label"].startswith("LOW FIDELITY") and "44.7" in study["label"]
    (row,) = study["rows"]
    assert row["success"] and row["grid_agrees"]
    # the references are feasible points of the optimised problem: it cannot do worse than either
    assert row["power_saving_vs_paper_mach_0.1_pct"] >= -1e-4 and row["power_saving_vs_paper_free_tip_pct"] >= -1e-4
    assert row["power_saving_vs_paper_mach_0.1_pct"] >= row["power_saving_vs_paper_free_tip_pct"] - 1e-4
    assert row["R_m"] <= row["max_span_m"] * (1 + 1e-6)
    paths = write_kinematics_outputs(study, tmp_path)
    assert all(p.stat().st_size > 0 for p in paths)
    assert "LOW FIDELITY" in (tmp_path / "table.md").read_text()

"""HoverSizing and HoverVehicle with the pitch amplitude A and delta of eq. 4 as inputs (issue 22,
item 2): the default path unchanged, the five-input (low fidelity) quasi-steady model against the
three-input one at the paper's values, a design at another A, and total derivatives with A and delta
as design variables."""

import json

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_totals

from marsflap.explore.sizing import size_design
from marsflap.groups.hover_sizing import HoverSizing
from marsflap.groups.hover_vehicle import HoverVehicle
from marsflap.surrogate.registry import load_ensemble, model_directory

FIVE = "quasi-steady-kinematics"


def _run(group, mass, AR, k, **values):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("model", group, promotes=["*"])
    prob.setup(force_alloc_complex=True)
    prob.set_val("mass", mass, units="kg")
    prob.set_val("aspect_ratio", AR)
    prob.set_val("reduced_frequency", k)
    for name, v in values.items():
        prob.set_val(name, v, units="rad" if name == "pitch_amplitude" else None)
    prob.run_model()
    return prob


def test_at_the_paper_values_the_inputs_give_the_fixed_waveform_vehicle():
    """Default model (navier-stokes-v3, eq. 16-18): kinematics_inputs at 45 deg / 2 reproduces the
    fixed-waveform vehicle to round-off, and its inputs default to the paper's values."""
    args = (np.array([0.003, 0.03]), np.array([3.0, 5.0]), np.array([0.3, 0.5]))
    fixed = _run(HoverVehicle(num_nodes=2), *args)
    free = _run(HoverVehicle(num_nodes=2, kinematics_inputs=True), *args)
    np.testing.assert_array_equal(free.get_val("pitch_amplitude", units="deg"), [45.0, 45.0])
    np.testing.assert_array_equal(free.get_val("delta"), [2.0, 2.0])
    for name in ("Re", "CL", "R", "f", "P_total", "P_flexible", "flight_time", "local_mach_max"):
        np.testing.assert_allclose(free.get_val(name), fixed.get_val(name), rtol=1e-12, err_msg=name)


def test_five_input_model_agrees_with_the_three_input_one_at_the_paper_values():
    """Within the stated (held-out eq. 7) errors of the two models, at the paper's A and delta."""
    x3 = np.array([[2.0, 0.2, 150.0], [4.0, 0.2, 900.0], [5.0, 0.45, 4000.0], [6.0, 0.6, 14000.0], [3.0, 0.3, 300.0]])
    x5 = np.column_stack([x3, np.full(len(x3), np.pi / 4), np.full(len(x3), 2.0)])
    for out in ("CL", "CP_aero_flap", "CP_aero_pitch"):
        three, five = load_ensemble("quasi-steady", out), load_ensemble(FIVE, out)
        stated = (three.manifest["metrics"]["test_eq7"]["max_percent"] + five.manifest["metrics"]["test_eq7"]["max_percent"])
        diff = np.abs(five.predict(x5)[0] / three.predict(x3)[0] - 1.0) * 100.0
        assert np.all(diff <= stated), (out, diff, stated)
    metrics = json.loads((model_directory(FIVE) / "metrics.json").read_text())
    assert metrics["CL"]["test_eq7"]["max_percent"] < 5.0      # a usable low-fidelity trend


def test_sizing_at_35_deg_converges_to_another_design():
    paper = size_design(0.01, 4.0, 0.2, surrogate=FIVE, power=True, pitch_amplitude=np.pi / 4, delta=2.0)
    other = size_design(0.01, 4.0, 0.2, surrogate=FIVE, power=True, pitch_amplitude=np.radians(35.0), delta=2.0)
    for res in (paper, other):
        weight = 0.01 * res["g"][0]
        assert 2.0 * res["lift"][0] / weight == pytest.approx(1.0, abs=1e-9)     # the balance is solved
    assert other["pitch_amplitude"][0] == pytest.approx(35.0)
    assert abs(other["CL"][0] / paper["CL"][0] - 1.0) > 0.02           # the model sees A ...
    assert abs(other["R"][0] / paper["R"][0] - 1.0) > 0.01             # ... and the design moves
    assert other["P_total_W"][0] != pytest.approx(paper["P_total_W"][0], rel=1e-3)
    fixed = size_design(0.01, 4.0, 0.2, surrogate=FIVE, power=True)    # options path, the paper's values
    assert fixed["R"][0] == pytest.approx(paper["R"][0], rel=1e-12)


def test_sizing_check_totals_complex_step_in_a_and_delta():
    prob = _run(HoverSizing(num_nodes=2, surrogate=FIVE, kinematics_inputs=True), np.array([0.005, 0.2]),
                np.array([3.0, 5.0]), np.array([0.3, 0.5]), pitch_amplitude=np.radians([35.0, 55.0]),
                delta=np.array([1.2, 3.5]))
    data = prob.check_totals(of=["Re", "R", "f", "CL"], wrt=["pitch_amplitude", "delta", "aspect_ratio"],
                             method="cs", out_stream=None)
    assert_check_totals(data, atol=1e-12, rtol=1e-6)
    assert np.max(np.abs(data["R", "pitch_amplitude"]["J_fd"])) > 0.0


@pytest.mark.parametrize("power_model", ["eq16-18", "upper-bound"])
def test_vehicle_check_totals_with_a_and_delta_as_design_variables(power_model):
    """Central differences (independent of the Jacobians; the power means continue complex inputs
    with their own) through the Newton-solved sizing and the power model."""
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("vehicle", HoverVehicle(num_nodes=2, surrogate=FIVE, kinematics_inputs=True,
                                                     power_model=power_model), promotes=["*"])
    for name in ("pitch_amplitude", "delta", "aspect_ratio"):
        prob.model.add_design_var(name)
    prob.model.add_objective("P_total", index=0)
    prob.model.add_constraint("flight_time", lower=0.0)
    prob.model.add_constraint("local_mach_max", upper=1.0)
    prob.setup()
    prob.set_val("mass", [0.01, 0.1], units="kg")
    prob.set_val("aspect_ratio", [4.0, 3.0])
    prob.set_val("reduced_frequency", [0.2, 0.4])
    prob.set_val("pitch_amplitude", np.radians([35.0, 55.0]))
    prob.set_val("delta", [1.5, 3.0])
    prob.run_model()
    data = prob.check_totals(method="fd", form="central", step=1e-6, step_calc="rel_avg", out_stream=None)
    assert_check_totals(data, atol=1e-9, rtol=2e-5)
    J = data["P_total", "pitch_amplitude"]["J_fd"]          # the objective is node 0's P_total
    assert J[0, 0] != 0.0 and J[0, 1] == 0.0


def test_a_three_input_vehicle_refuses_another_amplitude():
    with pytest.raises(om.AnalysisError, match="pitch_amplitude = 35 deg.*'navier-stokes-v3'.*trained only"):
        size_design(0.01, 4.0, 0.2, pitch_amplitude=np.radians(35.0))
    with pytest.raises(ValueError, match="pitch_amplitude = 35 deg: surrogate model 'quasi-steady'"):
        _run(HoverVehicle(num_nodes=1, surrogate="quasi-steady", pitch_amplitude=float(np.radians(35.0))),
             0.01, 4.0, 0.2)

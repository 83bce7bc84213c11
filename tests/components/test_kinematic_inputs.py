"""The pitch amplitude A and delta of eq. 4 as component inputs (issue 22, item 2): partials with
respect to them (central differences where the component continues complex inputs with its own
Jacobian, complex step through the networks), the five-input networks fed them, and the refusal of a
three-input model at any value but the paper's."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials
from partials_helpers import check_component, run_component

from marsflap.components.aero_moment_harmonics import AeroMomentHarmonics
from marsflap.components.aero_power_coefficients import AeroPowerCoefficients
from marsflap.components.flapping_power import FlappingPower
from marsflap.components.local_mach import LocalMach
from marsflap.components.mean_lift_coefficient import MeanLiftCoefficient
from marsflap.components.surrogate_coefficients import SurrogateDomainWarning
from marsflap.components.surrogate_domain_check import SurrogateDomainCheck
from marsflap.physics import moment_harmonics as mh
from marsflap.surrogate.registry import kinematic_models, load_ensemble, training_domain

FIVE = "quasi-steady-kinematics"
KIN = {"pitch_amplitude": np.radians([45.0, 30.0, 60.0]), "delta": np.array([2.0, 0.8, 4.0])}
DESIGN = {"aspect_ratio": np.array([4.0, 2.5, 5.5]), "reduced_frequency": np.array([0.2, 0.35, 0.55]),
          "Re": np.array([800.0, 3000.0, 12000.0])}
POWER = {"mass": np.array([0.001, 0.01, 0.1]), "f": np.array([80.7, 26.2, 8.1]),
         "Phi": np.array([0.625, 0.625, 0.42]), "R": np.array([0.077, 0.238, 0.74]),
         "c_root": np.array([0.0246, 0.0757, 0.157]), "rho": np.full(3, 0.0174), "U_ref": np.full(3, 12.25),
         "S": np.array([0.0015, 0.0142, 0.091]), "CP_aero_flap": np.array([1.16, 1.12, 1.5]),
         "CP_aero_pitch": np.array([0.128, 0.127, 0.2])}


def _fd(comp, inputs, atol=1e-8, rtol=2e-6):
    prob = run_component(comp, inputs, complex_step=False)
    data = prob.check_partials(method="fd", form="central", step=1e-6, step_calc="rel_avg", compact_print=True,
                               out_stream=None)
    assert_check_partials(data, atol=atol, rtol=rtol)
    checked = {k[1] for v in data.values() for k in v}
    assert {"pitch_amplitude", "delta"} <= checked
    return prob


def test_flapping_power_upper_bound_partials_in_a_and_delta():
    prob = _fd(FlappingPower(num_nodes=3, kinematics_inputs=True), dict(POWER, **KIN))
    assert "kappa" not in prob.model.comp._var_rel_names["input"]      # kappa stays an option


def test_flapping_power_eq18_partials_in_a_and_delta():
    H = 8
    cm = [mh.quasi_steady_moment_harmonics(ar, k, re, H, samples_per_period=400, n_span=12, pitch_amplitude=A,
                                           delta=d)[:2]
          for ar, k, re, A, d in zip(*DESIGN.values(), *KIN.values())]
    inputs = dict({k: v for k, v in POWER.items() if not k.startswith("CP")}, **KIN, c=POWER["S"] / POWER["R"],
                  CM_flap_harmonics=np.array([c[0] for c in cm]), CM_pitch_harmonics=np.array([c[1] for c in cm]))
    _fd(FlappingPower(num_nodes=3, kinematics_inputs=True, power_model="eq16-18", n_harmonics=H), inputs,
        atol=1e-7, rtol=1e-5)


def test_flapping_power_at_the_paper_values_equals_the_fixed_waveform():
    fixed = run_component(FlappingPower(num_nodes=3), POWER)
    free = run_component(FlappingPower(num_nodes=3, kinematics_inputs=True),
                         dict(POWER, pitch_amplitude=np.full(3, np.pi / 4), delta=np.full(3, 2.0)))
    for name in ("P_total", "P_inertial_pitch", "P_flexible"):
        np.testing.assert_allclose(free.get_val(name), fixed.get_val(name), rtol=1e-14)


def test_local_mach_partials_in_a_and_delta():
    inputs = {"f": np.array([26.2, 80.7, 40.0]), "Phi": np.array([0.625, 0.3, 0.9]),
              "R": np.array([0.238, 0.077, 0.1]), "c_root": np.array([0.0757, 0.0246, 0.064]),
              "a": np.array([175.0, 180.0, 240.0]), **KIN}
    prob = _fd(LocalMach(num_nodes=3, kinematics_inputs=True), inputs, atol=1e-9, rtol=1e-5)
    ref = run_component(LocalMach(num_nodes=3, pitch_amplitude=float(KIN["pitch_amplitude"][1]),
                                  delta=float(KIN["delta"][1])), {k: v for k, v in inputs.items() if k not in KIN})
    assert prob.get_val("local_mach_max")[1] == pytest.approx(ref.get_val("local_mach_max")[1], rel=1e-14)


def test_the_five_input_model_is_registered_and_low_fidelity():
    assert FIVE in kinematic_models()
    ens = load_ensemble(FIVE, "CL")
    assert ens.input_names == ["aspect_ratio", "reduced_frequency", "Re", "pitch_amplitude", "delta"]
    assert "low fidelity" in ens.manifest["label"] and ens.manifest["fidelity"] == "low"
    dom = training_domain(FIVE)          # the sampled box (its corners are cases): issue 22's A and delta ranges
    np.testing.assert_allclose(dom["pitch_amplitude"], np.radians([25.0, 65.0]), rtol=1e-12)
    np.testing.assert_allclose(dom["delta"], [0.5, 5.0], rtol=1e-12)
    assert "quasi-steady" not in kinematic_models() and "navier-stokes-v3" not in kinematic_models()


@pytest.mark.parametrize("cls", [MeanLiftCoefficient, AeroPowerCoefficients])
def test_five_input_networks_partials_complex_step(cls):
    prob = check_component(cls(num_nodes=3, surrogate=FIVE, kinematics_inputs=True, domain_check="ignore"),
                           dict(DESIGN, **KIN), method="cs", atol=1e-10, rtol=1e-8)
    # fed in the manifest's order: the same numbers as the ensemble at (AR, k, Re, A, delta)
    name = next(iter(cls.OUTPUTS))
    x = np.column_stack([*DESIGN.values(), *KIN.values()])
    np.testing.assert_allclose(prob.get_val(name), load_ensemble(FIVE, name).predict(x)[0], rtol=1e-14)


def test_five_input_phase_model_partials_complex_step():
    check_component(AeroMomentHarmonics(num_nodes=3, surrogate=FIVE, kinematics_inputs=True, domain_check="ignore"),
                    dict(DESIGN, **KIN), method="cs", atol=1e-10, rtol=1e-8)


def test_a_five_input_model_without_the_inputs_is_at_the_options():
    prob = run_component(MeanLiftCoefficient(num_nodes=3, surrogate=FIVE, pitch_amplitude=float(np.radians(30.0)),
                                             delta=0.8, domain_check="ignore"), DESIGN)
    x = np.column_stack([*DESIGN.values(), np.full(3, np.radians(30.0)), np.full(3, 0.8)])
    np.testing.assert_allclose(prob.get_val("CL"), load_ensemble(FIVE, "CL").predict(x)[0], rtol=1e-14)


@pytest.mark.parametrize("name, value, text", [("pitch_amplitude", np.radians(40.0), "pitch_amplitude = 40 deg"),
                                               ("delta", 1.5, "delta = 1.5")])
def test_a_three_input_model_refuses_other_kinematics(name, value, text):
    prob = run_component(MeanLiftCoefficient(num_nodes=2, surrogate="quasi-steady", kinematics_inputs=True),
                         {k: v[:2] for k, v in DESIGN.items()})
    prob.set_val(name, np.array([PAPER[name], value]))
    with pytest.raises(om.AnalysisError) as err:
        prob.run_model()
    msg = str(err.value)
    assert text + " (node 1)" in msg and "'quasi-steady'" in msg
    assert "trained only at the paper's kinematics, pitch_amplitude A = 45 deg and delta = 2" in msg
    assert f"models that accept other values: '{FIVE}'" in msg and "low fidelity" in msg
    # within 1e-9 of the paper's value it runs, and gives the fixed-waveform numbers
    prob.set_val(name, np.array([PAPER[name], PAPER[name] + 5e-10]))
    prob.run_model()
    ref = run_component(MeanLiftCoefficient(num_nodes=2, surrogate="quasi-steady"), {k: v[:2] for k, v in DESIGN.items()})
    np.testing.assert_array_equal(prob.get_val("CL"), ref.get_val("CL"))


PAPER = {"pitch_amplitude": np.pi / 4, "delta": 2.0}


def test_a_three_input_model_refuses_other_options_at_set_up():
    for cls in (MeanLiftCoefficient, AeroPowerCoefficients, AeroMomentHarmonics):
        with pytest.raises(ValueError, match="delta = 3: surrogate model 'quasi-steady'.*trained only"):
            run_component(cls(num_nodes=1, surrogate="quasi-steady", delta=3.0), {})
    with pytest.raises(ValueError, match="kappa = 0.3: surrogate model 'quasi-steady' was trained only"):
        run_component(MeanLiftCoefficient(num_nodes=1, surrogate="quasi-steady", kappa=0.3), {})


def test_the_domain_check_covers_a_and_delta_of_a_five_input_model():
    lo = training_domain(FIVE)["pitch_amplitude"][0]
    inputs = dict(DESIGN, pitch_amplitude=np.array([0.5 * (lo + np.pi / 4), 0.9 * lo, np.pi / 4]),
                  delta=np.array([2.0, 2.0, 2.0]))
    with pytest.warns(SurrogateDomainWarning, match=r"node 1: pitch_amplitude = 22\.5 deg outside \[25, 65\] deg"):
        prob = run_component(SurrogateDomainCheck(num_nodes=3, surrogate=FIVE, mode="warn", kinematics_inputs=True),
                             inputs)
    np.testing.assert_array_equal(prob.get_val("out_of_domain"), [0.0, 1.0, 0.0])
    prob = run_component(SurrogateDomainCheck(num_nodes=3, surrogate=FIVE, kinematics_inputs=True), {})
    prob.set_val("delta", np.array([2.0, 2.0, 7.0]))
    with pytest.raises(om.AnalysisError, match=r"node 2: delta = 7 outside \[0\.5"):
        prob.run_model()

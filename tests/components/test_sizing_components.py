"""check_partials (complex step) and bad-input errors of every sizing-loop component."""

import numpy as np
import openmdao.api as om
import pytest
from partials_helpers import check_component, run_component

from marsflap.components.aero_power_coefficients import AeroPowerCoefficients
from marsflap.components.atmosphere import Atmosphere
from marsflap.components.kinematics import Kinematics
from marsflap.components.lift_weight_balance import LiftWeightBalance
from marsflap.components.mean_lift_coefficient import MeanLiftCoefficient
from marsflap.components.surrogate_coefficients import SurrogateDomainWarning
from marsflap.components.surrogate_domain_check import SurrogateDomainCheck
from marsflap.components.tip_speed import TipSpeed
from marsflap.components.wing_geometry import WingGeometry
from marsflap.components.wing_lift import WingLift

N = 3


@pytest.mark.parametrize("preset", ["mars-glenn", "earth-isa"])
def test_atmosphere_partials(preset):
    check_component(Atmosphere(num_nodes=N, preset=preset), {"altitude": np.array([10.0, 3000.0, 9000.0])})


def test_atmosphere_mars_paper_has_no_altitude_input_and_constant_outputs():
    prob = run_component(Atmosphere(num_nodes=2), {})
    np.testing.assert_allclose(prob.get_val("rho"), 0.0142 * 1.225)
    with pytest.raises(KeyError):
        prob.get_val("altitude")


def test_atmosphere_rejects_altitude_outside_the_fit():
    with pytest.raises(om.AnalysisError, match=r"altitude \(earth-isa\) = 20000 m .*\[0, 11000\]"):
        run_component(Atmosphere(num_nodes=1, preset="earth-isa"), {"altitude": 20000.0})


def test_atmosphere_rejects_unknown_preset_at_setup():
    with pytest.raises(ValueError, match="venus"):
        Atmosphere(preset="venus")


def test_tip_speed_partials_and_values():
    prob = check_component(TipSpeed(num_nodes=N), {"a": np.array([245.0, 240.0, 340.0]),
                                                   "mach_max": np.array([0.1, 0.2, 0.05])})
    np.testing.assert_allclose(prob.get_val("U_tip"), [24.5, 48.0, 17.0])
    np.testing.assert_allclose(prob.get_val("U_ref"), [12.25, 24.0, 8.5])


@pytest.mark.parametrize("mach", [1.0, 1.5, 0.0])
def test_tip_speed_rejects_mach_outside_0_1(mach):
    with pytest.raises(om.AnalysisError, match=f"mach_max = {mach:g}.*\\(0, 1\\)"):
        run_component(TipSpeed(), {"mach_max": mach})


def test_wing_geometry_partials():
    check_component(WingGeometry(num_nodes=N), {"Re": np.array([100.0, 900.0, 12000.0]),
                                                "aspect_ratio": np.array([2.0, 4.0, 6.0]),
                                                "mu": 1.49e-5, "rho": 0.0174, "U_ref": 12.25})


def test_wing_geometry_rejects_negative_re():
    with pytest.raises(om.AnalysisError, match="Re = -5"):
        run_component(WingGeometry(), {"Re": -5.0})


def test_wing_lift_partials():
    check_component(WingLift(num_nodes=N), {"CL": np.array([0.8, 1.0, 1.3]), "S": np.array([0.01, 0.1, 1.0])})


def test_mean_lift_coefficient_partials_and_flag():
    prob = check_component(MeanLiftCoefficient(num_nodes=N),
                           {"aspect_ratio": np.array([2.0, 4.0, 6.0]), "reduced_frequency": np.array([0.2, 0.4, 0.6]),
                            "Re": np.array([150.0, 1000.0, 14000.0])}, atol=1e-9, rtol=1e-8)
    np.testing.assert_array_equal(prob.get_val("out_of_domain"), 0.0)
    # the shipped default is NS-trained; its label travels into the variable's description
    assert "high fidelity" in prob.model.comp._var_rel2meta["CL"]["desc"]
    qs = run_component(MeanLiftCoefficient(surrogate="quasi-steady"),
                       {"aspect_ratio": 4.0, "reduced_frequency": 0.2, "Re": 1000.0})
    assert "low fidelity" in qs.model.comp._var_rel2meta["CL"]["desc"]


def test_aero_power_coefficients_partials():
    check_component(AeroPowerCoefficients(num_nodes=N),
                    {"aspect_ratio": np.array([2.5, 4.0, 5.5]), "reduced_frequency": np.array([0.25, 0.4, 0.55]),
                     "Re": np.array([300.0, 1000.0, 8000.0])}, atol=1e-9, rtol=1e-8)


def test_surrogate_outside_training_domain_raises_warns_or_flags():
    inputs = {"aspect_ratio": np.array([4.0, 8.0]), "reduced_frequency": 0.3, "Re": np.array([1000.0, 1000.0])}
    with pytest.raises(om.AnalysisError, match=r"aspect_ratio = 8 outside \[2, 6\]"):
        run_component(MeanLiftCoefficient(num_nodes=2), inputs)
    with pytest.warns(SurrogateDomainWarning, match="extrapolate"):
        prob = run_component(MeanLiftCoefficient(num_nodes=2, domain_check="warn"), inputs)
    np.testing.assert_array_equal(prob.get_val("out_of_domain"), [0.0, 1.0])
    prob = run_component(SurrogateDomainCheck(num_nodes=2, mode="ignore"), inputs)
    np.testing.assert_array_equal(prob.get_val("out_of_domain"), [0.0, 1.0])


def test_surrogate_rejects_nan_input():
    with pytest.raises(om.AnalysisError, match="Re must be finite"):
        run_component(MeanLiftCoefficient(), {"Re": np.nan})


def test_lift_weight_balance_partials_and_guess():
    """Eq. 1 with the wing area of eq. 10-11 and the lift of eq. 12 at the state Re, its partials (complex
    step, Re and CL_factor included), and the explicit guess."""
    from marsflap.physics.wing import explicit_reynolds, wing_geometry, wing_lift
    mass, CL, f = np.array([0.001, 0.01, 1.0]), np.array([0.9, 1.1, 1.4]), np.array([1.0, 0.9, 1.1])
    prob = check_component(LiftWeightBalance(num_nodes=N), {"CL": CL, "CL_factor": f, "mass": mass, "g": 3.7})
    comp = prob.model.comp
    # the guess is the explicit relation with <CL> = 1 (inputs at their defaults otherwise)
    comp.guess_nonlinear(comp._inputs, comp._outputs, comp._residuals)
    Re = explicit_reynolds(mass, 3.7, 0.0174, 1.5e-5, 12.0, 4.0, 1.0)
    np.testing.assert_allclose(prob.get_val("Re"), Re)
    # residual 2L/(mg) - 1, the lift of one wing from the wing that Re sizes (eq. 10-12)
    prob.model.run_apply_nonlinear()
    S = wing_geometry(Re, 1.5e-5, 0.0174, 12.0, 4.0)["S"]
    np.testing.assert_allclose(comp._residuals["Re"], 2 * wing_lift(0.0174, 12.0, S, CL * f) / (mass * 3.7) - 1)
    # the guess assumed <CL> = 1 at f_CL = 1: the residual is the relative difference of <CL> f_CL from 1
    np.testing.assert_allclose(comp._residuals["Re"], CL * f - 1.0, rtol=1e-12)


@pytest.mark.parametrize("mass", [0.0, -0.01, np.inf])
def test_lift_weight_balance_rejects_bad_mass(mass):
    prob = run_component(LiftWeightBalance(), {"mass": mass})
    with pytest.raises(om.AnalysisError, match="mass (= -0.01 kg|= 0 kg|must be finite)"):
        prob.model.run_apply_nonlinear()


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_kinematics_partials_both_conventions(convention):
    prob = check_component(Kinematics(num_nodes=N, k_convention=convention),
                           {"reduced_frequency": np.array([0.2, 0.4, 0.6]), "aspect_ratio": np.array([4.0, 2.0, 6.0]),
                            "U_ref": 12.25, "R2": np.array([0.1, 0.3, 1.0]), "c": np.array([0.05, 0.3, 0.33])})
    k_act = prob.get_val("k_actual")
    expected = 2 * np.array([0.2, 0.4, 0.6]) if convention == "paper" else np.array([0.2, 0.4, 0.6])
    # c and R2 here are not tied by AR, so compare k_actual with its definition instead
    f, c = prob.get_val("f"), np.array([0.05, 0.3, 0.33])
    np.testing.assert_allclose(k_act, np.pi * f * c / 12.25)
    R2 = np.array([0.1, 0.3, 1.0])
    c_consistent = 2 * R2 / np.array([4.0, 2.0, 6.0])    # c = R/AR, R = 2 R2
    prob = run_component(Kinematics(num_nodes=N, k_convention=convention),
                         {"reduced_frequency": np.array([0.2, 0.4, 0.6]), "aspect_ratio": np.array([4.0, 2.0, 6.0]),
                          "U_ref": 12.25, "R2": R2, "c": c_consistent})
    np.testing.assert_allclose(prob.get_val("k_actual"), expected)


def test_kinematics_rejects_amplitude_above_90_degrees():
    with pytest.raises(om.AnalysisError, match=r"^reduced_frequency = 0.1 with aspect_ratio = 2 gives a flapping "
                                               r"amplitude Phi = 143.2 deg \(node 0\); eq. 13 allows at most 90 deg"):
        run_component(Kinematics(), {"reduced_frequency": 0.1, "aspect_ratio": 2.0})

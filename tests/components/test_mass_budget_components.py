"""Mass-budget components: partials (complex step), physics against the time histories, bad input."""

import numpy as np
import openmdao.api as om
import pytest
from partials_helpers import check_component, run_component

from marsflap.components.actuator_loads import ActuatorLoads
from marsflap.components.actuator_mass import ActuatorMass
from marsflap.components.battery_sizing import BatterySizing
from marsflap.components.gross_mass_balance import GrossMassBalance
from marsflap.components.mass_budget import MassBudget
from marsflap.components.structure_mass import StructureMass
from marsflap.components.wing_mass import WingMass
from marsflap.physics import inertial_power as ip
from marsflap.physics import mass_budget as mb

N = 3
LOAD_INPUTS = {"m_w": [1.3e-4, 1.3e-3, 0.013], "R": [0.18, 0.56, 1.8], "c_root": [0.057, 0.18, 0.57],
               "f": [69.0, 22.0, 7.0], "Phi": [0.31, 0.62, 0.42], "P_inertial_flap_wing": [1.4, 4.5, 14.0],
               "P_inertial_pitch_wing": [3.9, 12.0, 39.0], "P_aero_flap_wing": [0.19, 1.8, 18.0],
               "P_aero_pitch_wing": [0.47, 4.6, 46.0], "eta_flap": [0.0, 0.5, 1.0], "eta_pitch": [0.2, 0.9, 0.0]}


def test_waveform_factors_match_closed_forms_and_periodicity():
    c = mb.waveform_factors()
    # kappa = 0.01: the flap stroke is a sinusoid to 1e-5: max|phi''| = (2 pi)^2, max|phi'| = 2 pi,
    # <Xi(phi' phi'')> = (2 pi)^3 / (2 pi) and max|phi' phi''| = (2 pi)^3 / 2
    w = 2 * np.pi
    assert c["flap"]["C_M"] == pytest.approx(w ** 2, rel=1e-4)
    assert c["flap"]["C_V"] == pytest.approx(w, rel=1e-4)
    assert c["flap"]["C_Ppos"] == pytest.approx(w ** 2, rel=1e-4)
    assert c["flap"]["C_P"] == pytest.approx(w ** 3 / 2, rel=1e-4)
    assert c["flap"]["C_3"] == pytest.approx(4 / (3 * np.pi), rel=1e-4)
    for axis in ("flap", "pitch"):       # periodic motion: negative inertial work = positive
        assert c[axis]["C_N"] == pytest.approx(c[axis]["C_Ppos"], rel=1e-10)


def test_inertial_peaks_equal_the_casadi_time_history_maxima():
    """Independent of the shape-constant route: sample the dimensional history and take its maxima."""
    f, Phi, R, c_root, m_w = 31.0, 0.5, 0.3, 0.1, 2e-3
    hist = ip.time_history_function(1000, 2)(np.array([f, Phi, R, c_root, m_w, 0.01, 2.0, np.pi / 4]))
    names = ["tau", "phi", "phi_dot", "phi_ddot", "alpha", "alpha_dot", "alpha_ddot", "M_flap", "M_pitch",
             "p_flap", "p_pitch"]
    h = {k: np.asarray(v).ravel() for k, v in zip(names, hist)}
    vals, _ = mb.actuator_loads(np.array([m_w]), np.array([R]), np.array([c_root]), np.array([f]),
                                np.array([Phi]), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, mb.waveform_factors())
    assert vals["M_peak_flap"][0] == pytest.approx(np.max(np.abs(h["M_flap"])), rel=1e-9)
    assert vals["M_peak_pitch"][0] == pytest.approx(np.max(np.abs(h["M_pitch"])), rel=1e-9)
    assert vals["P_peak_flap"][0] == pytest.approx(np.max(np.abs(h["p_flap"])), rel=1e-9)
    assert vals["P_peak_pitch"][0] == pytest.approx(np.max(np.abs(h["p_pitch"])), rel=1e-9)
    # recoverable power at eta = 1 is the mean negative inertial power of the history
    vals1, _ = mb.actuator_loads(np.array([m_w]), np.array([R]), np.array([c_root]), np.array([f]),
                                 np.array([Phi]), 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, mb.waveform_factors())
    assert vals1["P_recovered_flap"][0] == pytest.approx(np.mean(np.maximum(-h["p_flap"], 0)), rel=1e-9)
    assert vals1["P_recovered_pitch"][0] == pytest.approx(np.mean(np.maximum(-h["p_pitch"], 0)), rel=1e-9)


def test_actuator_loads_rigid_is_eq18_and_flexible_is_aero_only():
    """With the inertial means of the casadi model, eta = 0 gives eq. 18 (P_total) and eta = 1 the
    paper's idealised flexible wing (aerodynamic power only), eta = 0.5 half the inertial part."""
    g = lambda k: np.asarray(LOAD_INPUTS[k])  # noqa: E731
    P_fl, P_pi = ip.mean_positive_inertial_power(g("f"), g("Phi"), g("R"), g("c_root"), g("m_w"))
    inputs = {**LOAD_INPUTS, "P_inertial_flap_wing": P_fl, "P_inertial_pitch_wing": P_pi}
    aero = 2 * (g("P_aero_flap_wing") + g("P_aero_pitch_wing"))
    inertial = 2 * (P_fl + P_pi)
    for eta, expect in ((0.0, aero + inertial), (1.0, aero), (0.5, aero + 0.5 * inertial)):
        prob = run_component(ActuatorLoads(num_nodes=N), {**inputs, "eta_flap": eta, "eta_pitch": eta},
                             complex_step=False)
        assert prob.get_val("P_shaft") == pytest.approx(expect, rel=1e-10)
        assert prob.get_val("P_recovered") == pytest.approx(eta * inertial, rel=1e-10)


def test_actuator_loads_partials():
    check_component(ActuatorLoads(num_nodes=N), LOAD_INPUTS)


@pytest.mark.parametrize("torque_density", [10.0, 1e4])       # torque-limited, power-limited
def test_actuator_mass_partials_both_branches(torque_density):
    prob = check_component(ActuatorMass(num_nodes=N),
                           {"P_peak_flap": [5.0, 20.0, 90.0], "M_peak_flap": [0.07, 0.7, 9.0],
                            "P_peak_pitch": [30.0, 120.0, 580.0], "M_peak_pitch": [0.06, 0.7, 9.5],
                            "torque_density": torque_density, "specific_power": 1000.0})
    lim = prob.get_val("power_limited_flap")
    assert np.all(lim == (1.0 if torque_density > 100 else 0.0))
    m = prob.get_val("m_actuators")
    expect = 2 * sum(np.maximum(np.array(P) / 1000.0, np.array(M) / torque_density) for P, M in
                     (([5.0, 20.0, 90.0], [0.07, 0.7, 9.0]), ([30.0, 120.0, 580.0], [0.06, 0.7, 9.5])))
    assert np.allclose(m, expect, rtol=1e-12)


def test_battery_sizing_inverts_eq21_and_partials():
    prob = check_component(BatterySizing(num_nodes=2),
                           {"P_shaft": [1.0, 10.0], "efficiency": [0.63, 0.3], "P_avionics": [0.1, 0.0],
                            "flight_time_required": [600.0, 60.0], "depth_of_discharge": [0.8, 1.0]})
    m_b = prob.get_val("m_battery")
    assert m_b == pytest.approx([(1.0 / 0.63 + 0.1) * 600 / (500e3 * 0.8), 10.0 / 0.3 * 60 / 500e3], rel=1e-12)


def test_structure_wing_budget_balance_partials():
    check_component(StructureMass(num_nodes=2), {"mass": [0.01, 1.0], "structure_fraction": [0.1, 0.3]})
    check_component(WingMass(num_nodes=2), {"mass": [0.01, 1.0], "wing_mass_fraction": [0.027, 0.05]})
    prob = check_component(WingMass(num_nodes=2, model="areal"),
                           {"mass": [0.01, 1.0], "S": [0.008, 0.8], "wing_areal_density": [0.1, 0.2]})
    assert prob.get_val("m_wings") == pytest.approx([2 * 0.1 * 0.008, 2 * 0.2 * 0.8])
    inputs = {"m_wings": [3e-4, 0.03], "m_actuators": [4e-3, 0.3], "m_structure": [1.5e-3, 0.15],
              "m_avionics": [2e-3, 0.1], "m_payload": [5e-3, 0.5], "m_battery": [2e-3, 0.2], "mass": [0.02, 1.0]}
    prob = check_component(MassBudget(num_nodes=2), inputs)
    assert prob.get_val("mass_required") == pytest.approx([0.0148, 1.28])
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("b", GrossMassBalance(num_nodes=2), promotes=["*"])
    prob.setup(force_alloc_complex=True)
    prob.set_val("mass_required", [0.02, 1.1])
    prob.set_val("mass", [0.03, 1.0])
    prob.run_model()
    data = prob.check_partials(method="cs", out_stream=None)
    from openmdao.utils.assert_utils import assert_check_partials
    assert_check_partials(data, atol=1e-10, rtol=1e-10)


@pytest.mark.parametrize("comp, inputs, match", [
    (ActuatorLoads(num_nodes=1), {"eta_flap": 1.5}, r"eta_flap = 1\.5 \(node 0\) is outside the allowed range \[0, 1\]"),
    (ActuatorLoads(num_nodes=1), {"f": -1.0}, r"f = -1 Hz \(node 0\) is outside"),
    (ActuatorMass(num_nodes=1), {"torque_density": 0.0}, r"torque_density = 0 N\*m/kg \(node 0\) is outside"),
    (BatterySizing(num_nodes=1), {"depth_of_discharge": 1.2}, r"depth_of_discharge = 1\.2 \(node 0\)"),
    (BatterySizing(num_nodes=1), {"efficiency": 0.0}, r"efficiency = 0 \(node 0\) is outside the allowed range \(0, 1\]"),
    (StructureMass(num_nodes=1), {"structure_fraction": 1.0}, r"structure_fraction = 1 \(node 0\)"),
    (MassBudget(num_nodes=1), {"m_payload": -0.001}, r"m_payload = -0\.001 kg"),
])
def test_bad_input_names_the_variable(comp, inputs, match):
    with pytest.raises(om.AnalysisError, match=match):
        run_component(comp, inputs, complex_step=False)


def test_actuator_class_unknown():
    with pytest.raises(ValueError, match=r"actuator = 'hydraulic' is unknown; allowed: bldc-gearbox, "
                                         r"brushed-dc-gearmotor, piezo-bimorph, em-resonant"):
        mb.actuator_class("hydraulic")
    with pytest.raises(ValueError):
        ActuatorMass(actuator="hydraulic")


@pytest.mark.parametrize("torque_density", [10.0, 1e4])       # torque-limited, power-limited
def test_passive_pitch_power_is_delivered_by_the_flap_actuator(torque_density):
    """pitch_actuated=False: no pitch actuator, the flap actuator is sized for P_flap + P_pitch (the pitch
    is driven passively through the hinge by the flap motion) and its own flap torque."""
    P_f, P_p, M_f = [5.0, 20.0, 90.0], [30.0, 120.0, 580.0], [0.07, 0.7, 9.0]
    prob = check_component(ActuatorMass(num_nodes=N, pitch_actuated=False),
                           {"P_peak_flap": P_f, "M_peak_flap": M_f, "P_peak_pitch": P_p,
                            "torque_density": torque_density, "specific_power": 200.0})
    expect = np.maximum((np.array(P_f) + P_p) / 200.0, np.array(M_f) / torque_density)
    assert np.allclose(prob.get_val("m_actuator_flap"), expect, rtol=1e-12)
    assert np.allclose(prob.get_val("m_actuators"), 2 * expect, rtol=1e-12)


def test_default_actuator_and_wing_values_are_the_data_sheet_arithmetic():
    bldc = mb.ACTUATOR_CLASSES["bldc-gearbox"]
    assert bldc["specific_power"] == pytest.approx(0.9 / 4.5e-3)               # Orbray BMS10-1003
    assert bldc["efficiency"] == pytest.approx(0.39 * 0.81)                    # motor max x one planetary stage
    # the data sheet's 0.9 W is the DC-motor peak power tau_stall omega_0 / 4 to 3 %
    o = mb.ORBRAY_BMS10_1003
    assert o["stall_torque_Nm"] * o["no_load_rpm"] * 2 * np.pi / 60 / 4 == pytest.approx(o["output_power_W"], rel=0.03)
    assert mb.WING_AREAL_DENSITY_DEFAULT == pytest.approx(1390.0 * 50.8e-6)   # 200-gauge Mylar
    assert mb.AVIONICS_MASS_DEFAULT == pytest.approx(1.9e-3)                  # Lisa/S autopilot
    # piezo bimorph: two strokes per cycle at 20 Hz, P/m = 2 f E_d; M/m = 2 E_d / Phi at Phi = 0.5 rad
    piezo = mb.ACTUATOR_CLASSES["piezo-bimorph"]
    assert mb.PZT_BIMORPH_ENERGY_DENSITY == pytest.approx(1.2)                # J/kg, measured bimorph
    assert piezo["specific_power"] == pytest.approx(2 * 20.0 * 1.2)           # 48 W/kg
    assert piezo["torque_density"] == pytest.approx(2 * 1.2 / 0.5)            # 4.8 N m/kg
    for name, cls in mb.ACTUATOR_CLASSES.items():                             # every value states its source
        for key in ("specific_power", "torque_density", "efficiency"):
            assert cls["sources"].get(key), (name, key)

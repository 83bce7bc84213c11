"""physics.power returns the flapping power (eq. 15-19) and its derivatives from one function: checked
against central differences and complex step without a Problem (issue 12, finding 3)."""

import numpy as np
import pytest

from marsflap.physics import inertial_power as ip
from marsflap.physics import power
from partials_helpers import check_physics_partials

INPUTS = {
    "mass": np.array([0.001, 0.01, 0.1]),
    "wing_mass_fraction": np.array([0.027, 0.03, 0.05]),
    "f": np.array([80.7, 26.2, 8.1]),
    "Phi": np.array([0.625, 0.625, 0.42]),
    "R": np.array([0.077, 0.238, 0.74]),
    "c_root": np.array([0.0246, 0.0757, 0.157]),
    "rho": np.full(3, 0.0174),
    "U_ref": np.full(3, 12.25),
    "S": np.array([0.0015, 0.0142, 0.091]),
    "CP_aero_flap": np.array([1.16, 1.12, 1.5]),
    "CP_aero_pitch": np.array([0.128, 0.127, 0.2]),
    "kappa": np.array([0.01, 0.3, 0.6]),
    "delta": np.array([2.0, 1.0, 4.0]),
    "pitch_amplitude": np.array([0.785, 0.5, 1.0]),
}


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_flapping_power_partials_match_central_differences(inertia):
    # rigid-body: the discrete mean has O(1/N) kinks in kappa, delta (inertial_power), hence the
    # looser tolerance, as in tests/components/test_local_mach_component.py
    check_physics_partials(power.flapping_power, INPUTS, method="fd", step=1e-6, atol=1e-9,
                           rtol=2e-6 if inertia == "paper" else 2e-5, inertia=inertia)


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_flapping_power_dependencies_are_the_partials_it_returns(inertia):
    _, d = power.flapping_power(**INPUTS, inertia=inertia)
    deps = power.flapping_power_dependencies(inertia)
    assert {out: sorted(dd) for out, dd in d.items()} == deps
    if inertia == "paper":            # each axis sees only its own kinematics
        assert "c_root" not in deps["P_inertial_flap_wing"] and "R" not in deps["P_inertial_pitch_wing"]
    else:                             # rigid body: flap-pitch coupling
        assert {"c_root", "delta"} <= set(deps["P_inertial_flap_wing"])


def test_flapping_power_values_are_those_of_the_value_functions():
    """One formula each: the values are those of inertial_power, aero_power and vehicle_power."""
    vals, none = power.flapping_power(**INPUTS, partials=False)
    assert none is None
    m_w = power.wing_mass(INPUTS["mass"], INPUTS["wing_mass_fraction"])
    P_f, P_p = ip.mean_positive_inertial_power(INPUTS["f"], INPUTS["Phi"], INPUTS["R"], INPUTS["c_root"], m_w,
                                               INPUTS["kappa"], INPUTS["delta"], INPUTS["pitch_amplitude"])
    np.testing.assert_array_equal(vals["P_inertial_flap_wing"], P_f)
    np.testing.assert_array_equal(vals["P_inertial_pitch_wing"], P_p)
    aero = power.aero_power(INPUTS["CP_aero_flap"], INPUTS["rho"], INPUTS["U_ref"], INPUTS["S"])
    np.testing.assert_array_equal(vals["P_aero_flap_wing"], aero)
    veh = power.vehicle_power(P_f, P_p, aero, vals["P_aero_pitch_wing"], INPUTS["mass"])
    for k, v in veh.items():
        np.testing.assert_array_equal(vals[k], v)
    # with partials, the same values to round-off (one casadi call gives values and Jacobian)
    vals2, _ = power.flapping_power(**INPUTS)
    for k, v in vals.items():
        np.testing.assert_allclose(vals2[k], v, rtol=1e-13)


def test_flapping_power_complex_inputs_continue_to_first_order():
    """casadi is real: a complex input is continued with the exact Jacobian, so complex step of the
    physics function reproduces its own partials."""
    check_physics_partials(power.flapping_power, {k: INPUTS[k] for k in INPUTS}, method="cs", rtol=1e-12,
                           atol=1e-15, partials=True)


def test_vehicle_aero_wing_mass_partials_complex_step():
    check_physics_partials(power.vehicle_power_partials,
                           {"P_inertial_flap": np.array([1.0, 2.0]), "P_inertial_pitch": np.array([0.3, 0.1]),
                            "P_aero_flap": np.array([0.2, 0.5]), "P_aero_pitch": np.array([0.02, 0.05]),
                            "mass": np.array([0.01, 0.1])})
    check_physics_partials(power.aero_power_partials, {"CP": np.array([1.1, 1.5]), "rho": np.array([0.017, 1.2]),
                                                       "U_ref": np.array([12.0, 30.0]), "S": np.array([0.01, 0.1])})
    check_physics_partials(power.wing_mass_partials, {"mass": np.array([0.01, 0.1]),
                                                      "wing_mass_fraction": np.array([0.027, 0.05])})


def test_flapping_power_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="Phi"):
        power.flapping_power(**dict(INPUTS, Phi=np.array([0.6, -0.1, 0.4])))


def test_endurance_partials_complex_step():
    """Eq. 21 and the battery/payload split return their derivatives (BatteryEndurance wires them)."""
    vals = check_physics_partials(power.flight_time_partials,
                                  {"power": np.array([0.5, 3.0]), "mass": np.array([0.01, 0.1]),
                                   "battery_fraction": np.array([0.3, 0.8]),
                                   "specific_energy": np.array([5e5, 9e5]), "efficiency": np.array([1.0, 0.6])})
    np.testing.assert_array_equal(vals["flight_time"], power.flight_time(np.array([0.5, 3.0]), np.array([0.01, 0.1]),
                                                                         np.array([0.3, 0.8]), np.array([5e5, 9e5]),
                                                                         np.array([1.0, 0.6])))
    vals = check_physics_partials(power.battery_payload_split, {"mass": np.array([0.01, 0.1]),
                                                                "battery_fraction": np.array([0.3, 0.8])})
    np.testing.assert_allclose(vals["battery_mass"] + vals["payload"], [0.01, 0.1], rtol=1e-15)

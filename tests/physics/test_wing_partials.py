"""The physics functions of eq. 1, 8-14 return their derivatives; checked by complex step without a
Problem (issue 12, finding 3: one function gives a component its values and its partials)."""

import numpy as np
import pytest

from marsflap.physics import wing
from partials_helpers import check_physics_partials

N = 4
RNG = np.random.default_rng(12)


def _u(lo, hi):
    return RNG.uniform(lo, hi, N)


def test_tip_speed_partials():
    vals = check_physics_partials(wing.tip_speed_partials, {"mach_max": _u(0.05, 0.5), "a": _u(200, 340)},
                                  r2=0.45)
    assert np.allclose(vals["U_ref"], 0.45 * vals["U_tip"])


def test_wing_geometry_partials_match_complex_step_and_values():
    inputs = {"Re": _u(100, 5000), "mu": _u(1e-5, 2e-5), "rho": _u(0.01, 1.2), "U_ref": _u(5, 40),
              "aspect_ratio": _u(2, 8)}
    vals = check_physics_partials(wing.wing_geometry_partials, inputs, r2=0.5)
    ref = wing.wing_geometry(inputs["Re"], inputs["mu"], inputs["rho"], inputs["U_ref"], inputs["aspect_ratio"])
    for k, v in ref.items():
        np.testing.assert_array_equal(vals[k], v)


def test_wing_lift_partials():
    check_physics_partials(wing.wing_lift_partials, {"rho": _u(0.01, 1.2), "U_ref": _u(5, 40),
                                                     "S": _u(1e-3, 0.1), "CL": _u(0.5, 2.0)})


def test_lift_weight_residual_partials():
    inputs = {"Re": _u(100, 1e4), "CL": _u(0.5, 2.0), "mass": _u(0.005, 0.5), "g": _u(3, 10), "rho": _u(0.01, 1.2),
              "mu": _u(1e-5, 2e-5), "U_ref": _u(5, 40), "aspect_ratio": _u(2, 6), "CL_factor": _u(0.8, 1.2)}
    vals = check_physics_partials(wing.lift_weight_residual_partials, inputs, n_wings=2)
    assert vals["lift_balance"].shape == (N,)
    S = wing.wing_geometry(inputs["Re"], inputs["mu"], inputs["rho"], inputs["U_ref"], inputs["aspect_ratio"])["S"]
    lift = wing.wing_lift(inputs["rho"], inputs["U_ref"], S, inputs["CL"] * inputs["CL_factor"])
    np.testing.assert_allclose(vals["lift_balance"], 2 * lift / (inputs["mass"] * inputs["g"]) - 1, rtol=1e-14)


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_flapping_kinematics_partials(convention):
    inputs = {"reduced_frequency": _u(0.2, 0.6), "aspect_ratio": _u(3, 8), "U_ref": _u(5, 40),
              "R2": _u(0.02, 0.2), "c": _u(0.01, 0.1)}
    vals = check_physics_partials(wing.flapping_kinematics, inputs, k_convention=convention)
    np.testing.assert_array_equal(vals["Phi"], wing.flap_amplitude(inputs["reduced_frequency"],
                                                                   inputs["aspect_ratio"], convention))


def test_check_physics_partials_catches_a_wrong_or_missing_partial():
    """The checker itself can fail: a wrong partial and a dependency left out are both caught."""
    def wrong(x, y):
        return {"z": x * y}, {"z": {"x": y * 1.01, "y": x}}

    def missing(x, y):
        return {"z": x * y}, {"z": {"x": y}}

    for fn in (wrong, missing):
        with pytest.raises(AssertionError):
            check_physics_partials(fn, {"x": _u(1, 2), "y": _u(1, 2)})

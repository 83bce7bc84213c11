"""The multiplicative error factors of <CL> (WingLift) and of the aerodynamic power (FlappingPower):
partials (complex step) away from 1, the scaling they stand for, bad values."""

import numpy as np
import openmdao.api as om
import pytest
from partials_helpers import check_component, run_component
from test_power_components import N, POWER_INPUTS, _eq18_inputs

from marsflap.components.flapping_power import FlappingPower
from marsflap.components.wing_lift import WingLift

FACTORS = {"CP_aero_flap_factor": np.array([0.9, 1.1, 1.25]), "CP_aero_pitch_factor": np.array([1.2, 0.8, 1.05])}


def test_wing_lift_cl_factor_partials_and_scaling():
    inputs = {"CL": np.array([0.8, 1.0, 1.3]), "S": np.array([0.01, 0.1, 1.0])}
    f = np.array([0.9, 1.1, 1.0 / 1.1])
    prob = check_component(WingLift(num_nodes=N), dict(inputs, CL_factor=f))
    base = run_component(WingLift(num_nodes=N), inputs)
    np.testing.assert_allclose(prob.get_val("lift"), base.get_val("lift") * f, rtol=1e-14)


@pytest.mark.parametrize("power_model", ["upper-bound", "eq16-18"])
def test_flapping_power_factor_partials_complex_step(power_model):
    if power_model == "upper-bound":
        comp, inputs = FlappingPower(num_nodes=N), POWER_INPUTS
    else:
        comp, inputs = FlappingPower(num_nodes=N, power_model="eq16-18", n_harmonics=4), _eq18_inputs(1)
    check_component(comp, dict(inputs, **FACTORS), method="cs", atol=1e-12, rtol=1e-9)


@pytest.mark.parametrize("power_model", ["upper-bound", "eq16-18"])
def test_factors_scale_the_aerodynamic_power_of_their_axis(power_model):
    def make():
        if power_model == "upper-bound":
            return FlappingPower(num_nodes=N), POWER_INPUTS
        return FlappingPower(num_nodes=N, power_model="eq16-18", n_harmonics=4), _eq18_inputs(2)
    comp, inputs = make()
    base = run_component(comp, inputs, complex_step=False)
    comp, inputs = make()
    scaled = run_component(comp, dict(inputs, **FACTORS), complex_step=False)
    for axis in ("flap", "pitch"):
        np.testing.assert_allclose(scaled.get_val(f"P_aero_{axis}_wing"),
                                   base.get_val(f"P_aero_{axis}_wing") * FACTORS[f"CP_aero_{axis}_factor"], rtol=1e-12)
        # the inertial power does not see the aerodynamic factors
        np.testing.assert_allclose(scaled.get_val(f"P_inertial_{axis}_wing"), base.get_val(f"P_inertial_{axis}_wing"))


@pytest.mark.parametrize("comp, name", [(WingLift, "CL_factor"), (FlappingPower, "CP_aero_flap_factor")])
def test_non_positive_factor_is_refused_by_name(comp, name):
    with pytest.raises(om.AnalysisError, match=rf"{name} = 0 .*\(0, inf"):
        run_component(comp(num_nodes=1), {name: 0.0} if comp is WingLift else dict(
            {k: v[:1] for k, v in POWER_INPUTS.items()}, **{name: 0.0}), complex_step=False)

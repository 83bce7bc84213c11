"""HoverVehicle(power_model='eq16-18'): eq. 15-18 on the summed axis power from phase-resolved moments."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_totals

from marsflap.groups.hover_vehicle import HoverVehicle
from marsflap.problems import solve_hover_vehicle

OF = ["P_total", "P_total_upper_bound", "flight_time", "flight_time_flexible"]
WRT = ["mass", "aspect_ratio", "reduced_frequency"]


def _vehicle(mass, AR, k, **options):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("vehicle", HoverVehicle(num_nodes=len(mass), power_model="eq16-18",
                                                     phase_surrogate="quasi-steady", **options), promotes=["*"])
    prob.setup(force_alloc_complex=True)
    prob.set_val("mass", mass)
    prob.set_val("aspect_ratio", AR)
    prob.set_val("reduced_frequency", k)
    prob.run_model()
    return prob


def test_check_totals_through_the_newton_loop():
    prob = _vehicle(np.array([0.003, 0.03]), np.array([3.0, 5.0]), np.array([0.3, 0.5]))
    for method, kw, tol in (("cs", {}, 1e-6), ("fd", dict(form="central", step=1e-5, step_calc="rel_avg"), 1e-4)):
        data = prob.check_totals(of=OF, wrt=WRT, method=method, out_stream=None, **kw)
        assert_check_totals(data, atol=1e-30, rtol=tol)


def test_quasi_steady_histories_give_the_issue_13_figures():
    """Issue 13 (computed independently, with quasi-steady histories): the four-term sum overstates
    eq. 16-18 by 0.5 % at 10 g / AR 4 / k 0.6, 11 % at 10 g / AR 4 / k 0.2 and 23 % at 100 g / AR 2 /
    k 0.2; here with the NS-sized designs and the quasi-steady phase model."""
    prob = solve_hover_vehicle([0.01, 0.01, 0.1], [4.0, 4.0, 2.0], [0.6, 0.2, 0.2], power_model="eq16-18",
                               phase_surrogate="quasi-steady")
    over = (prob.get_val("P_total_upper_bound") / prob.get_val("P_total") - 1.0) * 100.0
    np.testing.assert_allclose(over, [0.5, 11.0, 23.0], atol=0.6)
    assert np.all(prob.get_val("P_flexible") < prob.get_val("P_total"))


def test_a_power_model_without_phase_networks_is_named():
    with pytest.raises(ValueError, match="power_model='eq16-18': surrogate model 'navier-stokes-first-two-periods' has "
                                         "no phase-resolved networks.*quasi-steady.*power_model='upper-bound'"):
        solve_hover_vehicle([0.01], [4.0], [0.2], surrogate="navier-stokes-first-two-periods",
                            phase_surrogate="navier-stokes-first-two-periods")
    with pytest.raises(ValueError, match="aero_power_source='input' gives only cycle means"):
        solve_hover_vehicle([0.01], [4.0], [0.2], power_model="eq16-18", aero_power_source="input",
                            phase_surrogate="quasi-steady")
    # without a power_model, NS cycle-mean inputs get the upper bound (the only model they allow)
    from marsflap.groups.hover_vehicle import HoverVehicle
    assert HoverVehicle(aero_power_source="input").power_model() == "upper-bound"
    assert HoverVehicle().power_model() == "eq16-18"

"""A and delta of eq. 4 as inputs of the mission model (issue 22, item 2): the pitch shape constants of
the actuator loads with their partials, ActuatorLoads' partials in A and delta, and MissionSizing's
totals through both Newton loops with A and delta as design variables."""

import numpy as np
import pytest
from openmdao.utils.assert_utils import assert_check_partials, assert_check_totals
from partials_helpers import run_component

from marsflap.components.actuator_loads import ActuatorLoads
from marsflap.explore.mission import mission_problem, mission_report, set_mission
from marsflap.physics import mass_budget as mb
from marsflap.physics.pitch_factors import pitch_factors

LOADS = {"m_w": [1.3e-4, 1.3e-3, 0.013], "R": [0.18, 0.56, 1.8], "c_root": [0.057, 0.18, 0.57],
         "f": [69.0, 22.0, 7.0], "Phi": [0.31, 0.62, 0.42], "P_inertial_flap_wing": [1.4, 4.5, 14.0],
         "P_inertial_pitch_wing": [3.9, 12.0, 39.0], "P_aero_flap_wing": [0.19, 1.8, 18.0],
         "P_aero_pitch_wing": [0.47, 4.6, 46.0], "eta_flap": [0.1, 0.5, 0.8], "eta_pitch": [0.2, 0.9, 0.3]}
KIN = {"pitch_amplitude": np.radians([45.0, 30.0, 60.0]), "delta": np.array([2.0, 0.8, 4.0])}


def test_pitch_factors_are_those_of_waveform_factors_and_their_derivatives_hold():
    vals, d = pitch_factors(KIN["delta"], KIN["pitch_amplitude"], 1000)
    for i in range(3):
        ref = mb.waveform_factors(delta=float(KIN["delta"][i]), A=float(KIN["pitch_amplitude"][i]))["pitch"]
        for k, v in ref.items():
            assert vals[k][i] == pytest.approx(v, rel=1e-12), k
    for p, h in (("delta", 1e-6), ("pitch_amplitude", 1e-6)):
        up = dict(KIN, **{p: KIN[p] * (1 + h)})
        dn = dict(KIN, **{p: KIN[p] * (1 - h)})
        vu, _ = pitch_factors(up["delta"], up["pitch_amplitude"], 1000)
        vd, _ = pitch_factors(dn["delta"], dn["pitch_amplitude"], 1000)
        for k in vals:
            fd = (vu[k] - vd[k]) / (2 * h * KIN[p])
            np.testing.assert_allclose(d[k][p], fd, rtol=2e-5, atol=1e-9 * np.max(np.abs(vals[k])), err_msg=(k, p))


def test_actuator_loads_partials_in_a_and_delta():
    prob = run_component(ActuatorLoads(num_nodes=3, kinematics_inputs=True), {**LOADS, **KIN})
    for method, kw in (("cs", {}), ("fd", dict(form="central", step=1e-6, step_calc="rel_avg"))):
        data = prob.check_partials(method=method, compact_print=True, out_stream=None, **kw)
        assert_check_partials(data, atol=1e-8, rtol=1e-10 if method == "cs" else 2e-5)
    assert {k[1] for v in data.values() for k in v} >= {"pitch_amplitude", "delta"}
    fixed = run_component(ActuatorLoads(num_nodes=3), {k: v for k, v in LOADS.items()})
    free = run_component(ActuatorLoads(num_nodes=3, kinematics_inputs=True),
                         {**LOADS, "pitch_amplitude": np.full(3, np.pi / 4), "delta": np.full(3, 2.0)})
    for name in ("M_peak_pitch", "P_peak_pitch", "P_shaft", "P_recovered"):
        np.testing.assert_allclose(free.get_val(name), fixed.get_val(name), rtol=1e-12)


def test_mission_totals_with_a_and_delta_as_design_variables():
    """5 g for 5 min (the what-if actuator of test_mission_sizing) at A = 40 deg, delta = 1.5 with the
    five-input quasi-steady model (low fidelity): the budget closes, and the totals of the gross mass
    through both Newton loops hold in A and delta."""
    prob = mission_problem(1, surrogate="quasi-steady-kinematics", kinematics_inputs=True)
    prob.setup()
    set_mission(prob, 0.005, 300.0, 3.0, 0.25, 0.9, specific_power=1000.0, efficiency=0.63, m_avionics=0.002,
                pitch_amplitude=np.radians(40.0), delta=1.5)
    prob.run_model()
    rec = mission_report(prob)
    assert abs(rec["closure"]) < 1e-8          # the outer Newton atol is 1e-9
    data = prob.check_totals(of=["mass", "m_actuators"], wrt=["pitch_amplitude", "delta"], method="fd",
                             form="central", step=1e-5, step_calc="rel_avg", out_stream=None)
    assert_check_totals(data, atol=1e-12, rtol=1e-4)
    assert data["mass", "pitch_amplitude"]["J_fd"][0, 0] != 0.0

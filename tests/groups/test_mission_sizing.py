"""MissionSizing: closure of the mass budget through two nested Newton loops, totals, infeasible missions."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_totals

from marsflap.explore.mission import BUDGET_ROWS, mission_problem, mission_report, set_mission, solve_mission
from marsflap.groups.hover_sizing import LiftBalanceLoop
from marsflap.groups.mission_sizing import InfeasibleMissionError, MissionNewtonSolver

#: a mission: 5 g payload for 5 min, AR 3, k 0.25, 90 % elastic wing
MISSION = dict(payload=0.005, flight_time=300.0, aspect_ratio=3.0, reduced_frequency=0.25, eta=0.9)
#: a what-if actuator (1000 W/kg, efficiency 0.63, 2 g avionics: the former unsourced placeholders) that
#: closes MISSION, to exercise the two loops; with the sourced defaults MISSION is infeasible (see below)
WHAT_IF = dict(specific_power=1000.0, efficiency=0.63, m_avionics=0.002)


@pytest.fixture(scope="module")
def solved():
    prob = mission_problem(1)
    prob.setup(force_alloc_complex=True)
    set_mission(prob, **MISSION, **WHAT_IF)
    prob.run_model()
    return prob


def test_budget_closes_and_the_inner_loop_balances_lift(solved):
    rec = mission_report(solved)
    m = rec["gross_mass_kg"]
    assert sum(rec[f"{k}_kg"] for k in BUDGET_ROWS) == pytest.approx(m, rel=1e-10)
    assert abs(rec["closure"]) < 1e-10
    # the vehicle was sized (inner Newton) for the closed mass: 2 <L> = m g
    lift, g = solved.get_val("lift", units="N")[0], solved.get_val("g", units="m/s**2")[0]
    assert 2 * lift == pytest.approx(m * g, rel=1e-9)
    # the battery flies the required time (eq. 21 with the depth of discharge)
    t = 500e3 * 0.8 * rec["battery_kg"] / rec["P_electric_W"]
    assert t == pytest.approx(300.0, rel=1e-12)
    assert 0.01 < m < 0.05


def test_two_nested_newton_solvers(solved):
    mission = solved.model.mission
    assert isinstance(mission.nonlinear_solver, MissionNewtonSolver)
    assert mission.nonlinear_solver.options["solve_subsystems"]
    loops = list(mission.system_iter(recurse=True, typ=LiftBalanceLoop))
    assert len(loops) == 1 and isinstance(loops[0].nonlinear_solver, om.NewtonSolver)
    assert mission.nonlinear_solver._iter_count >= 1


def test_check_totals_through_both_loops(solved):
    wrt = ["m_payload", "flight_time_required", "aspect_ratio", "reduced_frequency", "eta_flap", "eta_pitch",
           "torque_density"]
    data = solved.check_totals(of=["mass", "m_battery", "m_actuators"], wrt=wrt, method="fd", form="central",
                               step=1e-6, step_calc="rel_avg", out_stream=None)
    assert_check_totals(data, atol=1e-12, rtol=2e-5)
    data = solved.check_totals(of=["mass"], wrt=["aspect_ratio", "m_payload"], method="cs", out_stream=None)
    assert_check_totals(data, atol=1e-14, rtol=1e-7)


def test_more_elastic_wing_is_lighter_and_vectorised_matches_scalar(solved):
    prob = mission_problem(2)
    prob.setup()
    set_mission(prob, MISSION["payload"], MISSION["flight_time"], 3.0, 0.25, eta=np.array([0.9, 1.0]), **WHAT_IF)
    prob.run_model()
    m = prob.get_val("mass", units="kg")
    assert m[0] == pytest.approx(solved.get_val("mass", units="kg")[0], rel=1e-9)
    assert m[1] < m[0]


def test_battery_limited_mission_is_named():
    with pytest.raises(InfeasibleMissionError, match=r"^infeasible mission: battery fraction needed > 1: "
                                                     r"for 600 min the battery alone outweighs the vehicle"):
        solve_mission(0.005, 36000.0, 3.0, 0.25, eta=1.0, **WHAT_IF)


def test_actuator_limited_mission_is_named():
    with pytest.raises(InfeasibleMissionError, match=r"^infeasible mission: actuator mass grows faster than "
                                                     r"lift: the actuators alone outweigh the vehicle"):
        solve_mission(0.005, 300.0, 3.0, 0.25, eta=0.0, **{**WHAT_IF, "torque_density": 1.0})


def test_payload_beyond_capacity_names_the_limit_and_the_numbers():
    with pytest.raises(InfeasibleMissionError) as err:
        solve_mission(0.05, 600.0, 3.0, 0.25, eta=1.0, **WHAT_IF)
    msg = str(err.value)
    assert msg.startswith("infeasible mission: actuator mass grows faster than lift: payload + avionics = 52 g")
    assert "carries at most" in msg and "nan" not in msg.lower()


def test_no_fixed_mass_is_bad_input():
    with pytest.raises(ValueError, match=r"m_payload \+ m_avionics = 0 kg \(node 0\) must be > 0"):
        solve_mission(0.0, 300.0, m_avionics=0.0)


def test_bad_mission_input_names_the_variable():
    with pytest.raises(om.AnalysisError, match=r"^eta_flap = 1\.2 \(node 0\) is outside the allowed range \[0, 1\]$"):
        solve_mission(0.005, 300.0, eta=1.2)
    with pytest.raises(om.AnalysisError, match=r"^depth_of_discharge = 0 \(node 0\) is outside the allowed range \(0, 1\]$"):
        solve_mission(0.005, 300.0, eta=1.0, depth_of_discharge=0.0)
    with pytest.raises(om.AnalysisError, match=r"^flight_time_required = -5 s \(node 0\) is outside"):
        solve_mission(0.005, -5.0, eta=1.0)


def test_passive_pitch_and_areal_wing_options(solved):
    """pitch_actuated=False drops the pitch actuators (lighter) but the flap actuator then delivers the
    pitch power too; the areal wing model feeds the power model's inertia with its own wing fraction."""
    passive = solve_mission(MISSION["payload"], MISSION["flight_time"], 3.0, 0.25, eta=MISSION["eta"],
                            options={"pitch_actuated": False}, **WHAT_IF)
    m_active = solved.get_val("mass", units="kg")[0]
    assert passive.get_val("mass", units="kg")[0] < m_active
    assert passive.get_val("m_actuators", units="kg")[0] == pytest.approx(
        2 * passive.get_val("m_actuator_flap", units="kg")[0])
    P = passive.get_val("P_peak_flap", units="W")[0] + passive.get_val("P_peak_pitch", units="W")[0]
    M = passive.get_val("M_peak_flap", units="N*m")[0]
    assert passive.get_val("m_actuator_flap", units="kg")[0] == pytest.approx(max(P / 1000.0, M / 10.0), rel=1e-12)
    assert passive.get_val("m_actuator_flap", units="kg")[0] > solved.get_val("m_actuator_flap", units="kg")[0]
    areal = solve_mission(MISSION["payload"], MISSION["flight_time"], 3.0, 0.25, eta=MISSION["eta"],
                          options={"wing_mass_model": "areal"}, wing_areal_density=0.01, **WHAT_IF)
    m = areal.get_val("mass", units="kg")[0]
    S = areal.get_val("S", units="m**2")[0]
    assert areal.get_val("m_wings", units="kg")[0] == pytest.approx(2 * 0.01 * S, rel=1e-12)
    assert areal.get_val("m_w", units="kg")[0] == pytest.approx(0.01 * S, rel=1e-9)   # one wing, in the inertia
    assert abs(areal.get_val("mass_required", units="kg")[0] / m - 1) < 1e-10


def test_sourced_default_actuator_closes_no_mission_and_says_why():
    """The default bldc-gearbox class from its data sheet (Orbray BMS10-1003: 0.9 W out of 4.5 g = 200 W/kg,
    efficiency 0.39 x 0.81): MISSION's actuators alone outweigh the vehicle at every gross mass."""
    from marsflap.physics.mass_budget import ACTUATOR_CLASSES
    cls = ACTUATOR_CLASSES["bldc-gearbox"]
    assert cls["specific_power"] == pytest.approx(200.0) and cls["efficiency"] == pytest.approx(0.3159)
    with pytest.raises(InfeasibleMissionError, match=r"^infeasible mission: actuator mass .*the actuators alone "
                                                     r"outweigh the vehicle.*specific power 200 W/kg"):
        solve_mission(**MISSION)


def test_hover_vehicle_endurance_outputs_are_not_in_the_mission(solved):
    """HoverVehicle's flight_time/payload/battery_mass at a battery_fraction would contradict the mission's
    battery (sized for the required flight time): MissionSizing builds it without them."""
    names = {meta["prom_name"] for meta in solved.model.get_io_metadata(iotypes=("input", "output")).values()}
    for name in ("flight_time", "flight_time_flexible", "payload", "battery_mass", "battery_fraction"):
        assert name not in names
    assert "m_battery" in names and "flight_time_required" in names


def test_outer_newton_failure_names_the_mission():
    """MissionNewtonSolver's message reads the gross-mass residual (public get_val(kind='residual'))
    and the last mass of each mission not closed."""
    prob = mission_problem(1, mission_maxiter=1)
    prob.setup()
    set_mission(prob, **MISSION, **WHAT_IF)
    with pytest.raises(om.AnalysisError, match=r"failed to converge in 1 iterations\. Mass budget not closed: "
                                               r"node 0: last mass = [0-9.]+ g, \|m_required/m - 1\| = [0-9.e-]+\."):
        prob.run_model()
    res = prob.model.mission.get_val("mass", kind="residual")
    assert 1e-10 < abs(res[0]) < 0.1


def test_each_mission_input_is_range_checked_once_per_solve(monkeypatch):
    """Issue 21: a mission solve checked its inputs 3 times (before the scan, in the scan's budget
    model, in MissionSizing's own components).  Now once, where they enter the solve: before the scan;
    no component of either model checks them again (others, e.g. the scan-set mass, still are)."""
    import marsflap.groups.mission_scan as scan
    import marsflap.variables as variables
    from marsflap.groups.mission_budget import mission_checked
    by_components, calls = set(), []
    own, check = variables._own_checks, scan.check_mission_inputs

    def spy_own(comp):
        names = own(comp)
        by_components.update(names)
        return names

    def spy_check(values, *args, **kwargs):
        calls.append(sorted(values))
        return check(values, *args, **kwargs)
    monkeypatch.setattr(variables, "_own_checks", spy_own)
    monkeypatch.setattr(scan, "check_mission_inputs", spy_check)
    prob = solve_mission(**MISSION, **WHAT_IF)
    assert abs(prob.get_val("mass_required")[0] / prob.get_val("mass")[0] - 1) < 1e-9
    assert len(calls) == 1 and set(mission_checked()) <= set(calls[0])
    assert by_components & set(mission_checked()) == set()
    assert "mass" in by_components


@pytest.mark.parametrize("inputs, message", [
    (dict(eta=1.5), "eta_flap = 1.5 (node 0) is outside the allowed range [0, 1]"),
    (dict(aspect_ratio=0.0), "aspect_ratio = 0 (node 0) is outside the allowed range (0, 20]"),
    (dict(m_avionics=-1e-3), "m_avionics = -0.001 kg (node 0) is outside the allowed range [0, inf] kg"),
])
def test_a_bad_mission_input_is_one_clear_error(inputs, message):
    from marsflap.variables import InputRangeError
    with pytest.raises(InputRangeError) as info:
        solve_mission(**{**MISSION, **WHAT_IF, **inputs})
    assert str(info.value) == message
    assert isinstance(info.value, ValueError) and isinstance(info.value, om.AnalysisError)

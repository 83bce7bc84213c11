"""Minimum-mass optimisation against a grid, actuator-class DOE, feasibility map against closed solves."""

import numpy as np
import pytest

from marsflap.explore.mission import feasibility_map, find_fixed_point, gross_mass_grid, solve_mission
from marsflap.explore.mission_optimise import actuator_doe, minimise_gross_mass, minimise_gross_mass_tip_speed

PAYLOAD, TIME, ETA = 0.005, 300.0, 0.95
#: a what-if actuator that closes the missions here (1000 W/kg, efficiency 0.63, 2 g avionics: the former
#: unsourced placeholders); with the sourced defaults they are infeasible
WHAT_IF = dict(specific_power=1000.0, efficiency=0.63, m_avionics=0.002)


def test_slsqp_optimum_is_no_heavier_than_any_grid_point():
    ARs, ks = np.linspace(2.0, 6.0, 3), np.linspace(0.2, 0.6, 3)
    grid, messages = gross_mass_grid(PAYLOAD, TIME, ARs, ks, eta=ETA, **WHAT_IF)
    assert np.any(np.isfinite(grid))
    # infeasible grid points carry their message, never NaN silently
    assert all(m.startswith("infeasible mission: ") for m in messages[~np.isfinite(grid)])
    i, j = np.unravel_index(np.nanargmin(grid), grid.shape)
    res = minimise_gross_mass(PAYLOAD, TIME, eta=ETA, start=(ARs[i], ks[j]), **WHAT_IF)
    assert res["success"]
    assert res["gross_mass_kg"] <= np.nanmin(grid) * (1 + 1e-9)
    assert 2.0 <= res["aspect_ratio"] <= 6.0 and 0.2 <= res["reduced_frequency"] <= 0.6
    # the optimum is a closed design of the same model
    again = solve_mission(PAYLOAD, TIME, res["aspect_ratio"], res["reduced_frequency"], eta=ETA, **WHAT_IF)
    assert again.get_val("mass", units="kg")[0] == pytest.approx(res["gross_mass_kg"], rel=1e-8)


def test_gross_mass_grid_scans_once_and_matches_closed_solves(monkeypatch):
    """The grid's feasibility scan seeds the closing solve: one scan per grid (was two), same masses."""
    from marsflap.groups import mission_scan, mission_sizing
    from marsflap.explore import mission as mission_module
    calls = []
    real = mission_scan.find_fixed_point

    def counting(*args, **kw):
        calls.append(len(np.ravel(args[0]["m_payload"])))
        return real(*args, **kw)
    monkeypatch.setattr(mission_sizing, "find_fixed_point", counting)
    monkeypatch.setattr(mission_module, "find_fixed_point", counting)
    ARs, ks = np.linspace(2.0, 6.0, 3), np.linspace(0.2, 0.6, 3)
    grid, _ = gross_mass_grid(PAYLOAD, TIME, ARs, ks, eta=ETA, **WHAT_IF)
    assert len(calls) == 1 and np.any(np.isfinite(grid))
    i, j = np.unravel_index(np.nanargmin(grid), grid.shape)
    one = solve_mission(PAYLOAD, TIME, ARs[i], ks[j], eta=ETA, **WHAT_IF)
    assert one.get_val("mass", units="kg")[0] == pytest.approx(grid[i, j], rel=1e-9)


def test_actuator_doe_ranks_classes_and_records_infeasible_ones():
    # sourced class data: no class closes this mission; each is recorded with its message, none NaN silently
    sourced = actuator_doe(PAYLOAD, TIME, eta=ETA, classes=["bldc-gearbox", "piezo-bimorph"])
    assert all(np.isnan(r["gross_mass_kg"]) and r["message"].startswith("infeasible mission: actuator mass")
               for r in sourced)
    # what-if power and efficiency for every class: the brushless class closes, the piezo bimorph's
    # 4.8 N m/kg torque density still cannot carry Mars-size wings
    results = actuator_doe(PAYLOAD, TIME, eta=ETA, classes=["piezo-bimorph", "bldc-gearbox"],
                           specific_power=1000.0, efficiency=0.63, m_avionics=0.002)
    assert [r["actuator"] for r in results][0] == "bldc-gearbox" and np.isfinite(results[0]["gross_mass_kg"])
    piezo = [r for r in results if r["actuator"] == "piezo-bimorph"][0]
    assert np.isnan(piezo["gross_mass_kg"]) and piezo["message"].startswith("infeasible mission: actuator mass")


def test_feasibility_map_agrees_with_the_closed_loop():
    payloads, times = np.array([0.002, 0.005, 0.05]), np.array([60.0, 300.0])
    mass, spiral = feasibility_map(payloads, times, 3.0, 0.25, eta=ETA, n_points=40, **WHAT_IF)
    assert np.isnan(mass[2]).all()                       # 50 g: infeasible at this design
    assert np.isfinite(mass[:2]).all()
    assert np.all(np.diff(mass[:2], axis=1) > 0) and np.all(np.diff(mass[:2], axis=0) > 0)
    closed = solve_mission(0.005, 300.0, 3.0, 0.25, eta=ETA, **WHAT_IF).get_val("mass", units="kg")[0]
    assert mass[1, 1] == pytest.approx(closed, rel=0.02)  # log-linear between 40 scan points


def test_fixed_point_scan_is_the_newton_start():
    vals = {"m_payload": 0.005, "flight_time_required": 300.0, "aspect_ratio": 3.0, "reduced_frequency": 0.25,
            "mach_max": 0.1, "eta_flap": ETA, "eta_pitch": ETA, "specific_power": 1000.0, "torque_density": 10.0,
            "efficiency": 0.63, "specific_energy": 500e3, "depth_of_discharge": 0.8, "structure_fraction": 0.15,
            "m_avionics": 0.002, "P_avionics": 0.0, "wing_mass_fraction": 0.027}
    opts = {"atmosphere": "mars-paper", "k_convention": "paper", "surrogate": "default", "maxiter": 20,
            "actuator": "bldc-gearbox", "pitch_actuated": True, "wing_mass_model": "fraction",
            "samples_per_period": 1000}
    guess = find_fixed_point(vals, opts)[0]
    closed = solve_mission(0.005, 300.0, 3.0, 0.25, eta=ETA, **WHAT_IF).get_val("mass", units="kg")[0]
    assert guess == pytest.approx(closed, rel=0.05)


def test_narrow_feasible_window_between_scan_points_is_found():
    """A mission near the feasibility boundary whose window of closed budgets falls between two of the
    25 default scan points (seen in the feasibility map): the rescan finds it, Newton closes it."""
    prob = solve_mission(0.004852, 36.24, 2.0, 0.2, eta=0.5, **WHAT_IF)
    rec_mass = prob.get_val("mass", units="kg")[0]
    assert abs(prob.get_val("mass_required", units="kg")[0] / rec_mass - 1) < 1e-10
    mass, _ = feasibility_map([0.004852], [36.24], 2.0, 0.2, eta=0.5, n_points=200, **WHAT_IF)
    assert mass[0, 0] == pytest.approx(rec_mass, rel=0.01)


def test_chosen_tip_speed_is_no_heavier_than_the_limit_and_below_it_where_a_slower_tip_closes_lighter():
    """5 g for 10 min with the what-if actuator, flexible wing: a slower tip lowers the power but needs
    more torque; 0.7 x the limit closes lighter than the limit, 0.4 x does not close (recorded)."""
    payload, t, what_if = 0.005, 600.0, dict(specific_power=1000.0, efficiency=0.63)
    res = minimise_gross_mass_tip_speed(payload, t, eta=1.0, start=(2.8, 0.2), max_solves=3, **what_if)
    tip = res["tip_mach"]
    limit = minimise_gross_mass(payload, t, eta=1.0, start=(2.8, 0.2), mach_max=0.1, **what_if)
    assert tip["evaluations"][0]["mach_max"] == 0.1
    assert tip["gross_mass_at_limit_kg"] == pytest.approx(limit["gross_mass_kg"], rel=1e-9)
    assert res["gross_mass_kg"] < limit["gross_mass_kg"] and res["mach_max"] < 0.1 and not tip["at_limit"]
    assert tip["solves"] == 3
    failed = [e for e in tip["evaluations"] if e["gross_mass_kg"] is None]
    assert failed and all(e["message"].startswith("infeasible mission: ") for e in failed)
    assert ("mach_max", "upper") not in {(b["name"], b["side"]) for b in res["binding"]}
    # the chosen design is a closed design of the same model at the chosen tip Mach number
    again = solve_mission(payload, t, res["aspect_ratio"], res["reduced_frequency"], eta=1.0,
                          mach_max=res["mach_max"], **what_if)
    assert again.get_val("mass", units="kg")[0] == pytest.approx(res["gross_mass_kg"], rel=1e-8)

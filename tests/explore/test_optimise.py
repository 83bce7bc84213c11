"""Design optimisation: SLSQP and IPOPT agree with each other and with a brute-force grid; the IPOPT
driver on a problem with a known answer; bad input; the Pareto helpers."""

import numpy as np
import openmdao.api as om
import pytest

from marsflap.explore.ipopt_driver import CasadiIpoptDriver
from marsflap.explore.grid_check import brute_force, compare_with_grid
from marsflap.explore.optimise import build_design_problem, finite_difference_check, non_dominated, run_design


def test_ipopt_driver_constrained_paraboloid():
    # min (x-3)^2 + xy + (y+4)^2 - 3 s.t. x + y = ... : the OpenMDAO paraboloid, with x - y >= 15 active
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("p", om.ExecComp("f = (x-3.0)**2 + x*y + (y+4.0)**2 - 3.0"), promotes=["*"])
    prob.model.add_subsystem("c", om.ExecComp("g = x - y"), promotes=["*"])
    prob.model.add_design_var("x", lower=-50, upper=50)
    prob.model.add_design_var("y", lower=-50, upper=50)
    prob.model.add_objective("f")
    prob.model.add_constraint("g", lower=15.0)
    prob.driver = CasadiIpoptDriver(tol=1e-10)
    prob.setup()
    result = prob.run_driver()
    assert result.success
    # known optimum of this OpenMDAO example: x = 7.16667, y = -7.83333, f = -27.08333
    assert prob.get_val("x")[0] == pytest.approx(7.166667, abs=1e-4)
    assert prob.get_val("y")[0] == pytest.approx(-7.833333, abs=1e-4)
    assert prob.get_val("f")[0] == pytest.approx(-27.083333, abs=1e-4)


@pytest.mark.parametrize("driver", ["SLSQP", "IPOPT"])
def test_specific_power_optimum_matches_grid(driver):
    mass = 1.0
    res = run_design(build_design_problem(mass, "specific_power", driver=driver))
    assert res["success"]
    best, grid, _ = brute_force(mass, "specific_power", n_ar=9, n_k=5)
    cmp = compare_with_grid(res, best, "specific_power")
    assert cmp["agree"], cmp
    # interior optimum in AR (not at a bound of 2-6; AR 3.0 with the NS-trained surrogate, 4.26 with
    # the quasi-steady one), lowest k, inside the insect regime
    assert 2.5 < res["aspect_ratio"] < 5.5
    assert res["reduced_frequency"] == pytest.approx(0.2, abs=1e-6)
    assert res["Re"] <= 1e4 + 1e-6 and res["Phi_deg"] <= 90.0
    # no feasible grid point beats the optimum
    assert np.all(grid["P_specific_W_per_kg"][grid["feasible"]] >= res["P_specific_W_per_kg"] * (1 - 1e-9))


def test_flight_time_for_payload_sets_battery_fraction():
    mass, payload = 0.01, 0.004
    design = build_design_problem(mass, "flight_time", payload=payload)
    res = run_design(design)
    assert res["success"]
    # t_f grows with mu and the power does not depend on it: the payload constraint is active
    assert res["payload_kg"] == pytest.approx(payload, rel=1e-6)
    assert res["battery_fraction"] == pytest.approx(0.6, rel=1e-6)
    chk = finite_difference_check(design.problem)
    assert chk["max_relative_difference"] < 1e-5


def test_design_problem_keeps_its_settings_next_to_the_problem():
    """build_design_problem returns a DesignProblem (the set-up Problem and its settings), and sets
    no attribute of its own on the OpenMDAO Problem."""
    from marsflap.explore.optimise import DesignProblem
    design = build_design_problem(0.01, "flight_time", payload=0.004, free_mach=True)
    assert isinstance(design, DesignProblem) and isinstance(design.problem, om.Problem)
    assert (design.mass, design.objective, design.payload, design.free_mach) == (0.01, "flight_time", 0.004, True)
    assert set(design.bounds) == {"aspect_ratio", "reduced_frequency", "mach_max", "battery_fraction"}
    assert design.bounds["battery_fraction"] == (0.0, 1.0)
    assert not [k for k in vars(design.problem) if k.startswith("_marsflap")]
    assert design.problem.get_val("battery_fraction")[0] == pytest.approx(0.3)


def test_bad_input():
    with pytest.raises(ValueError, match="objective"):
        build_design_problem(0.01, "lift")
    with pytest.raises(ValueError, match="payload"):
        build_design_problem(0.01, "flight_time", payload=0.02)
    with pytest.raises(ValueError, match="mass"):
        build_design_problem(-1.0)
    with pytest.raises(ValueError, match="driver"):
        build_design_problem(0.01, driver="CONMIN")


def test_non_dominated():
    payload = np.array([1.0, 2.0, 1.5, 0.5])
    tf = np.array([3.0, 1.0, 1.0, 3.0])
    assert non_dominated(payload, tf).tolist() == [True, True, False, False]


def test_pareto_front_free_mach_restarts_from_bounds():
    from marsflap.explore.optimise import pareto_front
    # the second point is warm-started with k and M_max exactly on their lower bounds, where SLSQP
    # stops with "positive directional derivative"; run_design restarts it inside the bounds
    front = pareto_front(0.01, [0.0, 0.1125], free_mach=True, progress=False)
    assert all(r["success"] for r in front)
    assert front[1]["payload_kg"] >= 0.1125 * 0.01 * (1 - 1e-7)
    assert front[1]["flight_time_min"] < front[0]["flight_time_min"]
    # same vehicle power along the front: AR, k, M_max do not depend on the payload
    assert abs(front[1]["aspect_ratio"] - front[0]["aspect_ratio"]) < 1e-3
    from marsflap.explore.design_limits import MACH_MIN_DEFAULT
    assert front[1]["mach_max"] == pytest.approx(MACH_MIN_DEFAULT, abs=1e-9)   # the free M_max's lower bound


def test_ipopt_driver_is_an_openmdao_plugin():
    from importlib.metadata import entry_points
    eps = {ep.name: ep for ep in entry_points(group="openmdao_driver") if ep.value.startswith("marsflap.")}
    assert eps["casadiipoptdriver"].load() is CasadiIpoptDriver

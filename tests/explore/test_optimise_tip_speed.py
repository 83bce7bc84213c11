"""The tip Mach number as a design variable (issue 20 item 2): bounded above by the user's limit, the
span and frequency limits that stop it, the binding-constraint report, the brute-force check and the
total derivatives; a refused mission names the inputs that would close it (item 4)."""

import numpy as np
import pytest
from openmdao.utils.assert_utils import assert_check_totals

from marsflap.explore.design_limits import MACH_MIN_DEFAULT
from marsflap.explore.grid_check import brute_force, compare_with_grid, lowest_feasible_mach
from marsflap.explore.optimise import build_design_problem, run_design

MASS = 0.01


def _binding(res):
    return {(b["name"], b["side"]) for b in res["binding"]}


def test_free_tip_speed_lowers_the_power_when_the_span_limit_does_not_bind():
    paper = run_design(build_design_problem(MASS, "specific_power"))
    free = run_design(build_design_problem(MASS, "specific_power", free_mach=True, max_span=5.0))
    assert paper["success"] and free["success"]
    assert paper["mach_max"] == pytest.approx(0.1)
    assert free["P_specific_W_per_kg"] < 0.5 * paper["P_specific_W_per_kg"]
    # the optimiser slows the tip down to its lower bound: a span of 5 m is not reached
    assert free["mach_max"] == pytest.approx(MACH_MIN_DEFAULT, rel=1e-6) and free["R_m"] < 5.0
    assert ("mach_max", "lower") in _binding(free) and ("R", "upper") not in _binding(free)
    assert ("mach_max", "upper") not in _binding(free)


def test_tight_span_limit_binds_and_agrees_with_the_grid():
    span = 0.3
    res = run_design(build_design_problem(MASS, "specific_power", free_mach=True, max_span=span))
    assert res["success"]
    assert ("R", "upper") in _binding(res)
    assert res["R_m"] == pytest.approx(span, rel=1e-5)
    assert MACH_MIN_DEFAULT < res["mach_max"] < 0.1          # between its bounds, set by the span
    best, grid, _ = brute_force(MASS, "specific_power", n_ar=9, n_k=5, mach_bounds=(MACH_MIN_DEFAULT, 0.1),
                                max_span=span)
    cmp = compare_with_grid(res, best, "specific_power")
    assert cmp["agree"], cmp
    assert np.all(grid["R_m"][grid["feasible"]] <= span * (1 + 1e-7))


def test_frequency_limit_binds():
    res = run_design(build_design_problem(MASS, "specific_power", free_mach=True, frequency_range=(10.0, None)))
    assert res["success"] and ("f", "lower") in _binding(res)
    assert res["f_Hz"] == pytest.approx(10.0, rel=1e-5)


def test_lowest_feasible_mach_uses_the_exact_scaling():
    """R ~ 1/M and f ~ M^2 at fixed mass, AR, k: the closed form lands on the limits after a re-solve."""
    best, grid, _ = brute_force(MASS, "specific_power", n_ar=3, n_k=2, mach_bounds=(MACH_MIN_DEFAULT, 0.1),
                                max_span=0.25)
    on = grid["mach_max"] > MACH_MIN_DEFAULT * (1 + 1e-9)
    assert on.any() and np.allclose(grid["R_m"][on & grid["feasible"]], 0.25, rtol=1e-6)
    g = {"mach_max": np.array([0.1]), "R_m": np.array([0.2]), "f_Hz": np.array([16.0]),
         "local_mach_max": np.array([0.12])}
    assert lowest_feasible_mach(g, (0.02, 0.1), max_span=0.4) == pytest.approx(0.05)
    assert lowest_feasible_mach(g, (0.02, 0.1), frequency_range=(4.0, None)) == pytest.approx(0.05)
    # a span limit that needs a faster tip than the limit allows: infeasible, left at the upper bound
    assert lowest_feasible_mach(g, (0.02, 0.1), max_span=0.1) == pytest.approx(0.1)


def test_check_totals_with_the_tip_mach_design_variable():
    design = build_design_problem(MASS, "flight_time", payload=0.003, free_mach=True, max_span=0.3,
                                  frequency_range=(2.0, 40.0), max_local_mach=0.3,
                                  x0={"aspect_ratio": 3.3, "reduced_frequency": 0.31, "mach_max": 0.07})
    prob = design.problem
    prob.run_model()
    data = prob.check_totals(method="fd", form="central", step=1e-6, out_stream=None)
    assert ("R", "mach_max") in data and ("f", "mach_max") in data
    assert_check_totals(data, atol=1e-6, rtol=1e-5)


def test_bad_span_and_frequency_and_mach_limit():
    with pytest.raises(ValueError, match=r"max_span = -1 m must be a positive"):
        build_design_problem(MASS, max_span=-1)
    with pytest.raises(ValueError, match=r"frequency_range = \(10.0, 5.0\) Hz must be \(low, high\)"):
        build_design_problem(MASS, frequency_range=(10.0, 5.0))
    with pytest.raises(ValueError, match=r"mach_max = 0.01 \(the tip Mach limit\) must lie in"):
        build_design_problem(MASS, free_mach=True, mach_max=0.01)


def test_closing_values_close_the_refused_mission():
    from marsflap.explore.mission import closing_values, feasibility_map
    payload, t = 1e-4, 30.0
    M, _ = feasibility_map([payload], [t], 4.0, 0.2, eta=1.0, n_points=40)
    assert not np.isfinite(M[0, 0])                       # refused with the sourced defaults
    vals = closing_values(payload, t, 4.0, 0.2, eta=1.0, levers=("specific_power",), steps=8)
    sp = vals["specific_power"]
    assert sp is not None and sp > 200.0                  # more than the sourced 200 W/kg
    M, _ = feasibility_map([payload], [t], 4.0, 0.2, eta=1.0, n_points=40, specific_power=sp)
    assert np.isfinite(M[0, 0])
    M, _ = feasibility_map([payload], [t], 4.0, 0.2, eta=1.0, n_points=40, specific_power=0.9 * sp)
    assert not np.isfinite(M[0, 0])                       # the least such value, to the bisection's step


# ---- the 1-D search around the fixed-M mission optimisation (mission --optimise's tip speed) ----------
def _search(f, start="upper", **kw):
    import math
    from marsflap.explore.scalar_search import bounded_scalar_search
    lo, hi = math.log(0.02), math.log(0.1)
    u, v, info = bounded_scalar_search(f, lo, hi, hi if start == "upper" else start, **kw)
    return math.exp(u), v, info


def test_scalar_search_finds_a_kinked_interior_minimum_and_skips_infinite_values():
    import math
    # V-shaped (the actuator's max(P/p_s, M/tau_s) switch) with no value below M = 0.045 (does not close)
    f = lambda u: math.inf if u < math.log(0.045) else 3.0 + abs(u - math.log(0.075))  # noqa: E731
    M, v, info = _search(f)
    assert M == pytest.approx(0.075, rel=0.03) and v < f(math.log(0.1))
    assert any(not math.isfinite(val) for _, val in info["evaluations"])     # it stepped there, and went on
    assert len(info["evaluations"]) <= 10 and "xtol" in info["stopped"]


def test_scalar_search_stops_on_the_bound_it_is_pushed_against():
    import math
    M, _, info = _search(lambda u: -u)                        # falls towards the upper end
    assert M == pytest.approx(0.1, rel=1e-12) and len(info["evaluations"]) == 3   # limit, a step, a probe
    M, _, _ = _search(lambda u: u)                            # falls towards the lower end
    assert M == pytest.approx(0.02, rel=1e-12)
    M, _, info = _search(lambda u: (u - math.log(0.06)) ** 2, max_evals=4)
    assert len(info["evaluations"]) == 4 and info["stopped"] == "max_evals = 4"


def test_scalar_search_rejects_a_start_outside_its_bounds():
    from marsflap.explore.scalar_search import bounded_scalar_search
    with pytest.raises(ValueError, match="start in"):
        bounded_scalar_search(lambda u: u, 0.0, 1.0, 2.0)

"""HoverSizing: the paper's design points, totals, vectorisation, convergence over the design box."""

import itertools
import warnings

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_totals
from conftest import PAPER_ASPECT_RATIOS, PAPER_MASSES_KG, PAPER_REDUCED_FREQUENCIES

from marsflap.api import HoverSizing, SurrogateDomainWarning, size_design


def _problem(n=1, **options):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("sizing", HoverSizing(num_nodes=n, **options), promotes=["*"])
    return prob


def test_showcase_design_balances_weight_with_the_papers_amplitude():
    res = size_design(0.01, 4.0, 0.2)
    weight = 0.01 * res["g"][0]
    assert abs(2 * res["lift"][0] - weight) / weight < 1e-4
    assert res["Phi"][0] == pytest.approx(35.8, abs=0.05)
    assert res["k_actual"][0] == pytest.approx(0.4)          # paper's eq. 13: actual k = 2k
    assert res["U_tip"][0] == pytest.approx(0.1 * 0.72 * 340.294)
    assert res["newton_iterations"] <= 6


@pytest.mark.parametrize("k, AR, deg", [(0.2, 2.0, 71.6), (0.6, 6.0, 7.96)])
def test_papers_amplitude_bounds(k, AR, deg):
    assert size_design(0.1, AR, k)["Phi"][0] == pytest.approx(deg, abs=0.025)


def test_consistent_convention_gives_the_requested_reduced_frequency():
    res = size_design(0.01, 4.0, 0.5, k_convention="consistent")
    assert res["k_actual"][0] == pytest.approx(0.5)
    assert res["Phi"][0] == pytest.approx(np.degrees(1 / (2 * 0.5 * 4 * 0.5)))
    # consistent k 0.3 is paper-form k 0.15 (the NS grid's actual k runs 0.4-1.2): outside the domain
    with pytest.raises(om.AnalysisError, match=r"reduced_frequency = 0.3 outside \[0.4, 1.2\]"):
        size_design(0.01, 4.0, 0.3, k_convention="consistent")


def test_family_of_masses_shows_the_trends_of_fig5():
    masses = np.geomspace(1e-3, 1.0, 12)
    for AR, k in [(2.0, 0.2), (6.0, 0.6)]:
        res = size_design(masses, AR, k)
        assert np.all(np.diff(res["R"]) > 0)       # wing span rises with mass
        assert np.all(np.diff(res["Re"]) > 0)      # and so does Re
        assert np.all(np.diff(res["f"]) < 0)       # frequency falls
        np.testing.assert_allclose(res["Phi"], res["Phi"][0])   # amplitude independent of mass


def test_vectorised_solve_equals_scalar_solves():
    designs = list(itertools.product(PAPER_MASSES_KG, PAPER_ASPECT_RATIOS, PAPER_REDUCED_FREQUENCIES))
    m, AR, k = (np.array(v) for v in zip(*designs))
    vec = size_design(m, AR, k)
    for i in range(0, len(designs), 7):
        one = size_design(m[i], AR[i], k[i])
        for key in ("Re", "CL", "R", "c", "S", "f", "Phi"):
            assert vec[key][i] == pytest.approx(one[key][0], rel=1e-9), key


def test_converges_in_a_handful_of_iterations_across_the_papers_box():
    grid = np.array(list(itertools.product(np.geomspace(1e-3, 1.0, 7), np.linspace(2, 6, 5), np.linspace(0.2, 0.6, 5))))
    iterations = []
    for row in grid[::5]:
        res = size_design(*row)
        iterations.append(res["newton_iterations"])
        assert abs(2 * res["lift"][0] / (row[0] * res["g"][0]) - 1) < 1e-8
        assert res["out_of_domain"][0] == 0.0
    assert max(iterations) <= 6


def test_refined_guess_halves_the_newton_iterations_and_keeps_the_solution():
    """guess_steps=2 (default) against the plain explicit guess (0): the same Re to the Newton
    tolerance, in fewer iterations of the vectorised solve (5 -> 3 over this sample of the box)."""
    from marsflap.groups.hover_sizing import LiftBalanceLoop
    from marsflap.problems import newton_iterations
    grid = np.array(list(itertools.product(np.geomspace(1e-3, 1.0, 4), [2.0, 4.0, 6.0], [0.2, 0.4, 0.6])))
    res = {}
    for steps in (0, 2):
        prob = _problem(len(grid))
        prob.setup()
        next(prob.model.system_iter(recurse=True, typ=LiftBalanceLoop)).options["guess_steps"] = steps
        prob.set_val("mass", grid[:, 0], units="kg")
        prob.set_val("aspect_ratio", grid[:, 1])
        prob.set_val("reduced_frequency", grid[:, 2])
        prob.run_model()
        res[steps] = (prob.get_val("Re").copy(), newton_iterations(prob))
    np.testing.assert_allclose(res[2][0], res[0][0], rtol=1e-10)
    assert res[2][1] <= res[0][1] - 2


@pytest.mark.parametrize("mass, AR", [(1e-4, 4.0), (2.0, 2.0)])
def test_beyond_the_box_converges_with_a_warning(mass, AR):
    with pytest.warns(SurrogateDomainWarning, match="Re = "):
        res = size_design(mass, AR, 0.2, domain_check="warn")
    assert res["out_of_domain"][0] == 1.0
    assert abs(2 * res["lift"][0] / (mass * res["g"][0]) - 1) < 1e-8


def test_beyond_the_box_raises_by_default():
    with pytest.raises(om.AnalysisError, match="outside the surrogate's training domain"):
        size_design(1e-4, 4.0, 0.2)


def test_newton_failure_names_the_design():
    prob = _problem(2, maxiter=1)
    prob.setup()
    prob.set_val("mass", [0.01, 0.5], units="kg")
    # SOLVER stays the parent's "NL: Newton" (N2's page breaks on unknown names), and the
    # subclass still names the designs
    with pytest.raises(om.AnalysisError, match=r"Solver 'NL: Newton' on system 'sizing.lift_balance' failed to "
                                               r"converge.*Designs not converged: node 0: mass = 10 g, AR = 4, k = 0.2"):
        prob.run_model()


def test_check_totals_to_1e6():
    prob = _problem(2)
    prob.model.add_design_var("mass", lower=1e-3, upper=1.0)
    prob.model.add_design_var("aspect_ratio", lower=2, upper=6)
    prob.model.add_design_var("reduced_frequency", lower=0.2, upper=0.6)
    for out in ("Re", "CL", "R", "c", "S", "f", "Phi"):
        prob.model.add_constraint(out)
    prob.setup(force_alloc_complex=True)
    prob.set_val("mass", [0.01, 0.3], units="kg")
    prob.set_val("aspect_ratio", [4.0, 2.5])
    prob.set_val("reduced_frequency", [0.2, 0.55])
    prob.run_model()
    data = prob.check_totals(method="cs", out_stream=None)
    assert_check_totals(data, atol=1e-12, rtol=1e-6)


@pytest.mark.parametrize("preset", ["mars-glenn", "earth-isa"])
def test_other_atmospheres(preset):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SurrogateDomainWarning)
        mars = size_design(0.01, 4.0, 0.2, atmosphere=preset, altitude=100.0, domain_check="warn")
    assert np.isfinite(mars["Re"][0])
    assert abs(2 * mars["lift"][0] / (0.01 * mars["g"][0]) - 1) < 1e-8


@pytest.mark.parametrize("kwargs, match", [
    (dict(mass=-0.01), "mass = -0.01 kg"),
    (dict(mass=float("nan")), "mass must be finite"),
    (dict(mass=0.01, aspect_ratio=0.0), r"aspect_ratio = 0 .*\(0, 20\]"),
    (dict(mass=0.01, reduced_frequency=-0.1), "reduced_frequency = -0.1"),
    (dict(mass=0.01, mach_max=1.0), r"mach_max = 1 .*\(0, 1\)"),
    (dict(mass=0.01, atmosphere="venus"), "atmosphere preset 'venus' is unknown"),
    (dict(mass=0.01, aspect_ratio=2.0, reduced_frequency=0.1), "at most 90 deg"),
])
def test_bad_inputs_are_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        size_design(**kwargs)


def test_bad_input_inside_a_run_is_an_analysis_error_not_nan():
    prob = _problem(1)
    prob.setup()
    prob.set_val("mass", -1.0)
    with pytest.raises(om.AnalysisError, match="mass = -1 kg"):
        prob.run_model()


def _atomic_warnings(records):
    return [str(r.message) for r in records if "treated as atomic" in str(r.message)]


def test_expected_atomic_group_warning_is_hidden_and_others_still_show():
    """OpenMDAO warns at every set-up with design variables that Newton-solved groups are 'treated
    as atomic'; for our lift_balance loop that is expected and hidden, for any other group it shows."""
    import re
    import warnings

    from marsflap.explore.doe import vehicle_problem
    from marsflap.explore.optimise import build_design_problem
    from marsflap.groups.hover_sizing import ATOMIC_GROUP_WARNING

    with warnings.catch_warnings(record=True) as records:
        warnings.simplefilter("always")
        # the vehicle problem with a design variable and an objective, run once
        prob = vehicle_problem(1)
        prob.model.add_design_var("aspect_ratio", lower=2.0, upper=6.0)
        prob.model.add_objective("P_specific")
        prob.setup()
        prob.run_model()
        # one optimiser step of the design optimisation (runs/optimise_design.py's problem)
        opt = build_design_problem(0.01, driver="SLSQP", maxiter=1)
        opt.problem.run_driver()
        # a user's own Newton-solved group next to the vehicle: its warning is meaningful and shows
        user = vehicle_problem(1)
        loop = user.model.add_subsystem("user_loop", om.Group())
        loop.add_subsystem("c", om.ExecComp("r = x**2 - 2.0"), promotes=["*"])
        loop.add_subsystem("b", om.BalanceComp("x", val=1.0, lhs_name="r", rhs_val=0.0), promotes=["*"])
        loop.nonlinear_solver = om.NewtonSolver(solve_subsystems=False, iprint=-1)
        loop.linear_solver = om.DirectSolver()
        user.model.add_design_var("aspect_ratio", lower=2.0, upper=6.0)
        user.model.add_objective("P_specific")
        user.setup()
        user.run_model()
        # and another real warning of our own code: a design outside the surrogates' training domain
        outside = _problem(1, domain_check="warn")
        outside.setup()
        outside.set_val("aspect_ratio", 7.0)
        outside.run_model()
        # the filter replaces itself at every set-up instead of piling up
        head = re.escape(ATOMIC_GROUP_WARNING)
        our_filters = sum(f[1] is not None and f[1].pattern.startswith(head) for f in warnings.filters)
    shown = _atomic_warnings(records)
    assert len(shown) == 1 and shown[0].startswith(ATOMIC_GROUP_WARNING), shown
    assert our_filters == 1
    assert "\nuser_loop\n" in shown[0]
    assert user.get_val("user_loop.x")[0] == pytest.approx(np.sqrt(2.0))
    assert [r for r in records if issubclass(r.category, SurrogateDomainWarning)]

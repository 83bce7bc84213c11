"""The one problem builder (marsflap.problems; the Problem object itself is made in
marsflap.groups.subproblem): every model key, the inputs' units, the solve
helper against size_design, newton_iterations, and that nothing else in the library, the run
scripts or the benches builds an ``om.Problem`` itself."""

import ast
from pathlib import Path

import numpy as np
import openmdao.api as om
import pytest

from marsflap.api import size_design
from marsflap.groups.hover_sizing import HoverSizing, LiftBalanceLoop
from marsflap.groups.hover_vehicle import HoverVehicle
from marsflap.groups.mission_sizing import MissionBudget, MissionSizing
from marsflap.problems import (INPUT_UNITS, MODELS, build_problem, newton_iterations, set_inputs,
                               solve_problem)

ROOT = Path(__file__).resolve().parents[2]

#: files that still build an om.Problem themselves until another part of issue 12 lands (none left:
#: surrogate/ns_source.py went with the NS-pipeline rework)
PENDING = set()


@pytest.mark.parametrize("key, cls", [("sizing", HoverSizing), ("vehicle", HoverVehicle),
                                      ("budget", MissionBudget), ("mission", MissionSizing)])
def test_each_model_key_builds_its_group_promoted_to_the_top(key, cls):
    assert MODELS[key] is cls
    prob = build_problem(key, 3)
    group = getattr(prob.model, key)
    assert type(group) is cls and group.options["num_nodes"] == 3


def test_subsystem_name_options_defaults_and_a_group_class():
    prob = build_problem("vehicle", 2, subsystem="sizing", name="builder_test", domain_check="warn",
                         input_defaults={"battery_fraction": np.full(2, 0.3)})
    prob.setup()
    prob.final_setup()
    assert prob.get_outputs_dir().name == "builder_test_out"
    assert type(prob.model.sizing) is HoverVehicle and prob.model.sizing.options["domain_check"] == "warn"
    assert prob.get_val("battery_fraction").tolist() == [0.3, 0.3]
    loops = [s.pathname for s in prob.model.system_iter(recurse=True, typ=LiftBalanceLoop)]
    assert loops == ["sizing.sizing.lift_balance"]
    prob = build_problem(HoverSizing, 1)
    assert type(prob.model.model) is HoverSizing


def test_unknown_model_is_a_clear_error():
    with pytest.raises(ValueError, match=r"model = 'wing' is unknown; allowed: 'sizing', 'vehicle', 'budget', "
                                         r"'mission'"):
        build_problem("wing")
    with pytest.raises(ValueError, match=r"model = 3 must be one of"):
        build_problem(3)


def test_set_inputs_uses_the_units_of_the_table():
    assert INPUT_UNITS["mass"] == "kg" and INPUT_UNITS["flight_time_required"] == "s"
    prob = build_problem("sizing", 1)
    prob.setup()
    set_inputs(prob, {"mass": 0.02, "aspect_ratio": 3.0})
    assert prob.get_val("mass", units="g")[0] == pytest.approx(20.0)
    assert prob.get_val("aspect_ratio")[0] == 3.0


def test_solve_problem_is_size_design():
    """The paper's 10 g, AR 4, k 0.2 vehicle through the builder and through size_design (which
    uses it); its span with the default model (navier-stokes-v3) is the README's 23.19 cm."""
    prob = solve_problem("sizing", {"mass": np.array([0.01, 0.1]), "aspect_ratio": 4.0, "reduced_frequency": 0.2})
    assert prob.model.sizing.options["num_nodes"] == 2          # from the largest input
    ref = size_design([0.01, 0.1], 4.0, 0.2)
    for key in ("Re", "R", "f", "Phi"):
        np.testing.assert_allclose(np.real(prob.get_val(key, units={"Phi": "deg"}.get(key))), ref[key],
                                   rtol=1e-12, err_msg=key)
    assert ref["R"][0] == pytest.approx(0.2319, abs=1e-4)
    assert newton_iterations(prob) == ref["newton_iterations"] <= 6


def test_newton_iterations_is_the_sizing_loops_count_and_needs_a_loop():
    prob = solve_problem("sizing", {"mass": 0.01})
    loop = next(prob.model.system_iter(recurse=True, typ=LiftBalanceLoop))
    assert newton_iterations(prob) >= 1
    # a further run from the converged state: the count is of that solve
    loop.nonlinear_solver.options["maxiter"] = 1
    prob.set_val("mass", 0.0101, units="kg")
    with pytest.raises(om.AnalysisError, match="Designs not converged"):
        prob.run_model()
    assert newton_iterations(prob) == 1
    plain = om.Problem(reports=False)
    plain.model.add_subsystem("c", om.ExecComp("y = 2 * x"))
    plain.setup()
    with pytest.raises(ValueError, match="no HoverSizing loop"):
        newton_iterations(plain)


def test_only_the_builder_constructs_a_problem():
    """One builder: om.Problem( appears in src/marsflap only in groups/subproblem.py (called by
    problems.build_problem and the mission's feasibility scan), and the run scripts and benches build
    through it too."""
    hits = []
    for folder in ("src/marsflap", "runs", "bench"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if rel in ("src/marsflap/groups/subproblem.py", *PENDING):
                continue
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.Call) and (getattr(node.func, "attr", None) == "Problem"
                                                   or getattr(node.func, "id", None) == "Problem"):
                    hits.append(f"{rel}:{node.lineno}")
    assert not hits, "om.Problem built outside marsflap.groups.subproblem:\n" + "\n".join(hits)

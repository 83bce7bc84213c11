"""The one builder of marsflap Problems: a sizing, vehicle or mission group promoted to the top.

Every caller that builds and runs a marsflap model goes through here:
:func:`marsflap.explore.sizing.size_design`, :func:`solve_hover_vehicle`,
:func:`marsflap.explore.doe.vehicle_problem` (and through it the DOE, the vectorised solve, the
optimiser and the N2 page), :mod:`marsflap.explore.mission` (the mission problem and the open-loop
mass-spiral scan) and the run scripts' ``sized_design``.

* :func:`build_problem` makes the Problem (not set up: a caller adds design variables, a driver or
  further subsystems first);
* :func:`set_inputs` sets promoted inputs in the units of :data:`INPUT_UNITS` (the variable table);
* :func:`solve_problem` builds, sets up, sets the inputs and runs the model;
* :func:`solve_hover_vehicle` does so for a :class:`~marsflap.groups.hover_vehicle.HoverVehicle`;
* :func:`newton_iterations` reads the iterations of the sizing Newton solve of a run Problem.

Its layer sits above ``groups/`` (physics <- cfd <- surrogate <- components <- groups <- problems <-
campaign/explore <- cli): a group module never builds a model by key, so the groups import no
problem code and form no import circle.  The Problem object itself is made by
:func:`marsflap.groups.subproblem.new_problem`, which the mission's feasibility scan also uses.
"""

import numpy as np
import openmdao.api as om

from ._openmdao_compat import solver_iterations
from .groups.hover_sizing import HoverSizing, LiftBalanceLoop
from .groups.hover_vehicle import HoverVehicle
from .groups.mission_sizing import MissionBudget, MissionSizing
from .groups.subproblem import INPUT_UNITS, new_problem, set_inputs

__all__ = ["MODELS", "INPUT_UNITS", "build_problem", "set_inputs", "solve_problem", "solve_hover_vehicle",
           "newton_iterations"]

#: the models a Problem can hold: key -> group class.  'sizing': eq. 1, 8-14 (HoverSizing);
#: 'vehicle': + power and endurance, eq. 15-21 (HoverVehicle); 'budget': the open-loop mission mass
#: budget (MissionBudget); 'mission': the budget closed on the gross mass (MissionSizing)
MODELS = {"sizing": HoverSizing, "vehicle": HoverVehicle, "budget": MissionBudget, "mission": MissionSizing}


def build_problem(model="sizing", num_nodes=1, subsystem=None, name=None, reports=False, input_defaults=None,
                  **options):
    """A Problem (not set up) whose model holds one marsflap group promoted to the top.

    ``model``: a key of :data:`MODELS` or a Group class; ``num_nodes`` designs; ``subsystem``: the
    group's name in the model (default: the key, or 'model' for a class); ``name`` and ``reports``
    go to ``om.Problem``; ``input_defaults``: {promoted input: value} set on the top model with
    ``set_input_defaults`` in the units of :data:`INPUT_UNITS`; ``options``: the group's options.
    The Problem lives on ``MPI.COMM_SELF`` when mpi4py is active
    (:func:`marsflap.groups.subproblem.new_problem`).
    """
    if isinstance(model, str):
        if model not in MODELS:
            raise ValueError(f"model = {model!r} is unknown; allowed: {', '.join(repr(k) for k in MODELS)}")
        cls, default_name = MODELS[model], model
    elif isinstance(model, type) and issubclass(model, om.Group):
        cls, default_name = model, "model"
    else:
        raise ValueError(f"model = {model!r} must be one of {', '.join(repr(k) for k in MODELS)} or a Group class")
    return new_problem(cls(num_nodes=num_nodes, **options), subsystem or default_name, name=name, reports=reports,
                       input_defaults=input_defaults)


def solve_problem(model, inputs, num_nodes=None, **build):
    """Build (:func:`build_problem`, keywords ``build``), set up, set ``inputs`` (:func:`set_inputs`)
    and run the model; returns the run Problem.  ``num_nodes`` None: the largest size of the inputs."""
    if num_nodes is None:
        num_nodes = max((int(np.size(v)) for v in inputs.values()), default=1)
    prob = build_problem(model, num_nodes, **build)
    prob.setup()
    set_inputs(prob, inputs)
    prob.run_model()
    return prob


def solve_hover_vehicle(mass, aspect_ratio, reduced_frequency, battery_fraction=0.5, **options):
    """Build, set up and run a Problem holding one :class:`~marsflap.groups.hover_vehicle.HoverVehicle`
    promoted to the top, over the broadcast designs (mass in kg).  ``options`` go to HoverVehicle.
    Returns the run Problem."""
    mass, aspect_ratio, reduced_frequency, battery_fraction = (
        np.atleast_1d(a).astype(float) for a in
        np.broadcast_arrays(mass, aspect_ratio, reduced_frequency, battery_fraction))
    return solve_problem("vehicle", dict(mass=mass, aspect_ratio=aspect_ratio, reduced_frequency=reduced_frequency,
                                         battery_fraction=battery_fraction), len(mass), **options)


def newton_iterations(prob):
    """Iterations of the (last) sizing Newton solve in a run Problem (the most of any of its
    HoverSizing loops)."""
    loops = [s for s in prob.model.system_iter(recurse=True, typ=LiftBalanceLoop)]
    if not loops:
        raise ValueError("the problem has no HoverSizing loop")
    return max(solver_iterations(loop.nonlinear_solver) for loop in loops)

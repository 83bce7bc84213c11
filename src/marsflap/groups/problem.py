"""The one builder of marsflap Problems: a sizing, vehicle or mission group promoted to the top.

Every caller that builds and runs a marsflap model goes through here:
:func:`marsflap.explore.sizing.size_design`, :func:`marsflap.groups.hover_vehicle.solve_hover_vehicle`,
:func:`marsflap.explore.doe.vehicle_problem` (and through it the DOE, the vectorised solve, the
optimiser and the N2 page), :mod:`marsflap.explore.mission` (the mission problem and the open-loop
mass-spiral scan) and the run scripts' ``sized_design``.

* :func:`build_problem` makes the Problem (not set up: a caller adds design variables, a driver or
  further subsystems first);
* :func:`set_inputs` sets promoted inputs in the units of :data:`INPUT_UNITS`;
* :func:`solve_problem` builds, sets up, sets the inputs and runs the model;
* :func:`newton_iterations` reads the iterations of the sizing Newton solve of a run Problem.

It lives in ``groups/`` (not ``explore/``) so that the groups' own helpers may use it: imports run
downward, physics <- cfd <- surrogate <- components <- groups <- campaign/explore <- cli.
"""

import numpy as np
import openmdao.api as om

from .._openmdao_compat import solver_iterations
from .hover_sizing import HoverSizing, LiftBalanceLoop
from .hover_vehicle import HoverVehicle
from .mission_sizing import MISSION_INPUTS, MissionBudget, MissionSizing

#: the models a Problem can hold: key -> group class.  'sizing': eq. 1, 8-14 (HoverSizing);
#: 'vehicle': + power and endurance, eq. 15-21 (HoverVehicle); 'budget': the open-loop mission mass
#: budget (MissionBudget); 'mission': the budget closed on the gross mass (MissionSizing)
MODELS = {"sizing": HoverSizing, "vehicle": HoverVehicle, "budget": MissionBudget, "mission": MissionSizing}

#: units in which :func:`set_inputs` sets a promoted input (None: dimensionless); others are set as given
INPUT_UNITS = {"mass": "kg", "altitude": "m", "aspect_ratio": None, "reduced_frequency": None, "mach_max": None,
               "battery_fraction": None, **MISSION_INPUTS, "wing_mass_fraction": None,
               "wing_areal_density": "kg/m**2"}


def _serial_comm():
    """MPI.COMM_SELF when OpenMDAO runs with mpi4py, else None (OpenMDAO's serial default)."""
    from openmdao.utils.mpi import MPI
    return MPI.COMM_SELF if MPI is not None else None


def build_problem(model="sizing", num_nodes=1, subsystem=None, name=None, reports=False, input_defaults=None,
                  **options):
    """A Problem (not set up) whose model holds one marsflap group promoted to the top.

    ``model``: a key of :data:`MODELS` or a Group class; ``num_nodes`` designs; ``subsystem``: the
    group's name in the model (default: the key, or 'model' for a class); ``name`` and ``reports``
    go to ``om.Problem``; ``input_defaults``: {promoted input: value} set on the top model with
    ``set_input_defaults`` in the units of :data:`INPUT_UNITS`; ``options``: the group's options.

    The Problem lives on ``MPI.COMM_SELF`` when mpi4py is active: every marsflap model is serial
    (vectorised over its nodes, no distributed variables), and on COMM_WORLD under ``mpiexec`` (the
    'mpi' NS batch executor) OpenMDAO would spread it over the ranks and ask for PETSc.
    """
    if isinstance(model, str):
        if model not in MODELS:
            raise ValueError(f"model = {model!r} is unknown; allowed: {', '.join(repr(k) for k in MODELS)}")
        cls, default_name = MODELS[model], model
    elif isinstance(model, type) and issubclass(model, om.Group):
        cls, default_name = model, "model"
    else:
        raise ValueError(f"model = {model!r} must be one of {', '.join(repr(k) for k in MODELS)} or a Group class")
    prob = om.Problem(name=name, reports=reports, comm=_serial_comm())
    prob.model.add_subsystem(subsystem or default_name, cls(num_nodes=num_nodes, **options), promotes=["*"])
    for key, value in (input_defaults or {}).items():
        prob.model.set_input_defaults(key, value, units=INPUT_UNITS.get(key))
    return prob


def set_inputs(prob, inputs):
    """Set each promoted input of a set-up Problem: {name: value} in the units of :data:`INPUT_UNITS`
    (a name not in it is set as given)."""
    for key, value in inputs.items():
        prob.set_val(key, value, units=INPUT_UNITS.get(key))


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


def newton_iterations(prob):
    """Iterations of the (last) sizing Newton solve in a run Problem (the most of any of its
    HoverSizing loops)."""
    loops = [s for s in prob.model.system_iter(recurse=True, typ=LiftBalanceLoop)]
    if not loops:
        raise ValueError("the problem has no HoverSizing loop")
    return max(solver_iterations(loop.nonlinear_solver) for loop in loops)

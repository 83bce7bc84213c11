"""The one place a marsflap ``om.Problem`` is made: :func:`new_problem` (a Problem, not set up, on a
serial communicator, holding one group promoted to the top) and :func:`set_inputs` (promoted inputs
in the units of the variable table).

Two callers: :func:`marsflap.problems.build_problem` (every problem a user, the CLI, a DOE or a study
builds) and the feasibility scan that starts :class:`~marsflap.groups.mission_sizing.MissionSizing`'s
outer Newton solve (:mod:`marsflap.groups.mission_scan`, an open-loop MissionBudget evaluated at many
masses).  It imports no marsflap group, so a group module may use it without an import circle.
"""

import openmdao.api as om

from ..variables import units_of

#: units in which :func:`set_inputs` sets a promoted input (None: dimensionless), from the variable
#: table; a name not in it is set as given
INPUT_UNITS = units_of((
    "mass", "altitude", "aspect_ratio", "reduced_frequency", "mach_max", "battery_fraction",
    "m_payload", "flight_time_required", "eta_flap", "eta_pitch", "specific_power", "torque_density",
    "efficiency", "specific_energy", "depth_of_discharge", "structure_fraction", "m_avionics", "P_avionics",
    "wing_mass_fraction", "wing_areal_density", "pitch_amplitude", "delta"))


def _serial_comm():
    """MPI.COMM_SELF when OpenMDAO runs with mpi4py, else None (OpenMDAO's serial default)."""
    from openmdao.utils.mpi import MPI
    return MPI.COMM_SELF if MPI is not None else None


def new_problem(group, subsystem, name=None, reports=False, input_defaults=None):
    """A Problem (not set up) whose model holds ``group`` as ``subsystem``, promoted to the top;
    ``name`` and ``reports`` go to ``om.Problem``; ``input_defaults``: {promoted input: value} set on
    the top model with ``set_input_defaults`` in the units of :data:`INPUT_UNITS`.

    The Problem lives on ``MPI.COMM_SELF`` when mpi4py is active: every marsflap model is serial
    (vectorised over its nodes, no distributed variables), and on COMM_WORLD under ``mpiexec`` (the
    'mpi' NS batch executor) OpenMDAO would spread it over the ranks and ask for PETSc."""
    prob = om.Problem(name=name, reports=reports, comm=_serial_comm())
    prob.model.add_subsystem(subsystem, group, promotes=["*"])
    for key, value in (input_defaults or {}).items():
        prob.model.set_input_defaults(key, value, units=INPUT_UNITS.get(key))
    return prob


def set_inputs(prob, inputs):
    """Set each promoted input of a set-up Problem: {name: value} in the units of :data:`INPUT_UNITS`
    (a name not in it is set as given)."""
    for key, value in inputs.items():
        prob.set_val(key, value, units=INPUT_UNITS.get(key))

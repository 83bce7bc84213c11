"""The open-loop mass budget of a mission vehicle, :class:`MissionBudget`: the mass spiral
m -> m_required(m) of a vehicle sized (by HoverVehicle) for the input ``mass``; the mission inputs
and their checks; :class:`InfeasibleMissionError`.  :mod:`marsflap.groups.mission_sizing` closes the
budget on the gross mass.

Data flow (vectorised over ``num_nodes`` missions)::

    mass -> HoverVehicle (inner Newton loop on Re: eq. 1, 8-21) -> WingMass, ActuatorLoads -> ActuatorMass,
    BatterySizing, StructureMass -> MassBudget (mass_required, mass_closure)
"""

import numpy as np
import openmdao.api as om

from ..components.actuator_loads import ActuatorLoads
from ..components.actuator_mass import ActuatorMass
from ..components.kinematic_inputs import declare_kinematics_option
from ..components.battery_sizing import BatterySizing
from ..components.mass_budget import MassBudget
from ..components.structure_mass import StructureMass
from ..components.wing_mass import WING_MASS_MODELS, WingMass
from ..physics import inertial_power as ip
from ..physics import waveforms
from ..physics.mass_budget import ACTUATOR_CLASSES, actuator_class
from ..physics.power import POWER_MODELS
from ..variables import InputRangeError, check, units_of
from .hover_sizing import declare_sizing_options
from .hover_vehicle import HoverVehicle

#: mission inputs read by the feasibility scan: promoted name -> units (the variable table's)
MISSION_INPUTS = units_of((
    "m_payload", "flight_time_required", "aspect_ratio", "reduced_frequency", "mach_max", "eta_flap", "eta_pitch",
    "specific_power", "torque_density", "efficiency", "specific_energy", "depth_of_discharge",
    "structure_fraction", "m_avionics", "P_avionics"))


#: the mission inputs :func:`check_mission_inputs` checks, in this order (ranges: the variable table),
#: plus the wing-mass input of the wing mass model (:func:`mission_checked`)
MISSION_CHECKED = ("m_payload", "m_avionics", "flight_time_required", "eta_flap", "eta_pitch", "specific_power",
                   "torque_density", "efficiency", "specific_energy", "depth_of_discharge", "structure_fraction",
                   "P_avionics", "aspect_ratio", "reduced_frequency", "mach_max")

#: the wing-mass input of each wing mass model
_WING_MASS_INPUT = {"fraction": "wing_mass_fraction", "areal": "wing_areal_density"}


def mission_checked(wing_mass_model="fraction"):
    """The inputs a mission solve checks where they enter, before its scan (:data:`MISSION_CHECKED` and
    the wing-mass input): the ``checked_inputs`` of MissionSizing and of the scan's budget model."""
    return MISSION_CHECKED + (_WING_MASS_INPUT[wing_mass_model],)


def check_mission_inputs(values, error=InputRangeError):
    """Raise ``error`` naming the first mission input of ``values`` outside its range in the variable
    table.  The one check of a mission solve's inputs: where they enter, before the feasibility scan
    (whose budget model, like MissionSizing's own components, then leaves them alone)."""
    for name in mission_checked("fraction") + ("wing_areal_density",):
        if name in values:
            check(name, values[name], error=error)


class InfeasibleMissionError(om.AnalysisError):
    """The mass spiral of a mission has no fixed point; the message names the binding limit."""


def declare_mission_options(options):
    """Options MissionBudget and MissionSizing share (and pass to HoverVehicle)."""
    declare_sizing_options(options)
    options.declare("actuator", default="bldc-gearbox", values=tuple(ACTUATOR_CLASSES),
                    desc="actuator class (defaults of specific_power, torque_density, efficiency)")
    options.declare("pitch_actuated", default=True, types=bool, desc="the pitch axis has its own actuator")
    options.declare("wing_mass_model", default="fraction", values=WING_MASS_MODELS, desc="wing mass model")
    options.declare("samples_per_period", default=ip.SAMPLES_PER_PERIOD, types=int,
                    desc="time samples per period of the power means and load histories")
    options.declare("power_model", default=None, values=POWER_MODELS, allow_none=True,
                    desc="HoverVehicle's power model ('eq16-18' or 'upper-bound'); None: its default")
    declare_kinematics_option(options)


class MissionBudget(om.Group):
    """The open-loop mass budget of a vehicle sized (by HoverVehicle) for the input ``mass``.

    Promoted inputs: ``mass``, ``m_payload``, ``flight_time_required``, ``aspect_ratio``,
    ``reduced_frequency``, ``mach_max``, ``eta_flap``, ``eta_pitch`` (elastic fractions, 0 rigid,
    1 flexible), ``specific_power``, ``torque_density``, ``efficiency`` (defaults of the actuator class),
    ``specific_energy`` (500 kJ/kg), ``depth_of_discharge``, ``structure_fraction``, ``m_avionics``,
    ``P_avionics``, ``wing_mass_fraction``.  Outputs: every output of HoverVehicle, ``m_wings``,
    ``m_actuators``, ``m_structure``, ``m_battery``, ``mass_required``, ``mass_closure``, the actuator loads
    (``M_peak_*``, ``P_peak_*``, ``P_shaft``, ``P_recovered``), ``P_electric``, ``battery_energy``.
    HoverVehicle is built with ``endurance=False``: its own ``flight_time``/``payload``/``battery_mass`` at
    a ``battery_fraction`` would contradict the mission budget, so they do not exist here; the battery is
    ``m_battery`` of BatterySizing (required flight time, eq. 21 inverted).  ``pitch_actuated=False``:
    passive pitch, its power delivered by the flap actuator (see
    :class:`~marsflap.components.actuator_mass.ActuatorMass`).  ``kinematics_inputs=True``: the pitch
    amplitude ``pitch_amplitude`` and ``delta`` of eq. 4 are promoted inputs (the paper's values by
    default) of HoverVehicle and ActuatorLoads (see :class:`~marsflap.groups.hover_vehicle.HoverVehicle`).
    """

    def initialize(self):
        declare_mission_options(self.options)

    def _vehicle_options(self):
        o = self.options
        return dict(num_nodes=o["num_nodes"], atmosphere=o["atmosphere"], k_convention=o["k_convention"],
                    surrogate=o["surrogate"], domain_check=o["domain_check"], maxiter=o["maxiter"],
                    samples_per_period=o["samples_per_period"], power_model=o["power_model"], endurance=False,
                    kinematics_inputs=o["kinematics_inputs"])

    def setup(self):
        o = self.options
        n = o["num_nodes"]
        cls = actuator_class(o["actuator"])
        self.add_subsystem("vehicle", HoverVehicle(**self._vehicle_options()), promotes=["*"])
        if o["wing_mass_model"] == "areal":
            self.add_subsystem("wing_mass", WingMass(num_nodes=n, model="areal"),
                               promotes_inputs=["mass", "S", "wing_areal_density"],
                               promotes_outputs=["m_wings", ("wing_mass_fraction_areal", "wing_mass_fraction")])
        else:
            self.add_subsystem("wing_mass", WingMass(num_nodes=n), promotes=["*"])
        self.add_subsystem("actuator_loads",
                           ActuatorLoads(num_nodes=n, samples_per_period=o["samples_per_period"],
                                         kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                                         pitch_amplitude=waveforms.PITCH_AMPLITUDE_DEFAULT,
                                         kinematics_inputs=o["kinematics_inputs"]),
                           promotes=["*"])
        self.add_subsystem("actuator_mass", ActuatorMass(num_nodes=n, actuator=o["actuator"],
                                                         pitch_actuated=o["pitch_actuated"]),
                           promotes=["*"])
        self.add_subsystem("battery", BatterySizing(num_nodes=n), promotes=["*"])
        self.add_subsystem("structure", StructureMass(num_nodes=n), promotes=["*"])
        self.add_subsystem("budget", MassBudget(num_nodes=n), promotes=["*"])
        v = np.ones(n)
        self.set_input_defaults("efficiency", cls["efficiency"] * v)
        self.set_input_defaults("specific_power", cls["specific_power"] * v, units="W/kg")
        self.set_input_defaults("torque_density", cls["torque_density"] * v, units="N*m/kg")
        self.set_input_defaults("mass", 0.02 * v, units="kg")

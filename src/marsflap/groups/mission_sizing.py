"""Size a vehicle for a mission: the lightest gross mass that carries a payload for a flight time.

Data flow (vectorised over ``num_nodes`` missions)::

    mass -> HoverVehicle (inner Newton loop on Re: eq. 1, 8-21) -> WingMass, ActuatorLoads -> ActuatorMass,
    BatterySizing, StructureMass -> MassBudget -> GrossMassBalance (state mass)      ]_outer Newton

:class:`MissionBudget` is the open loop (``mass`` an input, ``mass_required`` and ``mass_closure`` out):
the mass spiral m -> m_required(m).  :class:`MissionSizing` closes it with an outer Newton solver on the
gross mass (``GrossMassBalance``), the HoverVehicle's Newton loop nested inside.  Before each outer
solve a vectorised scan of the open loop over masses (:func:`marsflap.groups.mission_scan.find_fixed_point`)
finds the lighter fixed point for the initial guess, or raises :class:`InfeasibleMissionError`
naming the binding limit when the spiral has none.
"""

import numpy as np
import openmdao.api as om

from ..components.actuator_loads import ActuatorLoads
from ..components.actuator_mass import ActuatorMass
from ..components.battery_sizing import BatterySizing
from ..components.gross_mass_balance import GrossMassBalance
from ..components.mass_budget import MassBudget
from ..components.structure_mass import StructureMass
from ..components.wing_mass import WING_MASS_MODELS, WingMass
from ..physics import inertial_power as ip
from ..physics import waveforms
from ..physics.mass_budget import ACTUATOR_CLASSES, actuator_class
from ..physics.power import POWER_MODELS
from .hover_sizing import NamedFailureNewtonSolver, declare_sizing_options
from .hover_vehicle import HoverVehicle

#: mission inputs read by the feasibility scan: promoted name -> units
MISSION_INPUTS = {
    "m_payload": "kg", "flight_time_required": "s", "aspect_ratio": None, "reduced_frequency": None,
    "mach_max": None, "eta_flap": None, "eta_pitch": None, "specific_power": "W/kg",
    "torque_density": "N*m/kg", "efficiency": None, "specific_energy": "J/kg", "depth_of_discharge": None,
    "structure_fraction": None, "m_avionics": "kg", "P_avionics": "W",
}


#: allowed ranges of the mission inputs: name -> (low, high, low inclusive, high inclusive)
MISSION_RANGES = {
    "m_payload": (0.0, None, True, True), "m_avionics": (0.0, None, True, True),
    "flight_time_required": (0.0, None, False, True), "eta_flap": (0.0, 1.0, True, True),
    "eta_pitch": (0.0, 1.0, True, True), "specific_power": (0.0, None, False, True),
    "torque_density": (0.0, None, False, True), "efficiency": (0.0, 1.0, False, True),
    "specific_energy": (0.0, None, False, True), "depth_of_discharge": (0.0, 1.0, False, True),
    "structure_fraction": (0.0, 1.0, True, False), "P_avionics": (0.0, None, True, True),
}


def check_mission_inputs(values, error=ValueError):
    """Raise ``error`` naming the first mission input outside its range (before any scan or solve)."""
    from ..physics.validation import check_range
    for name, (lo, hi, lo_inc, hi_inc) in MISSION_RANGES.items():
        if name in values:
            check_range(name, values[name], lo, hi, lo_inc, hi_inc, error=error, units=MISSION_INPUTS.get(name) or "")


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
    :class:`~marsflap.components.actuator_mass.ActuatorMass`).
    """

    def initialize(self):
        declare_mission_options(self.options)

    def _vehicle_options(self):
        o = self.options
        return dict(num_nodes=o["num_nodes"], atmosphere=o["atmosphere"], k_convention=o["k_convention"],
                    surrogate=o["surrogate"], domain_check=o["domain_check"], maxiter=o["maxiter"],
                    samples_per_period=o["samples_per_period"], power_model=o["power_model"], endurance=False)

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
                                         pitch_amplitude=waveforms.PITCH_AMPLITUDE_DEFAULT),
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


class MissionNewtonSolver(NamedFailureNewtonSolver):
    """NewtonSolver whose failure message names the missions whose mass budget did not close."""

    STATE = "mass"
    HEADER = "Mass budget not closed"

    def node_values(self, system):
        return {"mass": np.real(system.get_val("mass", units="g"))}

    def describe_node(self, v, i, res):
        return f"node {i}: last mass = {v['mass'][i]:.6g} g, |m_required/m - 1| = {res[i]:.3g}"


class MissionSizing(MissionBudget):
    """Size the vehicle for a mission: outer Newton loop on the gross mass around HoverVehicle.

    Inputs as :class:`MissionBudget` less ``mass``, which becomes the state of ``GrossMassBalance``
    (residual mass_required/mass - 1).  The outer NewtonSolver (``solve_subsystems``: the inner sizing
    Newton re-converges at every outer iterate) uses a DirectSolver on the whole Jacobian, so total
    derivatives of ``mass`` and everything else come analytically through both loops.

    Before every solve :meth:`guess_nonlinear` scans the open loop over ``scan_points`` masses
    (log-spaced from just above the fixed masses to ``scan_max_mass``), starts Newton at the lighter
    fixed point, and raises :class:`InfeasibleMissionError` naming the binding limit (battery fraction
    needed > 1, actuator mass grows faster than lift, no fixed point inside the surrogate's training
    domain) if there is none.  Scans are cached on the input values.
    """

    def initialize(self):
        super().initialize()
        self.options.declare("mission_maxiter", default=30, types=int, desc="outer Newton iteration limit")
        self.options.declare("scan_points", default=25, types=int, lower=5, desc="masses of the feasibility scan")
        self.options.declare("scan_max_mass", default=5.0, types=float, desc="largest mass of the scan (kg)")

    def setup(self):
        super().setup()
        n = self.options["num_nodes"]
        self.add_subsystem("balance", GrossMassBalance(num_nodes=n), promotes=["*"])
        newton = self.nonlinear_solver = MissionNewtonSolver()
        newton.options["solve_subsystems"] = True
        newton.options["max_sub_solves"] = 100
        newton.options["maxiter"] = self.options["mission_maxiter"]
        # the norm is over every output's residual: the powers (a few W) carry the inner loop's tolerance on
        # Re (1e-10 relative), so 1e-10 could stall just above it with the budget closed to ~ 1e-11
        newton.options["atol"] = 1e-9
        newton.options["rtol"] = 1e-12
        newton.options["iprint"] = -1
        newton.options["err_on_non_converge"] = True
        newton.linesearch = om.BoundsEnforceLS(bound_enforcement="scalar", iprint=-1)
        self.linear_solver = om.DirectSolver()
        self._scan_cache = {}

    def mission_inputs(self):
        """Current values (real, per node) of the inputs the feasibility scan needs."""
        n = self.options["num_nodes"]
        vals = {}
        for name, units in MISSION_INPUTS.items():
            v = self.get_val(name, units=units) if units else self.get_val(name)
            vals[name] = np.broadcast_to(np.real(np.asarray(v, dtype=complex)), (n,)).astype(float).copy()
        if self.options["wing_mass_model"] == "fraction":
            vals["wing_mass_fraction"] = np.real(self.get_val("wing_mass_fraction")).astype(float).copy()
        else:
            vals["wing_areal_density"] = np.real(self.get_val("wing_areal_density", units="kg/m**2")).copy()
        return vals

    def budget_options(self):
        """Options of the open-loop MissionBudget the scan evaluates (same model, no outer loop)."""
        return {k: self.options[k] for k in ("atmosphere", "k_convention", "surrogate", "maxiter", "actuator",
                                              "pitch_actuated", "wing_mass_model", "samples_per_period",
                                              "power_model")}

    def guess_nonlinear(self, inputs, outputs, residuals):
        from .mission_scan import find_fixed_point
        vals = self.mission_inputs()
        check_mission_inputs(vals, error=om.AnalysisError)
        key = tuple((k, v.tobytes()) for k, v in sorted(vals.items()))
        if key not in self._scan_cache:
            if len(self._scan_cache) > 64:
                self._scan_cache.clear()
            self._scan_cache[key] = find_fixed_point(vals, self.budget_options(),
                                                     n_points=self.options["scan_points"],
                                                     max_mass=self.options["scan_max_mass"])
        outputs["mass"] = self._scan_cache[key]

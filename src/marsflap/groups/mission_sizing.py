"""Size a vehicle for a mission: :class:`MissionSizing` closes the open-loop budget
(:class:`~marsflap.groups.mission_budget.MissionBudget`) with an outer Newton solver on the gross
mass, the HoverVehicle's Newton loop nested inside.  Before each outer solve a vectorised scan of the
open loop over masses (:func:`marsflap.groups.mission_scan.find_fixed_point`) finds the lighter fixed
point for the initial guess, or raises :class:`InfeasibleMissionError` naming the binding limit when
the spiral has none.
"""

import numpy as np
import openmdao.api as om

from ..components.gross_mass_balance import GrossMassBalance
from .hover_sizing import NamedFailureNewtonSolver
from .mission_budget import (MISSION_INPUTS, InfeasibleMissionError, MissionBudget,  # noqa: F401 (importers)
                             check_mission_inputs, declare_mission_options, mission_checked)
from .mission_scan import find_fixed_point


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

    The mission inputs (:func:`~marsflap.groups.mission_budget.mission_checked`) are range-checked
    once, where they enter the solve: by the scan (:func:`find_fixed_point`); the components inside
    leave them alone (:func:`marsflap.variables.check_entering`).
    """

    @property
    def checked_inputs(self):
        """The inputs whose ranges this group checks itself, in :meth:`guess_nonlinear`."""
        return mission_checked(self.options["wing_mass_model"])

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
        if self.options["kinematics_inputs"]:          # A (rad) and delta of eq. 4, per mission
            for name, units in (("pitch_amplitude", "rad"), ("delta", None)):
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
                                              "power_model", "kinematics_inputs")}

    @staticmethod
    def _scan_key(vals):
        return tuple((k, v.tobytes()) for k, v in sorted(vals.items()))

    def seed_scan(self, guess):
        """Use ``guess`` (kg per node, from a :func:`find_fixed_point` of the same inputs that the caller
        already ran) as the scan's result for the current inputs, so the next solve does not scan again."""
        self._scan_cache[self._scan_key(self.mission_inputs())] = np.asarray(guess, dtype=float).copy()

    def guess_nonlinear(self, inputs, outputs, residuals):
        vals = self.mission_inputs()           # find_fixed_point checks them: checked_inputs
        key = self._scan_key(vals)
        if key not in self._scan_cache:
            if len(self._scan_cache) > 64:
                self._scan_cache.clear()
            self._scan_cache[key] = find_fixed_point(vals, self.budget_options(),
                                                     n_points=self.options["scan_points"],
                                                     max_mass=self.options["scan_max_mass"])
        outputs["mass"] = self._scan_cache[key]

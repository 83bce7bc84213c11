"""Implicit closure of the mass budget: state gross mass, residual mass_required/mass - 1."""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import mass_closure
from ..variables import add_output


class GrossMassBalance(om.ImplicitComponent):
    """State ``mass`` (kg) with residual mass_required/mass - 1 = 0: the sized vehicle weighs what its
    budget adds up to (the mass spiral's fixed point).  Normalised by the mass, so one tolerance fits
    grams to kilograms, like the lift balance of the inner loop (eq. 1).  The initial guess comes from
    the feasibility scan of :class:`~marsflap.groups.mission_sizing.MissionSizing`."""

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")

    def setup(self):
        n = self.options["num_nodes"]
        self.add_input("mass_required", val=0.01 * np.ones(n), units="kg", desc="sum of the mass budget")
        add_output(self, "mass", n, 0.01, lower=1e-5, upper=100.0)   # the state: the mass that closes the budget

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("mass", ["mass_required", "mass"], rows=ar, cols=ar)

    def apply_nonlinear(self, inputs, outputs, residuals):
        residuals["mass"] = mass_closure(inputs["mass_required"], outputs["mass"])[0]["mass_closure"]

    def linearize(self, inputs, outputs, partials):
        for key, val in mass_closure(inputs["mass_required"], outputs["mass"])[1]["mass_closure"].items():
            partials["mass", key] = val

"""Sum of the vehicle mass budget and the gross-mass closure residual."""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import mass_closure
from ..variables import VARIABLES, add_input, check_entering

#: the items of the budget summed into mass_required (all kg)
BUDGET_ITEMS = {
    "m_wings": "mass of both wings",
    "m_actuators": "mass of all actuators",
    "m_structure": "structure and fuselage mass",
    "m_avionics": "avionics mass (fixed)",
    "m_payload": "payload mass",
    "m_battery": "battery mass",
}


class MassBudget(om.ExplicitComponent):
    """mass_required = m_wings + m_actuators + m_structure + m_avionics + m_payload + m_battery, and
    the closure residual ``mass_closure`` = mass_required/mass - 1 (zero for a closed budget).

    ``m_avionics`` (default 1.9 g, the Lisa/S autopilot: see :mod:`marsflap.physics.mass_budget`) and
    ``m_payload`` are inputs of the mission."""

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("m_payload", "m_avionics")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")

    def setup(self):
        n = self.options["num_nodes"]
        v = np.ones(n)
        for name, desc in BUDGET_ITEMS.items():
            if name in VARIABLES:                 # m_avionics, m_payload: mission inputs of the table
                add_input(self, name, n)
            else:
                self.add_input(name, val=1e-3 * v, units="kg", desc=desc)
        add_input(self, "mass", n)                # the gross mass the vehicle was sized for
        self.add_output("mass_required", val=0.01 * v, units="kg", desc="sum of the mass budget")
        self.add_output("mass_closure", val=0.0 * v, units=None, desc="mass_required/mass - 1")

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("mass_required", list(BUDGET_ITEMS), rows=ar, cols=ar, val=1.0)
        self.declare_partials("mass_closure", list(BUDGET_ITEMS) + ["mass"], rows=ar, cols=ar)

    def compute(self, inputs, outputs):
        check_entering(self, inputs)
        total = sum(inputs[k] for k in BUDGET_ITEMS)
        outputs["mass_required"] = total
        outputs["mass_closure"] = mass_closure(total, inputs["mass"])[0]["mass_closure"]

    def compute_partials(self, inputs, partials):
        # d mass_required / d item = 1 is declared constant in setup_partials
        d = mass_closure(sum(inputs[k] for k in BUDGET_ITEMS), inputs["mass"])[1]["mass_closure"]
        for k in BUDGET_ITEMS:
            partials["mass_closure", k] = d["mass_required"]
        partials["mass_closure", "mass"] = d["mass"]

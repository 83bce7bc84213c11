"""Structure and fuselage mass as a fraction of the gross mass."""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import structure_mass
from ..variables import add_input, check_entering


class StructureMass(om.ExplicitComponent):
    """m_structure = structure_fraction x mass (fuselage, thorax/transmission frame, landing legs).

    The default fraction (0.15) is NOT from a published mass breakdown (none of this vehicle class
    was available to the project; see :mod:`marsflap.physics.mass_budget`); it is an input.
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("structure_fraction",)

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")

    def setup(self):
        n = self.options["num_nodes"]
        add_input(self, "mass", n)
        add_input(self, "structure_fraction", n)
        self.add_output("m_structure", val=1e-3 * np.ones(n), units="kg", desc="structure and fuselage mass")

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("m_structure", ["mass", "structure_fraction"], rows=ar, cols=ar)

    def compute(self, inputs, outputs):
        check_entering(self, inputs)
        outputs["m_structure"] = structure_mass(inputs["mass"], inputs["structure_fraction"])[0]["m_structure"]

    def compute_partials(self, inputs, partials):
        for key, val in structure_mass(inputs["mass"], inputs["structure_fraction"])[1]["m_structure"].items():
            partials["m_structure", key] = val

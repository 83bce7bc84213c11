"""Mass of both wings: the paper's fraction of the vehicle mass, or an areal density times the area."""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import wings_mass_areal, wings_mass_fraction
from ..variables import add_input, check_entering

WING_MASS_MODELS = ("fraction", "areal")


class WingMass(om.ExplicitComponent):
    """``model='fraction'`` (default, as the power model): m_wings = wing_mass_fraction x mass, 2.7 %
    of the vehicle (Pohly et al. 2021 section 3.4, from insect data).  ``model='areal'``:
    m_wings = 2 areal_density S (areal density of a membrane wing, kg/m^2; default 0.0706, a 200-gauge
    Mylar film without spars, partly sourced: see :mod:`marsflap.physics.mass_budget`), and the output ``wing_mass_fraction_areal`` = m_wings/mass
    feeds the inertia of the power model.
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("mass", "wing_mass_fraction", "wing_areal_density")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("model", default="fraction", values=WING_MASS_MODELS, desc="wing mass model")

    def setup(self):
        n = self.options["num_nodes"]
        v = np.ones(n)
        add_input(self, "mass", n)
        if self.options["model"] == "fraction":
            add_input(self, "wing_mass_fraction", n)
        else:
            add_input(self, "S", n, 0.01)
            add_input(self, "wing_areal_density", n)
            self.add_output("wing_mass_fraction_areal", val=0.027 * v, units=None,
                            desc="mass of both wings over the vehicle mass (areal model)")
        self.add_output("m_wings", val=2.7e-4 * v, units="kg", desc="mass of both wings")

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        if self.options["model"] == "fraction":
            self.declare_partials("m_wings", ["mass", "wing_mass_fraction"], rows=ar, cols=ar)
        else:
            self.declare_partials("m_wings", ["S", "wing_areal_density"], rows=ar, cols=ar)
            self.declare_partials("wing_mass_fraction_areal", ["S", "wing_areal_density", "mass"], rows=ar, cols=ar)

    def _evaluate(self, inputs):
        """Values and partials of :func:`marsflap.physics.mass_budget.wings_mass_fraction` or
        :func:`~marsflap.physics.mass_budget.wings_mass_areal`."""
        if self.options["model"] == "fraction":
            return wings_mass_fraction(inputs["mass"], inputs["wing_mass_fraction"])
        return wings_mass_areal(inputs["mass"], inputs["S"], inputs["wing_areal_density"])

    def compute(self, inputs, outputs):
        check_entering(self, inputs)
        for key, val in self._evaluate(inputs)[0].items():
            outputs[key] = val

    def compute_partials(self, inputs, partials):
        for out, d in self._evaluate(inputs)[1].items():
            for key, val in d.items():
                partials[out, key] = val

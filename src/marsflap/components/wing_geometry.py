"""Wing size from the Reynolds number (Pohly et al. 2021, eq. 10-11) for the quarter-elliptic wing."""

import numpy as np
import openmdao.api as om

from ..physics.validation import check_range
from ..physics.wing import R2_HAT, wing_geometry_partials
from ..variables import add_input, add_output, check_entering


class WingGeometry(om.ExplicitComponent):
    """Eq. 10: c = mu Re / (rho U_ref); eq. 11: R = c AR, S = c R; c_root = 4c/pi (S = pi c_root R/4)
    and R2 = r2 R for the quarter ellipse (section 2.2)."""

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("aspect_ratio",)

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("r2", default=R2_HAT, types=float, lower=0.0, upper=1.0,
                             desc="dimensionless radius of the second moment of area")

    def setup(self):
        n = self.options["num_nodes"]
        add_input(self, "Re", n, 1000.0)
        add_input(self, "mu", n, 1.5e-5)
        add_input(self, "rho", n, 0.0174)
        add_input(self, "U_ref", n, 12.0)
        add_input(self, "aspect_ratio", n)
        add_output(self, "c", n, 0.05)
        add_output(self, "R", n, 0.2)
        add_output(self, "S", n, 0.01)
        add_output(self, "c_root", n, 0.06)
        add_output(self, "R2", n, 0.1)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        ins = ["Re", "mu", "rho", "U_ref"]
        self.declare_partials(["c", "c_root"], ins, rows=ar, cols=ar)
        self.declare_partials(["R", "S", "R2"], ins + ["aspect_ratio"], rows=ar, cols=ar)

    def _evaluate(self, inputs):
        """Values and partials of eq. 10-11 (:func:`marsflap.physics.wing.wing_geometry_partials`)."""
        return wing_geometry_partials(inputs["Re"], inputs["mu"], inputs["rho"], inputs["U_ref"],
                                      inputs["aspect_ratio"], self.options["r2"])

    def compute(self, inputs, outputs):
        # aspect_ratio first: a bad one also makes Re bad, and the message must name the cause
        check_entering(self, inputs)
        check_range("Re", inputs["Re"], 0.0, None, low_inclusive=False, error=om.AnalysisError)
        values, _ = self._evaluate(inputs)
        for key, val in values.items():
            outputs[key] = val

    def compute_partials(self, inputs, partials):
        _, d = self._evaluate(inputs)
        for out, dd in d.items():
            for key, val in dd.items():
                partials[out, key] = val

"""Mach-limited tip speed and reference speed (Pohly et al. 2021, eq. 8-9)."""

import numpy as np
import openmdao.api as om

from ..physics.validation import check_range
from ..physics.wing import R2_HAT, tip_speed_partials
from ..variables import add_input, add_output, check_entering


class TipSpeed(om.ExplicitComponent):
    """Eq. 8: U_tip = 2 pi f Phi R = M_max a; eq. 9: U_ref = r2 U_tip (r2 = 1/2 for the quarter ellipse)."""

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("mach_max",)

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("r2", default=R2_HAT, types=float, lower=0.0, upper=1.0,
                             desc="dimensionless radius of the second moment of area")

    def setup(self):
        n = self.options["num_nodes"]
        add_input(self, "a", n, 245.0)
        add_input(self, "mach_max", n)
        add_output(self, "U_tip", n, 24.5)
        add_output(self, "U_ref", n, 12.0)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        for out in ("U_tip", "U_ref"):
            self.declare_partials(out, ["a", "mach_max"], rows=ar, cols=ar)

    def compute(self, inputs, outputs):
        check_entering(self, inputs)
        check_range("a (speed of sound)", inputs["a"], 0.0, None, low_inclusive=False,
                    error=om.AnalysisError, units="m/s")
        values, _ = tip_speed_partials(inputs["mach_max"], inputs["a"], self.options["r2"])
        for key, val in values.items():
            outputs[key] = val

    def compute_partials(self, inputs, partials):
        _, d = tip_speed_partials(inputs["mach_max"], inputs["a"], self.options["r2"])
        for out, dd in d.items():
            for key, val in dd.items():
                partials[out, key] = val

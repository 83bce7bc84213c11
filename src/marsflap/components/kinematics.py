"""Flapping amplitude and frequency of the sized wing (Pohly et al. 2021, eq. 13-14)."""

import numpy as np
import openmdao.api as om

from ..physics.wing import R2_HAT, check_flap_amplitude, flapping_kinematics
from ..variables import InputRangeError, add_input, add_output, check_entering

K_CONVENTIONS = ("paper", "consistent")


class Kinematics(om.ExplicitComponent):
    """Eq. 13: Phi = 1/(2 k AR) (``k_convention='paper'``, the default) or Phi = 1/(2 k AR r2)
    (``'consistent'``, which follows from k = pi f c/U_ref and U_ref = 2 pi f Phi R2; see DESIGN.md);
    eq. 14: f = U_ref/(2 pi Phi R2); and the reduced frequency the design actually has,
    k_actual = pi f c / U_ref (Table 1): 2k with the paper's eq. 13, k with the consistent form.

    Phi must not exceed 90 deg (a half stroke of more than 180 deg is not a flapping wing): the one
    check of that limit on the way of a sizing (:func:`marsflap.physics.wing.check_flap_amplitude`).
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("reduced_frequency", "aspect_ratio")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("k_convention", default="paper", values=K_CONVENTIONS,
                             desc="form of eq. 13 (paper's, or the one consistent with Table 1)")
        self.options.declare("r2", default=R2_HAT, types=float, lower=0.0, upper=1.0,
                             desc="dimensionless radius of the second moment of area")

    def setup(self):
        n = self.options["num_nodes"]
        add_input(self, "reduced_frequency", n)
        add_input(self, "aspect_ratio", n)
        add_input(self, "U_ref", n, 12.0)
        add_input(self, "R2", n, 0.1)
        add_input(self, "c", n, 0.05)
        add_output(self, "Phi", n, 0.6)
        add_output(self, "f", n, 30.0)
        add_output(self, "k_actual", n, 0.4)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("Phi", ["reduced_frequency", "aspect_ratio"], rows=ar, cols=ar)
        self.declare_partials("f", ["reduced_frequency", "aspect_ratio", "U_ref", "R2"], rows=ar, cols=ar)
        self.declare_partials("k_actual", ["reduced_frequency", "aspect_ratio", "R2", "c"], rows=ar, cols=ar)

    def _evaluate(self, inputs):
        """Values and partials of eq. 13-14 (:func:`marsflap.physics.wing.flapping_kinematics`), after
        the range checks."""
        k, AR = inputs["reduced_frequency"], inputs["aspect_ratio"]
        check_entering(self, inputs)
        values, partials = flapping_kinematics(k, AR, inputs["U_ref"], inputs["R2"], inputs["c"],
                                               self.options["k_convention"], self.options["r2"])
        check_flap_amplitude(k, AR, values["Phi"], self.options["k_convention"], self.options["r2"],
                             error=InputRangeError)
        return values, partials

    def compute(self, inputs, outputs):
        values, _ = self._evaluate(inputs)
        for key, val in values.items():
            outputs[key] = val

    def compute_partials(self, inputs, partials):
        _, d = self._evaluate(inputs)
        for out, dd in d.items():
            for key, val in dd.items():
                partials[out, key] = val

"""Mean lift of one wing (Pohly et al. 2021, eq. 12)."""

import numpy as np
import openmdao.api as om

from ..physics.validation import check_range
from ..physics.wing import wing_lift_partials
from ..variables import add_input, add_output


def add_cl_factor_input(comp, n):
    """The input ``CL_factor`` f_CL of the components that take <CL> into the lift (WingLift, and the
    LiftWeightBalance that drives Re with it)."""
    comp.add_input("CL_factor", val=np.ones(n), units=None,
                   desc="multiplicative error factor on <CL> in the lift (1: the surrogate's <CL>; an error "
                        "band or 1/lift margin otherwise, see marsflap.explore.uncertainty)")


class WingLift(om.ExplicitComponent):
    """Eq. 12: <L> = rho U_ref^2 S <CL> f_CL / 2 for one wing (the vehicle has two, eq. 1).

    ``CL_factor`` f_CL (default 1: eq. 12 as printed) multiplies the surrogate's <CL> here and in the lift
    balance (:class:`~marsflap.components.lift_weight_balance.LiftWeightBalance`, which drives Re with the
    same eq. 12), so that the Newton-solved Re, and with it c, R, f and Phi, follow an error of <CL>: :mod:`marsflap.explore.uncertainty` differentiates the sized design with respect to it (the
    data's stated accuracy and the ensemble spread, propagated), and a lift margin M sizes with
    f_CL = 1/M (the lift at the surrogate's <CL> is then M times the weight)."""

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")

    def setup(self):
        n = self.options["num_nodes"]
        add_input(self, "rho", n, 0.0174)
        add_input(self, "U_ref", n, 12.0)
        add_input(self, "S", n, 0.01)
        add_input(self, "CL", n, 1.0)
        add_cl_factor_input(self, n)
        add_output(self, "lift", n, 0.02)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("lift", ["rho", "U_ref", "S", "CL", "CL_factor"], rows=ar, cols=ar)

    def _evaluate(self, inputs):
        check_range("CL_factor", inputs["CL_factor"], 0.0, None, low_inclusive=False, error=om.AnalysisError)
        return wing_lift_partials(inputs["rho"], inputs["U_ref"], inputs["S"], inputs["CL"] * inputs["CL_factor"])

    def compute(self, inputs, outputs):
        outputs["lift"] = self._evaluate(inputs)[0]["lift"]

    def compute_partials(self, inputs, partials):
        d = self._evaluate(inputs)[1]["lift"]
        for key in ("rho", "U_ref", "S"):
            partials["lift", key] = d[key]
        partials["lift", "CL"] = d["CL"] * inputs["CL_factor"]       # d/d(CL f) = d["CL"], chain rule
        partials["lift", "CL_factor"] = d["CL"] * inputs["CL"]

"""Lift-weight balance that drives the Reynolds number (Pohly et al. 2021, eq. 1, step 2)."""

import numpy as np
import openmdao.api as om

from ..physics.validation import check_range
from ..physics.wing import explicit_reynolds, lift_weight_residual_partials
from ..variables import add_input, add_output, check_entering
from .wing_lift import add_cl_factor_input


class LiftWeightBalance(om.ImplicitComponent):
    """State Re with residual 2<L>/(m g) - 1 = 0 (eq. 1; the paper iterates Re until |2<L> - W|/W < 0.01 %),
    the lift of one wing at this Re from eq. 10-12, <L> = rho U_ref^2 S(Re) <CL> f_CL / 2
    (:func:`marsflap.physics.wing.lift_weight_residual_partials`; f_CL = ``CL_factor``).

    The wing area is computed here from Re rather than read from WingGeometry, so that the sizing's
    Newton loop holds only this component and the <CL> surrogate (3 unknowns per design, not 9):
    WingGeometry and WingLift run once after it, on the converged Re, with the same plain functions.

    The residual is normalised by the weight so that one tolerance serves every mass from 1 g to
    1 kg.  ``guess_nonlinear`` starts Re from the explicit relation of eq. 1 with eq. 10-11 and a
    typical <CL> (option ``cl_guess``), which puts Newton within a few iterations of the root.

    The mass enters the sizing here: its range (the variable table) is checked here, once
    (:func:`marsflap.variables.check_entering`); so is the aspect ratio's when no earlier component
    of the model reads it (used alone; in HoverSizing the <CL> surrogate, before it in the loop, checks it).
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("mass", "aspect_ratio")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("cl_guess", default=1.0, types=float, lower=1e-3,
                             desc="<CL> assumed for the initial guess of Re")
        self.options.declare("n_wings", default=2, types=int, lower=1, desc="number of wings")

    def setup(self):
        n = self.options["num_nodes"]
        add_input(self, "CL", n, 1.0)
        add_cl_factor_input(self, n)
        add_input(self, "mass", n)
        add_input(self, "g", n, 3.7)
        add_input(self, "rho", n, 0.0174)
        add_input(self, "mu", n, 1.5e-5)
        add_input(self, "U_ref", n, 12.0)
        add_input(self, "aspect_ratio", n)
        add_output(self, "Re", n, 1000.0, lower=1e-3)  # the state: Re that balances lift and weight

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("Re", ["Re", "CL", "CL_factor", "mass", "g", "rho", "mu", "U_ref", "aspect_ratio"],
                              rows=ar, cols=ar)

    def _check(self, inputs):
        # the design inputs first (named, with their allowed range), before the Re guess divides by them
        check_entering(self, inputs)
        check_range("g", inputs["g"], 0.0, None, low_inclusive=False, error=om.AnalysisError, units="m/s**2")
        check_range("CL_factor", inputs["CL_factor"], 0.0, None, low_inclusive=False, error=om.AnalysisError)

    def apply_nonlinear(self, inputs, outputs, residuals):
        self._check(inputs)
        residuals["Re"] = self._evaluate(inputs, outputs)[0]["lift_balance"]

    def guess_nonlinear(self, inputs, outputs, residuals):
        self._check(inputs)
        nw = self.options["n_wings"]
        # in a sizing loop WingGeometry checks aspect_ratio (it reads it first); a bad one may make this
        # guess NaN, which WingGeometry's check then reports by its cause, the aspect ratio
        with np.errstate(invalid="ignore", divide="ignore"):
            outputs["Re"] = explicit_reynolds(inputs["mass"] * 2.0 / nw, inputs["g"], inputs["rho"], inputs["mu"],
                                              inputs["U_ref"], inputs["aspect_ratio"], self.options["cl_guess"])

    def _evaluate(self, inputs, outputs):
        """Residual of eq. 1 and its partials (:func:`marsflap.physics.wing.lift_weight_residual_partials`)."""
        return lift_weight_residual_partials(outputs["Re"], inputs["CL"], inputs["mass"], inputs["g"], inputs["rho"],
                                             inputs["mu"], inputs["U_ref"], inputs["aspect_ratio"],
                                             inputs["CL_factor"], self.options["n_wings"])

    def linearize(self, inputs, outputs, partials):
        for key, val in self._evaluate(inputs, outputs)[1]["lift_balance"].items():
            partials["Re", key] = val

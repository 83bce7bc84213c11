"""Atmosphere component: rho, mu, a, g for a planet preset (see :mod:`marsflap.physics.atmosphere`)."""

import numpy as np
import openmdao.api as om

from ..physics import atmosphere as atm
from ..physics.validation import check_range
from ..variables import add_input, add_output


class Atmosphere(om.ExplicitComponent):
    """Density, dynamic viscosity, speed of sound and gravity of a preset atmosphere.

    Presets (sources in :mod:`marsflap.physics.atmosphere`): ``mars-paper`` (Pohly et al. 2021,
    ratios to Earth sea level: rho 0.0142, mu 0.83, a 0.72, g 0.38; no altitude input),
    ``mars-glenn`` (NASA Glenn Mars curve fit, Sutherland CO2 viscosity, a = sqrt(gamma R T)) and
    ``earth-isa`` (ISA troposphere).  ``altitude`` is an input only for the presets that use it.
    """

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("preset", default="mars-paper", values=atm.PRESETS,
                             desc="atmosphere model")

    def setup(self):
        n = self.options["num_nodes"]
        preset = self.options["preset"]
        self._uses_altitude = atm.USES_ALTITUDE[preset]
        if self._uses_altitude:
            add_input(self, "altitude", n)
        add_output(self, "rho", n, 1.0)
        add_output(self, "mu", n, 1e-5)
        add_output(self, "a", n, 300.0)
        add_output(self, "g", n, 3.7)

    def setup_partials(self):
        if self._uses_altitude:
            ar = np.arange(self.options["num_nodes"])
            for out in ("rho", "mu", "a", "g"):
                self.declare_partials(out, "altitude", rows=ar, cols=ar)

    def _evaluate(self, inputs):
        preset = self.options["preset"]
        n = self.options["num_nodes"]
        if self._uses_altitude:
            h = inputs["altitude"]
            low, high = atm.ALTITUDE_RANGE[preset]
            check_range(f"altitude ({preset})", h, low, high, error=om.AnalysisError, units="m")
        else:
            h = np.zeros(n)
        return atm.atmosphere(preset, h)

    def compute(self, inputs, outputs):
        values, _ = self._evaluate(inputs)
        for key, val in values.items():
            outputs[key] = val

    def compute_partials(self, inputs, partials):
        if self._uses_altitude:
            _, derivs = self._evaluate(inputs)
            for key, val in derivs.items():
                partials[key, "altitude"] = val

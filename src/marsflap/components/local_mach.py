"""Cycle-maximum local Mach number over the flapping and pitching wing (beyond eq. 8 of Pohly et al.
2021, which bounds only the flap speed of the tip)."""

import numpy as np
import openmdao.api as om

from ..physics import local_mach as lm
from ..variables import add_input, add_output
from .waveform_options import declare_waveform_options

#: inputs of the component -> parameter of :mod:`marsflap.physics.local_mach`
_INPUTS = {"f": "f", "Phi": "Phi", "R": "R", "c_root": "c_root", "a": "a"}


class LocalMach(om.ExplicitComponent):
    """local_mach_max = max over the cycle and the quarter-elliptic planform of |v| / a, with the
    velocity of each wing point from the flap rate (eq. 3, about the vertical axis through the root)
    and the pitch rate (eq. 4, about the straight leading edge) together; derivation, maximisation
    and accuracy in :mod:`marsflap.physics.local_mach`.  Partials are exact (envelope theorem on the
    casadi derivatives); under complex step the output is continued to first order with them.

    The waveform parameters kappa, delta and the pitch amplitude A are options (the paper's values
    by default), as in :class:`~marsflap.components.flapping_power.FlappingPower`.
    """

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        declare_waveform_options(self.options)

    def setup(self):
        o = self.options
        lm.check_parameters(ValueError, kappa=o["kappa"], delta=o["delta"], A=o["pitch_amplitude"])
        n = o["num_nodes"]
        for name, val in (("f", 30.0), ("Phi", 0.6), ("R", 0.2), ("c_root", 0.07), ("a", 245.0)):
            add_input(self, name, n, val)
        add_output(self, "local_mach_max", n, 0.1)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("local_mach_max", list(_INPUTS), rows=ar, cols=ar)

    def _evaluate(self, inputs):
        o = self.options
        real = {p: np.real(inputs[name]) for name, p in _INPUTS.items()}
        res = lm.local_mach_max(**real, kappa=o["kappa"], delta=o["delta"], A=o["pitch_amplitude"],
                                error=om.AnalysisError)
        return res

    def compute(self, inputs, outputs):
        res = self._evaluate(inputs)
        mach = res["mach"]
        if any(np.iscomplexobj(inputs[k]) for k in _INPUTS):
            mach = mach + 1j * sum(res["d_mach"][p] * np.imag(inputs[k]) for k, p in _INPUTS.items())
        outputs["local_mach_max"] = mach

    def compute_partials(self, inputs, partials):
        res = self._evaluate(inputs)
        for name, p in _INPUTS.items():
            partials["local_mach_max", name] = res["d_mach"][p]

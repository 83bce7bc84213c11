"""Cycle-maximum local Mach number over the flapping and pitching wing (beyond eq. 8 of Pohly et al.
2021, which bounds only the flap speed of the tip)."""

import numpy as np
import openmdao.api as om

from ..physics import local_mach as lm
from ..variables import add_input, add_output
from .kinematic_inputs import add_kinematic_inputs, declare_kinematics_option
from .waveform_options import declare_waveform_options

#: inputs of the component -> parameter of :mod:`marsflap.physics.local_mach`
_INPUTS = {"f": "f", "Phi": "Phi", "R": "R", "c_root": "c_root", "a": "a"}
#: with kinematics_inputs: the inputs A and delta of eq. 4 -> parameter of physics.local_mach
_KINEMATIC = {"pitch_amplitude": "A", "delta": "delta"}


class LocalMach(om.ExplicitComponent):
    """local_mach_max = max over the cycle and the quarter-elliptic planform of |v| / a, with the
    velocity of each wing point from the flap rate (eq. 3, about the vertical axis through the root)
    and the pitch rate (eq. 4, about the straight leading edge) together; derivation, maximisation
    and accuracy in :mod:`marsflap.physics.local_mach`.  Partials are exact (envelope theorem on the
    casadi derivatives); under complex step the output is continued to first order with them.

    The waveform parameters kappa, delta and the pitch amplitude A are options (the paper's values
    by default), as in :class:`~marsflap.components.flapping_power.FlappingPower`; with
    ``kinematics_inputs=True`` delta and A (``pitch_amplitude``) are per-node inputs instead, with their
    exact partials (the same envelope theorem).
    """

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        declare_waveform_options(self.options)
        declare_kinematics_option(self.options)

    def setup(self):
        o = self.options
        lm.check_parameters(ValueError, kappa=o["kappa"], delta=o["delta"], A=o["pitch_amplitude"])
        n = o["num_nodes"]
        for name, val in (("f", 30.0), ("Phi", 0.6), ("R", 0.2), ("c_root", 0.07), ("a", 245.0)):
            add_input(self, name, n, val)
        if o["kinematics_inputs"]:
            add_kinematic_inputs(self, n)
        add_output(self, "local_mach_max", n, 0.1)

    def _param_names(self):
        return {**_INPUTS, **(_KINEMATIC if self.options["kinematics_inputs"] else {})}

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("local_mach_max", list(self._param_names()), rows=ar, cols=ar)

    def _evaluate(self, inputs):
        o = self.options
        params = {"kappa": o["kappa"], "delta": o["delta"], "A": o["pitch_amplitude"]}
        params.update({p: np.real(inputs[name]) for name, p in self._param_names().items()})
        return lm.local_mach_max(**params, error=om.AnalysisError)

    def compute(self, inputs, outputs):
        res = self._evaluate(inputs)
        mach = res["mach"]
        names = self._param_names()
        if any(np.iscomplexobj(inputs[k]) for k in names):
            mach = mach + 1j * sum(res["d_mach"][p] * np.imag(inputs[k]) for k, p in names.items())
        outputs["local_mach_max"] = mach

    def compute_partials(self, inputs, partials):
        res = self._evaluate(inputs)
        for name, p in self._param_names().items():
            partials["local_mach_max", name] = res["d_mach"][p]

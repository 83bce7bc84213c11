"""Training-domain check of a converged design (outside the Newton loop)."""

import openmdao.api as om

from ..surrogate.registry import training_domain
from ..variables import add_input, add_output
from .kinematic_inputs import add_kinematic_inputs, declare_kinematics_option, kinematic_values
from .surrogate_coefficients import DOMAIN_CHECK_MODES, INPUTS, enforce_domain
from .waveform_options import declare_waveform_options


class SurrogateDomainCheck(om.ExplicitComponent):
    """Flag (and, by option, raise or warn about) designs whose converged (AR, k, Re) lie outside the
    training domain of the <CL> network.  It sits after the Newton-solved balance so that the check
    sees the solution, not Newton's intermediate iterates.  The reduced-frequency bounds are those of
    the network mapped onto the sizing loop's form of eq. 13 (``k_convention``; same motions).

    For a network that takes the pitch amplitude and delta of eq. 4 the domain includes their training
    ranges; their values are the inputs ``pitch_amplitude``, ``delta`` with ``kinematics_inputs``, else
    the options of the same names (the paper's values by default)."""

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("surrogate", default="default", types=str, desc="surrogate model name or directory")
        self.options.declare("mode", default="raise", values=DOMAIN_CHECK_MODES,
                             desc="raise, warn or ignore designs outside the training domain")
        self.options.declare("k_convention", default="paper", values=("paper", "consistent"),
                             desc="form of eq. 13 of the reduced_frequency input")
        declare_waveform_options(self.options)
        declare_kinematics_option(self.options)

    def setup(self):
        n = self.options["num_nodes"]
        self._domain = training_domain(self.options["surrogate"], "CL", self.options["k_convention"])
        add_input(self, "aspect_ratio", n)
        add_input(self, "reduced_frequency", n)
        add_input(self, "Re", n, 1000.0)
        if self.options["kinematics_inputs"]:
            add_kinematic_inputs(self, n)
        add_output(self, "out_of_domain", n, 0.0)

    def setup_partials(self):
        pass      # a flag: no derivatives

    def compute(self, inputs, outputs):
        values = {k: inputs[k] for k in INPUTS}
        values.update(kinematic_values(self, inputs))
        outputs["out_of_domain"] = enforce_domain(self.options["mode"], self._domain, values, "HoverSizing")

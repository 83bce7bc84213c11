"""Phase-resolved aerodynamic moments of one wing from a phase model (POD + networks) over (AR, k, Re)."""

import numpy as np
import openmdao.api as om

from ..surrogate.phase_model import QUANTITIES, load_phase_model
from ..physics.wing import k_convention_factor
from ..variables import add_output
from ..surrogate.registry import KINEMATIC_INPUTS
from .kinematic_inputs import add_kinematic_inputs
from .surrogate_coefficients import (DOMAIN_CHECK_MODES, SurrogateCoefficientsBase, add_design_inputs,
                                     check_kinematics_setup, declare_model_options, design_values,
                                     domain_in_input_convention, enforce_domain, model_columns, wrt_inputs)

#: outputs: quantity -> description
_OUTPUTS = {
    "CL": "lift coefficient C_L(tau) of one wing on 0.5 rho U_ref^2 S",
    "CM_flap": "aerodynamic flap moment C_M,flap(tau) of one wing on 0.5 rho U_ref^2 S c (air on wing)",
    "CM_pitch": "aerodynamic pitch moment C_M,pitch(tau) of one wing on 0.5 rho U_ref^2 S c (air on wing)",
}


class AeroMomentHarmonics(om.ExplicitComponent):
    """Fourier coefficients ``[a0, a1..aH, b1..bH]`` over the phase tau = t f of C_L, C_M,flap and
    C_M,pitch of one wing (outputs ``CL_harmonics``, ``CM_flap_harmonics``, ``CM_pitch_harmonics``,
    shape (n, 2 H + 1), and their ensemble spread ``*_harmonics_std``), from the phase model of a model
    directory (:class:`marsflap.surrogate.phase_model.PhaseModel`: POD of the coefficients, one network
    ensemble per score, Hesthaven & Ubbiali 2018).  They feed
    :class:`~marsflap.components.flapping_power.FlappingPower` with ``power_model='eq16-18'``.

    The reduced frequency is mapped onto the model's k convention as in
    :mod:`marsflap.components.surrogate_coefficients`; partials are the networks' exact Jacobians
    through the (linear) mode expansion; the training-domain check is the same as the coefficient
    networks' (``domain_check``).  A phase model whose score networks take ``pitch_amplitude`` and
    ``delta`` (eq. 4) is fed them as the coefficient networks are (inputs with ``kinematics_inputs``, else
    the options); a three-input one refuses values other than the paper's (see
    :mod:`marsflap.components.surrogate_coefficients`)."""

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("surrogate", default="default", types=str,
                             desc="a model name or directory that holds a phase model (phase.json)")
        self.options.declare("domain_check", default="raise", values=DOMAIN_CHECK_MODES,
                             desc="what to do with designs outside the training domain")
        self.options.declare("k_convention", default="paper", values=("paper", "consistent"),
                             desc="form of eq. 13 of the reduced_frequency input (the sizing loop's)")
        declare_model_options(self.options)

    def setup(self):
        o = self.options
        n = o["num_nodes"]
        self._model = load_phase_model(o["surrogate"])
        self._k_factor = k_convention_factor(o["k_convention"], self._model.k_convention)
        self._domain = domain_in_input_convention(self._model.domain, self._k_factor)
        label = self._model.manifest.get("label", "?")
        nc = self._model.nc
        self._columns, takes = model_columns(self._model.ensembles[0], o["surrogate"])
        for e in self._model.ensembles[1:]:
            if list(e.input_names) != self._columns:
                raise ValueError(f"phase model {o['surrogate']!r}: its score networks take different inputs "
                                 f"({self._columns} and {list(e.input_names)})")
        self._takes_kinematics = {"phase": takes}
        check_kinematics_setup(self, o["surrogate"], takes, "phase")
        add_design_inputs(self, n)
        if o["kinematics_inputs"]:
            add_kinematic_inputs(self, n)
            self.checked_inputs = SurrogateCoefficientsBase.checked_inputs + KINEMATIC_INPUTS
        for q in QUANTITIES:
            self.add_output(f"{q}_harmonics", val=np.zeros((n, nc)), units=None,
                            desc=f"Fourier coefficients of the {_OUTPUTS[q]} [{label}]")
            self.add_output(f"{q}_harmonics_std", val=np.zeros((n, nc)), units=None,
                            desc=f"ensemble spread (std) of {q}_harmonics, an uncertainty estimate")
        add_output(self, "out_of_domain", n, 0.0)

    def setup_partials(self):
        n = self.options["num_nodes"]
        nc = self._model.nc
        rows = np.arange(n * nc)
        cols = np.repeat(np.arange(n), nc)
        for q in QUANTITIES:
            self.declare_partials([f"{q}_harmonics", f"{q}_harmonics_std"], wrt_inputs(self, self._takes_kinematics["phase"]),
                                  rows=rows, cols=cols)

    checked_inputs = SurrogateCoefficientsBase.checked_inputs

    def _predict(self, values, jacobian):
        """Coefficients and std (n, 3, nc) at the design values (the networks' inputs in their
        manifests' order, k mapped onto the model's convention); with ``jacobian`` also their
        derivatives, the last axis over ``self._columns`` (d/dk times the k factor)."""
        xm = np.column_stack([np.asarray(values[k]) for k in self._columns])
        j = self._columns.index("reduced_frequency")
        xm = xm.copy()
        xm[:, j] = xm[:, j] * self._k_factor
        out = self._model.predict(xm, jacobian=jacobian)
        if jacobian:
            d, dstd = out[2].copy(), out[3].copy()
            d[..., j] *= self._k_factor
            dstd[..., j] *= self._k_factor
            return out[0], out[1], d, dstd
        return out

    def compute(self, inputs, outputs):
        values = design_values(self, inputs)
        outputs["out_of_domain"] = enforce_domain(self.options["domain_check"], self._domain, values,
                                                  self.pathname or "phase model")
        coeffs, std = self._predict(values, jacobian=False)
        for j, q in enumerate(QUANTITIES):
            outputs[f"{q}_harmonics"] = coeffs[:, j]
            outputs[f"{q}_harmonics_std"] = std[:, j]

    def compute_partials(self, inputs, partials):
        _, _, d, dstd = self._predict(design_values(self, inputs), jacobian=True)
        for j, q in enumerate(QUANTITIES):
            for key in wrt_inputs(self, self._takes_kinematics["phase"]):
                i = self._columns.index(key)
                partials[f"{q}_harmonics", key] = d[:, j, :, i].ravel()
                partials[f"{q}_harmonics_std", key] = dstd[:, j, :, i].ravel()

"""Peak torque, peak power and mean shaft power of the wing actuators, rigid to fully elastic wing."""

import numpy as np
import openmdao.api as om

from ..physics import inertial_power as ip
from ..physics.mass_budget import AXES, actuator_loads, waveform_factors
from ..physics.pitch_factors import PARAMS as SHAPE_PARAMS
from ..physics.pitch_factors import pitch_factors, pitch_shape_partials
from ..physics.validation import check_range
from ..variables import VARIABLES, add_input, check_entering
from .kinematic_inputs import add_kinematic_inputs, declare_kinematics_option
from .waveform_options import declare_waveform_options

_INPUTS = {
    "m_w": ("kg", 1e-4, "mass of one wing (FlappingPower)"),
    "R": ("m", 0.2, "single-wing span"),
    "c_root": ("m", 0.07, "root chord of the quarter ellipse"),
    "f": ("Hz", 30.0, "flapping frequency (eq. 14)"),
    "Phi": ("rad", 0.6, "flapping amplitude (eq. 13)"),
    "P_inertial_flap_wing": ("W", 0.01, "mean positive inertial flap power of one wing (eq. 15-17)"),
    "P_inertial_pitch_wing": ("W", 0.001, "mean positive inertial pitch power of one wing (eq. 15-17)"),
    "P_aero_flap_wing": ("W", 0.01, "mean positive aerodynamic flap power of one wing"),
    "P_aero_pitch_wing": ("W", 0.001, "mean positive aerodynamic pitch power of one wing"),
    "eta_flap": (None, None, "(the variable table's)"),
    "eta_pitch": (None, None, "(the variable table's)"),
}
#: argument names of physics.mass_budget.actuator_loads for each input
_ARG = {"P_inertial_flap_wing": "P_inertial_flap", "P_inertial_pitch_wing": "P_inertial_pitch",
        "P_aero_flap_wing": "P_aero_flap", "P_aero_pitch_wing": "P_aero_pitch"}
_OUT = {"M_peak": ("N*m", "peak actuator torque at the wing root, one wing (inertial (1-eta) + quasi-steady aero peaks)"),
        "P_peak": ("W", "peak actuator mechanical power, one wing (inertial (1-eta) + quasi-steady aero peaks)"),
        "P_shaft": ("W", "mean positive actuator shaft power, one wing: <Xi(p_in)> - eta <Xi(-p_in)> + <Xi(p_aero)>"),
        "P_recovered": ("W", "mean negative inertial power returned by the elastic element, eta <Xi(-p_in)>, one wing")}


class ActuatorLoads(om.ExplicitComponent):
    """Per wing and axis: peak torque and power the actuator must deliver and its mean shaft power,
    from the eq. 3-4/15 time histories with a partially elastic wing (fraction eta of the inertial
    torque carried elastically), see :mod:`marsflap.physics.mass_budget`.

    The inertial peaks are exact for the histories (shape constants from casadi); the aerodynamic peak
    is a quasi-steady estimate from the cycle-mean aerodynamic power (p_aero ~ |phi_dot|^3).  Also the
    vehicle's total shaft power ``P_shaft`` (both wings, both axes) and ``P_recovered``.

    ``kinematics_inputs=True``: the pitch amplitude A (``pitch_amplitude``) and delta of eq. 4 are
    per-node inputs; the pitch-axis shape constants are then computed per design with their exact
    partials (:mod:`marsflap.physics.pitch_factors`), and complex inputs of A and delta are continued to
    first order with them.  The flap constants depend on kappa only (an option).
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("eta_flap", "eta_pitch")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        declare_waveform_options(self.options)
        self.options.declare("samples_per_period", default=ip.SAMPLES_PER_PERIOD, types=int, lower=8,
                             desc="samples per period of the histories the shape constants come from")
        declare_kinematics_option(self.options)

    def setup(self):
        n = self.options["num_nodes"]
        o = self.options
        self._factors = waveform_factors(o["kappa"], o["delta"], o["pitch_amplitude"], o["samples_per_period"])
        for name, (units, val, desc) in _INPUTS.items():
            if name in VARIABLES:                 # units and description from the variable table
                add_input(self, name, n, val)
            else:
                self.add_input(name, val=val * np.ones(n), units=units, desc=desc)
        for base, (units, desc) in _OUT.items():
            for axis in AXES:
                self.add_output(f"{base}_{axis}", val=np.ones(n), units=units, desc=f"{desc}, {axis} axis")
        self.add_output("P_shaft", val=np.ones(n), units="W",
                        desc="mean actuator shaft power of the vehicle (both wings, flap + pitch)")
        self.add_output("P_recovered", val=np.zeros(n), units="W",
                        desc="mean power returned by the elastic elements of the vehicle (both wings, both axes)")
        if o["kinematics_inputs"]:
            add_kinematic_inputs(self, n)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        _, d = self._evaluate(self._shape_inputs_at_options())
        self._wrt = {}
        shape = self._shape_partials(self._shape_inputs_at_options()) if self.options["kinematics_inputs"] else {}
        for out, dd in d.items():
            wrt = [k for k in _INPUTS if _ARG.get(k, k) in dd] + (list(SHAPE_PARAMS) if out in shape else [])
            self._wrt[out] = wrt
            self.declare_partials(out, wrt, rows=ar, cols=ar)

    def _shape_inputs_at_options(self):
        n = self.options["num_nodes"]
        return {**{k: np.ones(n) for k in _INPUTS}, "delta": np.full(n, self.options["delta"]),
                "pitch_amplitude": np.full(n, self.options["pitch_amplitude"])}

    def _factors_at(self, inputs):
        """The shape constants: the options' (flap; pitch without kinematics_inputs), per design from the
        inputs A and delta (pitch, kinematics_inputs), with the pitch constants' partials (or None)."""
        if not self.options["kinematics_inputs"]:
            return self._factors, None
        vals, d = pitch_factors(np.real(inputs["delta"]), np.real(inputs["pitch_amplitude"]),
                                self.options["samples_per_period"])
        return {"flap": self._factors["flap"], "pitch": vals}, d

    def _shape_partials(self, inputs):
        """{output: {delta, pitch_amplitude: (n,)}} through the pitch constants (kinematics_inputs)."""
        factors, d = self._factors_at(inputs)
        r = {k: np.real(inputs[k]) for k in ("m_w", "c_root", "f", "P_aero_pitch_wing", "eta_pitch")}
        return pitch_shape_partials(r["m_w"], r["c_root"], r["f"], r["P_aero_pitch_wing"], r["eta_pitch"],
                                    factors["pitch"], d)

    def _evaluate(self, inputs):
        args = {_ARG.get(k, k): inputs[k] for k in _INPUTS}
        return actuator_loads(**args, factors=self._factors_at(inputs)[0])

    def _check(self, inputs):
        err = om.AnalysisError
        for name in ("m_w", "R", "c_root", "f", "Phi"):
            check_range(name, inputs[name], 0.0, None, low_inclusive=False, error=err, units=_INPUTS[name][0])
        for name in ("P_inertial_flap_wing", "P_inertial_pitch_wing", "P_aero_flap_wing", "P_aero_pitch_wing"):
            check_range(name, inputs[name], 0.0, None, error=err, units="W")
        check_entering(self, inputs)

    def compute(self, inputs, outputs):
        self._check(inputs)
        vals, _ = self._evaluate(inputs)
        if self.options["kinematics_inputs"] and any(np.iscomplexobj(inputs[p]) for p in SHAPE_PARAMS):
            for out, dd in self._shape_partials(inputs).items():   # complex step: first order, exact partials
                vals[out] = vals[out] + 1j * sum(dd[p] * np.imag(inputs[p]) for p in SHAPE_PARAMS)
        for k, v in vals.items():
            outputs[k] = v

    def compute_partials(self, inputs, partials):
        _, d = self._evaluate(inputs)
        shape = self._shape_partials(inputs) if self.options["kinematics_inputs"] else {}
        for out, dd in d.items():
            for k in self._wrt[out]:
                partials[out, k] = shape[out][k] if k in SHAPE_PARAMS else dd[_ARG.get(k, k)]

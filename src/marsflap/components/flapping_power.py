"""Mean positive flapping power of a two-winged vehicle (Pohly et al. 2021, eq. 15-19)."""

import numpy as np
import openmdao.api as om

from ..physics import inertial_power as ip
from ..physics import moment_harmonics as mh
from ..physics.power import (POWER_MODELS, flapping_power, flapping_power_dependencies,
                             flapping_power_eq18, flapping_power_eq18_dependencies)
from ..physics.validation import check_range
from ..variables import VARIABLES, add_input, add_output, check_entering
from .kinematic_inputs import declare_kinematics_option
from .waveform_options import declare_waveform_options

#: per-wing base quantities: name -> description
_BASE = {
    "P_inertial_flap_wing": "mean positive inertial flap power of one wing, <Xi(phi_dot I_phi phi_ddot)> (eq. 15-17; rigid-body: <Xi(phi_dot Q_phi)>)",
    "P_inertial_pitch_wing": "mean positive inertial pitch power of one wing, <Xi(alpha_dot I_alpha alpha_ddot)> (eq. 15-17; rigid-body: <Xi(alpha_dot Q_alpha)>)",
    "P_aero_flap_wing": "mean positive aerodynamic flap power of one wing, CP_aero_flap 0.5 rho U_ref^3 S (eq. 15-17)",
    "P_aero_pitch_wing": "mean positive aerodynamic pitch power of one wing, CP_aero_pitch 0.5 rho U_ref^3 S (eq. 15-17)",
}

#: vehicle outputs (those of physics.power.vehicle_power): name -> (units, description)
_VEHICLE = {
    "P_inertial_flap": ("W", "inertial flap power, both wings"),
    "P_inertial_pitch": ("W", "inertial pitch power, both wings"),
    "P_aero_flap": ("W", "aerodynamic flap power, both wings"),
    "P_aero_pitch": ("W", "aerodynamic pitch power, both wings"),
    "P_inertial": ("W", "inertial power (flap + pitch), both wings"),
    "P_aero": ("W", "aerodynamic power (flap + pitch), both wings"),
    "P_total": ("W", "eq. 18: the sum of the four positive parts"),
    "P_flexible": ("W", "mean power of the idealised flexible-wing vehicle (no inertial power, section 3.4)"),
    "P_specific": ("W/kg", "specific power P_total/m of the rigid wing, eq. 19"),
    "P_flexible_specific": ("W/kg", "specific power P_flexible/m of the idealised flexible wing, eq. 19"),
}

#: outputs added by power_model='eq16-18': name -> (units, description)
_EQ18 = {
    "P_flap_wing": ("W", "mean positive flap power of one wing, <Xi(phi_dot (M_in,phi - M_aero,phi))> (eq. 15-17 on "
                         "the summed axis power)"),
    "P_pitch_wing": ("W", "mean positive pitch power of one wing, <Xi(alpha_dot (M_in,alpha - M_aero,alpha))> "
                          "(eq. 15-17 on the summed axis power)"),
    "P_total_upper_bound": ("W", "the four positive parts summed (power_model='upper-bound') on the same histories, "
                                 "both wings"),
}
#: descriptions that change under power_model='eq16-18'
_EQ18_DESC = {
    "P_aero_flap_wing": "mean positive aerodynamic flap power of one wing, <Xi(-phi_dot M_aero,phi)> from the "
                        "moment series (the flexible wing's flap power)",
    "P_aero_pitch_wing": "mean positive aerodynamic pitch power of one wing, <Xi(-alpha_dot M_aero,alpha)> from the "
                         "moment series (the flexible wing's pitch power)",
    "P_total": "eq. 16-18: the positive part of each axis' summed (inertial + aerodynamic) power",
}

#: the waveform parameters, options or (waveform_inputs=True) inputs, named as physics.power.flapping_power's
_WAVEFORM = ("kappa", "delta", "pitch_amplitude")
#: the other inputs of physics.power.flapping_power
_INPUTS = ("mass", "wing_mass_fraction", "f", "Phi", "R", "c_root", "rho", "U_ref", "S", "CP_aero_flap",
           "CP_aero_pitch")
#: multiplicative error factors on the aerodynamic power of each axis: factor input -> the input it scales
#: under each power model ('upper-bound': the cycle-mean C_P; 'eq16-18': the aerodynamic moment series)
AERO_FACTORS = {"CP_aero_flap_factor": {"upper-bound": "CP_aero_flap", "eq16-18": "CM_flap_harmonics"},
                "CP_aero_pitch_factor": {"upper-bound": "CP_aero_pitch", "eq16-18": "CM_pitch_harmonics"}}
#: the inputs of physics.power.flapping_power_eq18 (power_model='eq16-18')
_INPUTS_EQ18 = ("mass", "wing_mass_fraction", "f", "Phi", "R", "c_root", "rho", "U_ref", "S", "c",
                "CM_flap_harmonics", "CM_pitch_harmonics")


class FlappingPower(om.ExplicitComponent):
    """Inertial and aerodynamic, flap and pitch power of a two-winged flapping vehicle, rigid and
    idealised flexible, per wing and for the vehicle (Pohly et al. 2021, section 3.4).

    Every value and partial comes from :func:`marsflap.physics.power.flapping_power`; this component
    checks the inputs and wires it:

    * eq. 15 inertial terms with I_phi = m_w R^2/4, I_alpha = m_w c_root^2/4 and the waveforms of
      eq. 3-4; positive part per axis (eq. 16-17); cycle mean over two periods (eq. 2), by
      :mod:`marsflap.physics.inertial_power`, whose casadi AD gives the partials.
    * aerodynamic terms from the cycle-mean positive power coefficients (the surrogate of
      :class:`~marsflap.components.aero_power_coefficients.AeroPowerCoefficients` or NS moments):
      <Xi(p_aero)> = C_P 0.5 rho U_ref^3 S per wing and axis.
    * eq. 18 total (the four positive parts summed, see :mod:`marsflap.physics.power`), the idealised
      flexible wing (aerodynamic power only), eq. 19 specific power P/m.
    * m_w = wing_mass_fraction m / 2 per wing; the fraction (0.027 by default) is for both wings.

    ``inertia``: ``'paper'`` (default) uses the paper's I_phi, I_alpha (eq. 15 as printed);
    ``'rigid-body'`` the rigid-body Lagrangian of the same lamina, with the chordwise offset of its
    mass centre from the pitch axis, the flap-pitch product of inertia and the coupling terms of the
    moments (derivation in :mod:`marsflap.physics.inertial_power`).  Under 'rigid-body' both
    inertial powers depend on both axes' kinematics, and the partials say so.

    ``power_model``: ``'upper-bound'`` (default) sums the four positive parts above, an upper bound of
    eq. 16-18 since Xi(a + b) <= Xi(a) + Xi(b); ``'eq16-18'`` takes the positive part of each axis'
    summed power, inertial + aerodynamic moment times angular rate, from the Fourier series of the
    aerodynamic moment coefficients (inputs ``CM_flap_harmonics``, ``CM_pitch_harmonics`` (n, 2 H + 1),
    H = ``n_harmonics``, on 0.5 rho U_ref^2 S c with ``c`` the mean chord;
    :mod:`marsflap.physics.axis_power`, evaluated in bulk with numpy and exact analytic partials; the
    partials with respect to kappa, delta, A only with ``waveform_inputs=True``): ``P_total`` is then
    eq. 18, ``P_total_upper_bound`` the four-term sum on the same histories, and the aerodynamic terms
    (the flexible wing) come from the same histories instead of ``CP_aero_*`` (which are not inputs then).

    The waveform parameters kappa, delta, A are options (the paper's values by default), or inputs
    with ``waveform_inputs=True`` (with their exact partials as well); ``kinematics_inputs=True`` makes
    only delta and A (``pitch_amplitude``) inputs, as the vehicle's option of the same name does
    (issue 22), kappa staying an option.

    ``CP_aero_flap_factor``, ``CP_aero_pitch_factor`` (default 1: the surrogate's values) multiply the
    aerodynamic input of each axis, ``CP_aero_*`` or, with 'eq16-18', the moment series
    ``CM_*_harmonics``: either way the aerodynamic power of that axis, <Xi(-rate M_aero)>, scales by the
    factor (it is homogeneous of degree one in a positive factor), which is how an error of C_P is
    stated.  With 'eq16-18' the factor also enters the summed axis power, so its effect on ``P_total``
    is not a plain scaling.  :mod:`marsflap.explore.uncertainty` differentiates the design with
    respect to them to propagate the data's stated C_P accuracy and the ensemble spread; their
    partials follow from those of the scaled input by the chain rule.

    Complex step: casadi is real-valued; under complex step the inertial terms are continued to
    first order with their exact casadi Jacobian (P(x + ih) = P(x) + i h P'(x) + O(h^2)), so the
    component takes part in complex-step total-derivative checks.
    """

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        declare_waveform_options(self.options)
        self.options.declare("waveform_inputs", default=False, types=bool,
                             desc="make kappa, delta, pitch_amplitude inputs instead of options")
        declare_kinematics_option(self.options)
        self.options.declare("samples_per_period", default=ip.SAMPLES_PER_PERIOD, types=int, lower=8,
                             desc="time samples per period of the cycle means (see inertial_power)")
        self.options.declare("inertia", default="paper", values=ip.INERTIA_MODELS,
                             desc="inertial power model: 'paper' (I_phi = m_w R^2/4, I_alpha = m_w c_root^2/4) "
                                  "or 'rigid-body' (Lagrangian with product of inertia and coupling)")
        self.options.declare("power_model", default="upper-bound", values=POWER_MODELS,
                             desc="'upper-bound': the four positive parts summed; 'eq16-18': the positive part of "
                                  "each axis' summed power from phase-resolved aerodynamic moments")
        self.options.declare("n_harmonics", default=mh.N_HARMONICS_DEFAULT, types=int, lower=0,
                             desc="harmonics of the aerodynamic moment series (power_model='eq16-18')")

    def setup(self):
        n = self.options["num_nodes"]
        o = self.options
        ip.check_parameters(ValueError, kappa=o["kappa"], delta=o["delta"], A=o["pitch_amplitude"])
        if o["samples_per_period"] % 4:
            raise ValueError(f"samples_per_period = {o['samples_per_period']} must be a multiple of 4 "
                             "(quarter-period grid points keep the positive set fixed)")
        v = np.ones(n)
        add_input(self, "mass", n)
        add_input(self, "wing_mass_fraction", n)      # section 3.4: 2.7 %
        for name, val in (("f", 30.0), ("Phi", 0.6), ("R", 0.2), ("c_root", 0.07), ("rho", 0.0174), ("U_ref", 12.0),
                          ("S", 0.014)):
            add_input(self, name, n, val)
        eq18 = o["power_model"] == "eq16-18"
        if eq18:
            nc = mh.n_coefficients(o["n_harmonics"])
            add_input(self, "c", n, 0.07)             # the moment coefficients' length
            for axis in ("flap", "pitch"):
                self.add_input(f"CM_{axis}_harmonics", val=np.zeros((n, nc)), units=None,
                               desc=f"Fourier coefficients [a0, a1..aH, b1..bH] over the phase t f of the aerodynamic "
                                    f"{axis} moment of one wing on 0.5 rho U_ref^2 S c (air on wing)")
        else:
            self.add_input("CP_aero_flap", val=1.0 * v, units=None,
                           desc="mean positive aerodynamic flap power of one wing on 0.5 rho U_ref^3 S")
            self.add_input("CP_aero_pitch", val=0.1 * v, units=None,
                           desc="mean positive aerodynamic pitch power of one wing on 0.5 rho U_ref^3 S")
        for name, scaled in AERO_FACTORS.items():
            self.add_input(name, val=v, units=None,
                           desc=f"multiplicative error factor on the aerodynamic {name.split('_')[2]} power "
                                f"(scales {scaled[o['power_model']]}; 1: the surrogate's value; see "
                                "marsflap.explore.uncertainty)")
        if "kappa" in self._wave_inputs():
            self.add_input("kappa", val=o["kappa"] * v, units=None, desc="flap waveform shape of eq. 3")
        for name in ("delta", "pitch_amplitude"):       # the variable table's, valued as the options
            if name in self._wave_inputs():
                add_input(self, name, n, o[name])
        self.add_output("m_w", val=1e-4 * v, units="kg", desc="mass of one wing")
        extra = _EQ18 if eq18 else {}
        for name, desc in _BASE.items():
            self.add_output(name, val=v, units="W", desc=_EQ18_DESC.get(name, desc) if eq18 else desc)
        for name, (units, desc) in {**_VEHICLE, **extra}.items():
            # specific powers are ~ 100 W/kg: res_ref puts their residual on the scale of the others' (W),
            # so a Newton solve around them (MissionSizing's) is not held up by their round-off
            res_ref = 100.0 if units == "W/kg" else 1.0
            if name == "P_total":                       # the table's description, the power model's form
                add_output(self, name, n, 1.0, desc_suffix=_EQ18_DESC[name] if eq18 else desc, res_ref=res_ref)
            elif name in VARIABLES:
                add_output(self, name, n, 1.0, res_ref=res_ref)
            else:
                self.add_output(name, val=v, units=units, desc=_EQ18_DESC.get(name, desc) if eq18 else desc,
                                res_ref=res_ref)

    def setup_partials(self):
        o = self.options
        n = o["num_nodes"]
        ar = np.arange(n)
        eq18 = o["power_model"] == "eq16-18"
        inputs = set(_INPUTS_EQ18 if eq18 else _INPUTS) | set(self._wave_inputs())
        deps = (flapping_power_eq18_dependencies if eq18 else flapping_power_dependencies)(o["inertia"])
        #: output -> inputs of its declared partials (the physics function's sparsity)
        self._wrt = {out: [x for x in wrt if x in inputs] for out, wrt in deps.items()}
        for factor, scaled in AERO_FACTORS.items():       # a factor moves what its scaled input moves
            for wrt in self._wrt.values():
                if scaled[o["power_model"]] in wrt:
                    wrt.append(factor)
        nc = mh.n_coefficients(o["n_harmonics"])
        for out, wrt in self._wrt.items():
            for x in wrt:
                if x.endswith("_harmonics"):            # (n, nc) input: one row of nc entries per node
                    self.declare_partials(out, x, rows=np.repeat(ar, nc), cols=np.arange(n * nc))
                else:
                    self.declare_partials(out, x, rows=ar, cols=ar)

    def _wave_inputs(self):
        """The waveform parameters that are inputs: all three (waveform_inputs), delta and A
        (kinematics_inputs) or none."""
        if self.options["waveform_inputs"]:
            return _WAVEFORM
        return ("delta", "pitch_amplitude") if self.options["kinematics_inputs"] else ()

    # -- physics ------------------------------------------------------------------------------------
    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("mass", "wing_mass_fraction")

    def _check(self, inputs):
        err = om.AnalysisError
        for name in AERO_FACTORS:
            check_range(name, inputs[name], 0.0, None, low_inclusive=False, error=err)
        check_entering(self, inputs)
        for name, units in (("rho", "kg/m**3"), ("U_ref", "m/s"), ("S", "m**2")):
            check_range(name, inputs[name], 0.0, None, low_inclusive=False, error=err, units=units)
        if self.options["power_model"] == "eq16-18":
            check_range("c", inputs["c"], 0.0, None, low_inclusive=False, error=err, units="m")
            for name in ("CM_flap_harmonics", "CM_pitch_harmonics"):
                check_range(name, inputs[name], error=err)
            return
        for name in ("CP_aero_flap", "CP_aero_pitch"):
            check_range(name, inputs[name], 0.0, None, error=err)

    def _evaluate(self, inputs, partials, partials_out=None):
        """Values (and partials) of :func:`marsflap.physics.power.flapping_power` at the inputs (eq. 16-18:
        the partials into ``partials_out`` where given)."""
        self._check(inputs)
        o = self.options
        wave_inputs = self._wave_inputs()
        wave = {k: (inputs[k] if k in wave_inputs else np.full(o["num_nodes"], o[k])) for k in _WAVEFORM}
        args = {k: inputs[k] for k in (_INPUTS_EQ18 if o["power_model"] == "eq16-18" else _INPUTS)}
        for factor, scaled in AERO_FACTORS.items():
            x = scaled[o["power_model"]]
            args[x] = args[x] * (inputs[factor][:, None] if args[x].ndim == 2 else inputs[factor])
        if o["power_model"] == "eq16-18":
            return flapping_power_eq18(**args, **wave,
                                       samples_per_period=o["samples_per_period"], inertia=o["inertia"],
                                       partials=partials, shape_partials=bool(wave_inputs),
                                       error=om.AnalysisError, partials_out=partials_out)
        return flapping_power(**args, **wave, samples_per_period=o["samples_per_period"],
                              inertia=o["inertia"], partials=partials, error=om.AnalysisError)

    def compute(self, inputs, outputs):
        values, _ = self._evaluate(inputs, partials=False)
        for name, val in values.items():
            outputs[name] = val
        total = np.real(outputs["P_total"])
        if np.any(~(total > 0.0)):
            i = int(np.flatnonzero(~(total > 0.0))[0])
            raise om.AnalysisError(f"{self.pathname}: P_total = {total[i]:g} W (node {i}) must be > 0 "
                                   f"(f = {np.real(inputs['f'][i]):g} Hz)")

    def compute_partials(self, inputs, partials):
        pm = self.options["power_model"]
        views = self._jacobian_views(partials) if pm == "eq16-18" else None
        _, d = self._evaluate(inputs, partials=True, partials_out=views)
        scaled_by = {scaled[pm]: factor for factor, scaled in AERO_FACTORS.items()}
        for out, wrt in self._wrt.items():
            # the factors first: their partials need those of the scaled inputs before these are scaled in place
            for x in sorted(wrt, key=lambda name: name not in AERO_FACTORS):
                if x in AERO_FACTORS:         # d/d factor = d/d(scaled input) . scaled input (chain rule)
                    x0 = AERO_FACTORS[x][pm]
                    dx = np.asarray(d[out][x0])
                    partials[out, x] = np.sum(dx * inputs[x0], axis=-1) if dx.ndim == 2 else dx * inputs[x0]
                    continue
                dx = d[out][x]
                written = views is not None and dx is views.get(out, {}).get(x)
                if x in scaled_by:            # the physics saw x * factor
                    f = inputs[scaled_by[x]]
                    f = f[:, None] if np.ndim(dx) == 2 else f
                    if written:
                        np.multiply(dx, f, out=dx)
                    else:
                        partials[out, x] = np.ravel(dx * f)
                elif not written:
                    partials[out, x] = np.ravel(dx)

    def _jacobian_views(self, partials):
        """{output: {input: the Jacobian's own array of that sub-Jacobian, shaped as the physics' partial}}:
        the eq. 16-18 partials are written there in place (a repeated linearisation then touches no fresh
        memory, see :func:`marsflap.physics.power.flapping_power_eq18`); a sub-Jacobian that the Jacobian
        does not hand out as a plain array of the declared size is left to the copy."""
        n = self.options["num_nodes"]
        nc = mh.n_coefficients(self.options["n_harmonics"])
        views = {}
        for out, wrt in self._wrt.items():
            for x in wrt:
                if x in AERO_FACTORS:
                    continue
                shape = (n, nc) if x.endswith("_harmonics") else (n,)
                target = partials[out, x]
                if isinstance(target, np.ndarray) and target.size == np.prod(shape) and target.flags.c_contiguous:
                    views.setdefault(out, {})[x] = target.reshape(shape)
        return views

"""From (mass, AR, k) to wing size, kinematics, power and endurance in one model (Pohly et al. 2021,
section 2.4.2 and 3.4).

Data flow (vectorised over ``num_nodes`` designs)::

    HoverSizing (eq. 1, 8-14, Newton loop on Re) -> AeroPowerCoefficients (C_P surrogates)
    -> FlappingPower (eq. 15-19) -> BatteryEndurance (eq. 21)
    HoverSizing -> LocalMach (cycle-maximum Mach number over the wing, beyond eq. 8)
"""

import numpy as np
import openmdao.api as om

from ..components.aero_moment_harmonics import AeroMomentHarmonics
from ..components.aero_power_coefficients import AeroPowerCoefficients
from ..components.battery_endurance import BatteryEndurance
from ..components.flapping_power import FlappingPower
from ..components.local_mach import LocalMach
from ..physics import inertial_power as ip
from ..physics.power import POWER_MODEL_DEFAULT, POWER_MODELS
from ..surrogate.registry import DEFAULT_MODEL, missing_output_message
from ..variables import VARIABLES, report_keys
from .hover_sizing import (HoverSizing, declare_sizing_options, kinematic_promotes, kinematics_options,
                           set_kinematic_defaults)
from ..components.kinematic_inputs import declare_kinematics_option
from ..components.waveform_options import declare_waveform_options

#: where the aerodynamic power coefficients come from
AERO_POWER_SOURCES = ("surrogate", "input")


class HoverVehicle(om.Group):
    """Size a two-winged flapping vehicle to hover and compute its power and endurance.

    Promoted inputs: ``mass`` (kg), ``aspect_ratio``, ``reduced_frequency``, ``mach_max``,
    ``wing_mass_fraction`` (0.027), ``battery_fraction`` (0.5), ``specific_energy`` (500 kJ/kg),
    ``efficiency`` (1); ``altitude`` for atmosphere presets that use it; with
    ``aero_power_source='input'`` also ``CP_aero_flap`` and ``CP_aero_pitch`` (normalised by
    0.5 rho U_ref^3 S like ``CP_aero_flap_NS`` of the Navier-Stokes verification, which can feed them).
    Promoted outputs: everything of :class:`~marsflap.groups.hover_sizing.HoverSizing`, the
    aerodynamic power coefficients ``CP_aero_flap``, ``CP_aero_pitch`` (and ``*_std``,
    ``aero_out_of_domain``), every output of :class:`~marsflap.components.flapping_power.FlappingPower`
    (``P_total``, ``P_flexible``, ``P_specific``, the four components per wing and vehicle...) and of
    :class:`~marsflap.components.battery_endurance.BatteryEndurance` (``flight_time``,
    ``flight_time_flexible``, ``payload``, ``battery_mass``), and ``local_mach_max``, the cycle-maximum
    Mach number of any wing point from flap and pitch motion together
    (:class:`~marsflap.components.local_mach.LocalMach`; eq. 8 bounds only the tip's flap speed).

    Option ``power_model``: 'eq16-18' (the positive part of each axis' summed inertial + aerodynamic
    power, eq. 15-18, from the phase-resolved aerodynamic moments of
    :class:`~marsflap.components.aero_moment_harmonics.AeroMomentHarmonics`, whose model is
    ``phase_surrogate`` (default: ``power_surrogate`` or ``surrogate``); it must hold a phase model, e.g.
    'navier-stokes-v3' or 'quasi-steady' (low fidelity)) or 'upper-bound' (the four positive parts summed,
    C_P from the power networks).  None (the default) is :data:`marsflap.physics.power.POWER_MODEL_DEFAULT`,
    or 'upper-bound' with ``aero_power_source='input'``.  With 'eq16-18' the aerodynamic (flexible-wing)
    powers come from the same histories, ``P_total_upper_bound`` is output beside ``P_total`` and
    ``aero_out_of_domain`` is the phase model's domain flag.

    Option ``inertia``: 'paper' (default) or 'rigid-body' inertial power, see
    :class:`~marsflap.components.flapping_power.FlappingPower`.  Option ``endurance=False`` leaves out
    BatteryEndurance (and its inputs ``battery_fraction``, ``specific_energy``, ``efficiency``), for a
    model whose battery is sized elsewhere (:class:`~marsflap.groups.mission_sizing.MissionSizing`).

    Option ``kinematics_inputs=True`` (issue 22): the pitch amplitude ``pitch_amplitude`` (A of eq. 4,
    rad, default the paper's 45 deg) and the rotation shape ``delta`` (default 2) are per-node promoted
    inputs, connected to every component that uses them: the surrogates (<CL>, C_P or the phase model;
    a network that takes them is fed them, a three-input one refuses any other value than the paper's),
    FlappingPower (inertial and, with 'eq16-18', aerodynamic power from the histories of eq. 4) and
    LocalMach, all with exact partials, so that A and delta can be design variables.  Without it the
    options ``kappa``, ``delta``, ``pitch_amplitude`` fix the waveform (the per-shape fast path of the
    power model), and a three-input surrogate accepts only the paper's values of them.
    """

    def initialize(self):
        declare_sizing_options(self.options)
        declare_waveform_options(self.options)
        declare_kinematics_option(self.options)
        self.options.declare("samples_per_period", default=ip.SAMPLES_PER_PERIOD, types=int,
                             desc="time samples per period of the power means")
        self.options.declare("aero_power_source", default="surrogate", values=AERO_POWER_SOURCES,
                             desc="'surrogate': C_P from AeroPowerCoefficients; 'input': CP_aero_flap and "
                                  "CP_aero_pitch are inputs (e.g. connected from a Navier-Stokes verification)")
        self.options.declare("power_surrogate", default=None, types=str, allow_none=True,
                             desc="model of the aerodynamic power coefficients (a shipped name or a directory); "
                                  "None: the same as 'surrogate'")
        self.options.declare("inertia", default="paper", values=ip.INERTIA_MODELS,
                             desc="inertial power model of FlappingPower: 'paper' or 'rigid-body'")
        self.options.declare("power_model", default=None, values=POWER_MODELS, allow_none=True,
                             desc="'upper-bound': four positive parts summed; 'eq16-18': positive part per axis of "
                                  "the summed power from phase-resolved aerodynamic moments; None: "
                                  f"'{POWER_MODEL_DEFAULT}', or 'upper-bound' with aero_power_source='input' (cycle-mean "
                                  "C_P inputs carry no phase)")
        self.options.declare("phase_surrogate", default=None, types=str, allow_none=True,
                             desc="model holding the phase-resolved networks (power_model='eq16-18'); None: "
                                  "power_surrogate or surrogate")
        self.options.declare("endurance", default=True, types=bool,
                             desc="include BatteryEndurance (eq. 21 at a battery_fraction); False where an outer "
                                  "mass budget sizes the battery instead (MissionSizing)")

    def power_model(self):
        """The power model in use: the option, or when it is None the default (:data:`POWER_MODEL_DEFAULT`),
        except with ``aero_power_source='input'``, whose cycle-mean C_P allow only 'upper-bound'."""
        o = self.options
        if o["power_model"] is not None:
            return o["power_model"]
        return "upper-bound" if o["aero_power_source"] == "input" else POWER_MODEL_DEFAULT

    def setup(self):
        o = self.options
        n = o["num_nodes"]
        self.add_subsystem("sizing", HoverSizing(num_nodes=n, atmosphere=o["atmosphere"],
                                                 k_convention=o["k_convention"], surrogate=o["surrogate"],
                                                 domain_check=o["domain_check"], maxiter=o["maxiter"],
                                                 **kinematics_options(o)),
                           promotes=["*"])
        kin_in = kinematic_promotes(o)
        power_model = self.power_model()
        eq18 = power_model == "eq16-18"
        n_harmonics = None
        if eq18:
            if o["aero_power_source"] != "surrogate":
                raise ValueError("power_model='eq16-18' needs the phase-resolved moments of a surrogate; "
                                 "aero_power_source='input' gives only cycle means (use power_model='upper-bound')")
            phase_source = o["phase_surrogate"] or o["power_surrogate"] or o["surrogate"]
            n_harmonics = _phase_harmonics(phase_source)
            phase = AeroMomentHarmonics(num_nodes=n, surrogate=phase_source, domain_check=o["domain_check"],
                                        k_convention=o["k_convention"], **kinematics_options(o))
            self.add_subsystem("aero_moment_harmonics", phase,
                               promotes_inputs=["aspect_ratio", "reduced_frequency", "Re"] + kin_in,
                               promotes_outputs=["CL_harmonics", "CM_flap_harmonics", "CM_pitch_harmonics",
                                                 "CL_harmonics_std", "CM_flap_harmonics_std",
                                                 "CM_pitch_harmonics_std", ("out_of_domain", "aero_out_of_domain")])
        elif o["aero_power_source"] == "surrogate":
            cp_model = o["power_surrogate"] or o["surrogate"]
            missing = missing_power_inputs("upper-bound", o["surrogate"], o["power_surrogate"],
                                           needed_by="the power model (HoverVehicle, aero_power_source='surrogate')")
            msg = missing and missing[1]
            if msg:
                raise ValueError(f"{msg}; train it, choose a power_surrogate that has it, or "
                                 f"set aero_power_source='input'")
            self.add_subsystem("aero_power_coefficients",
                               AeroPowerCoefficients(num_nodes=n, surrogate=cp_model,
                                                     domain_check=o["domain_check"],
                                                     k_convention=o["k_convention"], **kinematics_options(o)),
                               promotes_inputs=["aspect_ratio", "reduced_frequency", "Re"] + kin_in,
                               promotes_outputs=["CP_aero_flap", "CP_aero_pitch", "CP_aero_flap_std",
                                                 "CP_aero_pitch_std", ("out_of_domain", "aero_out_of_domain")])
        self.add_subsystem("power", FlappingPower(num_nodes=n, kappa=o["kappa"], delta=o["delta"],
                                                  pitch_amplitude=o["pitch_amplitude"],
                                                  samples_per_period=o["samples_per_period"],
                                                  inertia=o["inertia"], power_model=power_model,
                                                  kinematics_inputs=o["kinematics_inputs"],
                                                  **({"n_harmonics": n_harmonics} if eq18 else {})),
                           promotes=["*"])
        if o["endurance"]:
            self.add_subsystem("endurance", BatteryEndurance(num_nodes=n), promotes=["*"])
        self.add_subsystem("local_mach", LocalMach(num_nodes=n, **kinematics_options(o)), promotes=["*"])
        self.set_input_defaults("mass", np.full(n, VARIABLES["mass"].default), units=VARIABLES["mass"].units)
        set_kinematic_defaults(self, n)


def missing_power_inputs(power_model, surrogate, power_surrogate=None, phase_surrogate=None,
                         needed_by="the power model"):
    """What the models lack for ``power_model`` with aero_power_source='surrogate': None when they
    have it, else (option, message): the option naming the model that lacks it ('power_surrogate' or
    'phase_surrogate') and a one-line message.  'upper-bound' needs the C_P networks of
    ``power_surrogate`` (default ``surrogate``); 'eq16-18' the phase-resolved networks of
    ``phase_surrogate`` (default ``power_surrogate``, then ``surrogate``).  :class:`HoverVehicle`
    raises with it; the command line uses it to size without power instead."""
    from ..surrogate.phase_model import MANIFEST, has_phase_model
    if power_model == "eq16-18":
        name = phase_surrogate or power_surrogate or surrogate
        if has_phase_model(name):
            return None
        return "phase_surrogate", (f"surrogate model {name!r} has no phase-resolved networks ({MANIFEST}), "
                                   "which the power model eq16-18 needs")
    name = power_surrogate or surrogate
    msg = missing_output_message(name, AeroPowerCoefficients.OUTPUTS, needed_by)
    return None if msg is None else ("power_surrogate", msg)


def _phase_harmonics(name):
    """Harmonic order of the phase model of model ``name`` (a clear error when it has none)."""
    from ..surrogate.phase_model import load_phase_model
    missing = missing_power_inputs("eq16-18", name)
    if missing:
        raise ValueError(f"power_model='eq16-18': {missing[1]}; name one that has them with phase_surrogate "
                         f"(--phase-surrogate), e.g. '{DEFAULT_MODEL}' or 'quasi-steady' (low fidelity), "
                         "or use power_model='upper-bound' (--power-model upper-bound)")
    return load_phase_model(name).n_harmonics


#: CLI keys of :func:`power_report`: key -> (promoted variable, units), from the variable table
POWER_REPORT_KEYS = report_keys(("P_inertial", "P_aero", "P_total", "P_specific", "P_flexible", "P_flexible_specific",
                                 "flight_time", "flight_time_flexible", "payload", "battery_fraction",
                                 "local_mach_max"))


def power_report(source, prefix=""):
    """The power and endurance numbers of every design, for the ``marsflap size`` table and ``--json``.

    ``source`` is a run :class:`openmdao.api.Problem` whose model holds a :class:`HoverVehicle`
    (``prefix`` is its path plus a dot, e.g. ``'vehicle.'``, or ``''`` when promoted to the top), or a
    mapping from the promoted names of :data:`POWER_REPORT_KEYS` to values already in those units.
    Returns a list (one per design) of dicts {key: float} with the keys of :data:`POWER_REPORT_KEYS`:
    ``P_inertial_W``, ``P_aero_W``, ``P_total_W``, ``P_specific_W_per_kg``, ``P_flexible_W``,
    ``P_flexible_specific_W_per_kg``, ``flight_time_min``, ``flight_time_flexible_min`` (at the
    design's battery fraction), ``payload_kg``, ``battery_fraction``, ``local_mach_max``.
    """
    cols = {}
    for key, (name, units) in POWER_REPORT_KEYS.items():
        if isinstance(source, om.Problem):
            val = source.get_val(prefix + name, units=units) if units else source.get_val(prefix + name)
        else:
            val = source[name]
        cols[key] = np.atleast_1d(np.real(np.asarray(val, dtype=complex))).astype(float)
    n = max(len(v) for v in cols.values())
    return [{key: float(np.broadcast_to(v, (n,))[i]) for key, v in cols.items()} for i in range(n)]


def inertia_report(prob, prefix=""):
    """The inertial power (both wings, flap + pitch positive parts, W) of every design of a run
    :class:`HoverVehicle` under BOTH inertia models, whichever the model used, from its converged f,
    Phi, R, c_root, m_w (:mod:`marsflap.physics.inertial_power`).  Returns a list of dicts with
    ``P_inertial_paper_W``, ``P_inertial_rigid_body_W`` and ``rigid_body_over_paper``."""
    comp = next(s for s in prob.model.system_iter(recurse=True, typ=FlappingPower) if s.pathname.startswith(prefix))
    o = comp.options
    g = lambda name, units=None: np.real(prob.get_val(prefix + name, units=units))  # noqa: E731
    kin = o["kinematics_inputs"] or o["waveform_inputs"]      # A, delta per node: the inputs' values
    args = dict(f=g("f", "Hz"), Phi=g("Phi", "rad"), R=g("R", "m"), c_root=g("c_root", "m"), m_w=g("m_w", "kg"),
                kappa=g("kappa") if o["waveform_inputs"] else o["kappa"],
                delta=g("delta") if kin else o["delta"], A=g("pitch_amplitude", "rad") if kin else o["pitch_amplitude"],
                samples_per_period=o["samples_per_period"])
    out = {}
    for model in ip.INERTIA_MODELS:
        P_flap, P_pitch = ip.mean_positive_inertial_power(**args, inertia=model)
        out[model] = 2.0 * (P_flap + P_pitch)
    return [{"P_inertial_paper_W": float(p), "P_inertial_rigid_body_W": float(r),
             "rigid_body_over_paper": float(r / p)} for p, r in zip(out["paper"], out["rigid-body"])]

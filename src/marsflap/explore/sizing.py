"""Size one or many designs without writing a Problem: :func:`size_design` builds the sizing loop
(or the whole vehicle) with ``problems.solve_problem``, runs it and returns numpy arrays;
:func:`validate_design_inputs` checks a design before any Problem is built.  ``marsflap size`` and
the run scripts call them; problem scripts import them from :mod:`marsflap.api`.
"""

import numpy as np

from ..groups.hover_vehicle import inertia_report, power_report
from ..problems import newton_iterations, solve_problem
from ..physics.atmosphere import USES_ALTITUDE, check_preset
from ..physics.local_mach import LOCAL_MACH_LIMIT_DEFAULT, check_local_mach_limit
from ..physics.power import POWER_MODEL_DEFAULT, POWER_MODELS
from ..variables import VARIABLES, check_values, report_units


#: outputs of the sizing loop reported by :func:`size_design`: name -> units (the variable table's
#: report units)
SIZING_OUTPUTS = report_units(("Re", "CL", "CL_std", "c", "R", "S", "c_root", "R2", "f", "Phi", "U_ref", "U_tip",
                               "k_actual", "lift", "rho", "mu", "a", "g", "out_of_domain"))


def validate_design_inputs(mass, aspect_ratio, reduced_frequency, mach_max=0.1, atmosphere="mars-paper",
                           k_convention="paper"):
    """Check a design before building a Problem; raises ValueError naming variable, value and range.

    The ranges of the variable table (:data:`marsflap.variables.VARIABLES`): mass in [1 mg, 1 t];
    aspect ratio in (0, 20]; k in (0, 5]; 0 < M_max < 1; and the flapping amplitude of eq. 13 at
    most 90 deg.  :func:`size_design` does not call it: the model checks each range once, where the
    value enters (:func:`marsflap.variables.check_entering`), and the amplitude in Kinematics.
    """
    check_preset(atmosphere)
    check_values(dict(mass=mass, aspect_ratio=aspect_ratio, reduced_frequency=reduced_frequency, mach_max=mach_max))
    check_amplitude(aspect_ratio, reduced_frequency, k_convention)


def check_amplitude(aspect_ratio, reduced_frequency, k_convention="paper"):
    """Raise ValueError where the flapping amplitude of eq. 13 exceeds 90 deg (designs whose AR and k
    are in range; :func:`marsflap.physics.wing.check_flap_amplitude`, which Kinematics calls in a run)."""
    from ..physics.wing import check_flap_amplitude, flap_amplitude
    AR, k = np.broadcast_arrays(np.atleast_1d(np.asarray(aspect_ratio, float)),
                                np.atleast_1d(np.asarray(reduced_frequency, float)))
    ok = VARIABLES["aspect_ratio"].contains(AR) & VARIABLES["reduced_frequency"].contains(k)
    Phi = np.where(ok, flap_amplitude(np.where(ok, k, 1.0), np.where(ok, AR, 1.0), k_convention), 0.0)
    check_flap_amplitude(k, AR, Phi, k_convention)


def size_design(mass, aspect_ratio=4.0, reduced_frequency=0.2, mach_max=0.1, atmosphere="mars-paper",
                altitude=None, k_convention="paper", surrogate="default", domain_check="raise",
                power=False, battery_fraction=0.5, power_surrogate=None, inertia="paper",
                local_mach_limit=LOCAL_MACH_LIMIT_DEFAULT, power_model=POWER_MODEL_DEFAULT, phase_surrogate=None,
                lift_margin=1.0, bands=False, pitch_amplitude=None, delta=None):
    """Size one or many designs (arrays broadcast together); returns a dict of numpy arrays in the
    units of :data:`SIZING_OUTPUTS` plus ``newton_iterations``.  ``mass`` in kg.

    ``altitude`` (m, default 0) only for the atmosphere presets that depend on it (mars-glenn,
    earth-isa); giving one with ``mars-paper`` is an error rather than silently ignored.

    With ``power=True`` the model is the full :class:`~marsflap.groups.hover_vehicle.HoverVehicle`
    and the dict also holds the keys of its ``power_report`` (powers, flight time at
    ``battery_fraction``, payload) as arrays, ``local_mach_max`` (the cycle-maximum Mach number over
    the wing), ``local_mach_exceeded`` (above ``local_mach_limit``, default 0.3, see
    :data:`~marsflap.physics.local_mach.LOCAL_MACH_LIMIT_DEFAULT`) and the inertial power under both
    inertia models (``P_inertial_paper_W``, ``P_inertial_rigid_body_W``); ``inertia`` ('paper' or
    'rigid-body') selects the one the powers and flight time use;
    ``power_surrogate`` names the model of the C_P networks (default: ``surrogate``);
    ``power_model`` is 'upper-bound' (the four positive parts summed) or 'eq16-18' (the positive part of
    each axis' summed power from phase-resolved moments of ``phase_surrogate``, which must hold a phase
    model; the dict then also has ``P_total_upper_bound_W``).

    ``lift_margin`` M (a number >= 1, default 1, or 'band'): the design is sized so that the lift at
    the surrogate's <CL> is M times the weight (the lift requirement multiplied by M; in the model,
    ``CL_factor`` = 1/M in the lift balance, so ``lift`` is the weight share and ``CL`` the surrogate's).
    'band': M = 1/(1 - e_CL) with e_CL the <CL> error of the design sized without margin (data precision
    and ensemble spread, root-sum-square, :mod:`marsflap.explore.uncertainty`): the vehicle then hovers
    with <CL> at the lower end of its band.  The dict has ``lift_margin`` (M per design) and
    ``CL_factor``.

    ``pitch_amplitude`` (A of eq. 4, rad) and ``delta`` (issue 22): None (default) for the paper's 45 deg
    and 2 with the model's fixed-waveform path; a value (broadcast with the designs) builds the model with
    ``kinematics_inputs=True`` and sets them as inputs.  A surrogate whose networks take only (AR, k, Re)
    refuses any value but the paper's (the error names the models that accept others, e.g.
    'quasi-steady-kinematics', low fidelity); the dict then has ``pitch_amplitude`` (deg) and ``delta``.

    ``bands=True`` adds ``bands`` ({key of SIZING_BAND_OUTPUTS / POWER_BAND_OUTPUTS: entry of
    :func:`marsflap.explore.uncertainty.propagate`}, relative half-widths, linearised with analytic
    total derivatives through the Newton loop) and ``band_sources`` (per design, the data precision and
    ensemble spread of each coefficient, :func:`marsflap.explore.uncertainty.error_sources`).
    """
    from . import uncertainty
    margin = uncertainty.check_lift_margin(lift_margin)
    check_preset(atmosphere)
    if altitude is not None and not USES_ALTITUDE[atmosphere]:
        users = ", ".join(p for p, uses in USES_ALTITUDE.items() if uses)
        raise ValueError(f"altitude = {np.ravel(altitude)[0]:g} m is given but atmosphere {atmosphere!r} does not "
                         f"depend on altitude; altitude is allowed only with {users}")
    altitude = 0.0 if altitude is None else altitude
    mass, aspect_ratio, reduced_frequency, mach_max, altitude = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(v, dtype=float)) for v in (mass, aspect_ratio, reduced_frequency, mach_max, altitude)))
    # the ranges and the 90-deg amplitude of eq. 13: checked where each value enters the model
    from ..physics.inertial_power import check_inertia
    check_inertia(inertia)
    local_mach_limit = check_local_mach_limit(local_mach_limit)
    if power_model not in POWER_MODELS:
        raise ValueError(f"power_model = {power_model!r} is unknown; allowed: {', '.join(POWER_MODELS)}")
    n = mass.size
    options = dict(atmosphere=atmosphere, k_convention=k_convention, surrogate=surrogate, domain_check=domain_check)
    inputs = dict(mass=mass, aspect_ratio=aspect_ratio, reduced_frequency=reduced_frequency, mach_max=mach_max)
    kinematics = pitch_amplitude is not None or delta is not None
    if kinematics:
        options["kinematics_inputs"] = True
        inputs["pitch_amplitude"] = np.broadcast_to(VARIABLES["pitch_amplitude"].default if pitch_amplitude is None
                                                    else np.asarray(pitch_amplitude, float), (n,)).copy()
        inputs["delta"] = np.broadcast_to(VARIABLES["delta"].default if delta is None
                                          else np.asarray(delta, float), (n,)).copy()
    if power:
        options.update(power_surrogate=power_surrogate, inertia=inertia, power_model=power_model,
                       phase_surrogate=phase_surrogate)
        inputs["battery_fraction"] = np.broadcast_to(battery_fraction, (n,))
    if atmosphere != "mars-paper":
        inputs["altitude"] = altitude
    model = "vehicle" if power else "sizing"
    if isinstance(margin, str):           # 'band': the <CL> error at the design sized without margin
        prob = solve_problem(model, inputs, n, subsystem="sizing", **options)
        spread = uncertainty.ensemble_spread(prob)
        e_cl = uncertainty.coefficient_errors(uncertainty.stated_precision(surrogate), {"CL": spread["CL"]})["CL"]
        margin = uncertainty.lift_margin_factor("band", e_cl)[0]
    margin, cl_factor = uncertainty.lift_margin_factor(np.broadcast_to(margin, (n,)).astype(float))
    if np.any(margin != 1.0):
        inputs["CL_factor"] = cl_factor
    prob = solve_problem(model, inputs, n, subsystem="sizing", **options)
    out = {k: prob.get_val(k, units=u).copy() for k, u in SIZING_OUTPUTS.items()}
    out.update(mass=mass, aspect_ratio=aspect_ratio, reduced_frequency=reduced_frequency, mach_max=mach_max)
    out["newton_iterations"] = newton_iterations(prob)
    if kinematics:
        out["pitch_amplitude"] = np.degrees(inputs["pitch_amplitude"])
        out["delta"] = inputs["delta"]
    out["lift_margin"], out["CL_factor"] = margin, cl_factor
    if power:
        rows = power_report(prob)
        for key in rows[0]:
            out[key] = np.array([r[key] for r in rows])
        rows = inertia_report(prob)
        for key in ("P_inertial_paper_W", "P_inertial_rigid_body_W"):
            out[key] = np.array([r[key] for r in rows])
        if power_model == "eq16-18":
            out["P_total_upper_bound_W"] = prob.get_val("P_total_upper_bound", units="W").copy()
        out["local_mach_limit"] = local_mach_limit
        out["local_mach_exceeded"] = out["local_mach_max"] > local_mach_limit
    if bands:
        outputs = dict(uncertainty.SIZING_BAND_OUTPUTS, **(uncertainty.POWER_BAND_OUTPUTS if power else {}))
        if power and power_model == "eq16-18":
            outputs["P_total_upper_bound_W"] = ("P_total_upper_bound", "W")
        cp_model = (phase_surrogate or power_surrogate or surrogate) if power_model == "eq16-18" else \
            (power_surrogate or surrogate)
        out["bands"], out["band_sources"] = uncertainty.design_bands(prob, outputs, surrogate,
                                                                     cp_model if power else None)
    return out

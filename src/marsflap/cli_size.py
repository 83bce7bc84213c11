"""``marsflap size``: size one vehicle (:func:`marsflap.explore.sizing.size_design`) and print its
record as JSON (keys :data:`SIZE_KEYS`) or as a table with the bands (:func:`format_table`)."""

import json

from .cli_bands import band_footer, band_text
from .variables import report_keys


#: JSON keys of ``marsflap size --json``: key -> (sizing output, units), from the variable table
SIZE_KEYS = report_keys(("Re", "CL", "CL_std", "R", "c", "c_root", "S", "f", "Phi", "U_ref", "U_tip", "k_actual",
                         "lift", "rho", "mu", "g"))


def size_key_value(res, name, unit):
    """The first design's ``name`` of a :func:`~marsflap.explore.sizing.size_design` result (in the
    units of SIZING_OUTPUTS) in ``unit``, the unit its SIZE_KEYS key names (None: dimensionless)."""
    from .explore.sizing import SIZING_OUTPUTS
    value, have = float(res[name][0]), SIZING_OUTPUTS[name]
    if (have is None) != (unit is None):
        raise ValueError(f"SIZE_KEYS: {name} is {have!r} in size_design but {unit!r} in its JSON key")
    if unit is None or unit == have:
        return value
    import openmdao.api as om
    return float(om.convert_units(value, have, unit))


def _has_power_model():
    try:
        from .groups import hover_vehicle  # noqa: F401  (the power model, when installed)
    except ImportError:
        return False
    return True


#: the domain-check hint of the API (an option) and of the command line (a flag)
DOMAIN_HINT = ("Set domain_check='warn' to accept extrapolation.",
               "Use --domain-check warn to accept extrapolation.")


def _size(args):
    import openmdao.api as om
    from .api import size_design
    from .surrogate.registry import DEFAULT_MODEL, describe, spread_label
    power = _has_power_model()
    power_missing = None
    phase_model_name = args.phase_surrogate or args.power_surrogate or args.surrogate     # eq16-18's moments
    if power:                 # the same check HoverVehicle makes; here it sizes without power instead
        from .groups.hover_vehicle import missing_power_inputs
        missing = missing_power_inputs(args.power_model, args.surrogate, args.power_surrogate, args.phase_surrogate)
        if missing:
            option, power_missing = missing
            flag = "--" + option.replace("_", "-")
            if getattr(args, option):          # the model the user named lacks it: an error
                raise ValueError(f"{flag}: {power_missing}")
            power_missing += (f"; give a model that has them with {flag} (e.g. {DEFAULT_MODEL})"
                              + (" or use --power-model upper-bound" if args.power_model == "eq16-18" else ""))
            power = False
    try:
        res = size_design(args.mass, args.aspect_ratio, args.reduced_frequency, mach_max=args.mach_max,
                          atmosphere=args.atmosphere, altitude=args.altitude, k_convention=args.k_convention,
                          surrogate=args.surrogate, domain_check=args.domain_check, power=power,
                          battery_fraction=args.battery_fraction, power_surrogate=args.power_surrogate,
                          inertia=args.inertia, local_mach_limit=args.local_mach_limit,
                          power_model=args.power_model, phase_surrogate=args.phase_surrogate,
                          lift_margin=args.lift_margin, bands=True, pitch_amplitude=args.pitch_amplitude,
                          delta=args.delta)
    except om.AnalysisError as err:         # the API's option, as the flag that sets it here
        raise om.AnalysisError(str(err).replace(*DOMAIN_HINT)) from err
    record = {"mass_kg": args.mass, "aspect_ratio": args.aspect_ratio, "reduced_frequency": args.reduced_frequency,
              "mach_max": args.mach_max, "atmosphere": args.atmosphere, "k_convention": args.k_convention,
              **kinematics_record(args)}
    if args.altitude is not None:
        record["altitude_m"] = args.altitude
    record.update({key: size_key_value(res, name, unit) for key, (name, unit) in SIZE_KEYS.items()})
    record["weight_N"] = args.mass * record["g_m_s2"]
    record["lift_to_weight"] = 2.0 * record["lift_per_wing_N"] / record["weight_N"]
    if power:
        from .groups.hover_vehicle import POWER_REPORT_KEYS
        record.update({key: float(res[key][0]) for key in POWER_REPORT_KEYS})
        record["inertia"] = args.inertia
        record["power_model"] = args.power_model
        if args.power_model == "eq16-18":
            record["P_total_upper_bound_W"] = float(res["P_total_upper_bound_W"][0])
            from .surrogate.phase_model import load_phase_model
            record["phase_surrogate"] = load_phase_model(phase_model_name).manifest.get("label", phase_model_name)
        record.update({key: float(res[key][0]) for key in ("P_inertial_paper_W", "P_inertial_rigid_body_W")})
        record["local_mach_limit"] = float(res["local_mach_limit"])
        record["local_mach_exceeded"] = bool(res["local_mach_exceeded"][0])
    record["out_of_training_domain"] = bool(res["out_of_domain"][0])
    record["newton_iterations"] = int(res["newton_iterations"])
    record["surrogate"] = describe(args.surrogate)
    record["CL_spread_label"] = spread_label(args.surrogate)
    _size_bands(record, res, args.lift_margin)
    if power_missing:
        record["power_not_computed"] = power_missing
    elif power and args.power_model == "upper-bound":
        from .surrogate.registry import load_ensemble, averaging
        m = load_ensemble(args.power_surrogate or args.surrogate, "CP_aero_flap").manifest
        record["power_surrogate"] = f"{m.get('label', '?')}; means: {averaging(m)}"
    if args.json:
        print(json.dumps(record, indent=2))
    else:
        print(format_table(record))
    return 0


def kinematics_record(args):
    """The pitch amplitude (deg) and delta of eq. 4 the design is sized at: the flags', or the paper's."""
    import math
    from .variables import VARIABLES
    A = VARIABLES["pitch_amplitude"].default if args.pitch_amplitude is None else args.pitch_amplitude
    delta = VARIABLES["delta"].default if args.delta is None else args.delta
    return {"pitch_amplitude_deg": math.degrees(A), "delta": float(delta)}


def _size_bands(record, res, given_margin):
    """Add the lift margin and the bands (:mod:`marsflap.explore.uncertainty`) to a ``size`` record:
    'bands' {JSON key: {low, high, plus_minus, relative, from, contributions, source}}, 'band_errors'
    (data precision and ensemble spread per coefficient), 'band_method', 'lift_margin',
    'lift_to_weight_at_surrogate_CL' (2<L>/W with the surrogate's <CL>, = the margin)."""
    from .explore import uncertainty as u
    sources = res["band_sources"][0]
    bands = {}
    names = {name: key for key, (name, _) in SIZE_KEYS.items()}
    for name, band in res["bands"].items():
        key = names.get(name, name)
        if key in record:
            bands[key] = u.band_record(record[key], band, sources)
    bands["CL"] = u.coefficient_band(record["CL"], sources["CL"])
    record["bands"] = {k: bands[k] for k in sorted(bands, key=lambda k: list(record).index(k))}
    record["band_errors"] = sources
    record["band_method"] = u.METHOD
    M = float(res["lift_margin"][0])
    record["lift_margin"] = {"M": M, "CL_factor": float(res["CL_factor"][0]), "given": given_margin}
    record["lift_to_weight_at_surrogate_CL"] = record["lift_to_weight"] / float(res["CL_factor"][0])


def format_table(record):
    """A readable two-column table of a ``size`` record."""
    from .surrogate.registry import SPREAD_LABELS
    rows = [("vehicle mass", f"{record['mass_kg'] * 1e3:.6g} g"),
            ("aspect ratio AR", f"{record['aspect_ratio']:g}"),
            ("reduced frequency k (input)", f"{record['reduced_frequency']:g}"),
            ("reduced frequency pi f c/U_ref (actual)", f"{record['k_actual']:.4g}"),
            *([("pitch amplitude A, rotation shape delta (eq. 4)",
                f"{record['pitch_amplitude_deg']:.4g} deg, {record['delta']:.4g}")] if "delta" in record else []),
            ("atmosphere", record["atmosphere"]),
            ("Reynolds number Re", f"{record['Re']:.5g}" + _band(record, "Re")),
            ("mean lift coefficient <CL>", f"{record['CL']:.4f}" + _band(record, "CL")),
            (f"<CL> {record.get('CL_spread_label', SPREAD_LABELS['network'])}", f"{record['CL_std']:.1e}"),
            ("wing span R", f"{record['R_m'] * 100:.4g} cm" + _band(record, "R_m", 100, "cm")),
            ("mean chord c", f"{record['c_m'] * 100:.4g} cm" + _band(record, "c_m", 100, "cm")),
            ("wing area S (one wing)", f"{record['S_m2'] * 1e4:.4g} cm^2" + _band(record, "S_m2", 1e4, "cm^2")),
            ("flapping frequency f", f"{record['f_Hz']:.4g} Hz" + _band(record, "f_Hz", 1, "Hz")),
            ("flapping amplitude Phi", f"{record['Phi_deg']:.4g} deg" + _band(record, "Phi_deg", 1, "deg")),
            ("reference speed U_ref", f"{record['U_ref_m_s']:.4g} m/s"),
            ("tip speed U_tip", f"{record['U_tip_m_s']:.4g} m/s"),
            ("lift / weight", f"{record['lift_to_weight']:.6f}"),
            *([("lift / weight at the surrogate's <CL>", f"{record['lift_to_weight_at_surrogate_CL']:.6f}")]
              if record.get("lift_margin", {}).get("M", 1.0) != 1.0 else []),
            ("Newton iterations", f"{record['newton_iterations']}")]
    extra = {"P_inertial_W": ("inertial power (rigid)", "W"), "P_aero_W": ("aerodynamic power", "W"),
             "P_total_W": ("total power (rigid)", "W"), "P_specific_W_per_kg": ("specific power", "W/kg"),
             "P_flexible_W": ("power, idealised flexible wing", "W"),
             "flight_time_min": ("flight time", "min"), "payload_kg": ("payload", "kg")}
    for key, (label, unit) in extra.items():
        if key in record:
            if key == "flight_time_min" and "battery_fraction" in record:
                label = f"{label} (battery fraction {record['battery_fraction']:g})"
            rows.append((label, f"{record[key]:.4g} {unit}" + _band(record, key, 1, unit)))
    if record.get("power_not_computed"):
        rows.append(("power and flight time", "not computed: " + record["power_not_computed"]))
    if "local_mach_max" in record:
        rows.append(("local Mach number, max over wing and cycle", f"{record['local_mach_max']:.4g}"))
        rows.append(("inertial power, paper inertia", f"{record['P_inertial_paper_W']:.4g} W"))
        rows.append(("inertial power, rigid-body inertia", f"{record['P_inertial_rigid_body_W']:.4g} W"))
        rows.append(("inertia model of the powers above", record["inertia"]))
        if record.get("power_model") == "eq16-18":
            rows.append(("power model", "eq. 16-18 per axis (phase-resolved moments: "
                                        f"{record['phase_surrogate']})"))
            rows.append(("total power, four positive parts summed (upper bound)",
                         f"{record['P_total_upper_bound_W']:.4g} W" + _band(record, "P_total_upper_bound_W", 1, "W")))
        elif "power_model" in record:
            rows.append(("power model", "upper bound: the four positive parts summed"))
    if record.get("local_mach_exceeded"):
        rows.append(("WARNING", f"local Mach number {record['local_mach_max']:.3g} exceeds the limit "
                                f"{record['local_mach_limit']:g} (--local-mach-limit): compressibility"))
    if record.get("out_of_training_domain"):
        rows.append(("WARNING", "outside the surrogate's training domain (extrapolated)"))
    if "bands" in record:
        rows += band_footer(record)
    rows.append(("<CL> model", record["surrogate"]))
    if "power_surrogate" in record:
        rows.append(("C_P model", record["power_surrogate"]))
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"{label:<{width}}  {value}" for label, value in rows)


def _band(record, key, scale=1.0, unit=""):
    """The band text of ``record['bands'][key]`` (:func:`band_text`), '' where the record has none."""
    band = (record.get("bands") or {}).get(key)
    return band_text(band, scale, unit) if band else ""

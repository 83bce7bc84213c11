"""The ``marsflap`` command line.

    marsflap size [--mass 10g] [--aspect-ratio 4] [--reduced-frequency 0.2] [--json]
    marsflap train --dataset DATA.csv --out DIR        # retrain networks from any data set
    marsflap dataset quasi-steady --out DIR            # generate the quasi-steady training set
    marsflap ns run CASE_DIR                           # Navier-Stokes verification (OpenFOAM)
    marsflap n2 --out n2.html                          # N2 diagram of the vehicle model
    marsflap mission --payload 5g --flight-time 10min [--optimise] [--json]   # size for a mission

With no arguments, ``marsflap size`` sizes the paper's showcase vehicle (10 g, AR 4, k 0.2).
"""

import argparse
import json
import os
import re
import sys

from .cli_arguments import _fraction, _mach, _positive, parse_frequency, parse_length, parse_mass, parse_time


def parse_lift_margin(text):
    """'1.1' -> 1.1 (a number >= 1), 'band' -> 'band' (:func:`marsflap.explore.uncertainty.lift_margin_factor`)."""
    from .explore.uncertainty import check_lift_margin
    try:
        m = check_lift_margin(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err).replace("lift_margin", "lift-margin")) from None
    return m if isinstance(m, str) else float(m)


LIFT_MARGIN_HELP = ("size so that the lift at the surrogate's <CL> is M times the weight (the lift requirement x M, "
                    "i.e. sized with <CL>/M; M >= 1, default 1), or 'band': M = 1/(1 - e_CL), e_CL the <CL> error "
                    "(data accuracy and ensemble spread, root-sum-square) of the design sized without margin, so "
                    "that the vehicle still hovers at the lower end of the <CL> band")


def _mission(args):
    from .explore.mission import format_budget, mission_report, solve_mission
    from .explore.mission_optimise import minimise_gross_mass, minimise_gross_mass_tip_speed
    from .groups.mission_sizing import InfeasibleMissionError
    from .physics.mass_budget import actuator_class
    from .surrogate.registry import describe
    actuator_class(args.actuator)
    eta_flap = args.eta if args.eta_flap is None else args.eta_flap
    eta_pitch = args.eta if args.eta_pitch is None else args.eta_pitch
    inputs = {"eta_flap": eta_flap, "eta_pitch": eta_pitch}
    if args.avionics_mass is not None:
        inputs["m_avionics"] = args.avionics_mass
    if args.structure_fraction is not None:
        inputs["structure_fraction"] = args.structure_fraction
    for name in ("specific_power", "torque_density", "efficiency"):
        if getattr(args, name) is not None:
            inputs[name] = getattr(args, name)
    margin = getattr(args, "lift_margin", 1.0)
    margin_rec = None
    if margin != 1.0:
        margin_rec, inputs["CL_factor"] = _mission_lift_margin(args, dict(inputs), margin)
    freq = None if args.min_frequency is None and args.max_frequency is None else (args.min_frequency,
                                                                                   args.max_frequency)
    try:
        if args.optimise and args.fixed_mach:
            res = minimise_gross_mass(args.payload, args.flight_time, actuator=args.actuator, mach_max=args.mach_max,
                                      max_span=args.max_span, frequency_range=freq, **inputs)
            res["tip_mach"] = {"mode": "fixed", "limit": args.mach_max, "chosen": res["mach_max"], "solves": 1}
        elif args.optimise:
            res = minimise_gross_mass_tip_speed(args.payload, args.flight_time, actuator=args.actuator,
                                                mach_max=args.mach_max, max_span=args.max_span, frequency_range=freq,
                                                **inputs)
        else:
            solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                          actuator=args.actuator, mach_max=args.mach_max, **inputs)
    except InfeasibleMissionError as err:
        raise InfeasibleMissionError(f"{err}; {_closing_hint(args, inputs)}") from err
    if args.optimise:
        rec = res["report"]
        rec["optimised"] = {"success": res["success"], "iterations": res["iterations"]}
        rec["tip_mach"] = res["tip_mach"]
        rec["M_tip"] = res["mach_max"]
        for b in res["binding"]:
            b["flag"] = LIMIT_FLAGS.get((b["name"], b["side"]))
        # the bands at the optimum (to first order the optimum's own re-optimisation does not move them)
        at = {k: rec[k] for k in ("mach_max",) if k in rec}
        prob = solve_mission(args.payload, args.flight_time, rec["aspect_ratio"], rec["reduced_frequency"],
                             actuator=args.actuator, **inputs, **at)
    else:
        prob = solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                             actuator=args.actuator, mach_max=args.mach_max, **inputs)
        rec = mission_report(prob)
    from .explore.uncertainty import mission_bands
    rec.update(mission_bands(prob, rec))
    rec["lift_margin"] = margin_rec or {"M": 1.0, "CL_factor": 1.0, "given": 1.0}
    rec["actuator"] = args.actuator
    rec["actuator_overrides"] = {n: getattr(args, n) for n in ("specific_power", "torque_density", "efficiency")
                                 if getattr(args, n) is not None}
    rec["surrogate"] = describe()
    if args.json:
        print(json.dumps(rec, indent=2))
    else:
        print(format_budget(rec, args.actuator))
        if args.optimise:
            print("\n".join(f"{a:<22}{b}" for a, b in _tip_mach_rows(rec["tip_mach"]) + _binding_rows(rec["binding"])))
        print("")
        print(format_mission_bands(rec))
    return 0


#: what moves each lever of :func:`marsflap.explore.mission.closing_values`: lever -> (flag, format of its value)
CLOSING_FLAGS = {"specific_power": ("--specific-power", lambda v: f"{v:.3g}"),
                 "torque_density": ("--torque-density", lambda v: f"{v:.3g}"),
                 "flight_time": ("--flight-time", lambda v: f"{v:.3g}s"),
                 "payload": ("--payload", lambda v: f"{v * 1e3:.3g}g")}


def _closing_hint(args, inputs):
    """'it closes with --specific-power 274 (or ...)': the value of each flag that would close a refused
    mission at the --aspect-ratio/--reduced-frequency/--mach-max design, the other inputs as given; or,
    where --optimise had span or frequency limits and the design closes without them, those flags."""
    import numpy as np
    from .explore.mission import closing_values, feasibility_map
    limits = [f for f, v in (("--max-span", args.max_span), ("--min-frequency", args.min_frequency),
                             ("--max-frequency", args.max_frequency)) if v is not None]
    if args.optimise and limits:
        M, _ = feasibility_map([args.payload], [args.flight_time], args.aspect_ratio, args.reduced_frequency,
                               eta=args.eta, actuator=args.actuator, mach_max=args.mach_max, **inputs)
        if np.isfinite(M[0, 0]):
            return (f"binding: {' and '.join(limits)}: without them the mission closes (at AR {args.aspect_ratio:g}, "
                    f"k {args.reduced_frequency:g}, M_max {args.mach_max:g}: {M[0, 0] * 1e3:.4g} g); relax "
                    f"{' or '.join(limits)}")
    vals = closing_values(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                          eta=args.eta, actuator=args.actuator, mach_max=args.mach_max, **inputs)
    found = [f"{CLOSING_FLAGS[k][0]} {CLOSING_FLAGS[k][1](v)}" for k, v in vals.items() if v is not None]
    none = [CLOSING_FLAGS[k][0] for k, v in vals.items() if v is None]
    where = (f"at AR {args.aspect_ratio:g}, k {args.reduced_frequency:g}, M_max {args.mach_max:g}, the other "
             "inputs as given")
    text = (f"the mission closes {where} with any one of: {', '.join(found)}" if found
            else f"no single one of {', '.join(none)} closes it {where}")
    if found and none:
        text += f" ({', '.join(none)} alone cannot)"
    return text


def _mission_lift_margin(args, inputs, margin):
    """({'M', 'CL_factor', 'given'}, CL_factor) of a mission's --lift-margin: a number, or 'band' from the
    <CL> error of the mission sized without margin (at --aspect-ratio/--reduced-frequency)."""
    from .explore.mission import solve_mission
    from .explore import uncertainty
    e_cl = None
    if margin == "band":
        prob = solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                             actuator=args.actuator, **inputs)
        spread = uncertainty.ensemble_spread(prob)
        e_cl = uncertainty.coefficient_errors(uncertainty.stated_accuracy(), {"CL": spread["CL"]})["CL"]
    M, f = uncertainty.lift_margin_factor(margin, e_cl)
    import numpy as np
    M, f = float(np.ravel(M)[0]), float(np.ravel(f)[0])
    return {"M": M, "CL_factor": f, "given": margin}, f


#: the mission numbers shown with their bands: report key -> (label, scale to the shown unit, unit)
MISSION_BAND_ROWS = {"gross_mass_kg": ("gross mass", 1e3, "g"), "battery_kg": ("battery mass", 1e3, "g"),
                     "actuators_kg": ("actuator mass", 1e3, "g"), "R_m": ("wing span R", 100.0, "cm"),
                     "f_Hz": ("flapping frequency f", 1.0, "Hz"), "Phi_deg": ("flapping amplitude Phi", 1.0, "deg"),
                     "Re": ("Reynolds number Re", 1.0, ""), "P_shaft_W": ("shaft power (mean)", 1.0, "W"),
                     "P_electric_W": ("electrical power", 1.0, "W")}


def format_mission_bands(rec):
    """The mission's numbers with their bands (+-), the lift margin and the sources, as text."""
    rows = []
    for key, (label, scale, unit) in MISSION_BAND_ROWS.items():
        if key in rec and key in rec.get("bands", {}):
            u = f" {unit}" if unit else ""
            rows.append((label, f"{rec[key] * scale:.4g}{u}" + band_text(rec["bands"][key], scale, unit)))
    rows += band_footer(rec)
    w = max(len(a) for a, _ in rows)
    return "with bands (+-)\n" + "\n".join(f"{a:<{w}}  {b}" for a, b in rows)


def band_text(band, scale=1.0, unit=""):
    """'  +- 0.96 cm (4.2 %, from <CL>)' for a band of :func:`marsflap.explore.uncertainty.band_record`
    (``scale`` converts its units to the shown ``unit``)."""
    if not band["from"]:
        return "  (exact: no coefficient error moves it)"
    import numpy as np
    u = f" {unit}" if unit else ""
    sig = lambda x: np.format_float_positional(x * scale, precision=2, unique=False, fractional=False,  # noqa: E731
                                               trim="k").rstrip(".")
    src = ", ".join(band["from"])
    if "plus" in band:          # asymmetric band ends (a mission's re-solves)
        if band["plus"] is None or band["minus"] is None:
            return f"  band reaches a mission that does not close (from {src})"
        y = abs(band["high"] - band["plus"]) or 1.0
        return (f"  +{sig(band['plus'])}/-{sig(band['minus'])}{u} (+{100 * band['plus'] / y:.2g} %/"
                f"-{100 * band['minus'] / y:.2g} %, from {src})")
    return f"  +- {sig(band['plus_minus'])}{u} ({100 * band['relative']:.2g} %, from {src})"


def band_footer(rec):
    """Table rows that say how the bands are made, what errors went in and the lift margin used."""
    from .explore.uncertainty import QUANTITIES, source_text
    rows = []
    lm = rec.get("lift_margin")
    if lm is not None:
        M = lm["M"] if isinstance(lm, dict) else lm
        given = lm.get("given") if isinstance(lm, dict) else M
        text = (f"{M:.4g}: the lift at the surrogate's <CL> is {M:.4g} x the weight (sized with <CL>/{M:.4g})"
                if M != 1.0 else "1 (lift = weight at the surrogate's <CL>)")
        if given == "band":
            text += "; 'band': hovers with <CL> at the lower end of its band"
        rows.append(("lift margin (--lift-margin)", text))
    rows.append(("bands (+-)", rec.get("band_method", "")))
    for q, src in (rec.get("band_errors") or {}).items():
        rows.append((f"{QUANTITIES[q][1]} error in the bands", source_text(q, src)))
    return rows


#: the flags that move an active limit of ``marsflap optimise`` / ``mission --optimise``: (name, side) -> flags
LIMIT_FLAGS = {("mach_max", "upper"): "--mach-max", ("mach_max", "lower"): "--max-span or --min-frequency",
               ("R", "upper"): "--max-span", ("f", "lower"): "--min-frequency", ("f", "upper"): "--max-frequency",
               ("local_mach_max", "upper"): "--max-local-mach", ("Re", "upper"): "--re-max",
               ("payload", "lower"): "--payload"}


def _tip_mach_rows(tip):
    """(label, text) rows of the tip Mach number that ``mission --optimise`` chose or held."""
    if tip["mode"] == "fixed":
        return [("tip Mach M_tip", f"{tip['chosen']:.4g} (held at --mach-max: --fixed-mach)")]
    at = tip.get("gross_mass_at_limit_kg")
    rows = [("tip Mach M_tip", f"{tip['chosen']:.4g} (chosen in [{tip['lower']:g}, {tip['limit']:g}], the upper end "
                               f"--mach-max; {tip['solves']} fixed-M solves over AR, k, {tip['wall_s']:.0f} s)")]
    if at is not None and not tip["at_limit"]:
        rows.append(("", f"at M_tip = --mach-max {tip['limit']:g}: {at * 1e3:.4g} g"))
    elif at is None:
        rows.append(("", f"at M_tip = --mach-max {tip['limit']:g} the mission does not close"))
    return rows


def _binding_rows(binding):
    """(label, text) rows of the active limits, each naming the flag that moves it."""
    if not binding:
        return [("binding constraints", "none (interior optimum)")]
    rows = []
    for b in binding:
        flag = LIMIT_FLAGS.get((b["name"], b["side"]))
        unit = f" {b['units']}" if b["units"] else ""
        rows.append(("binding" if not rows else "", f"{b['description']}: {b['name']} = {b['value']:.5g}{unit}"
                     + (f" (moved by {flag})" if flag else "")))
    return rows


def _optimise(args):
    from .explore.optimise import build_design_problem, run_design
    from .surrogate.registry import describe
    objective = args.objective.replace("-", "_")
    if objective == "flight_time" and args.payload is None:
        raise ValueError("--objective flight-time needs --payload (a mass, e.g. 3g)")
    freq = None if args.min_frequency is None and args.max_frequency is None else (args.min_frequency,
                                                                                   args.max_frequency)
    design = build_design_problem(args.mass, objective, payload=args.payload, free_mach=not args.fixed_mach,
                                  flexible=args.flexible, re_max=args.re_max, mach_max=args.mach_max,
                                  driver=args.driver, surrogate=args.surrogate, max_local_mach=args.max_local_mach,
                                  inertia=args.inertia, max_span=args.max_span, frequency_range=freq)
    res = run_design(design)
    res["surrogate"] = describe(args.surrogate)
    res["objective"] = objective
    res["tip_mach"] = "fixed (the paper's equality)" if args.fixed_mach else f"free, <= {args.mach_max:g}"
    for b in res["binding"]:
        b["flag"] = LIMIT_FLAGS.get((b["name"], b["side"]))
    if args.json:
        print(json.dumps(res, indent=2, default=float))
        return 0 if res["success"] else 1
    rows = [("vehicle mass", f"{res['mass_kg'] * 1e3:.6g} g"),
            ("objective", "min specific power" if objective == "specific_power"
             else f"max flight time at payload >= {args.payload * 1e3:.4g} g"),
            ("optimiser", f"{res['driver']}: {'converged' if res['success'] else 'NOT converged: ' + res['message']} "
                          f"({res['iterations']} iterations)"),
            ("tip Mach number M_max", f"{res['mach_max']:.4g} ({res['tip_mach']})"),
            ("aspect ratio AR", f"{res['aspect_ratio']:.4g}"), ("reduced frequency k", f"{res['reduced_frequency']:.4g}"),
            ("Reynolds number Re", f"{res['Re']:.5g}"), ("wing span R", f"{res['R_m'] * 100:.4g} cm"),
            ("flapping frequency f", f"{res['f_Hz']:.4g} Hz"), ("flapping amplitude Phi", f"{res['Phi_deg']:.4g} deg"),
            ("local Mach number, max over wing and cycle", f"{res['local_mach_max']:.4g}"),
            ("total power (rigid)", f"{res['P_total_W']:.4g} W"),
            ("specific power", f"{res['P_specific_W_per_kg']:.4g} W/kg"),
            (f"flight time (battery fraction {res['battery_fraction']:.3g})", f"{res['flight_time_min']:.4g} min")]
    if objective == "flight_time":
        rows.append(("payload", f"{res['payload_kg'] * 1e3:.4g} g"))
    rows += _binding_rows(res["binding"])
    rows.append(("<CL> model", res["surrogate"]))
    width = max(len(r[0]) for r in rows)
    print("\n".join(f"{label:<{width}}  {value}" for label, value in rows))
    return 0 if res["success"] else 1


#: JSON keys of ``marsflap size --json``: key -> (sizing output, units)
SIZE_KEYS = {
    "Re": ("Re", None), "CL": ("CL", None), "CL_std": ("CL_std", None),
    "R_m": ("R", "m"), "c_m": ("c", "m"), "c_root_m": ("c_root", "m"), "S_m2": ("S", "m**2"),
    "f_Hz": ("f", "Hz"), "Phi_deg": ("Phi", "deg"), "U_ref_m_s": ("U_ref", "m/s"),
    "U_tip_m_s": ("U_tip", "m/s"), "k_actual": ("k_actual", None), "lift_per_wing_N": ("lift", "N"),
    "rho_kg_m3": ("rho", "kg/m**3"), "mu_Pa_s": ("mu", "Pa*s"), "g_m_s2": ("g", "m/s**2"),
}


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
    from .surrogate.registry import describe, missing_output_message
    power = _has_power_model()
    power_missing = None
    if power and args.power_model == "upper-bound":   # eq16-18 takes the aerodynamic terms from the phase model
        # a model trained on only some outputs still sizes; the power model says what it lacks
        power_model = args.power_surrogate or args.surrogate
        power_missing = missing_output_message(power_model, ("CP_aero_flap", "CP_aero_pitch"), "the power model")
        if power_missing and args.power_surrogate:
            raise ValueError(f"--power-surrogate: {power_missing}")
        if power_missing:
            power_missing += "; give a model that has them with --power-surrogate (e.g. navier-stokes)"
        power = power_missing is None
    phase = args.phase_surrogate or args.power_surrogate or args.surrogate     # eq16-18's moments
    if power and args.power_model == "eq16-18":       # the phase model must exist
        from .surrogate.phase_model import MANIFEST, has_phase_model
        if not has_phase_model(phase):
            power_missing = (f"surrogate model {phase!r} has no phase-resolved networks ({MANIFEST}), which the "
                             "power model eq16-18 needs")
            if args.phase_surrogate:
                raise ValueError(f"--phase-surrogate: {power_missing}")
            power_missing += ("; give a model that has them with --phase-surrogate (e.g. navier-stokes-v2) or "
                              "use --power-model upper-bound")
            power = False
    try:
        res = size_design(args.mass, args.aspect_ratio, args.reduced_frequency, mach_max=args.mach_max,
                          atmosphere=args.atmosphere, altitude=args.altitude, k_convention=args.k_convention,
                          surrogate=args.surrogate, domain_check=args.domain_check, power=power,
                          battery_fraction=args.battery_fraction, power_surrogate=args.power_surrogate,
                          inertia=args.inertia, local_mach_limit=args.local_mach_limit,
                          power_model=args.power_model, phase_surrogate=args.phase_surrogate,
                          lift_margin=args.lift_margin, bands=True)
    except om.AnalysisError as err:         # the API's option, as the flag that sets it here
        raise om.AnalysisError(str(err).replace(*DOMAIN_HINT)) from err
    record = {"mass_kg": args.mass, "aspect_ratio": args.aspect_ratio, "reduced_frequency": args.reduced_frequency,
              "mach_max": args.mach_max, "atmosphere": args.atmosphere, "k_convention": args.k_convention}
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
            record["phase_surrogate"] = load_phase_model(phase).manifest.get("label", phase)
        record.update({key: float(res[key][0]) for key in ("P_inertial_paper_W", "P_inertial_rigid_body_W")})
        record["local_mach_limit"] = float(res["local_mach_limit"])
        record["local_mach_exceeded"] = bool(res["local_mach_exceeded"][0])
    record["out_of_training_domain"] = bool(res["out_of_domain"][0])
    record["newton_iterations"] = int(res["newton_iterations"])
    record["surrogate"] = describe(args.surrogate)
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


def _size_bands(record, res, given_margin):
    """Add the lift margin and the bands (:mod:`marsflap.explore.uncertainty`) to a ``size`` record:
    'bands' {JSON key: {low, high, plus_minus, relative, from, contributions, source}}, 'band_errors'
    (data accuracy and ensemble spread per coefficient), 'band_method', 'lift_margin',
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
    rows = [("vehicle mass", f"{record['mass_kg'] * 1e3:.6g} g"),
            ("aspect ratio AR", f"{record['aspect_ratio']:g}"),
            ("reduced frequency k (input)", f"{record['reduced_frequency']:g}"),
            ("reduced frequency pi f c/U_ref (actual)", f"{record['k_actual']:.4g}"),
            ("atmosphere", record["atmosphere"]),
            ("Reynolds number Re", f"{record['Re']:.5g}" + _band(record, "Re")),
            ("mean lift coefficient <CL>", f"{record['CL']:.4f}" + _band(record, "CL")),
            ("<CL> ensemble spread (network disagreement)", f"{record['CL_std']:.1e}"),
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


def _train(args):
    from .surrogate.build import train_model
    from .surrogate.dataset import Dataset
    ds = Dataset.load(args.dataset)
    if not ds.split:
        ds.make_split(args.n_test, args.seed)
    outputs = args.outputs.split(",") if args.outputs else None
    metrics = train_model(ds, args.out, outputs=outputs, n_members=args.members, seed=args.seed,
                          adam_steps=args.adam_steps)
    for o, m in metrics.items():
        e = m["test_eq7"]
        print(f"{o}: held-out eq. 7 error max {e['max_percent']:.3g} %, min {e['min_percent']:.3g} %, "
              f"mean {e['mean_percent']:.3g} % over {e['n_cases']} cases")
    print(f"wrote {args.out} (use it with surrogate='{args.out}')")
    return 0


def _dataset(args):
    from .surrogate import quasi_steady_source
    ds = quasi_steady_source.generate(levels=args.levels)
    path = ds.save(args.out)
    print(f"wrote {ds.n_cases} cases ({ds.source['label']}) to {path}")
    return 0


#: set to 1 (or pass ``--debug``) to get the full traceback of an error instead of its one line
DEBUG_ENV = "MARSFLAP_DEBUG"


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line (and whose sub-parsers are the same class)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def one_line(text):
    """``text`` with its line breaks and runs of blanks collapsed: CLI errors are one line."""
    return " ".join(str(text).split())


#: the prefix OpenMDAO puts before a component's error ("'sizing.geometry' <class WingGeometry>:
#: Error calling compute(), "): it names model internals, not what the user gave
_OPENMDAO_PREFIX = re.compile(r"^'[^']*' <class \w+>: Error calling \w+\(\), ")


def error_message(err):
    """The one-line message the CLI prints for a user error."""
    return _OPENMDAO_PREFIX.sub("", one_line(err))


def user_errors():
    """The exception types the CLI reports as one-line errors (exit 2): bad input and files
    (ValueError, OSError: missing or corrupt files, BadZipFile), a missing optional dependency
    (ImportError: the message names the extra to install) and failed analyses (om.AnalysisError)."""
    import zipfile
    import openmdao.api as om
    return (ValueError, OSError, ImportError, zipfile.BadZipFile, om.AnalysisError)


def build_parser():
    from .physics.mass_budget import MISSION_DEFAULTS
    from .physics.power import POWER_MODEL_DEFAULT, POWER_MODELS
    from .surrogate.registry import DEFAULT_MODEL, MODELS
    parser = _Parser(prog="marsflap", description="Size bioinspired flapping-wing vehicles "
                     "to hover on Mars (Pohly et al. 2021) with OpenMDAO.")
    parser.add_argument("--debug", action="store_true",
                        help=f"show the full traceback of an error (or set {DEBUG_ENV}=1)")
    sub = parser.add_subparsers(dest="command")

    size = sub.add_parser("size", help="size a vehicle (default: the paper's 10 g, AR 4, k 0.2)")
    size.add_argument("--mass", type=parse_mass, default=0.01, help="vehicle mass, e.g. 10g or 0.5kg (default 10g)")
    size.add_argument("--aspect-ratio", type=float, default=4.0, help="single-wing aspect ratio (default 4)")
    size.add_argument("--reduced-frequency", type=float, default=0.2, help="reduced frequency k (default 0.2)")
    size.add_argument("--mach-max", type=float, default=0.1, help="wing-tip Mach limit (default 0.1)")
    size.add_argument("--atmosphere", default="mars-paper", help="mars-paper, mars-glenn or earth-isa")
    size.add_argument("--altitude", type=float, default=None,
                      help="altitude in m (mars-glenn, earth-isa; default 0); an error with mars-paper")
    size.add_argument("--k-convention", default="paper", choices=["paper", "consistent"],
                      help="eq. 13 as printed (paper) or consistent with Table 1")
    size.add_argument("--surrogate", default="default",
                      help=f"surrogate model: a registered name ({', '.join(sorted(MODELS))}; default "
                           f"{DEFAULT_MODEL}) or the directory of a model trained with marsflap train")
    size.add_argument("--power-surrogate", default=None,
                      help="model of the aerodynamic power coefficients (default: --surrogate's)")
    size.add_argument("--domain-check", default="raise", choices=["raise", "warn", "ignore"],
                      help="a design whose converged (AR, k, Re) lies outside the surrogate's training domain: "
                           "raise an error (default), warn and extrapolate, or ignore it; the out-of-domain "
                           "flag is reported in every mode")
    size.add_argument("--battery-fraction", type=float, default=0.5,
                      help="battery mass / vehicle mass for the flight time (default 0.5)")
    size.add_argument("--inertia", default="paper",
                      help="inertial power model: paper (I_phi = m_w R^2/4, I_alpha = m_w c_root^2/4, default) "
                           "or rigid-body (Lagrangian with product of inertia)")
    size.add_argument("--power-model", default=POWER_MODEL_DEFAULT, choices=list(POWER_MODELS),
                      help="upper-bound: the four positive parts summed; eq16-18: the positive part of each axis' "
                           "summed power from phase-resolved moments (--phase-surrogate) "
                           f"(default {POWER_MODEL_DEFAULT})")
    size.add_argument("--phase-surrogate", default=None,
                      help="model with phase-resolved networks for --power-model eq16-18 (e.g. quasi-steady)")
    size.add_argument("--local-mach-limit", type=float, default=0.3,
                      help="flag designs whose cycle-maximum Mach number over the wing exceeds this "
                           "(default 0.3, the incompressibility bound)")
    size.add_argument("--lift-margin", type=parse_lift_margin, default=1.0, metavar="M|band", help=LIFT_MARGIN_HELP)
    size.add_argument("--json", action="store_true", help="print one JSON object")
    size.set_defaults(func=_size)

    train = sub.add_parser("train", help="retrain the surrogate networks from a data set (needs torch)")
    train.add_argument("--dataset", required=True, help="data set CSV or JSON (marsflap format)")
    train.add_argument("--out", required=True, help="directory for the trained model")
    train.add_argument("--outputs", default=None, help="comma-separated outputs (default: all it has)")
    train.add_argument("--members", type=int, default=5, help="ensemble size (default 5)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--n-test", type=int, default=25, help="held-out cases if the data set has no split")
    train.add_argument("--adam-steps", type=int, default=1500)
    train.set_defaults(func=_train)

    dataset = sub.add_parser("dataset", help="generate a training data set")
    dataset.add_argument("source", choices=["quasi-steady"])
    dataset.add_argument("--out", required=True)
    dataset.add_argument("--levels", type=int, default=5, help="grid levels per input (default 5: 125 cases)")
    dataset.set_defaults(func=_dataset)

    opt = sub.add_parser("optimise", help="choose AR, k and the tip Mach number of a vehicle of given mass: "
                         "min specific power or max flight time at a payload (SLSQP on analytic totals)")
    opt.add_argument("--mass", type=parse_mass, default=0.01, help="vehicle mass, e.g. 10g or 0.5kg (default 10g)")
    opt.add_argument("--objective", choices=["specific-power", "flight-time"], default="specific-power",
                     help="minimise the specific power <P>/m (eq. 19, default) or maximise the flight time "
                          "(eq. 21) with at least --payload")
    opt.add_argument("--payload", type=parse_mass, default=None, help="required payload for flight-time, e.g. 3g")
    opt.add_argument("--mach-max", type=_mach("mach-max"), default=0.1,
                     help="tip Mach limit (eq. 8; default 0.1, the paper's): the upper bound of the free tip Mach "
                          "number, or its value with --fixed-mach")
    opt.add_argument("--fixed-mach", action="store_true",
                     help="hold the tip Mach number at --mach-max (the paper's equality) instead of choosing it")
    opt.add_argument("--max-span", type=parse_length, default=None,
                     help="packaging limit on the wing span R (one wing, root to tip), e.g. 30cm (default none)")
    opt.add_argument("--min-frequency", type=parse_frequency, default=None,
                     help="lowest allowed flapping frequency, e.g. 5Hz (default none)")
    opt.add_argument("--max-frequency", type=parse_frequency, default=None,
                     help="highest allowed flapping frequency, e.g. 100Hz (default none)")
    opt.add_argument("--max-local-mach", type=_mach("max-local-mach"), default=None,
                     help="limit on the cycle-maximum Mach number over the wing, flap and pitch (default none)")
    opt.add_argument("--re-max", type=_positive("re-max"), default=1e4,
                     help="upper limit of Re (default 10000, the insect regime; the training domain also bounds it)")
    opt.add_argument("--flexible", action="store_true", help="use the idealised flexible-wing power")
    opt.add_argument("--inertia", default="paper", choices=["paper", "rigid-body"], help="inertial power model")
    opt.add_argument("--driver", default="SLSQP", choices=["SLSQP", "IPOPT"],
                     help="ScipyOptimizeDriver SLSQP (default) or IPOPT through casadi")
    opt.add_argument("--surrogate", default="default", help="surrogate model (as for size)")
    opt.add_argument("--json", action="store_true", help="print one JSON object (with the binding constraints)")
    opt.set_defaults(func=_optimise)

    mission = sub.add_parser("mission", help="size the lightest vehicle for a payload and a flight time "
                             "(mass budget closed by a Newton loop around the hover sizing)")
    mission.add_argument("--payload", type=parse_mass, required=True, help="payload mass, e.g. 5g")
    mission.add_argument("--flight-time", type=parse_time, required=True, help="hover time, e.g. 10min, 90s")
    mission.add_argument("--aspect-ratio", type=float, default=MISSION_DEFAULTS["aspect_ratio"],
                         help=f"single-wing aspect ratio (default {MISSION_DEFAULTS['aspect_ratio']:g})")
    mission.add_argument("--reduced-frequency", type=float, default=MISSION_DEFAULTS["reduced_frequency"],
                         help=f"reduced frequency k (default {MISSION_DEFAULTS['reduced_frequency']:g})")
    mission.add_argument("--eta", type=_fraction("eta"), default=MISSION_DEFAULTS["eta"],
                         help="elastic fraction of the inertial torque, both axes: 0 rigid, 1 the paper's "
                              "idealised flexible wing (default 1)")
    mission.add_argument("--eta-flap", type=_fraction("eta-flap"), default=None, help="eta of the flap axis")
    mission.add_argument("--eta-pitch", type=_fraction("eta-pitch"), default=None, help="eta of the pitch axis")
    mission.add_argument("--actuator", default=MISSION_DEFAULTS["actuator"],
                         help="actuator class: bldc-gearbox (default), brushed-dc-gearmotor, piezo-bimorph, em-resonant")
    mission.add_argument("--avionics-mass", type=parse_mass, default=None, help="avionics mass (default 1.9g)")
    mission.add_argument("--structure-fraction", type=_fraction("structure-fraction"), default=None,
                         help="structure mass / gross mass (default 0.15)")
    mission.add_argument("--specific-power", type=_positive("specific-power"), default=None,
                         help="actuator peak specific power in W/kg (default: the actuator class's)")
    mission.add_argument("--torque-density", type=_positive("torque-density"), default=None,
                         help="actuator torque per mass at the wing root in N m/kg (default: the class's)")
    mission.add_argument("--efficiency", type=_fraction("efficiency"), default=None,
                         help="electrical-to-mechanical efficiency (default: the class's)")
    mission.add_argument("--optimise", action="store_true",
                         help="minimise the gross mass over AR in [2, 6], k in [0.2, 0.6] (SLSQP from the lightest "
                              "point of a 3 x 3 grid; --aspect-ratio/--reduced-frequency ignored) and the tip Mach "
                              "number in [0.02, --mach-max] (a 1-D search around the fixed-M optimisation)")
    mission.add_argument("--fixed-mach", action="store_true",
                         help="with --optimise: hold the tip Mach number at --mach-max (the paper's equality) "
                              "instead of choosing it")
    mission.add_argument("--lift-margin", type=parse_lift_margin, default=1.0, metavar="M|band",
                         help=LIFT_MARGIN_HELP)
    mission.add_argument("--mach-max", type=_mach("mach-max"), default=0.1,
                         help="tip Mach number (eq. 8; default 0.1, the paper's); with --optimise the upper limit "
                              "of the chosen one (its value with --fixed-mach)")
    mission.add_argument("--max-span", type=parse_length, default=None,
                         help="with --optimise: packaging limit on the wing span R (one wing), e.g. 30cm")
    mission.add_argument("--min-frequency", type=parse_frequency, default=None,
                         help="with --optimise: lowest allowed flapping frequency, e.g. 5Hz")
    mission.add_argument("--max-frequency", type=parse_frequency, default=None,
                         help="with --optimise: highest allowed flapping frequency, e.g. 100Hz")
    mission.add_argument("--json", action="store_true", help="print one JSON object")
    mission.set_defaults(func=_mission)

    from .n2 import add_n2_parser
    from .cfd.cli import add_ns_parser
    add_n2_parser(sub)
    add_ns_parser(sub)
    return parser


def main(argv=None):
    """Run the command line; returns the exit status: 0 ok, 2 a user error (one line on stderr:
    ``marsflap COMMAND: error: ...``), 1 an unexpected error (one line naming its type), 130
    interrupted.  With ``--debug`` or ``MARSFLAP_DEBUG=1`` errors raise with their traceback."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        args = parser.parse_args(argv + ["size"])
    debug = args.debug or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    prefix = f"marsflap {args.command}"
    try:
        return args.func(args)
    except BrokenPipeError:        # stdout closed early (``marsflap size | head``): not an error to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except KeyboardInterrupt:
        if debug:
            raise
        print(f"{prefix}: interrupted", file=sys.stderr)
        return 130
    except user_errors() as err:
        if debug:
            raise
        print(f"{prefix}: error: {error_message(err)}", file=sys.stderr)
        return 2
    except Exception as err:       # a bug: still one line, with the way to the traceback
        if debug:
            raise
        print(f"{prefix}: internal error: {type(err).__name__}: {one_line(err)} "
              f"(rerun with --debug or {DEBUG_ENV}=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

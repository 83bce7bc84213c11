"""``marsflap mission``: size the lightest vehicle for a payload and a flight time
(:mod:`marsflap.explore.mission`, with ``--optimise`` :mod:`marsflap.explore.mission_optimise`), the
flags that would close a refused mission (:func:`_closing_hint`), the lift margin, and the table of the
mass budget with the bands."""

import json

from .cli_bands import band_footer, band_text
from .cli_optimise import LIMIT_FLAGS, _binding_rows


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
        margin_rec, inputs["CL_factor"] = _mission_lift_margin(args, dict(inputs), margin, {"surrogate": args.surrogate})
    freq = None if args.min_frequency is None and args.max_frequency is None else (args.min_frequency,
                                                                                   args.max_frequency)
    opts = {"surrogate": args.surrogate}
    if args.free_kinematics and not args.optimise:
        raise ValueError("--free-kinematics chooses A and delta in the optimisation: give --optimise too")
    if args.pitch_amplitude is not None or args.delta is not None or args.free_kinematics:
        from .explore.design_limits import check_kinematic_surrogate
        from .variables import VARIABLES
        check_kinematic_surrogate(args.surrogate)
        opts["kinematics_inputs"] = True
        inputs["pitch_amplitude"] = (VARIABLES["pitch_amplitude"].default if args.pitch_amplitude is None
                                     else args.pitch_amplitude)
        inputs["delta"] = VARIABLES["delta"].default if args.delta is None else args.delta
    try:
        if args.optimise and args.fixed_mach:
            res = minimise_gross_mass(args.payload, args.flight_time, actuator=args.actuator, mach_max=args.mach_max,
                                      max_span=args.max_span, frequency_range=freq, options=opts,
                                      free_kinematics=args.free_kinematics, **inputs)
            res["tip_mach"] = {"mode": "fixed", "limit": args.mach_max, "chosen": res["mach_max"], "solves": 1}
        elif args.optimise:
            res = minimise_gross_mass_tip_speed(args.payload, args.flight_time, actuator=args.actuator,
                                                mach_max=args.mach_max, max_span=args.max_span, frequency_range=freq,
                                                options=opts, free_kinematics=args.free_kinematics, **inputs)
        else:
            solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                          actuator=args.actuator, mach_max=args.mach_max, options=opts, **inputs)
    except InfeasibleMissionError as err:
        raise InfeasibleMissionError(f"{err}; {_closing_hint(args, inputs, opts)}") from err
    if args.optimise:
        rec = res["report"]
        rec["optimised"] = {"success": res["success"], "iterations": res["iterations"]}
        rec["tip_mach"] = res["tip_mach"]
        rec["M_tip"] = res["mach_max"]
        for b in res["binding"]:
            b["flag"] = LIMIT_FLAGS.get((b["name"], b["side"]))
        # the bands at the optimum (to first order the optimum's own re-optimisation does not move them)
        at = {k: rec[k] for k in ("mach_max",) if k in rec}
        if "delta" in rec:                      # the optimum's kinematics (chosen or held)
            at.update(pitch_amplitude=rec["pitch_amplitude_rad"], delta=rec["delta"])
        prob = solve_mission(args.payload, args.flight_time, rec["aspect_ratio"], rec["reduced_frequency"],
                             actuator=args.actuator, options=opts, **{**inputs, **at})
    else:
        prob = solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                             actuator=args.actuator, mach_max=args.mach_max, options=opts, **inputs)
        rec = mission_report(prob)
    from .explore.uncertainty import mission_bands
    rec.update(mission_bands(prob, rec))
    rec["lift_margin"] = margin_rec or {"M": 1.0, "CL_factor": 1.0, "given": 1.0}
    rec["actuator"] = args.actuator
    rec["actuator_overrides"] = {n: getattr(args, n) for n in ("specific_power", "torque_density", "efficiency")
                                 if getattr(args, n) is not None}
    rec["surrogate"] = describe(args.surrogate)
    if args.json:
        print(json.dumps(rec, indent=2))
    else:
        print(format_budget(rec, args.actuator))
        if args.optimise:
            print("\n".join(f"{a:<22}{b}" for a, b in _tip_mach_rows(rec["tip_mach"]) + _kinematics_rows(rec, args)
                            + _binding_rows(rec["binding"])))
        elif "delta" in rec:
            print("\n".join(f"{a:<22}{b}" for a, b in _kinematics_rows(rec, args)))
        print("")
        print(format_mission_bands(rec))
    return 0


#: what moves each lever of :func:`marsflap.explore.mission.closing_values`: lever -> (flag, format of its value)
CLOSING_FLAGS = {"specific_power": ("--specific-power", lambda v: f"{v:.3g}"),
                 "torque_density": ("--torque-density", lambda v: f"{v:.3g}"),
                 "flight_time": ("--flight-time", lambda v: f"{v:.3g}s"),
                 "payload": ("--payload", lambda v: f"{v * 1e3:.3g}g")}


def _closing_hint(args, inputs, options=None):
    """'it closes with --specific-power 274 (or ...)': the value of each flag that would close a refused
    mission at the --aspect-ratio/--reduced-frequency/--mach-max design, the other inputs as given; or,
    where --optimise had span or frequency limits and the design closes without them, those flags."""
    import numpy as np
    from .explore.mission import closing_values, feasibility_map
    limits = [f for f, v in (("--max-span", args.max_span), ("--min-frequency", args.min_frequency),
                             ("--max-frequency", args.max_frequency)) if v is not None]
    if args.optimise and limits:
        M, _ = feasibility_map([args.payload], [args.flight_time], args.aspect_ratio, args.reduced_frequency,
                               eta=args.eta, actuator=args.actuator, mach_max=args.mach_max, options=options, **inputs)
        if np.isfinite(M[0, 0]):
            return (f"binding: {' and '.join(limits)}: without them the mission closes (at AR {args.aspect_ratio:g}, "
                    f"k {args.reduced_frequency:g}, M_max {args.mach_max:g}: {M[0, 0] * 1e3:.4g} g); relax "
                    f"{' or '.join(limits)}")
    vals = closing_values(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                          eta=args.eta, actuator=args.actuator, mach_max=args.mach_max, options=options, **inputs)
    found = [f"{CLOSING_FLAGS[k][0]} {CLOSING_FLAGS[k][1](v)}" for k, v in vals.items() if v is not None]
    none = [CLOSING_FLAGS[k][0] for k, v in vals.items() if v is None]
    where = (f"at AR {args.aspect_ratio:g}, k {args.reduced_frequency:g}, M_max {args.mach_max:g}, the other "
             "inputs as given")
    text = (f"the mission closes {where} with any one of: {', '.join(found)}" if found
            else f"no single one of {', '.join(none)} closes it {where}")
    if found and none:
        text += f" ({', '.join(none)} alone cannot)"
    return text


def _mission_lift_margin(args, inputs, margin, options=None):
    """({'M', 'CL_factor', 'given'}, CL_factor) of a mission's --lift-margin: a number, or 'band' from the
    <CL> error of the mission sized without margin (at --aspect-ratio/--reduced-frequency)."""
    from .explore.mission import solve_mission
    from .explore import uncertainty
    e_cl = None
    if margin == "band":
        prob = solve_mission(args.payload, args.flight_time, args.aspect_ratio, args.reduced_frequency,
                             actuator=args.actuator, options=options, **inputs)
        spread = uncertainty.ensemble_spread(prob)
        surrogate = (options or {}).get("surrogate", "default")
        e_cl = uncertainty.coefficient_errors(uncertainty.stated_precision(surrogate), {"CL": spread["CL"]})["CL"]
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


def _kinematics_rows(rec, args):
    """(label, text) rows of the pitch amplitude and delta of eq. 4 where they are inputs of the mission."""
    if "delta" not in rec:
        return []
    how = "chosen by --free-kinematics" if args.free_kinematics else "given"
    return [("pitch A, delta", f"{rec['pitch_amplitude_deg']:.4g} deg, {rec['delta']:.4g} ({how}; surrogate "
                               f"{args.surrogate})")]

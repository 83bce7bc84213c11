"""``marsflap optimise``: choose AR, k and the tip Mach number (with ``--free-kinematics`` also the pitch
amplitude A and delta of eq. 4) of a vehicle of given mass
(:func:`marsflap.explore.optimise.run_design`), and the rows of the active limits, each with the flag
that moves it (:data:`LIMIT_FLAGS`, shared with ``marsflap mission --optimise``)."""

import json


#: the flags that move an active limit of ``marsflap optimise`` / ``mission --optimise``: (name, side) -> flags
LIMIT_FLAGS = {("mach_max", "upper"): "--mach-max", ("mach_max", "lower"): "--max-span or --min-frequency",
               ("R", "upper"): "--max-span", ("f", "lower"): "--min-frequency", ("f", "upper"): "--max-frequency",
               ("local_mach_max", "upper"): "--max-local-mach", ("Re", "upper"): "--re-max",
               ("payload", "lower"): "--payload"}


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
                                  inertia=args.inertia, max_span=args.max_span, frequency_range=freq,
                                  free_kinematics=args.free_kinematics)
    res = run_design(design)
    res["surrogate"] = describe(args.surrogate)
    res["objective"] = objective
    res["tip_mach"] = "fixed (the paper's equality)" if args.fixed_mach else f"free, <= {args.mach_max:g}"
    res["kinematics"] = "free (A, delta chosen)" if args.free_kinematics else "the paper's (A 45 deg, delta 2)"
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
            ("pitch amplitude A, rotation shape delta",
             f"{res['pitch_amplitude_deg']:.4g} deg, {res['delta']:.4g} ({res['kinematics']})"),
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

"""Mission sizing: solve and report one mission, grids of them, feasibility maps and what would close a
refused mission.  The minimum-mass optimisation and the actuator DOE are
:mod:`marsflap.explore.mission_optimise`.

The feasibility scan of the mass spiral (:func:`find_fixed_point`, :func:`mass_spiral`,
:func:`light_root`) is :mod:`marsflap.groups.mission_scan`, which MissionSizing starts from; its names
are imported here for the studies below and for existing scripts.
"""

import numpy as np

from ..groups.mission_scan import SPIRAL_OUTPUTS, find_fixed_point, light_root, mass_spiral  # noqa: F401
from ..physics.mass_budget import MISSION_DEFAULTS, actuator_class
from ..physics.power import BATTERY_SPECIFIC_ENERGY_DEFAULT


# ---- solving and reporting ----------------------------------------------------------------------------
_D = MISSION_DEFAULTS     # one table with ``marsflap mission`` (physics.mass_budget)

#: rows of the mass-budget table: key -> (output, label)
BUDGET_ROWS = {"payload": ("m_payload", "payload"), "avionics": ("m_avionics", "avionics"),
               "battery": ("m_battery", "battery"), "actuators": ("m_actuators", "actuators"),
               "structure": ("m_structure", "structure / fuselage"), "wings": ("m_wings", "wings (both)")}


def mission_problem(num_nodes=1, **options):
    """A Problem (not set up) with one MissionSizing promoted to the top (options to MissionSizing)."""
    from ..problems import build_problem
    return build_problem("mission", num_nodes, **options)


def set_mission(prob, payload, flight_time, aspect_ratio=_D["aspect_ratio"],
                reduced_frequency=_D["reduced_frequency"], eta=_D["eta"], **inputs):
    """Set the mission inputs (payload kg, flight time s; ``eta`` sets eta_flap and eta_pitch; other
    ``inputs`` by promoted name in the units of MISSION_INPUTS)."""
    from ..problems import set_inputs
    set_inputs(prob, {"m_payload": payload, "flight_time_required": flight_time, "aspect_ratio": aspect_ratio,
                      "reduced_frequency": reduced_frequency, "eta_flap": eta, "eta_pitch": eta, **inputs})


def solve_mission(payload, flight_time, aspect_ratio=_D["aspect_ratio"],
                  reduced_frequency=_D["reduced_frequency"], eta=_D["eta"], actuator=_D["actuator"],
                  options=None, **inputs):
    """Size one mission (payload kg, flight time s); returns the run Problem."""
    prob = mission_problem(1, actuator=actuator, **(options or {}))
    prob.setup()
    set_mission(prob, payload, flight_time, aspect_ratio, reduced_frequency, eta, **inputs)
    prob.run_model()
    return prob


def mission_report(prob, i=0):
    """The mass budget and key numbers of node ``i`` of a run MissionSizing Problem, as a dict."""
    g = lambda name, units=None: float(np.real(prob.get_val(name, units=units) if units  # noqa: E731
                                               else prob.get_val(name))[i])
    m = g("mass", "kg")
    rec = {"gross_mass_kg": m}
    for key, (name, _) in BUDGET_ROWS.items():
        rec[f"{key}_kg"] = g(name, "kg")
    rec["closure"] = g("mass_required", "kg") / m - 1.0
    rec.update(aspect_ratio=g("aspect_ratio"), reduced_frequency=g("reduced_frequency"), mach_max=g("mach_max"),
               local_mach_max=g("local_mach_max"),
               eta_flap=g("eta_flap"), eta_pitch=g("eta_pitch"),
               flight_time_min=g("flight_time_required", "min"), f_Hz=g("f", "Hz"), R_m=g("R", "m"),
               Phi_deg=g("Phi", "deg"), Re=g("Re"), P_shaft_W=g("P_shaft", "W"), P_electric_W=g("P_electric", "W"),
               P_recovered_W=g("P_recovered", "W"), efficiency=g("efficiency"),
               M_peak_flap_Nm=g("M_peak_flap", "N*m"), P_peak_flap_W=g("P_peak_flap", "W"),
               M_peak_pitch_Nm=g("M_peak_pitch", "N*m"), P_peak_pitch_W=g("P_peak_pitch", "W"),
               battery_energy_J=g("battery_energy", "J"), specific_power_W_kg=g("specific_power", "W/kg"),
               torque_density_Nm_kg=g("torque_density", "N*m/kg"))
    try:                                 # A (eq. 4) and delta where they are inputs (kinematics_inputs)
        rec.update(pitch_amplitude_rad=g("pitch_amplitude", "rad"), pitch_amplitude_deg=g("pitch_amplitude", "deg"),
                   delta=g("delta"))
    except KeyError:
        pass
    return rec


def format_budget(rec, actuator=""):
    """The mass budget as a text table (CLI).  ``rec`` may carry ``actuator_overrides`` (the actuator
    values the user set instead of the class's: name -> value) and ``surrogate`` (the <CL> model's
    provenance and accuracy, ``surrogate.registry.describe``)."""
    m = rec["gross_mass_kg"]
    lines = [f"{'item':<22}{'mass':>12}{'fraction':>10}"]
    for key, (_, label) in BUDGET_ROWS.items():
        v = rec[f"{key}_kg"]
        lines.append(f"{label:<22}{v * 1e3:>10.4g} g{v / m:>10.1%}")
    lines.append(f"{'gross mass':<22}{m * 1e3:>10.4g} g{1:>10.1%}")
    lines.append("")
    overrides = rec.get("actuator_overrides") or {}
    set_by = (lambda name: " (set by --" + name.replace("_", "-") + ")" if name in overrides
              else f" ({actuator} class)")
    info = [("actuator class", actuator + (f", overridden: {', '.join(n.replace('_', ' ') for n in overrides)}"
                                           if overrides else "")),
            ("actuator specific power", f"{rec['specific_power_W_kg']:.4g} W/kg" + set_by("specific_power")),
            ("actuator torque density", f"{rec['torque_density_Nm_kg']:.4g} N m/kg" + set_by("torque_density")),
            ("flight time", f"{rec['flight_time_min']:.4g} min"),
            ("AR, k", f"{rec['aspect_ratio']:g}, {rec['reduced_frequency']:g}"),
            ("tip Mach number M_tip", f"{rec['mach_max']:.4g}"),
            ("elastic fraction eta (flap, pitch)", f"{rec['eta_flap']:g}, {rec['eta_pitch']:g}"),
            ("wing span R", f"{rec['R_m'] * 100:.4g} cm"), ("flapping frequency f", f"{rec['f_Hz']:.4g} Hz"),
            ("shaft power (mean)", f"{rec['P_shaft_W']:.4g} W"),
            ("electrical power", f"{rec['P_electric_W']:.4g} W (efficiency {rec['efficiency']:g}"
                                 + (", set by --efficiency)" if "efficiency" in overrides else ")")),
            ("peak flap torque / power (one wing)", f"{rec['M_peak_flap_Nm'] * 1e3:.4g} mN m / {rec['P_peak_flap_W']:.4g} W"),
            ("peak pitch torque / power (one wing)",
             f"{rec['M_peak_pitch_Nm'] * 1e3:.4g} mN m / {rec['P_peak_pitch_W']:.4g} W"),
            ("budget closure |m_req/m - 1|", f"{abs(rec['closure']):.1e}")]
    if rec.get("surrogate"):
        info.append(("<CL> surrogate", rec["surrogate"]))
    w = max(len(a) for a, _ in info)
    lines += [f"{a:<{w}}  {b}" for a, b in info]
    return "\n".join(lines)


def gross_mass_grid(payload, flight_time, aspect_ratios, reduced_frequencies, eta=0.0, actuator="bldc-gearbox",
                    options=None, details=False, **inputs):
    """Gross mass (kg; NaN where infeasible) over a grid AR x k, every feasible point closed by one
    vectorised MissionSizing solve.  Returns (mass array (len(AR), len(k)), messages), with
    ``details=True`` also {'R_m', 'f_Hz', 'local_mach_max': arrays of the grid's shape, NaN where
    infeasible}."""
    AR, K = np.meshgrid(np.asarray(aspect_ratios, float), np.asarray(reduced_frequencies, float), indexing="ij")
    n = AR.size
    prob = mission_problem(n, actuator=actuator, **(options or {}))
    prob.setup()
    set_mission(prob, payload, flight_time, AR.ravel(), K.ravel(), eta, **inputs)
    from ..groups.mission_budget import MISSION_INPUTS
    from ..problems import set_inputs
    prob.final_setup()
    values = {}
    for name, units in MISSION_INPUTS.items():
        v = prob.get_val(name, units=units) if units else prob.get_val(name)
        values[name] = np.broadcast_to(np.asarray(v, float), (n,)).copy()
    values["wing_mass_fraction"] = np.broadcast_to(np.asarray(prob.get_val("wing_mass_fraction"), float), (n,)).copy()
    sub = prob.model.mission
    guess, messages = find_fixed_point(values, sub.budget_options(), n_points=sub.options["scan_points"],
                                       max_mass=sub.options["scan_max_mass"], raise_errors=False)
    ok = np.isfinite(guess)
    out = np.full(n, np.nan)
    extra = {k: np.full(n, np.nan) for k in ("R_m", "f_Hz", "local_mach_max")}
    if np.any(ok):
        sel = {k: v[ok] for k, v in values.items()}
        p2 = mission_problem(int(ok.sum()), actuator=actuator, **(options or {}))
        p2.setup()
        set_inputs(p2, sel)
        p2.final_setup()
        p2.model.mission.seed_scan(guess[ok])        # the scan above already found the fixed points
        p2.run_model()
        out[ok] = p2.get_val("mass", units="kg")
        extra["R_m"][ok] = p2.get_val("R", units="m")
        extra["f_Hz"][ok] = p2.get_val("f", units="Hz")
        extra["local_mach_max"][ok] = p2.get_val("local_mach_max")
    res = out.reshape(AR.shape), np.array(messages, dtype=object).reshape(AR.shape)
    return res + ({k: v.reshape(AR.shape) for k, v in extra.items()},) if details else res


# ---- feasibility map --------------------------------------------------------------------------------
def feasibility_map(payloads, flight_times, aspect_ratio=4.0, reduced_frequency=0.4, eta=0.0,
                    actuator="bldc-gearbox", n_points=60, max_mass=5.0, options=None, **inputs):
    """Gross mass (kg; NaN where infeasible) over payload x flight time for one design and wing.

    The open-loop budget separates: m_required(m) = m_payload + m_avionics + A(m) + t B(m), A the wings,
    structure and actuators (sized by peaks, independent of t) and B the battery per second of flight
    (linear in t, eq. 21).  One scan of the spiral at t = 1 s therefore gives every mission of the map;
    each is the lighter root on the scan grid (:func:`light_root`), log-linear between scan points.
    Returns (mass array (len(payloads), len(flight_times)), spiral)."""
    cls = actuator_class(actuator)
    from ..physics import mass_budget as mb
    values = {"m_payload": 0.0, "flight_time_required": 1.0, "aspect_ratio": aspect_ratio,
              "reduced_frequency": reduced_frequency, "mach_max": 0.1, "eta_flap": eta, "eta_pitch": eta,
              "specific_power": cls["specific_power"], "torque_density": cls["torque_density"],
              "efficiency": cls["efficiency"], "specific_energy": BATTERY_SPECIFIC_ENERGY_DEFAULT,
              "depth_of_discharge": mb.DEPTH_OF_DISCHARGE_DEFAULT, "structure_fraction": mb.STRUCTURE_FRACTION_DEFAULT,
              "m_avionics": mb.AVIONICS_MASS_DEFAULT, "P_avionics": mb.AVIONICS_POWER_DEFAULT,
              "wing_mass_fraction": 0.027}
    values.update(inputs)
    values = {k: np.atleast_1d(np.asarray(v, float)) for k, v in values.items()}
    opts = {"atmosphere": "mars-paper", "k_convention": "paper", "surrogate": "default", "maxiter": 20,
            "actuator": actuator, "pitch_actuated": True, "wing_mass_model": "fraction",
            "samples_per_period": 1000}
    opts.update(options or {})
    lo = max(1.02 * float(values["m_avionics"][0]) + 1e-5, 1e-4)
    masses = np.exp(np.linspace(np.log(lo), np.log(max_mass), n_points))[None, :]
    sp = mass_spiral(values, opts, masses)
    m = masses[0]
    A = sp["m_wings"][0] + sp["m_structure"][0] + sp["m_actuators"][0]
    B = sp["m_battery"][0]                     # per second (t = 1 s)
    valid = ~sp["out_of_domain"][0]
    out = np.full((len(payloads), len(flight_times)), np.nan)
    for a, p in enumerate(payloads):
        for b, t in enumerate(flight_times):
            fixed = p + float(values["m_avionics"][0])
            closure = (fixed + A + t * B) / m - 1.0
            ok = valid & (m > fixed)
            root = light_root(m, closure, ok)
            out[a, b] = np.nan if root is None else root
    sp["A"], sp["B"] = A, B
    return out, sp


# ---- what would close a refused mission --------------------------------------------------------------
#: the inputs :func:`closing_values` moves: name -> (direction that helps, search range, units)
CLOSING_LEVERS = {"specific_power": ("up", (10.0, 1e5), "W/kg"), "torque_density": ("up", (0.1, 1e4), "N*m/kg"),
                  "flight_time": ("down", (1.0, None), "s"), "payload": ("down", (1e-6, None), "kg")}


def closing_values(payload, flight_time, aspect_ratio=_D["aspect_ratio"], reduced_frequency=_D["reduced_frequency"],
                   eta=_D["eta"], actuator=_D["actuator"], levers=tuple(CLOSING_LEVERS), steps=10, n_points=40,
                   mach_max=0.1, options=None, **inputs):
    """For a mission that does not close at one design (AR, k, M_max), the value of each input of
    ``levers`` that would close it with the others as given: the least actuator specific power
    (W/kg), the least torque density (N m/kg), the longest flight time (s), the heaviest payload (kg).
    Each by bisection in log(value) (``steps`` halvings, a few per cent) on the open-loop map
    (:func:`feasibility_map`).  Returns {lever: value, or None where even the end of its range does not
    close}.  ``options``: MissionSizing's (e.g. the surrogate), as :func:`feasibility_map`'s."""
    cls = actuator_class(actuator)
    base = {"specific_power": cls["specific_power"], "torque_density": cls["torque_density"], **inputs}
    design = dict(aspect_ratio=aspect_ratio, reduced_frequency=reduced_frequency, eta=eta, actuator=actuator,
                  n_points=n_points, mach_max=mach_max, options=options)

    def closes(p, t, **over):
        M, _ = feasibility_map([p], [t], **design, **{**base, **over})
        return bool(np.isfinite(M[0, 0]))

    out = {}
    for name in levers:
        direction, (lo, hi), _ = CLOSING_LEVERS[name]
        if name == "flight_time":
            lo, hi = lo, flight_time
            test = lambda v: closes(payload, v)  # noqa: E731
        elif name == "payload":
            lo, hi = lo, payload
            test = lambda v: closes(v, flight_time)  # noqa: E731
        else:
            test = lambda v, n=name: closes(payload, flight_time, **{n: v})  # noqa: E731
        good, bad = (hi, lo) if direction == "up" else (lo, hi)
        if not test(good):
            out[name] = None
            continue
        for _ in range(steps):
            mid = float(np.sqrt(good * bad))
            good, bad = (mid, bad) if test(mid) else (good, mid)
        out[name] = float(good)
    return out

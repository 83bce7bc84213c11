"""Mission sizing: solve, minimum-mass optimisation, actuator DOE, feasibility maps.

The feasibility scan of the mass spiral (:func:`find_fixed_point`, :func:`mass_spiral`,
:func:`light_root`) is :mod:`marsflap.groups.mission_scan`, which MissionSizing starts from; its names
are imported here for the studies below and for existing scripts.
"""

import numpy as np
import openmdao.api as om

from ..groups.mission_scan import SPIRAL_OUTPUTS, find_fixed_point, light_root, mass_spiral  # noqa: F401
from ..physics.mass_budget import ACTUATOR_CLASSES, MISSION_DEFAULTS, actuator_class
from ..physics.power import BATTERY_SPECIFIC_ENERGY_DEFAULT


# ---- solving and reporting ----------------------------------------------------------------------------
_D = MISSION_DEFAULTS     # one table with ``marsflap mission`` (physics.mass_budget)

#: rows of the mass-budget table: key -> (output, label)
BUDGET_ROWS = {"payload": ("m_payload", "payload"), "avionics": ("m_avionics", "avionics"),
               "battery": ("m_battery", "battery"), "actuators": ("m_actuators", "actuators"),
               "structure": ("m_structure", "structure / fuselage"), "wings": ("m_wings", "wings (both)")}


def mission_problem(num_nodes=1, **options):
    """A Problem (not set up) with one MissionSizing promoted to the top (options to MissionSizing)."""
    from ..groups.problem import build_problem
    return build_problem("mission", num_nodes, **options)


def set_mission(prob, payload, flight_time, aspect_ratio=_D["aspect_ratio"],
                reduced_frequency=_D["reduced_frequency"], eta=_D["eta"], **inputs):
    """Set the mission inputs (payload kg, flight time s; ``eta`` sets eta_flap and eta_pitch; other
    ``inputs`` by promoted name in the units of MISSION_INPUTS)."""
    from ..groups.problem import set_inputs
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
    rec.update(aspect_ratio=g("aspect_ratio"), reduced_frequency=g("reduced_frequency"),
               eta_flap=g("eta_flap"), eta_pitch=g("eta_pitch"),
               flight_time_min=g("flight_time_required", "min"), f_Hz=g("f", "Hz"), R_m=g("R", "m"),
               Phi_deg=g("Phi", "deg"), Re=g("Re"), P_shaft_W=g("P_shaft", "W"), P_electric_W=g("P_electric", "W"),
               P_recovered_W=g("P_recovered", "W"), efficiency=g("efficiency"),
               M_peak_flap_Nm=g("M_peak_flap", "N*m"), P_peak_flap_W=g("P_peak_flap", "W"),
               M_peak_pitch_Nm=g("M_peak_pitch", "N*m"), P_peak_pitch_W=g("P_peak_pitch", "W"),
               battery_energy_J=g("battery_energy", "J"), specific_power_W_kg=g("specific_power", "W/kg"),
               torque_density_Nm_kg=g("torque_density", "N*m/kg"))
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


# ---- optimisation -----------------------------------------------------------------------------------
AR_BOUNDS = (2.0, 6.0)
K_BOUNDS = (0.2, 0.6)


def minimise_gross_mass(payload, flight_time, eta=_D["eta"], actuator=_D["actuator"], start=None,
                        options=None, tol=1e-8, maxiter=50, **inputs):
    """Minimum gross mass over AR in [2, 6] and k in [0.2, 0.6] (the paper's design space) for one
    mission: ScipyOptimizeDriver SLSQP with analytic total derivatives through both Newton loops.

    ``start`` (AR, k); None: the lightest point of a 3 x 3 grid (:func:`gross_mass_grid`), which also
    raises InfeasibleMissionError (the message of the grid's centre) when no grid point closes.
    Returns a dict (aspect_ratio, reduced_frequency, gross_mass_kg, success, iterations, report)."""
    from ..groups.mission_sizing import InfeasibleMissionError
    if start is None:
        ARs, ks = np.linspace(*AR_BOUNDS, 3), np.linspace(*K_BOUNDS, 3)
        grid, messages = gross_mass_grid(payload, flight_time, ARs, ks, eta=eta, actuator=actuator,
                                         options=options, **inputs)
        if not np.any(np.isfinite(grid)):
            raise InfeasibleMissionError(f"{messages[1, 1]} (and at every point of the AR x k grid "
                                         f"{[float(a) for a in ARs]} x {[float(k) for k in ks]})")
        i, j = np.unravel_index(np.nanargmin(grid), grid.shape)
        start = (ARs[i], ks[j])
    prob = mission_problem(1, actuator=actuator, **(options or {}))
    prob.model.add_design_var("aspect_ratio", lower=AR_BOUNDS[0], upper=AR_BOUNDS[1])
    prob.model.add_design_var("reduced_frequency", lower=K_BOUNDS[0], upper=K_BOUNDS[1])
    prob.model.add_objective("mass", units="kg", scaler=1.0 / max(payload, 1e-3))
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=tol, maxiter=maxiter, disp=False)
    prob.setup()
    set_mission(prob, payload, flight_time, start[0], start[1], eta, **inputs)
    result = prob.run_driver()
    success = bool(result.success) if hasattr(result, "success") else not result
    rec = mission_report(prob)
    return {"aspect_ratio": rec["aspect_ratio"], "reduced_frequency": rec["reduced_frequency"],
            "gross_mass_kg": rec["gross_mass_kg"], "success": success,
            "iterations": int(prob.driver.iter_count), "report": rec}


def gross_mass_grid(payload, flight_time, aspect_ratios, reduced_frequencies, eta=0.0, actuator="bldc-gearbox",
                    options=None, **inputs):
    """Gross mass (kg; NaN where infeasible) over a grid AR x k, every feasible point closed by one
    vectorised MissionSizing solve.  Returns (mass array (len(AR), len(k)), messages)."""
    AR, K = np.meshgrid(np.asarray(aspect_ratios, float), np.asarray(reduced_frequencies, float), indexing="ij")
    n = AR.size
    prob = mission_problem(n, actuator=actuator, **(options or {}))
    prob.setup()
    set_mission(prob, payload, flight_time, AR.ravel(), K.ravel(), eta, **inputs)
    from ..groups.mission_sizing import MISSION_INPUTS
    from ..groups.problem import set_inputs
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
    if np.any(ok):
        sel = {k: v[ok] for k, v in values.items()}
        p2 = mission_problem(int(ok.sum()), actuator=actuator, **(options or {}))
        p2.setup()
        set_inputs(p2, sel)
        p2.run_model()
        out[ok] = p2.get_val("mass", units="kg")
    return out.reshape(AR.shape), np.array(messages, dtype=object).reshape(AR.shape)


def actuator_doe(payload, flight_time, eta=0.0, classes=None, options=None, **inputs):
    """The actuator class as a discrete choice: minimise the gross mass for every class (a DOE over the
    classes, each an SLSQP optimisation over AR and k) and rank them.  Returns a list of dicts sorted by
    gross mass; an infeasible class is recorded with its message and mass NaN."""
    from ..groups.mission_sizing import InfeasibleMissionError
    results = []
    for name in classes or ACTUATOR_CLASSES:
        actuator_class(name)
        try:
            res = minimise_gross_mass(payload, flight_time, eta=eta, actuator=name, options=options, **inputs)
            res["message"] = ""
        except InfeasibleMissionError as err:
            res = {"aspect_ratio": np.nan, "reduced_frequency": np.nan, "gross_mass_kg": np.nan,
                   "success": False, "iterations": 0, "message": str(err)}
        res["actuator"] = name
        results.append(res)
    return sorted(results, key=lambda r: (np.isnan(r["gross_mass_kg"]), r["gross_mass_kg"]))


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

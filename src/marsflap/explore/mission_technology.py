"""What a mission needs from its actuators: the technology plane (specific power x torque density) and a
tornado of the gross mass over the mass budget's unsourced inputs (issue 20 item 4).

The technology plane rests on a separation of the open-loop budget of
:class:`~marsflap.groups.mission_sizing.MissionBudget`: at a given design (AR, k, tip Mach, eta) and
gross mass m, the wing size, kinematics, the per-wing peak loads (P_peak, M_peak per axis) and the shaft
power P_shaft do not depend on the actuator technology, the payload or the flight time.  One vectorised
MissionBudget run over designs x masses (:func:`design_loads`) therefore gives, through the budget's own
plain functions (:func:`marsflap.physics.mass_budget.actuator_mass`, ``vehicle_actuator_mass``,
``battery_mass``, ``structure_mass``), the open-loop required mass for every (specific power, torque
density, efficiency, payload, flight time) at once (:func:`required_mass`).  A mission closes where the
mass spiral has a fixed point: the lighter root of m_required(m)/m - 1 on the mass grid
(:func:`light_roots`, the vectorised :func:`marsflap.groups.mission_scan.light_root`).

:func:`least_specific_power` bisects, per torque density, the lowest specific power that closes a
mission (feasibility is monotone in it: the actuator mass only falls as it grows); its closure is
checked against the closed-loop :func:`marsflap.explore.mission.solve_mission` in the tests.
:func:`tornado` re-solves the closed loop at the low and high end of each input's stated range.
"""

import numpy as np

from ..groups.mission_scan import light_root  # noqa: F401  (the scalar reference of light_roots)
from ..physics import mass_budget as mb
from ..physics.power import BATTERY_SPECIFIC_ENERGY_DEFAULT

#: loads read from the open-loop budget: output -> units
LOAD_OUTPUTS = {"P_peak_flap": "W", "M_peak_flap": "N*m", "P_peak_pitch": "W", "M_peak_pitch": "N*m",
                "P_shaft": "W", "m_wings": "kg"}

#: the open-loop budget options the studies use (those of :func:`marsflap.explore.mission.feasibility_map`)
BUDGET_OPTIONS = {"atmosphere": "mars-paper", "k_convention": "paper", "surrogate": "default", "maxiter": 20,
                  "actuator": "bldc-gearbox", "pitch_actuated": True, "wing_mass_model": "fraction",
                  "samples_per_period": 1000}

#: nodes per vectorised budget run (larger runs are chunked)
CHUNK_NODES = 2048


def budget_defaults(actuator="bldc-gearbox"):
    """The mass-budget inputs at their defaults (:mod:`marsflap.physics.mass_budget`; the actuator class's
    specific power, torque density and efficiency), as a dict of floats."""
    cls = mb.actuator_class(actuator)
    return {"specific_power": float(cls["specific_power"]), "torque_density": float(cls["torque_density"]),
            "efficiency": float(cls["efficiency"]), "specific_energy": BATTERY_SPECIFIC_ENERGY_DEFAULT,
            "depth_of_discharge": mb.DEPTH_OF_DISCHARGE_DEFAULT, "structure_fraction": mb.STRUCTURE_FRACTION_DEFAULT,
            "m_avionics": mb.AVIONICS_MASS_DEFAULT, "P_avionics": mb.AVIONICS_POWER_DEFAULT,
            "wing_mass_fraction": 0.027}


def design_loads(aspect_ratios, reduced_frequencies, eta, masses, mach_max=0.1, wing_mass_fraction=0.027,
                 options=None):
    """Peak loads, shaft power and wing mass of D designs at P gross masses, from the open-loop MissionBudget
    (one vectorised run, chunked at :data:`CHUNK_NODES` nodes; the actuator technology does not enter them).

    ``aspect_ratios``, ``reduced_frequencies``, ``eta`` (elastic fraction of both axes), ``mach_max``:
    broadcast to (D,); ``masses``: (P,) kg.  Returns {name: array (D, P)} for :data:`LOAD_OUTPUTS` (SI),
    ``mass`` and ``out_of_domain`` (bool: outside the surrogates' training domain)."""
    from ..problems import build_problem, set_inputs
    AR, K, E, M = (np.atleast_1d(np.asarray(a, float)) for a in
                   np.broadcast_arrays(aspect_ratios, reduced_frequencies, eta, mach_max))
    masses = np.atleast_1d(np.asarray(masses, float))
    D, P = AR.size, masses.size
    flat = {"aspect_ratio": np.repeat(AR, P), "reduced_frequency": np.repeat(K, P), "eta_flap": np.repeat(E, P),
            "eta_pitch": np.repeat(E, P), "mach_max": np.repeat(M, P), "mass": np.tile(masses, D)}
    n = D * P
    out = {k: np.empty(n) for k in LOAD_OUTPUTS}
    out["out_of_domain"] = np.empty(n, bool)
    opts = {**BUDGET_OPTIONS, **(options or {})}
    if not opts.get("pitch_actuated", True):
        raise ValueError("design_loads: pitch_actuated=False is not supported (the technology plane assumes "
                         "one actuator per wing and axis)")
    probs = {}
    for start in range(0, n, CHUNK_NODES):
        sl = slice(start, min(start + CHUNK_NODES, n))
        size = sl.stop - sl.start
        if size not in probs:
            probs[size] = build_problem("budget", size, domain_check="ignore", **opts)
            probs[size].setup()
        prob = probs[size]
        set_inputs(prob, {k: v[sl] for k, v in flat.items() if k != "mass"})
        prob.set_val("wing_mass_fraction", np.full(size, float(wing_mass_fraction)))
        prob.set_val("mass", flat["mass"][sl], units="kg")
        prob.run_model()
        for k, units in LOAD_OUTPUTS.items():
            out[k][sl] = np.real(prob.get_val(k, units=units))
        out["out_of_domain"][sl] = (np.asarray(prob.get_val("out_of_domain"), bool)
                                    | np.asarray(prob.get_val("aero_out_of_domain"), bool))
    res = {k: v.reshape(D, P) for k, v in out.items()}
    res["mass"] = np.broadcast_to(masses, (D, P)).copy()
    return res


def required_mass(loads, payload, flight_time, specific_power, torque_density, efficiency,
                  structure_fraction=mb.STRUCTURE_FRACTION_DEFAULT, m_avionics=mb.AVIONICS_MASS_DEFAULT,
                  P_avionics=mb.AVIONICS_POWER_DEFAULT, specific_energy=BATTERY_SPECIFIC_ENERGY_DEFAULT,
                  depth_of_discharge=mb.DEPTH_OF_DISCHARGE_DEFAULT):
    """Open-loop required mass m_required(m) (kg) of the MissionBudget from :func:`design_loads`:
    payload + avionics + wings + structure (:func:`~marsflap.physics.mass_budget.structure_mass`) +
    actuators (:func:`~marsflap.physics.mass_budget.actuator_mass` per axis,
    :func:`~marsflap.physics.mass_budget.vehicle_actuator_mass`) + battery
    (:func:`~marsflap.physics.mass_budget.battery_mass`, eq. 21 inverted).

    Technology and mission arguments broadcast against each other to a shape T; the result has shape
    T + (D, P)."""
    tech = np.broadcast_arrays(*(np.asarray(a, float) for a in (
        payload, flight_time, specific_power, torque_density, efficiency, structure_fraction, m_avionics,
        P_avionics, specific_energy, depth_of_discharge)))
    T = tech[0].shape
    x = [a.reshape(T + (1, 1)) for a in tech]
    pay, t, sp, td, eff, sf, mav, pav, se, dod = x
    m = loads["mass"]
    per_axis = {axis: mb.actuator_mass(loads[f"P_peak_{axis}"], loads[f"M_peak_{axis}"], sp, td)[0]
                for axis in mb.AXES}
    m_act = mb.vehicle_actuator_mass(per_axis, {axis: {} for axis in mb.AXES})[0]
    m_bat = mb.battery_mass(loads["P_shaft"], eff, pav, t, se, dod)[2]
    m_str = mb.structure_mass(m, sf)[0]["m_structure"]
    return pay + mav + loads["m_wings"] + m_str + m_act + m_bat


def light_roots(masses, closure, valid):
    """Vectorised :func:`marsflap.groups.mission_scan.light_root` over the last axis: the first sign change
    of ``closure`` from + to - between two valid neighbours, interpolated linearly in ln m; else masses[0]
    where that point is valid with closure <= 0; else NaN.  ``masses`` broadcasts against ``closure``."""
    masses = np.broadcast_to(masses, closure.shape)
    g0, g1 = closure[..., :-1], closure[..., 1:]
    change = valid[..., :-1] & valid[..., 1:] & (g0 > 0) & (g1 <= 0)
    any_change = change.any(axis=-1)
    i = np.argmax(change, axis=-1)[..., None]
    x0 = np.log(np.take_along_axis(masses, i, -1))[..., 0]
    x1 = np.log(np.take_along_axis(masses, i + 1, -1))[..., 0]
    a, b = np.take_along_axis(g0, i, -1)[..., 0], np.take_along_axis(g1, i, -1)[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.exp(x0 + (x1 - x0) * a / (a - b))
    first = valid[..., 0] & (closure[..., 0] <= 0)
    return np.where(any_change, root, np.where(first, masses[..., 0], np.nan))


def gross_mass(loads, payload, flight_time, specific_power, torque_density, efficiency, **inputs):
    """Lightest closed gross mass (kg; NaN where no design closes) over the D designs of ``loads``, for
    every broadcast technology/mission point (shape T), and the index of the design that gives it
    (-1 where none).  ``inputs``: the other arguments of :func:`required_mass`."""
    req = required_mass(loads, payload, flight_time, specific_power, torque_density, efficiency, **inputs)
    m = loads["mass"]
    fixed = np.asarray(payload, float) + np.asarray(inputs.get("m_avionics", mb.AVIONICS_MASS_DEFAULT), float)
    fixed = np.broadcast_to(fixed, req.shape[:-2])[..., None, None]
    valid = ~loads["out_of_domain"] & (m > fixed)
    roots = light_roots(m, req / m - 1.0, valid)                      # T + (D,)
    r = np.where(np.isfinite(roots), roots, np.inf)
    best, g = np.argmin(r, axis=-1), np.min(r, axis=-1)
    ok = np.isfinite(g)
    return np.where(ok, g, np.nan), np.where(ok, best, -1)


def _least_closing(closes, n, lo, hi, rtol):
    """Lowest value in [lo, hi] for which ``closes(values)`` (vectorised over ``n`` cases) is True, by
    bisection in ln(value) to the relative tolerance ``rtol``: NaN where even ``hi`` does not close,
    ``lo`` where ``lo`` already does."""
    lo_v, hi_v = np.full(n, float(lo)), np.full(n, float(hi))
    ok_hi, ok_lo = closes(hi_v), closes(lo_v)
    while np.any(hi_v / lo_v > 1.0 + rtol):
        mid = np.sqrt(lo_v * hi_v)
        c = closes(mid)
        hi_v, lo_v = np.where(c, mid, hi_v), np.where(c, lo_v, mid)
    return np.where(ok_lo, float(lo), np.where(ok_hi, hi_v, np.nan))


def least_specific_power(loads, payload, flight_time, torque_density, efficiency, lo=1.0, hi=1e7,
                         rtol=1e-4, **inputs):
    """Lowest actuator specific power (W/kg) that closes the mission at some design of ``loads``, per
    torque density (array-like, N m/kg) at the given efficiency, by bisection in ln(specific power) to a
    relative tolerance ``rtol`` (the returned value closes; value/(1 + rtol) does not, on the mass grid of
    ``loads``).  NaN where the mission does not close even at ``hi`` (the torque density or the battery
    binds); ``lo`` where it closes already there."""
    td = np.atleast_1d(np.asarray(torque_density, float))
    return _least_closing(lambda sp: np.isfinite(gross_mass(loads, payload, flight_time, sp, td, efficiency,
                                                            **inputs)[0]), td.shape, lo, hi, rtol)


def least_torque_density(loads, payload, flight_time, specific_power, efficiency, lo=1e-2, hi=1e7,
                         rtol=1e-4, **inputs):
    """Lowest torque density (N m/kg) that closes the mission, per specific power (the mirror of
    :func:`least_specific_power`)."""
    sp = np.atleast_1d(np.asarray(specific_power, float))
    return _least_closing(lambda td: np.isfinite(gross_mass(loads, payload, flight_time, sp, td, efficiency,
                                                            **inputs)[0]), sp.shape, lo, hi, rtol)


def technology_map(loads, payload, flight_time, specific_powers, torque_densities, efficiency, **inputs):
    """Lightest closed gross mass (kg, NaN where infeasible) over the plane specific power x torque
    density at one efficiency: array (len(specific_powers), len(torque_densities)), and the index of
    the governing design."""
    sps, tds = np.atleast_1d(np.asarray(specific_powers, float)), np.atleast_1d(np.asarray(torque_densities, float))
    M, best = np.empty((sps.size, tds.size)), np.empty((sps.size, tds.size), int)
    for i, sp in enumerate(sps):                 # one row at a time: T x D x P values stay small
        M[i], best[i] = gross_mass(loads, payload, flight_time, sp, tds, efficiency, **inputs)
    return M, best


# ---- tornado ------------------------------------------------------------------------------------
#: the mass budget's inputs that are NOT sourced (physics.mass_budget says so) with a plausible range
#: (low, high) and why that range: name -> (low, high, units, reason)
UNSOURCED_RANGES = {
    "structure_fraction": (0.05, 0.30, "", "STRUCTURE_FRACTION_DEFAULT 0.15 is a placeholder; the range spans a "
                           "bare carbon-rod frame to a fuselage with landing gear and a payload bay"),
    "torque_density": (3.0, 30.0, "N m/kg", "bldc-gearbox torque density at the wing root after a gearhead, "
                       "10 N m/kg placeholder; the motor shaft alone gives 0.21 N m/kg (data sheet), a "
                       "gearhead multiplies it by its ratio less its own mass: a factor 3 either side"),
    "P_avionics": (0.0, 0.3, "W", "avionics power, 0 W by default (not modelled); up to 0.3 W for a "
                   "microcontroller, IMU and radio"),
    "specific_power": (500.0, 2000.0, "W/kg", "the what-if actuator's 1000 W/kg is a placeholder (the "
                       "sourced micro brushless motor gives 200 W/kg): a factor 2 either side"),
    "efficiency": (0.45, 0.80, "", "the what-if actuator's 0.63 is a placeholder (the sourced motor + "
                   "gearhead gives 0.316)"),
}


def tornado(payload, flight_time, inputs, ranges=None, aspect_ratio=mb.MISSION_DEFAULTS["aspect_ratio"],
            reduced_frequency=mb.MISSION_DEFAULTS["reduced_frequency"], eta=mb.MISSION_DEFAULTS["eta"],
            actuator=mb.MISSION_DEFAULTS["actuator"], options=None):
    """Sensitivity of the closed gross mass to each input of ``ranges`` ({name: (low, high, ...)}:
    default :data:`UNSOURCED_RANGES`) at a fixed design (AR, k, eta): the baseline ``inputs`` (promoted
    MissionSizing inputs, e.g. the what-if actuator) solved once, then each input set to its low and
    its high end, the others at the baseline, and the mission re-solved in closed loop
    (:func:`marsflap.explore.mission.solve_mission`).  An end where the mission does not close has
    gross mass NaN and the InfeasibleMissionError's message.

    Returns (baseline_kg, bars): bars a list of dicts (name, low, high, mass_low_kg, mass_high_kg,
    message_low, message_high, swing_kg) sorted by swing |mass_high - mass_low| (an infeasible end:
    infinite swing) from the largest down."""
    from ..groups.mission_sizing import InfeasibleMissionError
    from .mission import solve_mission
    ranges = UNSOURCED_RANGES if ranges is None else ranges

    def solve(values):
        try:
            prob = solve_mission(payload, flight_time, aspect_ratio, reduced_frequency, eta, actuator=actuator,
                                 options=options, **values)
            return float(prob.get_val("mass", units="kg")[0]), ""
        except InfeasibleMissionError as err:
            return float("nan"), str(err)

    base, msg = solve(dict(inputs))
    if not np.isfinite(base):
        raise InfeasibleMissionError(f"tornado: the baseline does not close: {msg}")
    bars = []
    for name, spec in ranges.items():
        low, high = float(spec[0]), float(spec[1])
        m_lo, msg_lo = solve({**inputs, name: low})
        m_hi, msg_hi = solve({**inputs, name: high})
        swing = abs(m_hi - m_lo) if np.isfinite(m_lo) and np.isfinite(m_hi) else float("inf")
        bars.append({"name": name, "low": low, "high": high, "mass_low_kg": m_lo, "mass_high_kg": m_hi,
                     "message_low": msg_lo, "message_high": msg_hi, "swing_kg": swing})
    bars.sort(key=lambda b: -b["swing_kg"])
    return base, bars

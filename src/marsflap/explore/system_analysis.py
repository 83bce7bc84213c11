"""A system analysis at scale: random designs over gross mass, AR, k, tip Mach, elastic fraction and
battery fraction, their flight time and payload from the mission mass budget, and the Pareto front of
flight time against payload (issue 20 item 5; after the system analyser of Dunne et al. 2020).

Each design is a vehicle of a given gross mass m with a battery of the fraction mu of it.  One open-loop
:class:`~marsflap.groups.mission_sizing.MissionBudget` evaluation at m (through
:func:`marsflap.groups.mission_scan.mass_spiral`, with payload 0 and a required flight time of 1 s) gives
the wings, structure, actuators and avionics (independent of the flight time) and the battery mass per
second of flight B (eq. 21 inverted, linear in the flight time), so that

    flight time t = mu m / B,    payload = m - m_avionics - m_wings - m_structure - m_actuators - mu m,

exactly the budget MissionSizing closes (a design with payload p and flight time t is the fixed point of
the mission (p, t)).  The designs are evaluated vectorised in chunks (one HoverVehicle Newton solve per
chunk, never a Python loop per design), each chunk a task of an executor of
:func:`marsflap.campaign.batch.make_executor` ('serial' in this process, 'dask' on a cluster).

Nothing is dropped silently: every design gets a ``status``: 'ok', 'infeasible: ...' (the budget does
not close: the non-battery items and the battery outweigh the vehicle; the largest item is named) or
'failed: ...' (outside the surrogates' training domain; the sizing Newton did not converge, with its
message; a non-finite result; a lost worker).
"""

import math
import time
import warnings

import numpy as np

from ..physics import mass_budget as mb
from ..physics.power import BATTERY_SPECIFIC_ENERGY_DEFAULT

#: sampled variables: name -> (low, high, scale); mass in kg.  AR and k span the surrogates' training
#: domain (and the paper's design space), the tip Mach number up to the paper's M_max = 0.1 (eq. 8),
#: eta the elastic fraction of both axes (0 rigid, 1 the paper's flexible wing), the battery fraction
#: the whole of [0, 1].  A range with low == high fixes the variable.
SAMPLE_RANGES = {"mass": (1e-3, 0.1, "log"), "aspect_ratio": (2.0, 6.0, "linear"),
                 "reduced_frequency": (0.2, 0.6, "linear"), "mach_max": (0.03, 0.1, "linear"),
                 "eta": (0.0, 1.0, "linear"), "battery_fraction": (0.0, 1.0, "linear")}

#: input sets of the mass budget: the sourced defaults, the what-if actuator of the mission README
#: section (unsourced placeholders: 1000 W/kg, efficiency 0.63, 2 g avionics) and the idealised limits of
#: Pohly et al. 2021 section 3.4 (epsilon = 1, the whole battery energy, no structure, avionics or
#: actuator mass; the wings keep the paper's 2.7 %), the bracket of the Dunne et al. 2020 comparison
INPUT_SETS = {
    "sourced": {},
    "what-if": {"specific_power": 1000.0, "efficiency": 0.63, "m_avionics": 0.002},
    "ideal": {"specific_power": 1e9, "torque_density": 1e9, "efficiency": 1.0, "m_avionics": 0.0,
              "structure_fraction": 0.0, "depth_of_discharge": 1.0},
}

#: designs per chunk (one vectorised budget run; about the fastest size per design on a CPU core)
CHUNK_SIZE = 2048

#: per-design result columns (SI: kg, s, W)
RESULT_COLUMNS = ("flight_time_s", "payload_kg", "m_wings_kg", "m_structure_kg", "m_actuators_kg",
                  "m_battery_kg", "m_avionics_kg", "P_electric_W")


def budget_inputs(inputs=None, actuator="bldc-gearbox"):
    """The mass-budget inputs (defaults of :mod:`marsflap.physics.mass_budget` and the actuator class)
    updated by ``inputs`` (a dict, or the name of one of :data:`INPUT_SETS`)."""
    if isinstance(inputs, str):
        if inputs not in INPUT_SETS:
            raise ValueError(f"inputs = {inputs!r} is unknown; allowed: {', '.join(INPUT_SETS)}")
        inputs = INPUT_SETS[inputs]
    cls = mb.actuator_class(actuator)
    out = {"specific_power": float(cls["specific_power"]), "torque_density": float(cls["torque_density"]),
           "efficiency": float(cls["efficiency"]), "specific_energy": BATTERY_SPECIFIC_ENERGY_DEFAULT,
           "depth_of_discharge": mb.DEPTH_OF_DISCHARGE_DEFAULT, "structure_fraction": mb.STRUCTURE_FRACTION_DEFAULT,
           "m_avionics": mb.AVIONICS_MASS_DEFAULT, "P_avionics": mb.AVIONICS_POWER_DEFAULT,
           "wing_mass_fraction": 0.027}
    unknown = sorted(set(inputs or {}) - set(out))
    if unknown:
        raise ValueError(f"unknown mass-budget inputs {unknown}; allowed: {', '.join(out)}")
    out.update(inputs or {})
    return out


def sample_designs(n, ranges=None, seed=0):
    """``n`` designs from a scrambled Sobol sequence (:class:`scipy.stats.qmc.Sobol`) over ``ranges``
    (default :data:`SAMPLE_RANGES`; {name: (low, high, 'linear' | 'log')}, a fixed variable where
    low == high).  The first ``n`` points of the sequence (its balance holds exactly for powers of 2).
    Returns {name: array (n,)}."""
    from scipy.stats import qmc
    ranges = dict(SAMPLE_RANGES if ranges is None else ranges)
    missing = sorted(set(SAMPLE_RANGES) - set(ranges))
    if missing:
        raise ValueError(f"sample_designs: ranges lack {missing}")
    n = int(n)
    if n < 1:
        raise ValueError(f"n = {n} must be >= 1")
    free = [k for k, (lo, hi, _) in ranges.items() if hi != lo]
    for k, (lo, hi, scale) in ranges.items():
        if hi < lo or scale not in ("linear", "log") or (scale == "log" and lo <= 0):
            raise ValueError(f"range of {k} = {(lo, hi, scale)!r}: need low <= high, scale 'linear' or 'log' "
                             "(log: low > 0)")
    u = np.empty((n, 0))
    if free:
        with warnings.catch_warnings():            # the balance warning for n not a power of 2
            warnings.simplefilter("ignore", UserWarning)
            u = qmc.Sobol(len(free), scramble=True, seed=seed).random(n)
    out = {}
    for k, (lo, hi, scale) in ranges.items():
        if k not in free:
            out[k] = np.full(n, float(lo))
            continue
        x = u[:, free.index(k)]
        out[k] = (np.exp(np.log(lo) + x * (np.log(hi) - np.log(lo))) if scale == "log" else lo + x * (hi - lo))
    return out


def _budget_values(designs, inputs):
    n = len(designs["mass"])
    vals = {k: np.full(n, float(v)) for k, v in inputs.items()}
    vals.update(m_payload=np.zeros(n), flight_time_required=np.ones(n),
                aspect_ratio=np.asarray(designs["aspect_ratio"], float),
                reduced_frequency=np.asarray(designs["reduced_frequency"], float),
                mach_max=np.asarray(designs["mach_max"], float), eta_flap=np.asarray(designs["eta"], float),
                eta_pitch=np.asarray(designs["eta"], float))
    return vals


def _evaluate(designs, inputs, options, status):
    """Evaluate designs (dict of arrays), splitting a chunk whose Newton solve fails in halves down to
    single designs, whose failure is recorded in ``status`` (a list of str, one per design)."""
    import openmdao.api as om
    from ..groups.mission_scan import mass_spiral
    n = len(designs["mass"])
    res = {k: np.full(n, np.nan) for k in RESULT_COLUMNS}
    ood = np.zeros(n, bool)
    try:
        sp = mass_spiral(_budget_values(designs, inputs), options, np.asarray(designs["mass"], float)[:, None])
    except om.AnalysisError as err:
        if n == 1:
            status[0] = "failed: sizing not converged: " + " ".join(str(err).split())[:300]
            return res, ood
        half = n // 2
        for sl in (slice(0, half), slice(half, n)):
            sub_status = status[sl]
            r, o = _evaluate({k: v[sl] for k, v in designs.items()}, inputs, options, sub_status)
            status[sl] = sub_status
            for k in RESULT_COLUMNS:
                res[k][sl] = r[k]
            ood[sl] = o
        return res, ood
    m = np.asarray(designs["mass"], float)
    mu = np.asarray(designs["battery_fraction"], float)
    B = sp["m_battery"][:, 0]                        # kg of battery per second of flight
    with np.errstate(divide="ignore", invalid="ignore"):
        res["flight_time_s"] = mu * m / B
    res["m_wings_kg"] = sp["m_wings"][:, 0]
    res["m_structure_kg"] = sp["m_structure"][:, 0]
    res["m_actuators_kg"] = sp["m_actuators"][:, 0]
    res["m_battery_kg"] = mu * m
    res["m_avionics_kg"] = np.full(n, float(inputs["m_avionics"]))
    res["P_electric_W"] = sp["P_electric"][:, 0]
    res["payload_kg"] = m - (res["m_avionics_kg"] + res["m_wings_kg"] + res["m_structure_kg"]
                             + res["m_actuators_kg"] + res["m_battery_kg"])
    ood = sp["out_of_domain"][:, 0].copy()
    return res, ood


def evaluate_chunk(designs, inputs, label="chunk", options=None):
    """Flight time, payload and mass items of a chunk of designs (one vectorised budget run), with a
    status per design (module docstring).  The task of :func:`run_system_analysis`'s executor: it never
    raises for a failed design.  ``label`` names the task (the Dask key).  Returns {results: {column:
    list}, status: list, error: None, seconds}."""
    from .mission_technology import BUDGET_OPTIONS
    t0 = time.time()
    opts = {**BUDGET_OPTIONS, **(options or {})}
    designs = {k: np.asarray(v, float) for k, v in designs.items()}
    n = len(designs["mass"])
    status = ["ok"] * n
    res, ood = _evaluate(designs, dict(inputs), opts, status)
    names = ("avionics", "wings", "structure", "actuators", "battery")
    items = np.stack([res["m_avionics_kg"], res["m_wings_kg"], res["m_structure_kg"], res["m_actuators_kg"],
                      res["m_battery_kg"]])
    for i in range(n):
        if status[i] != "ok":
            continue
        if ood[i]:
            status[i] = "failed: outside the surrogate training domain"
        elif not all(np.isfinite(res[k][i]) for k in RESULT_COLUMNS):
            status[i] = "failed: non-finite result"
        elif res["payload_kg"][i] < 0.0:
            status[i] = f"infeasible: payload < 0 (largest item: {names[int(np.argmax(items[:, i]))]})"
    return {"results": {k: v.tolist() for k, v in res.items()}, "status": status, "error": None,
            "seconds": time.time() - t0}


def run_system_analysis(designs, inputs=None, executor="serial", chunk_size=CHUNK_SIZE, options=None,
                        **executor_options):
    """Evaluate every design (dict of arrays from :func:`sample_designs`) with the mass-budget ``inputs``
    (:func:`budget_inputs`), in chunks of ``chunk_size`` designs, each chunk a task of
    :func:`marsflap.campaign.batch.make_executor` (``executor``: 'serial', 'dask' with
    ``executor_options`` such as n_workers or scheduler, or an executor object).

    Returns {designs, results: {column: array}, status: array of str, counts: {status: n}, seconds,
    chunks, executor}; results are in the order of the designs, a chunk lost by its worker has every
    design 'failed: <the executor's error>'."""
    from ..campaign.batch import make_executor
    inputs = budget_inputs(inputs)
    designs = {k: np.asarray(v, float) for k, v in designs.items()}
    n = len(designs["mass"])
    chunk_size = int(chunk_size)
    if chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size} must be >= 1")
    starts = list(range(0, n, chunk_size))
    args = [({k: v[s:s + chunk_size].tolist() for k, v in designs.items()}, inputs,
             f"system-analysis-{i:05d}-of-{len(starts)}", options) for i, s in enumerate(starts)]
    results = {k: np.full(n, np.nan) for k in RESULT_COLUMNS}
    status = np.empty(n, dtype=object)
    t0 = time.time()
    ex = make_executor(executor, **executor_options)
    try:
        for i, value in ex.map_unordered(evaluate_chunk, args):
            sl = slice(starts[i], min(starts[i] + chunk_size, n))
            if value.get("results") is None:
                status[sl] = f"failed: {value.get('error')}"
                continue
            for k in RESULT_COLUMNS:
                results[k][sl] = value["results"][k]
            status[sl] = value["status"]
    finally:
        ex.close()
    missing = np.array([s is None for s in status])
    status[missing] = "failed: chunk not run"
    kinds, counts = np.unique(status.astype(str), return_counts=True)
    return {"designs": designs, "inputs": inputs, "results": results, "status": status.astype(str),
            "counts": dict(zip(kinds.tolist(), counts.tolist())), "seconds": time.time() - t0,
            "chunks": len(starts), "executor": getattr(ex, "name", str(executor))}


def pareto_front(flight_time, payload):
    """Indices of the non-dominated points of (flight time, payload), both maximised, among the finite
    ones, sorted by increasing flight time.  A point is dominated when another has flight time >= and
    payload >= with at least one strictly greater; of exact duplicates one is kept."""
    t = np.asarray(flight_time, float)
    p = np.asarray(payload, float)
    idx = np.flatnonzero(np.isfinite(t) & np.isfinite(p))
    if idx.size == 0:
        return idx
    order = idx[np.lexsort((-p[idx], -t[idx]))]        # flight time descending, payload descending
    best = np.maximum.accumulate(p[order])
    keep = np.concatenate([[True], p[order][1:] > best[:-1]])
    return order[keep][::-1]


def feasible(result, mask=None):
    """Boolean mask of the 'ok' designs of a :func:`run_system_analysis` result (and ``mask``)."""
    ok = result["status"] == "ok"
    return ok if mask is None else ok & mask


def extremes(result, mask=None, min_flight_time=60.0):
    """The longest flight time (s) of the feasible designs (payload >= 0) and the largest payload (kg) of
    those that fly at least ``min_flight_time`` s, with the index of each design (NaN and -1 where none
    closes: a value of 0 would read as a design that hovers for no time)."""
    ok = feasible(result, mask)
    t, p = result["results"]["flight_time_s"], result["results"]["payload_kg"]
    out = {}
    i = np.flatnonzero(ok)
    out["max_flight_time_s"], out["i_flight_time"] = ((float(t[i].max()), int(i[np.argmax(t[i])])) if i.size
                                                      else (math.nan, -1))
    j = np.flatnonzero(ok & (t >= min_flight_time))
    out["max_payload_kg"], out["i_payload"] = ((float(p[j].max()), int(j[np.argmax(p[j])])) if j.size
                                               else (math.nan, -1))
    return out


def serial_vs_dask(n, chunk_size, workers):
    """Wall time of the same ``n`` designs (the ideal set) run serially and on a Dask LocalCluster of
    ``workers`` processes, whether they agree, and the serial estimates for 1e5 and 1e6 designs."""
    from ..campaign.run_outputs import machine_info
    designs = sample_designs(n, seed=7)
    res = {"designs": n, "chunk_size": chunk_size, "machine": machine_info()}
    t0 = time.time()
    s = run_system_analysis(designs, "ideal", executor="serial", chunk_size=chunk_size)
    res["serial_s"] = time.time() - t0
    t0 = time.time()
    d = run_system_analysis(designs, "ideal", executor="dask", chunk_size=chunk_size, n_workers=workers)
    res["dask_s_incl_cluster_start"] = time.time() - t0
    res["dask_workers"] = workers
    res["same_status"] = bool(np.all(s["status"] == d["status"]))
    res["max_abs_diff_flight_time_s"] = float(np.nanmax(np.abs(s["results"]["flight_time_s"] - d["results"]["flight_time_s"])))
    res["serial_ms_per_design"] = 1e3 * res["serial_s"] / n
    res["estimate_1e5_serial_s"] = res["serial_ms_per_design"] * 1e2
    res["estimate_1e6_serial_s"] = res["serial_ms_per_design"] * 1e3
    return res

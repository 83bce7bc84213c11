"""Mission feasibility: which payload x flight-time missions close a mass budget on Mars, for rigid,
partially elastic and flexible wings; the minimum-mass design of one mission checked against a grid;
the actuator class as a discrete choice; sanity numbers against Dunne et al. 2020 (with the sourced, the
what-if and an idealised input set, the limits of Pohly et al. 2021) and Ingenuity.

Model: :class:`marsflap.groups.mission_sizing.MissionSizing` (mass budget closed by a Newton loop on the
gross mass around HoverVehicle); the maps use its open loop (:func:`marsflap.explore.mission.feasibility_map`)
and are checked against closed-loop solves (verification.csv).

Two sets of actuator inputs: SOURCED, the defaults of :mod:`marsflap.physics.mass_budget` (the
bldc-gearbox class from the Orbray BMS10-1003 data sheet: 200 W/kg, efficiency 0.316, avionics 1.9 g),
and WHAT_IF, the former unsourced placeholders (1000 W/kg, efficiency 0.63, avionics 2 g) that show
what a four to five times better actuator would allow.  The optimisation example uses WHAT_IF because
no mission of interest closes with the sourced values.

The study is :func:`feasibility_study`; ``runs/mission_feasibility.py`` writes its tables ( mission_feasibility.png, feasibility_map.csv, verification.csv, optimum.csv, optimum_grid.csv,
actuator_doe.csv, required_specific_power.csv, comparison.csv), summary.json and the figure.
"""

from __future__ import annotations

import time

import numpy as np

from marsflap.physics import mass_budget as mb

from . import mission as ms
from . import mission_optimise as mo

WINGS = {"rigid (eta = 0)": 0.0, "partially elastic (eta = 0.5)": 0.5, "flexible (eta = 1)": 1.0}
DESIGN = (2.0, 0.2)                  # the paper's least-power baseline (Fig. 11)
MISSION = (0.005, 600.0, 1.0)        # payload kg, flight time s, eta of the optimisation example
#: the two actuator input sets (see the module docstring)
SOURCED = {}
WHAT_IF = {"specific_power": 1000.0, "efficiency": 0.63, "m_avionics": 0.002}
CASES = {"sourced": SOURCED, "what-if": WHAT_IF}
CASE_LABELS = {"sourced": "sourced actuator (200 W/kg, 31.6 %)", "what-if": "what-if actuator (1000 W/kg, 63 %)"}
#: the limiting assumptions of Pohly et al. 2021 section 3.4 (same group as Dunne et al. 2020, one year
#: later), used as an upper bound for the Dunne comparison: "epsilon = 1 (no loss of efficiency)", the full
#: battery energy used (eq. 21: t_f = S_b m_b / (<P>/epsilon), so DoD = 1), and the "'payload' ... includes
#: all of the masses that are not the battery - the structures, sensors, control actuators, electronics":
#: no structure, no avionics, massless actuators (specific power and torque density 1e9).  The wings keep
#: the paper's 2.7 %.  Dunne et al.'s own inputs were not readable (README "Against published systems").
IDEAL = {"specific_power": 1e9, "torque_density": 1e9, "efficiency": 1.0, "m_avionics": 0.0,
         "structure_fraction": 0.0, "depth_of_discharge": 1.0}
#: published reference numbers: Dunne et al. 2020 abstract (PMC8780952); Ingenuity 1.8 kg (Pohly et al.
#: 2021: "around 1.8 kg vehicle with a 1.21 m rotor diameter"; NASA), battery 273 g and power 350 W (the
#: Wikipedia infobox, citing the NASA landing press kit and mars.nasa.gov), flight 5 of 7 May 2021 "lasted
#: 108 seconds" (SlashGear, reporting NASA; flight 3: "The entire flight was about 80 seconds", news report)
DUNNE = {"flight_time_min": {0.0: 53.0, 1.0: 114.0}, "payload_g": {0.0: 28.0, 1.0: 61.0}}
INGENUITY = {"mass_kg": 1.8, "battery_kg": 0.273, "power_W": 350.0, "flight_s": 108.0}
#: the default actuator class (its sourced values)
CLS = mb.ACTUATOR_CLASSES["bldc-gearbox"]


def _maps(payloads, times, n_points, inputs):
    out = {}
    for label, eta in WINGS.items():
        out[label], _ = ms.feasibility_map(payloads, times, *DESIGN, eta=eta, n_points=n_points, **inputs)
    return out


def _verify(all_maps, payloads, times):
    rows = {k: [] for k in ("case", "wing", "payload_g", "flight_time_min", "map_mass_g", "closed_mass_g",
                            "rel_diff")}
    for case, maps in all_maps.items():
        _verify_case(case, maps, payloads, times, rows)
    return rows


def _verify_case(case, maps, payloads, times, rows):
    for label, eta in WINGS.items():
        M = maps[label]
        ok = np.argwhere(np.isfinite(M))
        for a, b in ok[np.linspace(0, len(ok) - 1, min(3, len(ok))).astype(int)] if len(ok) else []:
            closed = ms.solve_mission(payloads[a], times[b], *DESIGN, eta=eta,
                                      **CASES[case]).get_val("mass", units="kg")[0]
            rows["case"].append(case)
            rows["wing"].append(label)
            rows["payload_g"].append(payloads[a] * 1e3)
            rows["flight_time_min"].append(times[b] / 60)
            rows["map_mass_g"].append(M[a, b] * 1e3)
            rows["closed_mass_g"].append(closed * 1e3)
            rows["rel_diff"].append(M[a, b] / closed - 1)


def _class_limits(eta, max_gross, ARs, ks, n_points, inputs):
    """Max flight time (payload 0) and max payload (1 min flight) over designs AR x k with a gross mass
    <= max_gross, from the open-loop spirals (m_required = m_payload + m_avionics + A(m) + t B(m))."""
    best_t, best_p = (0.0, None), (0.0, None)
    m_av = inputs.get("m_avionics", mb.AVIONICS_MASS_DEFAULT)
    for AR in ARs:
        for k in ks:
            _, sp = ms.feasibility_map([0.0], [1.0], AR, k, eta=eta, n_points=n_points, max_mass=max_gross,
                                       **inputs)
            m = sp["mass"][0]
            ok = ~sp["out_of_domain"][0]
            spare = m - m_av - sp["A"]
            t = np.where(ok & (spare > 0), spare / sp["B"], 0.0)
            p = np.where(ok, spare - 60.0 * sp["B"], 0.0)
            i, j = int(np.argmax(t)), int(np.argmax(p))
            if t[i] > best_t[0]:
                best_t = (float(t[i]), (AR, k, float(m[i])))
            if p[j] > best_p[0]:
                best_p = (float(p[j]), (AR, k, float(m[j])))
    return best_t, best_p


def _required_specific_power(payload, flight_time, eta, efficiency, n_points, lo=50.0, hi=1e5):
    """The least actuator specific power (W/kg) at which a mission closes at DESIGN (other inputs the
    sourced defaults, the given efficiency), by bisection in log(specific power) on the open-loop map;
    NaN if it does not close even at ``hi``."""
    def closes(sp):
        M, _ = ms.feasibility_map([payload], [flight_time], *DESIGN, eta=eta, n_points=n_points,
                                  specific_power=sp, efficiency=efficiency)
        return bool(np.isfinite(M[0, 0]))
    if not closes(hi):
        return float("nan")
    for _ in range(14):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if closes(mid) else (mid, hi)
    return float(hi)


def _ingenuity(eta, ARs, ks):
    """The open-loop budget of a 1.8 kg flapper: over the designs AR x k, the one with the smallest
    mass_required/m inside the surrogates' training domain (else the smallest overall, flagged)."""
    opts = {"atmosphere": "mars-paper", "k_convention": "paper", "surrogate": "default", "maxiter": 20,
            "actuator": "bldc-gearbox", "pitch_actuated": True, "wing_mass_model": "fraction",
            "samples_per_period": 1000}
    m = INGENUITY["mass_kg"]
    AR, K = (a.ravel() for a in np.meshgrid(ARs, ks, indexing="ij"))
    n = AR.size
    vals = {"m_payload": np.zeros(n), "flight_time_required": np.ones(n), "aspect_ratio": AR, "reduced_frequency": K,
            "mach_max": 0.1 * np.ones(n), "eta_flap": eta * np.ones(n), "eta_pitch": eta * np.ones(n),
            "specific_power": CLS["specific_power"] * np.ones(n), "torque_density": CLS["torque_density"] * np.ones(n),
            "efficiency": CLS["efficiency"] * np.ones(n),
            "specific_energy": mb.BATTERY_SPECIFIC_ENERGY_DEFAULT * np.ones(n),
            "depth_of_discharge": mb.DEPTH_OF_DISCHARGE_DEFAULT * np.ones(n),
            "structure_fraction": mb.STRUCTURE_FRACTION_DEFAULT * np.ones(n),
            "m_avionics": mb.AVIONICS_MASS_DEFAULT * np.ones(n), "P_avionics": np.zeros(n),
            "wing_mass_fraction": 0.027 * np.ones(n)}
    sp = ms.mass_spiral(vals, opts, np.full((n, 1), m))
    A = (sp["m_wings"] + sp["m_structure"] + sp["m_actuators"])[:, 0]
    B = sp["m_battery"][:, 0]
    ood = sp["out_of_domain"][:, 0]
    score = np.where(ood, np.inf, A + B * 60)
    i = int(np.argmin(score)) if np.isfinite(score).any() else int(np.argmin(A + B * 60))
    spare = m - mb.AVIONICS_MASS_DEFAULT - A[i]
    return {"eta": eta, "aspect_ratio": float(AR[i]), "reduced_frequency": float(K[i]),
            "P_electric_W": float(sp["P_electric"][i, 0]), "actuators_kg": float(sp["m_actuators"][i, 0]),
            "max_flight_time_min": float(max(spare, 0) / B[i] / 60),
            "flight_time_with_ingenuity_battery_s": float(INGENUITY["battery_kg"] / B[i]),
            "out_of_domain": bool(ood[i])}


def feasibility_study(quick=False):
    """Run the whole study; returns ``(tables, messages, maps, summary)``: {file name: columns} of every
    CSV table, the actuator DOE's messages (text), the feasibility maps ({case: {wing: gross mass
    [payload, flight time]}} with their ``payloads`` and ``times``) and the summary dict.  ``quick``:
    small maps and grids (tests)."""
    t0 = time.time()
    n = 6 if quick else 30
    payloads = np.geomspace(0.5e-3, 0.2, n)
    times = np.geomspace(30.0, 7200.0, n)
    all_maps = {case: _maps(payloads, times, 25 if quick else 80, inputs) for case, inputs in CASES.items()}
    cols = {"payload_g": [], "flight_time_min": []}
    for case in CASES:
        for label in WINGS:
            cols[f"gross_mass_g {case} {label}"] = []
    for a, p in enumerate(payloads):
        for b, t in enumerate(times):
            cols["payload_g"].append(p * 1e3)
            cols["flight_time_min"].append(t / 60)
            for case, maps in all_maps.items():
                for label, M in maps.items():
                    cols[f"gross_mass_g {case} {label}"].append(M[a, b] * 1e3)
    tables = {"feasibility_map.csv": cols, "verification.csv": _verify(all_maps, payloads, times)}

    # the least specific power that closes the optimisation example, at the sourced and the what-if efficiency
    p, t, eta = MISSION
    req = {"efficiency": [CLS["efficiency"], WHAT_IF["efficiency"]],
           "required_specific_power_W_per_kg": [_required_specific_power(p, t, eta, e, 25 if quick else 60)
                                                for e in (CLS["efficiency"], WHAT_IF["efficiency"])]}
    tables["required_specific_power.csv"] = req

    # minimum gross mass of one mission over AR x k, checked against a grid
    p, t, eta = MISSION
    ng = 3 if quick else 5
    ARs, ks = np.linspace(*mo.AR_BOUNDS, ng), np.linspace(*mo.K_BOUNDS, ng)
    grid, msgs = ms.gross_mass_grid(p, t, ARs, ks, eta=eta, **WHAT_IF)
    tables["optimum_grid.csv"] = {"aspect_ratio": np.repeat(ARs, ng), "reduced_frequency": np.tile(ks, ng),
                                  "gross_mass_g": grid.ravel() * 1e3}
    opt = mo.minimise_gross_mass(p, t, eta=eta, **WHAT_IF)
    tables["optimum.csv"] = {"payload_g": [p * 1e3], "flight_time_min": [t / 60], "eta": [eta],
                             "aspect_ratio": [opt["aspect_ratio"]], "reduced_frequency": [opt["reduced_frequency"]],
                             "gross_mass_g": [opt["gross_mass_kg"] * 1e3], "grid_min_g": [np.nanmin(grid) * 1e3],
                             "slsqp_iterations": [opt["iterations"]], "success": [int(opt["success"])]}
    doe = mo.actuator_doe(p, t, eta=eta)          # every class with its own (sourced) values
    tables["actuator_doe.csv"] = {"actuator": [r["actuator"] for r in doe],
                                  "gross_mass_g": [r["gross_mass_kg"] * 1e3 for r in doe],
                                  "aspect_ratio": [r["aspect_ratio"] for r in doe],
                                  "reduced_frequency": [r["reduced_frequency"] for r in doe]}
    messages = "".join(f"{r['actuator']}: {r['message'] or 'feasible'}\n" for r in doe)

    # sanity: Dunne et al. 2020 (Marsbee class, gross mass <= 100 g) and Ingenuity (1.8 kg)
    cmp_rows = {"case": [], "quantity": [], "wing": [], "marsflap": [], "published": [],
                "design (AR, k, gross mass g)": []}
    dARs, dks = (np.linspace(2, 6, 2), np.linspace(0.2, 0.6, 2)) if quick else (np.linspace(2, 6, 3),
                                                                                       np.linspace(0.2, 0.6, 3))
    cmp_cases = {**CASES, "ideal (Pohly et al. 2021 limits)": IDEAL}
    for (case, inputs), (eta_c, wing) in ((c, w) for c in cmp_cases.items() for w in ((0.0, "rigid"), (1.0, "flexible"))):
        (tmax, dt), (pmax, dp) = _class_limits(eta_c, 0.1, dARs, dks, 25 if quick else 60, inputs)
        cmp_rows["case"] += [case, case]
        cmp_rows["quantity"] += ["max flight time (min), payload 0, gross <= 100 g",
                                 "max payload (g), 1 min flight, gross <= 100 g"]
        cmp_rows["wing"] += [wing, wing]
        cmp_rows["marsflap"] += [tmax / 60, pmax * 1e3]
        cmp_rows["published"] += [DUNNE["flight_time_min"][eta_c], DUNNE["payload_g"][eta_c]]
        cmp_rows["design (AR, k, gross mass g)"] += [
            "" if dt is None else f"{dt[0]:g}, {dt[1]:g}, {dt[2] * 1e3:.4g}",
            "" if dp is None else f"{dp[0]:g}, {dp[1]:g}, {dp[2] * 1e3:.4g}"]
    ing = [_ingenuity(e, dARs, dks) for e in (0.0, 1.0)]
    for r, wing in zip(ing, ("rigid", "flexible")):
        cmp_rows["case"] += ["sourced"] * 3
        cmp_rows["quantity"] += ["1.8 kg: electrical power (W)", "1.8 kg: flight time on a 273 g battery (s)",
                                 "1.8 kg: actuator mass (kg)"]
        cmp_rows["wing"] += [wing] * 3
        cmp_rows["marsflap"] += [r["P_electric_W"], r["flight_time_with_ingenuity_battery_s"], r["actuators_kg"]]
        cmp_rows["published"] += [INGENUITY["power_W"], INGENUITY["flight_s"], float("nan")]
        flag = " (outside training domain)" if r["out_of_domain"] else ""
        cmp_rows["design (AR, k, gross mass g)"] += [f"{r['aspect_ratio']:g}, {r['reduced_frequency']:g}, 1800{flag}"] * 3
    tables["comparison.csv"] = cmp_rows
    summary = {"design": DESIGN, "actuator": "bldc-gearbox", "defaults": {
        "specific_power_W_per_kg": CLS["specific_power"], "torque_density_Nm_per_kg": CLS["torque_density"],
        "efficiency": CLS["efficiency"], "structure_fraction": mb.STRUCTURE_FRACTION_DEFAULT,
        "avionics_g": mb.AVIONICS_MASS_DEFAULT * 1e3, "depth_of_discharge": mb.DEPTH_OF_DISCHARGE_DEFAULT},
        "what_if": WHAT_IF, "ideal_for_dunne_bound": IDEAL, "optimisation_inputs": "what-if",
        "feasible_share": {case: {k: float(np.mean(np.isfinite(M))) for k, M in maps.items()}
                           for case, maps in all_maps.items()},
        "required_specific_power_W_per_kg": dict(zip(("sourced_efficiency", "what_if_efficiency"),
                                                     req["required_specific_power_W_per_kg"])),
        "optimum": {k: opt[k] for k in ("aspect_ratio", "reduced_frequency", "gross_mass_kg", "iterations", "success")},
        "grid_min_kg": float(np.nanmin(grid)), "ingenuity_class": ing, "runtime_s": time.time() - t0}
    return tables, messages, {"maps": all_maps, "payloads": payloads, "times": times}, summary

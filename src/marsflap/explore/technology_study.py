"""What a mission needs from its actuators (issue 20 item 4), as one study: the feasibility map of a
mission in the technology plane (actuator specific power x torque density, at stated efficiencies), the
least specific power and torque density that close a set of missions, closed-loop checks of the map and
a tornado of the gross mass over the mass budget's unsourced inputs (:mod:`.mission_technology` does
the computing; ``runs/mission_technology.py`` writes and draws :func:`technology_study`'s results).
"""

from __future__ import annotations

import time

import numpy as np

from marsflap.physics import mass_budget as mb
from marsflap.surrogate.registry import model_label

from . import mission as ms
from . import mission_optimise as mo
from . import mission_technology as mt

#: the mission of the map and the tornado (that of runs/mission_feasibility.py): payload kg, flight time s,
#: elastic fraction (flexible wing)
MISSION = (0.005, 600.0, 1.0)
#: design grid of the map: the lightest closed design of AR x k counts
ARS, KS = np.linspace(2.0, 6.0, 5), np.array([0.2, 0.4, 0.6])
#: efficiencies of the boundaries: the sourced brushless + gearhead (0.316), 0.5, the what-if 0.63, ideal 1
EFFICIENCIES = (float(mb.ACTUATOR_CLASSES["bldc-gearbox"]["efficiency"]), 0.5, 0.63, 1.0)
#: the tornado's baseline: the what-if actuator (the former placeholders; no mission closes with the sourced
#: values, README "Mission sizing"), sourced values for everything else
WHAT_IF = {"specific_power": 1000.0, "efficiency": 0.63, "m_avionics": 0.002}
#: missions of the least-technology table: payload kg x flight time s
TABLE_PAYLOADS, TABLE_TIMES = (0.002, 0.005, 0.01, 0.02), (300.0, 600.0, 1800.0)
LABELS = {"structure_fraction": "structure fraction", "torque_density": "torque density (N m/kg)",
          "P_avionics": "avionics power (W)", "specific_power": "specific power (W/kg)",
          "efficiency": "efficiency"}


def technology_study(quick=False):
    """Run the study; returns ``(tables, plots, summary, markdown)``: {file name: CSV columns}, the
    arguments of the two figures ({'map': (M, sps, tds, boundaries, title), 'tornado': (base, bars,
    title)}), the summary dict and summary.md.  ``quick``: small grids (tests)."""
    t0 = time.time()
    payload, flight_time, eta = MISSION
    ars, ks = (ARS[::2], KS[:1]) if quick else (ARS, KS)
    AR, K = (a.ravel() for a in np.meshgrid(ars, ks, indexing="ij"))
    masses = np.geomspace(2e-3, 1.0, 60 if quick else 160)
    loads = mt.design_loads(AR, K, eta, masses)
    t_loads = time.time() - t0
    base_inputs = {k: v for k, v in mt.budget_defaults().items() if k in (
        "structure_fraction", "m_avionics", "P_avionics", "specific_energy", "depth_of_discharge")}
    n = 25 if quick else 90
    sps, tds = np.geomspace(30.0, 1e4, n), np.geomspace(0.3, 300.0, n)
    M, best = mt.technology_map(loads, payload, flight_time, sps, tds, EFFICIENCIES[0], **base_inputs)
    boundaries = {e: mt.least_specific_power(loads, payload, flight_time, tds, e, rtol=1e-3, **base_inputs)
                  for e in EFFICIENCIES}
    tables = {"technology_map.csv":
              {"specific_power_W_per_kg": np.repeat(sps, n), "torque_density_Nm_per_kg": np.tile(tds, n),
               "gross_mass_g": M.ravel() * 1e3,
               "aspect_ratio": np.where(best.ravel() >= 0, AR[best.ravel()], np.nan),
               "reduced_frequency": np.where(best.ravel() >= 0, K[best.ravel()], np.nan)}}

    # least technology for a set of missions, at the sourced and the what-if efficiency
    rows = {k: [] for k in ("payload_g", "flight_time_min", "efficiency", "least_specific_power_at_10_Nm_per_kg",
                            "least_specific_power_unlimited_torque", "least_torque_density_unlimited_power",
                            "closed_check_rel_diff")}
    for p in TABLE_PAYLOADS:
        for t in TABLE_TIMES:
            for e in (EFFICIENCIES[0], 0.63):
                sp10 = float(mt.least_specific_power(loads, p, t, 10.0, e, rtol=1e-3, **base_inputs)[0])
                spinf = float(mt.least_specific_power(loads, p, t, 1e9, e, rtol=1e-3, **base_inputs)[0])
                tdinf = float(mt.least_torque_density(loads, p, t, 1e9, e, rtol=1e-3, **base_inputs)[0])
                for k, v in zip(rows, (p * 1e3, t / 60, e, sp10, spinf, tdinf, np.nan)):
                    rows[k].append(v)
    # closed-loop checks of the map: 2 % above the least specific power at 10 N m/kg, at the map's design
    checks = {k: [] for k in ("payload_g", "flight_time_min", "efficiency", "specific_power_W_per_kg",
                              "aspect_ratio", "reduced_frequency", "map_mass_g", "closed_mass_g", "rel_diff")}
    picks = [(payload, flight_time, EFFICIENCIES[0]), (payload, flight_time, 0.63)]
    if not quick:
        picks.append((0.01, 1800.0, 0.63))
    for p, t, e in picks:
        sp = 1.02 * float(mt.least_specific_power(loads, p, t, 10.0, e, rtol=1e-3, **base_inputs)[0])
        if not np.isfinite(sp):
            continue
        g, i = mt.gross_mass(loads, p, t, sp, 10.0, e, **base_inputs)
        i = int(i)
        closed = float(ms.solve_mission(p, t, AR[i], K[i], eta, specific_power=sp, efficiency=e,
                                        options={"scan_points": 200}).get_val("mass", units="kg")[0])
        for k, v in zip(checks, (p * 1e3, t / 60, e, sp, AR[i], K[i], float(g) * 1e3, closed * 1e3,
                                 float(g) / closed - 1)):
            checks[k].append(v)
    tables["least_technology.csv"] = {k: v for k, v in rows.items() if k != "closed_check_rel_diff"}
    tables["map_checks.csv"] = checks

    # tornado: what-if baseline at its minimum-mass design, closed-loop re-solves at each range end
    opt = mo.minimise_gross_mass(payload, flight_time, eta=eta, **WHAT_IF)
    ranges = ({k: mt.UNSOURCED_RANGES[k] for k in ("structure_fraction", "torque_density")} if quick
              else mt.UNSOURCED_RANGES)
    base, bars = mt.tornado(payload, flight_time, WHAT_IF, ranges, aspect_ratio=opt["aspect_ratio"],
                            reduced_frequency=opt["reduced_frequency"], eta=eta)
    tables["tornado.csv"] = ({
        "input": [b["name"] for b in bars], "low": [b["low"] for b in bars], "high": [b["high"] for b in bars],
        "range_reason": [ranges[b["name"]][3] for b in bars],
        "gross_mass_low_g": [b["mass_low_kg"] * 1e3 for b in bars],
        "gross_mass_high_g": [b["mass_high_kg"] * 1e3 for b in bars],
        "message_low": [b["message_low"] for b in bars], "message_high": [b["message_high"] for b in bars]})

    label = model_label("default", "CL")
    g_pay = f"{payload * 1e3:g} g payload, {flight_time / 60:g} min, flexible wing (eta = {eta:g})"
    plots = {"map": (M, sps, tds, boundaries,
             f"Technology a Mars mission needs: {g_pay}; lightest of AR {ars.min():g}-{ars.max():g} x k "
             f"{ks.min():g}-{ks.max():g}, tip Mach 0.1\nsurrogate: {label}\n"
             f"grey: does not close; each line ends at the least torque density that closes.\n"
             f"Structure {mb.STRUCTURE_FRACTION_DEFAULT:.0%} and avionics power 0 W are "
             "unsourced assumptions; avionics 1.9 g, DoD 0.8, 500 kJ/kg sourced"),
             "tornado": (base, bars,
                 f"Gross mass over the unsourced mass-budget inputs: {g_pay}, AR {opt['aspect_ratio']:.3g}, "
                 f"k {opt['reduced_frequency']:.3g}\nbaseline: what-if actuator (1000 W/kg, 0.63, 2 g avionics; "
                 f"itself an assumption), every end re-solved in closed loop\nsurrogate: {label}")}
    i_sp = {e: float(mt.least_specific_power(loads, payload, flight_time, 10.0, e, rtol=1e-3, **base_inputs)[0])
            for e in EFFICIENCIES}
    summary = {"mission": {"payload_kg": payload, "flight_time_s": flight_time, "eta": eta},
               "design_grid": {"aspect_ratio": ars.tolist(), "reduced_frequency": ks.tolist(), "mach_max": 0.1},
               "mass_grid_kg": [float(masses[0]), float(masses[-1]), len(masses)],
               "least_specific_power_at_10_Nm_per_kg": i_sp,
               "least_specific_power_unlimited_torque": {
                   e: float(mt.least_specific_power(loads, payload, flight_time, 1e9, e, rtol=1e-3, **base_inputs)[0])
                   for e in EFFICIENCIES},
               "least_torque_density_unlimited_power": {
                   e: float(mt.least_torque_density(loads, payload, flight_time, 1e9, e, rtol=1e-3, **base_inputs)[0])
                   for e in EFFICIENCIES},
               "bisection_rtol": 1e-3, "tornado_design": {k: opt[k] for k in ("aspect_ratio", "reduced_frequency")},
               "tornado_baseline_g": base * 1e3, "loads_seconds": t_loads, "runtime_s": time.time() - t0}
    lines = [f"# What the mission {g_pay} needs", "", f"Surrogate: {label}", "",
             "| efficiency | least specific power at 10 N m/kg (W/kg) | with unlimited torque density (W/kg) | "
             "least torque density, unlimited power (N m/kg) |", "|---|---|---|---|"]
    for e in EFFICIENCIES:
        lines.append(f"| {e:.3g} | {i_sp[e]:.4g} | {summary['least_specific_power_unlimited_torque'][e]:.4g} | "
                     f"{summary['least_torque_density_unlimited_power'][e]:.4g} |")
    lines += ["", f"Tornado (baseline {base * 1e3:.4g} g, what-if actuator, AR {opt['aspect_ratio']:.3g}, "
              f"k {opt['reduced_frequency']:.3g}):", "", "| input | range | gross mass at low / high end (g) |",
              "|---|---|---|"]
    for b in bars:
        f = lambda v: f"{v * 1e3:.4g}" if np.isfinite(v) else "infeasible"  # noqa: E731
        lines.append(f"| {LABELS.get(b['name'], b['name'])} | {b['low']:g} – {b['high']:g} | "
                     f"{f(b['mass_low_kg'])} / {f(b['mass_high_kg'])} |")
    return tables, plots, summary, "\n".join(lines) + "\n"

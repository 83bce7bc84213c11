"""The data behind the paper's Figs. 8-11 (Pohly et al. 2021, section 3.4), from the vehicle model
(``HoverVehicle``): one wing's moments and powers over a period (Fig. 8), the power components of the
Table 3 designs (Fig. 9), specific power over AR x k x mass (Fig. 10) and the flexible wing's endurance
(Fig. 11).  The ``runs/fig*.py`` scripts draw them."""

from __future__ import annotations

import csv
import itertools

import numpy as np

from marsflap.problems import solve_hover_vehicle
from marsflap.physics import axis_power as ap
from marsflap.physics import inertial_power as ip
from marsflap.physics import moment_harmonics as mh
from marsflap.physics.wing import k_convention_factor
from marsflap.surrogate.phase_model import QUANTITIES, load_phase_model

MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
ASPECT_RATIOS = (2.0, 4.0, 6.0)
REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
COMPONENTS = (("P_inertial_flap", "inertial flap"), ("P_inertial_pitch", "inertial pitch"),
              ("P_aero_flap", "aero flap"), ("P_aero_pitch", "aero pitch"))
COLUMNS = ("Re", "f", "Phi", "R", "S", "m_w", "P_inertial_flap", "P_inertial_pitch", "P_aero_flap",
           "P_aero_pitch", "P_inertial", "P_aero", "P_total", "P_flexible", "P_specific",
           "P_flexible_specific")
UNITS = {"Re": None, "f": "Hz", "Phi": "deg", "R": "m", "S": "m**2", "m_w": "kg", "P_specific": "W/kg",
         "P_flexible_specific": "W/kg"}



def fig8_histories(mass=0.01, aspect_ratio=4.0, k=0.2, samples_per_period=400, phase_surrogate="default"):
    """(sizing values, inertial histories, aerodynamic histories from the phase model) of one wing of a
    design over a period: the data of Fig. 8 (moments and powers, eq. 15)."""
    prob = solve_hover_vehicle(mass, aspect_ratio, k)
    v = {n: float(prob.get_val(n)[0]) for n in
         ("f", "Phi", "R", "c_root", "c", "S", "rho", "U_ref", "Re", "m_w", "P_inertial_flap_wing",
          "P_inertial_pitch_wing", "P_aero_flap_wing", "P_aero_pitch_wing")}
    h = ip.inertial_time_history(v["f"], v["Phi"], v["R"], v["c_root"], v["m_w"],
                                 samples_per_period=samples_per_period)
    model = load_phase_model(phase_surrogate)
    x = np.array([[aspect_ratio, k * k_convention_factor("paper", model.k_convention), v["Re"]]])
    coeffs = model.predict(x)[0][0]                         # (quantity, 2 H + 1)
    M_ref = ap.moment_reference(v["rho"], v["U_ref"], v["S"], v["c"])
    cm = {q: mh.evaluate(coeffs[j], np.asarray(h["tau"]) % 1.0) for j, q in enumerate(QUANTITIES)}
    aero = {
        "M_flap": -cm["CM_flap"] * M_ref,                    # actuator against the air, N m
        "M_pitch": -cm["CM_pitch"] * M_ref,
        "p_flap": -np.asarray(h["phi_dot"]) * cm["CM_flap"] * M_ref,      # W, eq. 15 with air on wing
        "p_pitch": -np.asarray(h["alpha_dot"]) * cm["CM_pitch"] * M_ref,
        "label": model.manifest.get("label", phase_surrogate),
    }
    return v, h, aero


def fig9_components(masses=MASSES_KG, aspect_ratios=ASPECT_RATIOS, ks=REDUCED_FREQUENCIES):
    """The four power components (and totals) of the Table 3 designs: the data of Fig. 9."""
    cases = np.array(list(itertools.product(masses, aspect_ratios, ks)))
    prob = solve_hover_vehicle(cases[:, 0], cases[:, 1], cases[:, 2])
    data = {"mass_kg": cases[:, 0], "aspect_ratio": cases[:, 1], "k": cases[:, 2]}
    for name in COLUMNS:
        data[name] = prob.get_val(name, units=UNITS.get(name, "W")) if UNITS.get(name, "W") else prob.get_val(name)
    return data


def write_fig9_csv(path, data):
    """Fig. 9's table with units in the column names."""
    keys = list(data)
    header = [k if k in ("mass_kg", "aspect_ratio", "k", "Re") else f"{k}_{UNITS.get(k, 'W')}".replace("**", "").replace("/", "_per_")
              for k in keys]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in zip(*(np.asarray(data[k]) for k in keys)):
            w.writerow([f"{x:.6g}" for x in row])


def fig10_specific_power(masses, aspect_ratios=(2.0, 4.0, 6.0), ks=(0.2, 0.4, 0.6)):
    """Specific power (rigid and flexible) over AR x k x masses: the data of Fig. 10."""
    cases = np.array(list(itertools.product(aspect_ratios, ks, masses)))
    prob = solve_hover_vehicle(cases[:, 2], cases[:, 0], cases[:, 1])
    return {"aspect_ratio": cases[:, 0], "k": cases[:, 1], "mass_kg": cases[:, 2],
            "P_total_W": prob.get_val("P_total", units="W"),
            "P_specific_W_per_kg": prob.get_val("P_specific", units="W/kg"),
            "P_flexible_specific_W_per_kg": prob.get_val("P_flexible_specific", units="W/kg")}


def write_table(path, data):
    """A dict of equal-length columns as CSV, 6 significant digits."""
    keys = list(data)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(np.asarray(data[k]) for k in keys)):
            w.writerow([f"{x:.6g}" for x in row])


def fig11_flexible_endurance(masses_sweep, baseline_masses, n_mu, AR=2.0, k=0.2):
    """(specific power rigid/flexible over a mass sweep, payload and flight time over the battery fraction
    of the baseline masses): the data of Fig. 11 at AR, k."""
    sweep = solve_hover_vehicle(masses_sweep, AR, k)
    a = {"mass_kg": np.asarray(masses_sweep, dtype=float),
         "P_specific_rigid_W_per_kg": sweep.get_val("P_specific", units="W/kg"),
         "P_specific_flexible_W_per_kg": sweep.get_val("P_flexible_specific", units="W/kg")}
    mu = np.linspace(0.0, 1.0, n_mu)
    m, mu_grid = (g.ravel() for g in np.meshgrid(np.asarray(baseline_masses, dtype=float), mu, indexing="ij"))
    prob = solve_hover_vehicle(m, AR, k, battery_fraction=mu_grid)
    b = {"mass_kg": m, "battery_fraction": mu_grid,
         "payload_kg": prob.get_val("payload", units="kg"),
         "flight_time_flexible_min": prob.get_val("flight_time_flexible", units="min"),
         "flight_time_rigid_min": prob.get_val("flight_time", units="min"),
         "P_flexible_W": prob.get_val("P_flexible", units="W"),
         "P_total_W": prob.get_val("P_total", units="W")}
    return a, b

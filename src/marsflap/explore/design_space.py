"""The 36-case design space of Pohly et al. (2021), Table 3 (m = 1, 10, 100, 1000 g x AR 2, 4, 6 x
k 0.2, 0.4, 0.6), with wing size, kinematics, power (eq. 15-19) and flight time (eq. 21) at a stated
battery fraction; and the paper's Table 4: the 1 g and 10 g Mars designs beside a bumblebee and a
hummingbird hovering on Earth.

All numbers come from the full vehicle model (HoverVehicle).  For the animals the table gives the
literature morphology and kinematics (marsflap.physics.animals, sources there), the dimensionless
parameters they imply, and HoverVehicle's design for the same m, AR, k and tip Mach number on Earth
(atmosphere 'earth-isa', the consistent form of eq. 13, which the animals' measured k obeys), to show
how close the sizing comes to the animal.

:func:`design_space_files` builds the tables; ``runs/design_space_table.py`` writes them.
"""

from __future__ import annotations

import math

from marsflap.physics.animals import ANIMALS, animal_parameters

from .doe import solve_vectorised

PAPER_MASSES_KG = (1e-3, 1e-2, 1e-1, 1.0)
PAPER_ASPECT_RATIOS = (2.0, 4.0, 6.0)
PAPER_REDUCED_FREQUENCIES = (0.2, 0.4, 0.6)
#: the Mars designs of Table 4 ("small" and "medium"): the paper's showcase AR 4, k 0.2
TABLE4_MARS = ({"label": "small Mars vehicle (1 g)", "mass": 1e-3, "aspect_ratio": 4.0, "reduced_frequency": 0.2},
               {"label": "medium Mars vehicle (10 g)", "mass": 1e-2, "aspect_ratio": 4.0, "reduced_frequency": 0.2})

#: (column, source key, scale, format) of the 36-case table
TABLE3_COLUMNS = [
    ("m [g]", "mass", 1e3, "{:g}"), ("AR", "aspect_ratio", 1, "{:g}"), ("k", "reduced_frequency", 1, "{:g}"),
    ("Re", "Re", 1, "{:.0f}"), ("<CL>", "CL", 1, "{:.3f}"), ("c [cm]", "c", 100, "{:.2f}"),
    ("R [cm]", "R", 100, "{:.1f}"), ("S [cm^2]", "S", 1e4, "{:.1f}"), ("f [Hz]", "f", 1, "{:.1f}"),
    ("Phi [deg]", "Phi", 1, "{:.1f}"), ("P_inertial [W]", "P_inertial", 1, "{:.4g}"),
    ("P_aero [W]", "P_aero", 1, "{:.4g}"), ("P_total [W]", "P_total", 1, "{:.4g}"),
    ("P* [W/kg]", "P_specific", 1, "{:.4g}"), ("P*_flexible [W/kg]", "P_flexible_specific", 1, "{:.4g}"),
    ("t_f [min]", "flight_time", 1, "{:.2f}"), ("t_f flexible [min]", "flight_time_flexible", 1, "{:.1f}"),
    ("payload [g]", "payload", 1e3, "{:.4g}"),
]


def markdown(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def design_space(masses, battery_fraction):
    cases = [{"mass": m, "aspect_ratio": ar, "reduced_frequency": k}
             for m in masses for ar in PAPER_ASPECT_RATIOS for k in PAPER_REDUCED_FREQUENCIES]
    res, wall, _ = solve_vectorised(cases, domain_check="warn", battery_fraction=battery_fraction)
    return res, wall


def table4(battery_fraction):
    """Rows of Table 4 (dicts of parameter -> value) and their labels."""
    mars, _, _ = solve_vectorised(TABLE4_MARS, domain_check="warn", battery_fraction=battery_fraction)
    rows = []
    for i, d in enumerate(TABLE4_MARS):
        rows.append({"design": d["label"], "planet": "Mars (mars-paper)", "m [g]": d["mass"] * 1e3,
                     "g [m/s^2]": mars["g"][i], "rho [kg/m^3]": mars["rho"][i], "M_tip": 0.1,
                     "AR": d["aspect_ratio"], "k": d["reduced_frequency"],
                     "Re": mars["Re"][i], "Phi [deg]": mars["Phi"][i], "f [Hz]": mars["f"][i],
                     "R [mm]": mars["R"][i] * 1e3, "c [mm]": mars["c"][i] * 1e3, "S [mm^2]": mars["S"][i] * 1e6,
                     "U_ref [m/s]": mars["U_ref"][i], "<CL>": mars["CL"][i], "P* [W/kg]": mars["P_specific"][i],
                     "source": "HoverVehicle (mars-paper, eq. 13 as in the paper)"})
    for animal in ANIMALS:
        p = animal_parameters(animal)
        rows.append({"design": animal.name, "planet": "Earth (ISA sea level)", "m [g]": p["mass_kg"] * 1e3,
                     "g [m/s^2]": p["g_m_s2"], "rho [kg/m^3]": p["rho_kg_m3"], "M_tip": p["mach_tip"],
                     "AR": p["aspect_ratio"], "k": p["k"], "Re": p["Re"],
                     "Phi [deg]": p["Phi_deg"], "f [Hz]": p["f_Hz"], "R [mm]": p["R_m"] * 1e3,
                     "c [mm]": p["c_m"] * 1e3, "S [mm^2]": p["S_m2"] * 1e6, "U_ref [m/s]": p["U_ref_m_s"],
                     "<CL>": p["CL_hover"], "P* [W/kg]": math.nan,
                     "source": f"measured: {animal.source}; <CL> = m g/(rho U_ref^2 S) needed to hover"})
        model, _, _ = solve_vectorised(
            [{"mass": p["mass_kg"], "aspect_ratio": p["aspect_ratio"], "reduced_frequency": p["k"]}],
            domain_check="warn", atmosphere="earth-isa", k_convention="consistent",
            battery_fraction=battery_fraction, extra_inputs={"mach_max": p["mach_tip"]})
        rows.append({"design": f"  HoverVehicle at the {animal.name.split(' (')[0]}'s m, AR, k, M_tip",
                     "planet": "Earth (earth-isa)", "m [g]": p["mass_kg"] * 1e3, "g [m/s^2]": model["g"][0],
                     "rho [kg/m^3]": model["rho"][0], "M_tip": p["mach_tip"], "AR": p["aspect_ratio"], "k": p["k"], "Re": model["Re"][0], "Phi [deg]": model["Phi"][0],
                     "f [Hz]": model["f"][0], "R [mm]": model["R"][0] * 1e3, "c [mm]": model["c"][0] * 1e3,
                     "S [mm^2]": model["S"][0] * 1e6, "U_ref [m/s]": model["U_ref"][0], "<CL>": model["CL"][0],
                     "P* [W/kg]": model["P_specific"][0],
                     "source": "HoverVehicle (earth-isa, consistent eq. 13, wings 2.7 % of m)"})
    return rows


def fmt(v):
    if isinstance(v, str):
        return v
    if not math.isfinite(v):
        return "-"
    return f"{v:.4g}"


def design_space_files(masses, battery_fraction):
    """({file name: CSV columns or markdown text}, the 36-case results): design_space.csv/.md (Table 3)
    and table4.csv/.md (Table 4: the Mars designs beside hovering animals on Earth)."""
    res, wall = design_space(masses, battery_fraction)
    n = len(res["mass"])
    cols = {name: res[key] * scale for name, key, scale, _ in TABLE3_COLUMNS}
    files = {"design_space.csv": cols}
    rows = [[f.format(cols[name][i]) for name, _, _, f in TABLE3_COLUMNS] for i in range(n)]
    md = (f"# Design space (Pohly et al. 2021, Table 3): {n} cases\n\n"
          f"HoverVehicle, atmosphere mars-paper, wings 2.7 % of m, battery fraction {battery_fraction:g}, "
          f"specific energy 500 kJ/kg, efficiency 1 (eq. 21).  Solved as one vectorised problem in {wall:.2f} s.\n\n"
          + markdown([c[0] for c in TABLE3_COLUMNS], rows))
    files["design_space.md"] = md
    t4 = table4(battery_fraction)
    keys = list(t4[0])
    files["table4.csv"] = {k: [r[k] for r in t4] for k in keys}
    files["table4.md"] = (
        "# Mars designs beside hovering animals on Earth (cf. Pohly et al. 2021, Table 4)\n\n"
        + markdown(keys[:-1], [[fmt(r[k]) for k in keys[:-1]] for r in t4])
        + "\nSources:\n\n" + "".join(f"- {r['design'].strip()}: {r['source']}\n" for r in t4))
    return files, res

"""The family of Mars hover solutions (Pohly et al. 2021, Fig. 5) as a DOE of the vehicle model
(``DOEDriver`` with a recorder), checked against one vectorised solve of the same cases
(``runs/family_of_solutions.py`` writes and draws :func:`family_study`'s results)."""

from __future__ import annotations

import math

import numpy as np

from .doe import FAMILY_OUTPUTS, family_cases, read_doe, run_doe, solve_vectorised

#: the insect-regime limits drawn on the figure (section 3.1 of the paper): Re of insects <~ 10^4,
#: and a flapping amplitude of at most 90 deg (eq. 13 with a 180-deg stroke)
RE_LIMIT = 1.0e4
PHI_LIMIT_DEG = 90.0
COMPARED = ("Re", "CL", "c", "R", "S", "f", "Phi", "P_total", "P_specific", "flight_time")
#: the columns of family.csv
FAMILY_CSV_ORDER = ["mass", "aspect_ratio", "reduced_frequency", "success", *FAMILY_OUTPUTS, "vectorised_R_m", "msg"]


def family_study(n_mass, recorder_path, progress=True):
    """Run the family's DOE (recorded in ``recorder_path``) and the vectorised solve of the same cases;
    returns ``(family, summary, worst)``: the DOE's columns (with the vectorised R), the summary dict and
    the largest relative difference between the two solves (NaN when no case succeeded)."""
    cases = family_cases(n_mass)
    rec, doe_s, _ = run_doe(cases, recorder_path, domain_check="raise", progress=progress,
                            name="family")
    fam = read_doe(rec)
    vec, vec_s, _ = solve_vectorised(cases, domain_check="warn")
    ok = fam["success"]
    diff = {k: float(np.nanmax(np.abs(fam[k][ok] / vec[k][ok] - 1.0))) if ok.any() else math.nan
            for k in COMPARED}
    worst = max(diff.values()) if ok.any() else math.nan
    faster = "vectorised" if vec_s < doe_s else "DOEDriver"
    fam["vectorised_R_m"] = vec["R"]
    summary = {
        "cases": len(cases), "succeeded": int(ok.sum()), "failed": int((~ok).sum()),
        "failed_messages": [m for m, s in zip(fam["msg"], ok) if not s][:10],
        "doe_wall_s": doe_s, "doe_per_case_ms": 1e3 * doe_s / len(cases),
        "vectorised_wall_s": vec_s, "faster": faster, "speed_ratio": max(doe_s, vec_s) / min(doe_s, vec_s),
        "max_relative_difference_doe_vs_vectorised": diff,
        "Re_range": [float(np.nanmin(fam["Re"])), float(np.nanmax(fam["Re"]))],
        "designs_above_Re_limit": int(np.sum(fam["Re"][ok] > RE_LIMIT)),
        "Phi_range_deg": [float(np.nanmin(fam["Phi"])), float(np.nanmax(fam["Phi"]))],
        "battery_fraction": 0.5,
    }
    return fam, summary, worst

"""The plan of the five-input NS campaign (issue 22, item 1): which (AR, k, Re, A, delta) cases to run,
why, and in which order, kept in one JSON file (``plan.json``) that the run script extends batch by batch.

* **Start set** (role ``train``, batch 0): :data:`N_START` points of a scrambled Sobol sequence over the box
  (:func:`marsflap.campaign.adaptive_sampling.sobol_points`, seed :data:`SEED`).
* **Held-out set** (role ``test``): the first :data:`N_TEST` points of a second scrambled Sobol stream
  (seed + 1) that lie inside the limits of a real design (relevance 1: Re <= 10^4, Phi <= 90 deg, local
  Mach <= 0.3); they are never trained on, and the stopping test is judged on them: the region a design
  optimisation uses, sampled space-filling.
* **Adaptive batches** (role ``train``, batch 1, 2, ...): added by :func:`add_batch` (the selection is
  :func:`marsflap.campaign.adaptive_sampling.select_batch`'s).
* **Mesh-correction ladders** (:data:`LADDER_POINTS`): the medium / baseline / fine levels (2 periods,
  maxCo 1, as the resolution studies) at the box centre (AR 4, k 0.4, Re 1225) with (A, delta) =
  (30 deg, 1) and (60 deg, 3), beside the existing ladder at the paper's (45 deg, 2)
  (``runs/results/resolution_study/AR4_k0.4_Re1225``): the correction r(AR, k, Re) of the v3 data was
  learned at A = 45 deg, delta = 2 only, and these two ladders measure whether it transfers
  (:func:`marsflap.campaign.kinematics_fit.correction_transfer`).  (60 deg, 3) has a local Mach number of
  0.32 at that point, just past the relevance limit: the sharpest rotation the campaign samples much.

Every case of the campaign counts against :data:`~marsflap.campaign.adaptive_sampling.BUDGET` (250),
ladder levels included (:func:`budget_used`).  A case maps to its NS design as the database's grid cases
do (:func:`marsflap.campaign.designs.grid_design_values`, eq. 8-11 and 13-14, paper k convention) with the
case's A and delta in the eq. 4 pitch motion (:func:`kinematics_design`).  Records carry the five inputs
in their ``point`` (A in degrees).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from marsflap.cfd.design import design_from_sizing
from marsflap.cfd.settings import RunSettings

from . import adaptive_sampling as ads
from .batch import Case
from .resolution_study import record_name

FORMAT = "marsflap-kinematics-plan/1"
SEED = 22
N_START = 64
N_TEST = 24
ROLES = ("train", "test")
#: (study folder, point) of the mesh-correction transfer ladders
LADDER_CENTRE = {"aspect_ratio": 4.0, "reduced_frequency": 0.4, "Re": 1225.0}
LADDER_POINTS = (("AR4_k0.4_Re1225_A30_d1", {**LADDER_CENTRE, "pitch_amplitude": 30.0, "delta": 1.0}),
                 ("AR4_k0.4_Re1225_A60_d3", {**LADDER_CENTRE, "pitch_amplitude": 60.0, "delta": 3.0}))
LADDER_LEVELS = ("medium", "baseline", "fine")
#: the existing ladder at the paper's kinematics (same AR, k, Re) under runs/results/resolution_study
LADDER_REFERENCE = "AR4_k0.4_Re1225"
LADDER_PERIODS = 2


def kinematics_design(point, label=""):
    """The NS design (:class:`~marsflap.cfd.design.FlappingDesign`) of a five-input point: the grid mapping
    of (AR, k, Re) (eq. 8-11, 13-14) with the point's pitch amplitude (deg) and delta in eq. 4."""
    from .designs import grid_design_values
    ads.point_matrix([point])                                  # names every missing input
    v = grid_design_values(point["aspect_ratio"], point["reduced_frequency"], point["Re"])
    return design_from_sizing(v["c"], v["R"], v["f"], v["Phi"], v["rho"], v["mu"], v["U_ref"], mass=v["mass"],
                              g=v["g"], A=math.radians(point["pitch_amplitude"]), delta=point["delta"],
                              label=label or "AR={aspect_ratio:g} k={reduced_frequency:g} Re={Re:.0f} "
                                             "A={pitch_amplitude:.1f}deg delta={delta:.2f}".format(**point))


def held_out_points(n, seed, limits=None, max_draws=20):
    """The first ``n`` points of the Sobol stream ``seed`` inside the design limits (relevance 1)."""
    found, drawn = [], 0
    for _ in range(max_draws):
        x = ads.sobol_points(4 * n, seed, skip=drawn)
        drawn += len(x)
        w = ads.relevance(x, limits)
        found += [row for row, wi in zip(x, w) if wi >= 1.0 - 1e-12]
        if len(found) >= n:
            return np.array(found[:n])
    raise ValueError(f"only {len(found)} of {drawn} Sobol points lie inside the design limits; asked for {n}")


def make_plan(n_start=N_START, n_test=N_TEST, seed=SEED, ladders=LADDER_POINTS, ladder_levels=LADDER_LEVELS,
              settings=None, limits=None):
    """A new plan (dict): the start set, the held-out set and the ladders (module docstring)."""
    settings = settings or RunSettings()
    settings.check()
    start = ads.sobol_points(n_start, seed)
    test = held_out_points(n_test, seed + 1, limits) if n_test else np.zeros((0, 5))
    cases = [{"case_id": f"start_{i:03d}", "role": "train", "batch": 0, "point": ads.point_dict(x),
              "why": f"scrambled Sobol start set (seed {seed}), point {i}"} for i, x in enumerate(start)]
    cases += [{"case_id": f"test_{i:03d}", "role": "test", "batch": 0, "point": ads.point_dict(x),
               "why": f"held-out: Sobol stream seed {seed + 1}, inside the design limits"} for i, x in enumerate(test)]
    plan = {"format": FORMAT, "seed": seed, "box": {n: list(v) for n, v in ads.BOX.items()},
            "limits": {**ads.LIMITS, **(limits or {})}, "budget": ads.BUDGET, "settings": settings.to_dict(),
            "cases": cases,
            "ladders": [{"study": s, "point": dict(p), "levels": list(ladder_levels), "reference": LADDER_REFERENCE,
                         "n_periods": LADDER_PERIODS} for s, p in ladders]}
    check_budget(plan)
    return plan


def budget_used(plan):
    """NS cases the plan holds: every train and test case and every ladder level."""
    return len(plan["cases"]) + sum(len(lad["levels"]) for lad in plan["ladders"])


def check_budget(plan):
    used = budget_used(plan)
    if used > plan.get("budget", ads.BUDGET):
        raise ValueError(f"the plan holds {used} NS cases; the budget is {plan.get('budget', ads.BUDGET)}")
    return used


def add_batch(plan, points, why):
    """Append the adaptive batch ``points`` (box points) as the next batch; ``why``: one text per point.
    Returns the new case ids.  Raises when the budget would be exceeded."""
    points = (ads.point_matrix(points) if len(points) and isinstance(points[0], dict)
              else np.asarray(points, dtype=float).reshape(-1, len(ads.INPUT_NAMES)))
    if len(points) == 0:
        return []
    why = [why] * len(points) if isinstance(why, str) else list(why)
    if len(why) != len(points):
        raise ValueError(f"{len(why)} reasons for {len(points)} points")
    batch = 1 + max((c["batch"] for c in plan["cases"]), default=0)
    left = plan.get("budget", ads.BUDGET) - budget_used(plan)
    if len(points) > left:
        raise ValueError(f"batch of {len(points)} cases exceeds the budget left ({left} of {plan.get('budget')})")
    ids = [f"adapt{batch:02d}_{i:02d}" for i in range(len(points))]
    plan["cases"] += [{"case_id": cid, "role": "train", "batch": batch, "point": ads.point_dict(x), "why": w}
                      for cid, x, w in zip(ids, points, why)]
    return ids


def run_settings(plan):
    return RunSettings(**plan["settings"])


def plan_cases(plan, roles=ROLES):
    """The train/test cases of the plan as a batch (:class:`~.batch.Case` list, the plan's settings), in
    run order: batch by batch, the held-out cases interleaved with the start set (one after every
    N_START / N_TEST start cases), so that a campaign stopped early can already be tested."""
    chosen = [c for c in plan["cases"] if c["role"] in roles]
    start = [c for c in chosen if c["batch"] == 0 and c["role"] == "train"]
    test = [c for c in chosen if c["role"] == "test"]
    ordered = []
    every = max(1, round(len(start) / max(len(test), 1)))
    for i, c in enumerate(start):
        ordered.append(c)
        if (i + 1) % every == 0 and test:
            ordered.append(test.pop(0))
    ordered += test + sorted((c for c in chosen if c["batch"] > 0), key=lambda c: (c["batch"], c["case_id"]))
    return [Case(c["case_id"], kinematics_design(c["point"]), {**c["point"], "role": c["role"],
                                                               "batch": c["batch"]}) for c in ordered]


def ladder_batches(plan):
    """[(study, cases)] of the ladders: one case per level (2 periods, maxCo 1, the plan's other settings),
    its id the resolution studies' record stem (``mesh_<level>_Co1_P2``), so that
    :func:`marsflap.campaign.mesh_ladders.read_ladders` reads them."""
    base = plan["settings"]
    out = []
    for lad in plan["ladders"]:
        design = kinematics_design(lad["point"], label=f"ladder {lad['study']}")
        cases = []
        for lv in lad["levels"]:
            st = RunSettings(**{**base, "level": lv, "n_periods": lad["n_periods"], "max_courant": 1.0})
            cases.append(Case(Path(record_name("mesh", st)).stem, design, {**lad["point"], "role": "ladder"}, st))
        out.append((lad["study"], cases))
    return out


def read_plan(path):
    """The plan in ``path``; a clear error when it is missing or not a plan."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no campaign plan yet (write it with the 'plan' step)")
    plan = json.loads(path.read_text())
    if plan.get("format") != FORMAT:
        raise ValueError(f"{path}: format {plan.get('format')!r} is not {FORMAT!r}")
    return plan


def write_plan(path, plan):
    """Write the plan atomically (checks the budget first)."""
    check_budget(plan)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(plan, indent=1) + "\n")
    tmp.replace(path)
    return path

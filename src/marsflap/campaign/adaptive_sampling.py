"""Adaptive sampling of the five-input NS campaign over (AR, k, Re, A, delta) (issue 22, item 1).

The paper's surrogate has three inputs (AR, k, Re) at fixed pitch amplitude A = 45 deg and rotation
shape delta = 2 (Pohly et al. 2021, sections 2.2 and 2.4.1).  This module is the sampling logic of a
campaign that adds A and delta; it is plain numpy/scipy on numbers (no NS run, no training, no git):

* **Box** (:data:`BOX`): AR, k and Re over the existing NS database's training domain
  (:data:`marsflap.surrogate.grid.TRAINING_DOMAIN`: AR 2-6, k 0.2-0.6, Re 100-15 000), A over
  [25, 65] deg and delta over [0.5, 5] (issue 22).  Unit-cube coordinates (:func:`to_unit`) are linear
  in AR, k and A and logarithmic in Re and delta (:data:`LOG_VARIABLES`): Re as in the grid (log-spaced
  levels); delta because it sets the rotation time scale (the pitch rate at stroke reversal is
  A 2 pi f delta / tanh delta, linear in delta for delta > 2, while the waveform's shape changes most
  below 2), so a log scale spends as many samples on 0.5-1.6 as on 1.6-5.
* **Start set** (:func:`sobol_points`): a scrambled Sobol sequence (``scipy.stats.qmc.Sobol``,
  Owen scrambling) in the unit cube, mapped to the box.
* **Relevance** (:func:`relevance`) of a point to real designs: 1 inside the limits of a design --
  Re <= 10^4 (the insect regime, section 3.1 of the paper; ``explore.design_limits.RE_MAX_DEFAULT``),
  Phi <= 90 deg (``PHI_MAX_DEG_DEFAULT``, issue 22 item 3) and the cycle-maximum local Mach number
  <= 0.3 (``physics.local_mach.LOCAL_MACH_LIMIT_DEFAULT``, the incompressibility bound of the NS model)
  -- and exp(-sum_j (excess_j / scale_j)^2) outside, floored at :data:`RELEVANCE_FLOOR` so that the whole
  training box keeps being sampled (the optimiser's training-domain constraint is the box).  Excess and
  scale (:data:`DECAY`): ln(Re / 10^4) over ln 1.5 (weight 1/e at the box's Re 15 000), Phi - 90 deg over
  15 deg, M - 0.3 over 0.05.  A candidate maps to its design exactly as the campaign's cases do
  (:func:`marsflap.campaign.designs.grid_design_values`: eq. 8-11, 13-14, mars-paper atmosphere,
  M_tip = 0.1), so Phi = 1/(2 k AR) (paper's eq. 13) and the local Mach number is
  :func:`marsflap.physics.local_mach.local_mach_max` of that design with the candidate's A and delta
  (all candidates in one vectorised call; :func:`trailing_edge_mach` is the closed-form lower bound
  it reduces to for near-sinusoidal flapping: max(M_tip, 8 k A delta / (pi tanh delta) M_tip)).
* **Next batch** (:func:`select_batch`): the candidates with the largest score = disagreement x
  relevance, the disagreement being each output's ensemble std over |mean|, divided by that output's
  target max error (:data:`TARGETS`), the largest over the outputs; picked greedily with a minimum
  unit-cube distance between the picks and to the cases already planned.
* **Mixed batches** (:func:`propose_batch`): a share (:data:`SPACE_FILLING_FRACTION`) of each batch is
  picked space-filling (maximin distance to the planned cases) among the candidates inside the limits.
* **Stopping test** (:func:`stop_test`): the held-out cases' eq. 7 errors, <CL> max < 3 % and
  mean < 1 %, C_P,flap and C_P,pitch max < 5 % (issue 22).
* **Budget** (:data:`BUDGET` = 250 NS cases, every case of the campaign: start set, held-out set,
  adaptive batches, ladders) and the learning curve (:func:`learning_curve_row`,
  :func:`write_learning_curve`: JSON + CSV of the errors against the number of cases).
"""

from __future__ import annotations

import csv
import io
import json
import math
import warnings
from pathlib import Path

import numpy as np

from marsflap.physics import local_mach, wing
from marsflap.surrogate import grid

#: the five inputs, in order (A in degrees, delta dimensionless)
INPUT_NAMES = ("aspect_ratio", "reduced_frequency", "Re", "pitch_amplitude", "delta")
#: the sampled box: AR, k, Re of the existing NS database; A and delta of issue 22
BOX = {**{n: tuple(grid.TRAINING_DOMAIN[n]) for n in grid.INPUT_NAMES},
       "pitch_amplitude": (25.0, 65.0), "delta": (0.5, 5.0)}
#: inputs sampled (and fitted) on a logarithmic scale
LOG_VARIABLES = ("Re", "delta")
#: the paper's kinematics (section 2.2): where the three-input database lies in the box
PAPER_KINEMATICS = {"pitch_amplitude": 45.0, "delta": 2.0}
#: at most this many NS cases in the campaign (issue 22)
BUDGET = 250
#: held-out eq. 7 targets, percent (issue 22; eq. 7 of Pohly et al. 2021)
TARGETS = {"CL": {"max_percent": 3.0, "mean_percent": 1.0},
           "CP_aero_flap": {"max_percent": 5.0}, "CP_aero_pitch": {"max_percent": 5.0}}
#: limits of a real design (module docstring for their sources)
LIMITS = {"Re": 1.0e4, "Phi_deg": 90.0, "local_mach": local_mach.LOCAL_MACH_LIMIT_DEFAULT}
#: decay scale of the relevance outside each limit (excess measure in the module docstring)
DECAY = {"Re": math.log(1.5), "Phi_deg": 15.0, "local_mach": 0.05}
RELEVANCE_FLOOR = 0.05
#: default minimum unit-cube distance between picks (about 1/3 of a Sobol cell side at 64 points)
MIN_DISTANCE = 0.1


def _check_box_points(points):
    x = np.atleast_2d(np.asarray(points, dtype=float))
    if x.shape[1] != len(INPUT_NAMES):
        raise ValueError(f"points have {x.shape[1]} columns; expected {len(INPUT_NAMES)}: {', '.join(INPUT_NAMES)}")
    for j, n in enumerate(INPUT_NAMES):
        lo, hi = BOX[n]
        tol = 1e-9 * max(abs(lo), abs(hi))
        bad = ~np.isfinite(x[:, j]) | (x[:, j] < lo - tol) | (x[:, j] > hi + tol)
        if bad.any():
            raise ValueError(f"{n} = {float(x[bad, j][0])!r} is outside the campaign box [{lo:g}, {hi:g}]")
    return x


def _scales():
    lo = np.array([math.log(BOX[n][0]) if n in LOG_VARIABLES else BOX[n][0] for n in INPUT_NAMES])
    hi = np.array([math.log(BOX[n][1]) if n in LOG_VARIABLES else BOX[n][1] for n in INPUT_NAMES])
    return lo, hi, np.array([n in LOG_VARIABLES for n in INPUT_NAMES])


def to_unit(points):
    """Box points (n, 5) -> unit-cube coordinates (linear in AR, k, A; log in Re, delta)."""
    x = _check_box_points(points)
    lo, hi, is_log = _scales()
    f = np.where(is_log, np.log(np.where(is_log, x, 1.0)), x)
    return np.clip((f - lo) / (hi - lo), 0.0, 1.0)


def from_unit(u):
    """Unit-cube coordinates (n, 5) -> box points."""
    u = np.atleast_2d(np.asarray(u, dtype=float))
    if u.shape[1] != len(INPUT_NAMES) or np.any((u < 0) | (u > 1)) or not np.all(np.isfinite(u)):
        raise ValueError(f"unit-cube points must be (n, {len(INPUT_NAMES)}) with every value in [0, 1]")
    lo, hi, is_log = _scales()
    f = lo + u * (hi - lo)
    return np.where(is_log, np.exp(f), f)


def sobol_points(n, seed, skip=0):
    """``n`` points of a scrambled Sobol sequence (``scipy.stats.qmc.Sobol``, seeded) in the box,
    after skipping the first ``skip`` points of the same sequence (separate streams: other seeds)."""
    from scipy.stats import qmc
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ValueError(f"n = {n!r} must be an integer >= 1")
    engine = qmc.Sobol(d=len(INPUT_NAMES), scramble=True, seed=seed)
    with warnings.catch_warnings():                 # balance warning for n not a power of two
        warnings.simplefilter("ignore", UserWarning)
        if skip:
            engine.fast_forward(int(skip))
        return from_unit(engine.random(int(n)))


def point_dict(row):
    """A box point (sequence of 5) as the campaign's point dict."""
    return {n: float(v) for n, v in zip(INPUT_NAMES, row)}


def point_matrix(points):
    """A list of point dicts -> (n, 5) array; a missing input raises naming it."""
    rows = []
    for p in points:
        missing = [n for n in INPUT_NAMES if n not in p]
        if missing:
            raise ValueError(f"point {p} lacks {missing}")
        rows.append([float(p[n]) for n in INPUT_NAMES])
    return np.array(rows, dtype=float).reshape(-1, len(INPUT_NAMES))


# ---------------------------------------------------------------------------------- relevance

def design_quantities(points):
    """{'Re', 'Phi_deg', 'local_mach', 'trailing_edge_mach'} of each point's design (module docstring)."""
    from .designs import MACH_MAX, grid_design_values
    x = _check_box_points(points)
    vals = [grid_design_values(ar, k, re) for ar, k, re in x[:, :3]]
    f = np.array([v["f"] for v in vals])
    Phi = np.array([v["Phi"] for v in vals])
    R = np.array([v["R"] for v in vals])
    c_root = wing.ROOT_TO_MEAN_CHORD * np.array([v["c"] for v in vals])
    a = np.array([v["U_ref"] / (wing.R2_HAT * MACH_MAX) for v in vals])         # U_ref = r2 M_max a (eq. 8-9)
    A = np.radians(x[:, 3])
    lm = local_mach.local_mach_max(f, Phi, R, c_root, a, delta=x[:, 4], A=A)
    return {"Re": x[:, 2], "Phi_deg": np.degrees(Phi), "local_mach": lm["mach"],
            "trailing_edge_mach": trailing_edge_mach(x[:, 1], A, x[:, 4], MACH_MAX)}


def trailing_edge_mach(k, A, delta, mach_tip=0.1):
    """max(M_tip, M_TE): M_TE = c_root max|alpha_dot| / a of the root trailing edge at stroke reversal.
    With alpha = A tanh(delta sin wt)/tanh delta (eq. 4), max|alpha_dot| = 2 pi f A delta / tanh delta; with
    eq. 8 (2 pi f Phi R = M_tip a for a near-sinusoidal flap), c_root = 4 c / pi and eq. 13
    (Phi = 1/(2 k AR)): M_TE = 8 k A delta / (pi tanh delta) M_tip (``A`` in rad).  For kappa = 0.01 it
    equals the exact maximum (:func:`marsflap.physics.local_mach.local_mach_max`) to 2e-5 relative over
    4096 Sobol points of the box (the flap and pitch peaks do not overlap); a cheap check, not the weight."""
    k, A, delta = (np.asarray(v, dtype=float) for v in (k, A, delta))
    return np.maximum(mach_tip, 8.0 * k * A * delta / (math.pi * np.tanh(delta)) * mach_tip)


def relevance(points, limits=None, quantities=None):
    """Relevance weight in [RELEVANCE_FLOOR, 1] of each box point (module docstring); ``limits``
    overrides entries of :data:`LIMITS` (e.g. {'local_mach': 0.2}); ``quantities``: precomputed
    :func:`design_quantities`."""
    lim = {**LIMITS, **(limits or {})}
    unknown = set(lim) - set(LIMITS)
    if unknown:
        raise ValueError(f"unknown limits {sorted(unknown)}; allowed: {', '.join(LIMITS)}")
    q = quantities if quantities is not None else design_quantities(points)
    excess = {"Re": np.maximum(0.0, np.log(q["Re"] / lim["Re"])),
              "Phi_deg": np.maximum(0.0, q["Phi_deg"] - lim["Phi_deg"]),
              "local_mach": np.maximum(0.0, q["local_mach"] - lim["local_mach"])}
    z = sum((excess[n] / DECAY[n]) ** 2 for n in LIMITS)
    return np.maximum(RELEVANCE_FLOOR, np.exp(-z))


# ----------------------------------------------------------------------------- next batch

def disagreement(predictions):
    """Score of the ensembles' disagreement per candidate: max over outputs of (std / |mean|) / target
    max error (fraction).  ``predictions``: {output: (mean, std)} over the same candidates."""
    if not predictions:
        raise ValueError("no ensemble predictions to score")
    scores = []
    for o, (mean, std) in predictions.items():
        if o not in TARGETS:
            raise ValueError(f"output {o!r} has no target; allowed: {', '.join(TARGETS)}")
        mean, std = np.asarray(mean, dtype=float), np.asarray(std, dtype=float)
        scores.append(std / np.maximum(np.abs(mean), 1e-12) / (TARGETS[o]["max_percent"] / 100.0))
    return np.max(scores, axis=0)


def select_batch(candidates, score, n, existing=(), min_distance=MIN_DISTANCE):
    """Indices of up to ``n`` candidates (box points) with the largest ``score``, picked greedily so that
    every pick is at least ``min_distance`` (unit cube) from the other picks and from ``existing`` (box
    points already planned).  Fewer come back when the distance rule leaves no more candidates."""
    u = to_unit(candidates)
    score = np.asarray(score, dtype=float)
    if score.shape != (u.shape[0],) or not np.all(np.isfinite(score)):
        raise ValueError(f"score must hold one finite value per candidate ({u.shape[0]})")
    if not min_distance >= 0:
        raise ValueError(f"min_distance = {min_distance!r} must be >= 0")
    ok = np.ones(len(u), dtype=bool)
    if len(existing):
        e = to_unit(existing)
        d = np.min(np.linalg.norm(u[:, None, :] - e[None, :, :], axis=2), axis=1)
        ok &= d >= min_distance
    picks = []
    while len(picks) < n and ok.any():
        i = int(np.flatnonzero(ok)[np.argmax(score[ok])])
        picks.append(i)
        ok &= np.linalg.norm(u - u[i], axis=1) >= max(min_distance, 1e-12)
    return picks


def space_filling_picks(candidates, n, existing=(), eligible=None, min_distance=MIN_DISTANCE):
    """Indices of up to ``n`` candidates (box points) picked greedily farthest (unit cube) from ``existing``
    and from each other (maximin), among the ``eligible`` ones (a mask; default all), none nearer than
    ``min_distance`` to those."""
    u = to_unit(candidates)
    ok = np.ones(len(u), dtype=bool) if eligible is None else np.asarray(eligible, dtype=bool).copy()
    nearest = (np.min(np.linalg.norm(u[:, None, :] - to_unit(existing)[None, :, :], axis=2), axis=1)
               if len(existing) else np.full(len(u), np.inf))
    picks = []
    while len(picks) < n:
        free = ok & (nearest >= min_distance)
        if not free.any():
            break
        i = int(np.flatnonzero(free)[np.argmax(nearest[free])])
        picks.append(i)
        ok[i] = False
        nearest = np.minimum(nearest, np.linalg.norm(u - u[i], axis=1))
    return picks


#: default share of a batch picked space-filling inside the design limits (:func:`propose_batch`)
SPACE_FILLING_FRACTION = 0.5


def propose_batch(predict, existing, n, seed, n_candidates=4096, min_distance=MIN_DISTANCE, limits=None,
                  space_filling=SPACE_FILLING_FRACTION):
    """(points, reasons) of the next batch from ``n_candidates`` points of a fresh scrambled Sobol stream
    (``seed``): ``n - round(space_filling n)`` picked by score = :func:`disagreement` x :func:`relevance`
    (:func:`select_batch`), the rest space-filling among the candidates inside the design limits
    (relevance 1; :func:`space_filling_picks`), all away from ``existing`` (box points already planned)
    and from each other.  The held-out mean error is an average over the relevant box, while the
    disagreement peaks at the box's edges and corners (where the adaptive picks of 2026-12-20/21 went),
    so the space-filling share samples the interior where the held-out cases lie.  ``predict(x)``:
    {output: (mean, std)} of the ensembles trained on the cases so far."""
    if not 0.0 <= space_filling <= 1.0:
        raise ValueError(f"space_filling = {space_filling!r} must be in [0, 1]")
    cand = sobol_points(n_candidates, seed)
    rel = relevance(cand, limits)
    dis = disagreement(predict(cand))
    score = dis * rel
    n_fill = int(round(space_filling * n))
    picks = select_batch(cand, score, n - n_fill, existing, min_distance)
    why = [f"adaptive: disagreement {dis[i]:.3g} x relevance {rel[i]:.3g} = {score[i]:.3g} "
           f"(best of {n_candidates} Sobol candidates, seed {seed})" for i in picks]
    taken = np.concatenate([np.reshape(existing, (-1, len(INPUT_NAMES))), cand[picks]])
    fill = space_filling_picks(cand, n_fill, taken, eligible=rel >= 1.0, min_distance=min_distance)
    u, ut = to_unit(cand), to_unit(taken)
    why += [f"space-filling: unit-cube distance {np.min(np.linalg.norm(ut - u[i], axis=1)):.3g} to the nearest "
            f"planned case, inside the design limits (disagreement {dis[i]:.3g}; of {n_candidates} Sobol "
            f"candidates, seed {seed})" for i in fill]
    return cand[picks + fill], why


# ---------------------------------------------------------------------------- stopping rule

def stop_test(metrics):
    """(met, reasons) of the held-out eq. 7 errors ``metrics`` ({output: {'max_percent', 'mean_percent'}})
    against :data:`TARGETS`; an output without metrics counts as not met."""
    reasons = []
    for o, target in TARGETS.items():
        m = metrics.get(o)
        if m is None:
            reasons.append(f"{o}: no held-out errors")
            continue
        for key, limit in target.items():
            if not m[key] < limit:
                reasons.append(f"{o} {key.split('_')[0]} {m[key]:.2f} % >= {limit:g} %")
    return not reasons, reasons


# --------------------------------------------------------------------------- learning curve

CURVE_FIELDS = ("mode", "n_campaign_train", "n_slice", "n_train", "n_test", "cases_run", "CL_max", "CL_mean",
                "CP_aero_flap_max", "CP_aero_flap_mean", "CP_aero_pitch_max", "CP_aero_pitch_mean",
                "CL_test_std", "CL_vs_3input_max", "CL_vs_3input_mean", "stop_met", "fitted")


def learning_curve_row(mode, n_campaign_train, n_slice, n_test, cases_run, metrics, test_std=None, fitted="",
                       slice_check=None):
    """One learning-curve row: errors (percent) of ``mode`` against the number of cases; ``slice_check``
    (:func:`marsflap.campaign.kinematics_fit.paper_slice_check`) adds the <CL> difference from the three-input
    model at A 45 deg, delta 2."""
    met, _ = stop_test(metrics)
    row = {"mode": mode, "n_campaign_train": int(n_campaign_train), "n_slice": int(n_slice),
           "n_train": int(n_campaign_train + n_slice), "n_test": int(n_test), "cases_run": int(cases_run),
           "CL_test_std": None if test_std is None else float(test_std), "stop_met": bool(met), "fitted": fitted}
    cl = ((slice_check or {}).get("outputs") or {}).get("CL") or {}
    row["CL_vs_3input_max"], row["CL_vs_3input_mean"] = cl.get("max_percent"), cl.get("mean_percent")
    for o in TARGETS:
        m = metrics.get(o, {})
        row[f"{o}_max"] = m.get("max_percent")
        row[f"{o}_mean"] = m.get("mean_percent")
    return row


def read_learning_curve(path):
    """The rows of a learning-curve JSON (``[]`` if there is none yet)."""
    path = Path(path)
    return json.loads(path.read_text())["rows"] if path.exists() else []


def write_learning_curve(path, row):
    """Add ``row`` to the curve at ``path`` (.json; a .csv beside it), replacing a row of the same mode
    and training-set size (a refit on the same cases); rows sorted by mode, then size.  Returns the rows."""
    path = Path(path).with_suffix(".json")
    rows = [r for r in read_learning_curve(path)
            if (r["mode"], r["n_train"], r["n_test"]) != (row["mode"], row["n_train"], row["n_test"])] + [row]
    rows.sort(key=lambda r: (r["mode"], r["n_train"], r["n_test"]))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"targets_percent": TARGETS, "budget": BUDGET, "rows": rows}, indent=1) + "\n")
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CURVE_FIELDS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in CURVE_FIELDS})
    path.with_suffix(".csv").write_text(buf.getvalue())
    return rows

"""Data set, fit, held-out test and mesh-correction transfer check of the five-input NS campaign (issue 22).

* :func:`campaign_dataset`: the finished records as a :class:`~marsflap.surrogate.dataset.Dataset` over
  (AR, k, Re, A, delta) (:data:`~marsflap.campaign.adaptive_sampling.INPUT_NAMES`; A in degrees) with the
  cycle means over periods 2..n of <CL>, C_P,flap and C_P,pitch, the held-out cases as its split.  Records
  without A and delta in their point (the three-input database) read as the paper's A = 45 deg,
  delta = 2 (:func:`marsflap.campaign.records.point_with_kinematics`), so the 125 v2 grid cases can join
  as the A = 45 deg, delta = 2 slice of the box without being rewritten.
* The v3 data are the medium mesh times the mesh correction r(AR, k, Re)
  (:func:`marsflap.campaign.mesh_correction.corrected_dataset` with
  ``runs/results/mesh_correction_v3/correction.json``); the same function is applied here, so r is
  evaluated at each case's (AR, k, Re) and **ignores A and delta** -- an assumption that the ladders of
  :mod:`.kinematics_plan` test (:func:`correction_transfer`).
* :func:`fit`, mode ``'ns'``: one ensemble per output on the NS values (``train_ensemble``, power
  coefficients in log space as the shipped models); mode ``'qs-ratio'`` (multi-fidelity): the networks
  learn NS / QS, the ratio of the NS value to the quasi-steady blade-element model's
  (:func:`marsflap.physics.quasi_steady.evaluate` with the case's A and delta: the low-fidelity trend,
  which carries the first-order dependence on A and delta), and predict QS x ratio; mode ``'ns-gp'``: one
  Gaussian process per output on ln of the NS values
  (:func:`marsflap.surrogate.training.train_gaussian_process`), the regression for a smooth response at a
  few hundred points, whose posterior std is its disagreement.
* :func:`evaluate`: eq. 7 errors on the held-out cases (Pohly et al. 2021), the input of the stopping
  test and the learning curve.
* :func:`cross_validate`: K-fold cross-validation of the networks' size and weight decay on the training
  cases alone; the fit then uses the best settings per output.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from marsflap.surrogate.dataset import Dataset
from marsflap.surrogate.gaussian_process import load_surrogate

from . import records as rec_mod
from .adaptive_sampling import BOX, INPUT_NAMES, TARGETS
from .database import RESULT_KEYS

OUTPUTS = tuple(TARGETS)
MODES = ("ns", "qs-ratio", "ns-gp")
#: outputs fitted in log space in mode 'ns' (as marsflap.surrogate.build.LOG_OUTPUTS); every ratio in 'qs-ratio'
LOG_OUTPUTS = ("CP_aero_flap", "CP_aero_pitch")
#: quasi-steady resolution (that of the shipped quasi-steady data set)
QS_SAMPLES, QS_SPAN = 400, 24


def campaign_dataset(records, test_ids=(), name="ns_kinematics", correction=None):
    """The finished cases among ``records`` ({case_id: schema-2 record}) as a five-input data set; the
    held-out ``test_ids`` that finished are its split; ``correction``: a mesh ``correction.json`` to apply
    (module docstring).  Raises when no case has finished."""
    done = [r for r in records.values() if r.get("status") == "done"]
    if not done:
        raise ValueError("no finished NS cases to build the five-input data set from")
    points = [rec_mod.point_with_kinematics(r) for r in done]
    res = [rec_mod.flat_results(r) for r in done]
    for r, p, x in zip(done, points, res):
        missing = [n for n in INPUT_NAMES if n not in p] + [RESULT_KEYS[o] for o in OUTPUTS
                                                          if not isinstance(x.get(RESULT_KEYS[o]), (int, float))]
        if missing:
            raise ValueError(f"NS case {r['case_id']}: its record lacks {missing}")
    ids = [r["case_id"] for r in done]
    filled = ["point" if "pitch_amplitude" in (r.get("point") or {}) else "design/paper" for r in done]
    ds = Dataset(
        name=name,
        inputs={n: np.array([float(p[n]) for p in points]) for n in INPUT_NAMES},
        outputs={o: np.array([float(x[RESULT_KEYS[o]]) for x in res]) for o in OUTPUTS},
        case_ids=ids,
        source={"kind": "3D incompressible laminar Navier-Stokes (OpenFOAM pimpleFoam, moving mesh)",
                "fidelity": "high",
                "label": "Navier-Stokes (OpenFOAM, " + "/".join(sorted({r["settings"]["level"] for r in done}))
                         + " mesh, five inputs; high fidelity)",
                "kinematics": {"k_convention": "paper", "kappa": 0.01, "inputs": "pitch_amplitude (deg), delta",
                               "mapping": "marsflap.campaign.kinematics_plan.kinematics_design"},
                "averaging": rec_mod.WINDOWS["periods-2-n"], "averaging_window": "periods-2-n",
                "box": {n: list(v) for n, v in BOX.items()}},
        provenance={"role": [str((r.get("point") or {}).get("role", "v2-slice")) for r in done],
                    "kinematics_from": filled,
                    "level": [r["settings"].get("level", "") for r in done],
                    "wall_s": [str(x.get("wall_s", "")) for x in res],
                    "case_dir": [r.get("case_dir", "") for r in done]},
        variables={"pitch_amplitude": {"units": "deg"}},
    )
    present = [c for c in test_ids if c in set(ids)]
    ds.split = {"seed": None, "test_case_ids": present,
                "rule": "the campaign's held-out cases (role test) that finished"}
    if correction is not None:
        from .mesh_correction import corrected_dataset
        ds = corrected_dataset(ds, correction)
    return ds


def campaign_phase_dataset(records, test_ids=(), name="ns_kinematics_phase", correction=None):
    """The phase data set (Fourier coefficients of C_L, C_M,flap, C_M,pitch over the phase, from each record's
    phase-binned histories) of the finished cases over the five inputs, the held-out ``test_ids`` as its
    split; with ``correction``, the histories scaled by the mesh correction r(AR, k, Re) as the v3 phase model
    (:func:`marsflap.campaign.mesh_correction.corrected_dataset` with ``histories=True``).  Unlike the means'
    data set, A is in **radians** here: the unit of the variable table (``pitch_amplitude``) that the phase
    component feeds and that the history metrics' eq. 4 rates take."""
    from marsflap.surrogate.phase_model import records_phase_dataset
    means = campaign_dataset(records, test_ids, correction=None)

    def point(rec):
        pt = rec_mod.point_with_kinematics(rec)
        return {**pt, "pitch_amplitude": math.radians(pt["pitch_amplitude"])}
    source = {**means.source, "kinematics": {**means.source["kinematics"], "inputs": "pitch_amplitude (rad), delta"}}
    ds = records_phase_dataset(list(records.values()), name, source=source, input_names=INPUT_NAMES,
                               point=point, test_case_ids=list(test_ids))
    if correction is not None:
        from .mesh_correction import corrected_dataset
        ds = corrected_dataset(ds, correction, histories=True)
    return ds


def fit_phase(dataset, out_dir, n_members=5, seed=0, adam_steps=1500, lbfgs_steps=300):
    """The five-input phase model (POD + one score ensemble per mode,
    :func:`marsflap.surrogate.phase_model.train_phase_model`) on a :func:`campaign_phase_dataset`, written to
    ``out_dir``; returns (model, its held-out history metrics)."""
    from marsflap.surrogate.phase_model import train_phase_model
    model = train_phase_model(dataset, out_dir, n_members=n_members, seed=seed, input_names=INPUT_NAMES,
                              adam_steps=adam_steps, lbfgs_steps=lbfgs_steps)
    return model, model.manifest["metrics"]["test"]


def quasi_steady_outputs(x):
    """{output: values} of the quasi-steady model at box points ``x`` (n, 5) (A in degrees)."""
    from marsflap.physics import quasi_steady
    rows = [quasi_steady.evaluate(ar, k, re, delta=d, pitch_amplitude=math.radians(a),
                                  samples_per_period=QS_SAMPLES, n_span=QS_SPAN)
            for ar, k, re, a, d in np.atleast_2d(x)]
    out = {o: np.array([r[o] for r in rows]) for o in OUTPUTS}
    for o, v in out.items():
        if np.any(~(v > 0)):
            i = int(np.flatnonzero(~(v > 0))[0])
            raise ValueError(f"quasi-steady {o} = {v[i]!r} at {np.atleast_2d(x)[i]} is not positive: no ratio")
    return out


class KinematicsModel:
    """The fitted ensembles of one mode; :meth:`predict` gives {output: (mean, std)}."""

    def __init__(self, mode, ensembles, info=None):
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r} is unknown; allowed: {', '.join(MODES)}")
        self.mode, self.ensembles, self.info = mode, dict(ensembles), dict(info or {})

    def predict(self, x, relative=False):
        """{output: (mean, std)} at box points ``x``; ``relative``: in mode 'qs-ratio' skip the quasi-steady
        factor (the relative spread std/|mean| is the same, and the QS evaluation is not needed)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        qs = quasi_steady_outputs(x) if self.mode == "qs-ratio" and not relative else None
        out = {}
        for o, ens in self.ensembles.items():
            mean, std = ens.predict(x)
            if qs is not None:
                mean, std = mean * qs[o], std * qs[o]
            out[o] = (mean, std)
        return out

    def save(self, directory):
        d = Path(directory) / self.mode
        for o, ens in self.ensembles.items():
            ens.save(d / o)
        (d / "model.json").write_text(json.dumps({"mode": self.mode, "outputs": list(self.ensembles),
                                                  **self.info}, indent=1) + "\n")
        return d

    @classmethod
    def load(cls, directory, mode):
        d = Path(directory) / mode
        info = json.loads((d / "model.json").read_text())
        return cls(mode, {o: load_surrogate(d / o) for o in info["outputs"]}, info)


#: the network settings of a fit unless cross-validation chose others: those of the shipped models
DEFAULT_SETTINGS = {"hidden": (64, 64), "weight_decay": 1e-6}


def fit(dataset, mode="ns", n_members=5, seed=0, adam_steps=1500, lbfgs_steps=300, outputs=OUTPUTS, settings=None):
    """Train one ensemble per output on the training cases of ``dataset`` (module docstring for the modes).
    ``settings``: {output: {'hidden', 'weight_decay'}} (:func:`cross_validate`'s choice), else
    :data:`DEFAULT_SETTINGS` for every output."""
    from marsflap.surrogate.training import train_ensemble, train_gaussian_process
    if mode not in MODES:
        raise ValueError(f"mode = {mode!r} is unknown; allowed: {', '.join(MODES)}")
    if not dataset.split.get("test_case_ids"):
        raise ValueError(f"data set {dataset.name!r} has no finished held-out case: run some 'test' cases first")
    chosen = {o: {**DEFAULT_SETTINGS, **((settings or {}).get(o) or {})} for o in outputs}
    fit_ds = dataset
    if mode == "qs-ratio":
        qs = quasi_steady_outputs(dataset.input_matrix(list(INPUT_NAMES)))
        fit_ds = Dataset(dataset.name + "_over_qs", dict(dataset.inputs),
                         {o: dataset.outputs[o] / qs[o] for o in outputs}, list(dataset.case_ids),
                         {**dataset.source, "fidelity": "NS / quasi-steady ratio (multi-fidelity)"},
                         dict(dataset.provenance), dict(dataset.split), dict(dataset.variables))
    if mode == "ns-gp":
        ensembles = {o: train_gaussian_process(dataset, o, input_names=INPUT_NAMES, log_output=True) for o in outputs}
        chosen = {o: {"hidden": [], "weight_decay": 0.0, "family": "gaussian-process"} for o in outputs}
    else:
        ensembles = {o: train_ensemble(fit_ds, o, input_names=INPUT_NAMES, n_members=n_members, seed=seed,
                                       log_output=(mode == "qs-ratio" or o in LOG_OUTPUTS), adam_steps=adam_steps,
                                       lbfgs_steps=lbfgs_steps, hidden=tuple(chosen[o]["hidden"]),
                                       weight_decay=float(chosen[o]["weight_decay"]))
                     for o in outputs}
    train, test = dataset.train_test()
    info = {"n_train": train.n_cases, "n_test": test.n_cases, "data_hash": dataset.manifest()["data_hash"],
            "n_members": n_members, "seed": seed, "adam_steps": adam_steps, "lbfgs_steps": lbfgs_steps,
            "settings": {o: {"hidden": list(c["hidden"]), "weight_decay": c["weight_decay"],
                             **{k: v for k, v in c.items() if k == "family"}} for o, c in chosen.items()}}
    return KinematicsModel(mode, ensembles, info)


#: the settings :func:`cross_validate` compares: the fit on 205 cases (weight decay 1e-6, no regularisation
#: to speak of) matched its training cases to 0.4 % mean and missed the held-out ones by 2.7 %
CV_GRID = ({"hidden": (64, 64), "weight_decay": 1e-6}, {"hidden": (64, 64), "weight_decay": 1e-4},
           {"hidden": (64, 64), "weight_decay": 1e-3}, {"hidden": (32, 32), "weight_decay": 1e-4})


def cross_validate(dataset, mode, grid=CV_GRID, n_folds=4, n_members=2, seed=0, adam_steps=1500, lbfgs_steps=300,
                   outputs=OUTPUTS, progress=None):
    """K-fold cross-validation of the network settings ``grid`` on the TRAINING cases of ``dataset`` (its
    held-out cases stay out, so that choosing settings does not look at the stopping test's cases).  The
    folds are a seeded random partition of the training cases; each case is predicted by the fit without
    its fold.  Returns {'results': [{'settings', 'metrics': {output: eq. 7 errors}}], 'best': {output:
    settings with the least mean error}, 'n_cases', 'n_folds', 'n_members'}."""
    from marsflap.surrogate.training import eq7_errors
    train, _ = dataset.train_test()
    ids = list(train.case_ids)
    fold = np.random.default_rng(seed).permutation(len(ids)) % n_folds
    position = {c: i for i, c in enumerate(ids)}
    results = []
    for settings in grid:
        pred = {o: np.full(len(ids), np.nan) for o in outputs}
        for f in range(n_folds):
            held = [ids[i] for i in np.flatnonzero(fold == f)]
            sub = Dataset(f"{train.name}_cv{f}", dict(train.inputs), dict(train.outputs), ids, dict(train.source),
                          dict(train.provenance), {"test_case_ids": held}, dict(train.variables))
            model = fit(sub, mode, n_members=n_members, seed=seed, adam_steps=adam_steps, lbfgs_steps=lbfgs_steps,
                        outputs=outputs, settings={o: settings for o in outputs})
            _, te = sub.train_test()
            p = model.predict(te.input_matrix(list(INPUT_NAMES)))
            rows = [position[c] for c in te.case_ids]
            for o in outputs:
                pred[o][rows] = p[o][0]
            if progress:
                progress(f"cv {mode} {settings}: fold {f + 1}/{n_folds}")
        results.append({"settings": {"hidden": list(settings["hidden"]), "weight_decay": settings["weight_decay"]},
                        "metrics": {o: eq7_errors(train.outputs[o], pred[o]) for o in outputs}})
    best = {o: min(results, key=lambda r: r["metrics"][o]["mean_percent"])["settings"] for o in outputs}
    return {"mode": mode, "results": results, "best": best, "n_cases": len(ids), "n_folds": n_folds,
            "n_members": n_members, "seed": seed}


def evaluate(model, dataset):
    """({output: eq. 7 errors on the held-out cases}, mean relative ensemble std of <CL> there)."""
    from marsflap.surrogate.training import eq7_errors
    _, test = dataset.train_test()
    x = test.input_matrix(list(INPUT_NAMES))
    pred = model.predict(x)
    metrics = {o: eq7_errors(test.outputs[o], pred[o][0]) for o in model.ensembles}
    mean, std = pred["CL"] if "CL" in pred else next(iter(pred.values()))
    return metrics, float(np.mean(std / np.abs(mean)))


def paper_slice_check(model, reference="navier-stokes-v3"):
    """The five-input model against the three-input model ``reference`` at the paper's kinematics (A 45 deg,
    delta 2) on the 5 x 5 x 5 grid: {output: {'max_percent', 'mean_percent'} of |five - three| / three, and
    'stated_percent' (the reference data's stated precision)} -- issue 22, item 2 asks them to agree within
    it.  Outputs the reference lacks are left out."""
    from marsflap.surrogate import grid, registry
    x3 = np.array([c[1:] for c in grid.grid_cases()])
    x5 = np.column_stack([x3, np.full(len(x3), 45.0), np.full(len(x3), 2.0)])
    pred = model.predict(x5)
    stated = registry.stated_precision(reference)
    out = {}
    for o, (mean, _) in pred.items():
        if o not in registry.available_outputs(reference):
            continue
        ref, _ = registry.load_ensemble(reference, o).predict(x3)
        d = np.abs(mean - ref) / np.abs(ref) * 100.0
        out[o] = {"max_percent": float(d.max()), "mean_percent": float(d.mean()),
                  "stated_percent": 100.0 * stated[o] if o in stated else None}
    return {"reference": reference, "outputs": out}


# ----------------------------------------------------------------------------- correction transfer

def _ladder_ratio(ladder, quantity, levels):
    from .mesh_ladders import best_estimate
    missing = [lv for lv in levels if lv not in ladder.levels or ladder.value(lv, quantity) is None]
    if missing:
        return None
    from marsflap.cfd.settings import LEVELS
    vals = [ladder.value(lv, quantity) for lv in levels]
    est = best_estimate([LEVELS[lv].cells_per_chord for lv in levels], vals)
    ref = vals[list(levels).index("medium")]
    return {"values": vals, "target": est["value"], "method": est["method"], "converges": est["converges"],
            "r": est["value"] / ref, "u_r": est["uncertainty"] / abs(ref), "fine_over_medium": vals[-1] / ref}


def correction_transfer(ladder_root, reference_root, reference_study, levels=("medium", "baseline", "fine"),
                        correction=None):
    """Whether the mesh correction learned at A = 45 deg, delta = 2 transfers to other (A, delta): per
    ladder under ``ladder_root`` (the campaign's, :func:`.kinematics_plan.ladder_batches`) and quantity,
    r = target / medium from the same ``levels`` as the reference ladder ``reference_study`` under
    ``reference_root`` (same AR, k, Re, paper kinematics), the difference of the two r and its uncertainty
    (the two u_r in quadrature), and the raw fine/medium change of both (no extrapolation in it).
    ``transfers``: |r - r_ref| <= u for every quantity.  With ``correction`` (a correction.json) the fitted
    r(AR, k, Re) at the point is listed too.  Ladders missing a level are reported as incomplete."""
    from .mesh_ladders import QUANTITIES, read_ladders
    ref = [lad for lad in read_ladders(reference_root) if lad.study == reference_study]
    if not ref:
        raise ValueError(f"{reference_root}: no ladder {reference_study!r} to compare with")
    ref = ref[0]
    try:
        ladders = read_ladders(ladder_root)
    except ValueError:
        ladders = []
    models = {}
    if correction is not None:
        from .mesh_correction import load_correction
        models, _ = load_correction(correction)
    out = []
    for lad in ladders:
        row = {"study": lad.study, "levels": list(levels), "quantities": {}}
        ok = True
        for q in QUANTITIES:
            a, b = _ladder_ratio(lad, q, levels), _ladder_ratio(ref, q, levels)
            if a is None or b is None:
                row["quantities"][q] = None
                ok = None
                continue
            u = math.hypot(a["u_r"], b["u_r"])
            entry = {"r": a["r"], "u_r": a["u_r"], "r_reference": b["r"], "u_r_reference": b["u_r"],
                     "difference": a["r"] - b["r"], "u_difference": u, "within": abs(a["r"] - b["r"]) <= u,
                     "fine_over_medium": a["fine_over_medium"], "fine_over_medium_reference": b["fine_over_medium"],
                     "method": a["method"], "method_reference": b["method"]}
            if q in models:
                entry["r_model"] = float(models[q].evaluate(lad.aspect_ratio, lad.k, lad.Re)[0])
            row["quantities"][q] = entry
            ok = ok and entry["within"] if ok is not None else None
        row["transfers"] = ok
        out.append(row)
    return {"reference": reference_study, "ladders": out}


def correction_transfer_markdown(out):
    """The table of a :func:`correction_transfer` result (``correction_transfer.md``)."""
    lines = ["# Mesh correction at other (A, delta): ladders against the paper's kinematics", "",
             f"Reference ladder `{out['reference']}` (A 45 deg, delta 2); r = target / medium from the same levels.",
             "", "| ladder | quantity | r | r at 45 deg / 2 | difference | its uncertainty | fine/medium | "
             "reference fine/medium | r(AR, k, Re) fitted |", "|---|---|---|---|---|---|---|---|---|"]
    for lad in out["ladders"]:
        for q, e in lad["quantities"].items():
            if e is None:
                lines.append(f"| {lad['study']} | {q} | incomplete | | | | | | |")
                continue
            lines.append(f"| {lad['study']} | {q} | {e['r']:.4f} | {e['r_reference']:.4f} | {e['difference']:+.4f} | "
                         f"{e['u_difference']:.4f} | {e['fine_over_medium']:.4f} | {e['fine_over_medium_reference']:.4f} "
                         f"| {e.get('r_model', float('nan')):.4f} |")
        lines.append(f"| {lad['study']} | **transfers** | {lad['transfers']} | | | | | | |")
    return "\n".join(lines) + "\n"

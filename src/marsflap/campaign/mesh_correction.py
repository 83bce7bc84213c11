"""Multi-fidelity mesh correction of the NS database (issue 13): the medium-level means times a ratio
r(AR, k, Re) learned from resolution studies run at finer levels.

The NS training database is run at the cheap 'medium' level (8 cells per mean chord); resolution
studies at a few (AR, k, Re) points add coarser and finer levels of the same mesh family.  At each such
point and for each quantity (<CL>, C_P,flap, C_P,pitch; cycle means over periods 2..n, the
'periods-2-n' window of :mod:`marsflap.campaign.records`) this module

1. estimates the converged value ("target") from the finest three levels of the point's ladder
   (:func:`marsflap.campaign.mesh_ladders.best_estimate`), with an uncertainty;
2. forms the correction ratio r = target / medium and its uncertainty u_r = u_target / medium (the
   medium value is taken as exact: its own cycle-to-cycle noise is not part of the mesh error);
3. fits r(AR, k, Re) by weighted least squares on a low-order polynomial basis in the normalised
   variables (AR, k, ln Re) (:func:`fit_correction`), the basis chosen by leave-one-out
   cross-validation among :data:`CANDIDATE_BASES` (one-standard-error rule, :func:`select_basis`);
4. reports the leave-one-out errors of the corrected medium value against the target and the
   combined error of the corrected data (:func:`combined_error`).

The ladders and the rule for the target are :mod:`.mesh_ladders`'.

Everything here is plain numpy on recorded numbers; no NS run, no git.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np

from .mesh_ladders import FS_NON_ASYMPTOTIC, QUANTITIES, correction_points, read_ladders

#: the input variables of the model, in order
VARIABLES = ("aspect_ratio", "k", "Re")

#: candidate bases: name -> monomial exponents of (a, kk, l), the normalised AR, k and ln Re
#: (each in [-1, 1] over the fitted box)
CANDIDATE_BASES = {
    "constant": ((0, 0, 0),),
    "linear": ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "linear + k*AR": ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0)),
    "linear + k*lnRe": ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 1, 1)),
    "linear + AR*lnRe": ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1)),
    "bilinear": ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1)),
}


# ---------------------------------------------------------------------------------------- model

def _unit(x, lo, hi):
    """Affine map of [lo, hi] to [-1, 1] and its slope (1 for a zero-width box: the variable is then
    constant and every basis term in it is rank-deficient)."""
    half = (hi - lo) / 2
    if half <= 0:
        return np.zeros_like(x), 1.0
    return (x - (lo + hi) / 2) / half, 1.0 / half


def _design(z, exponents):
    """Basis matrix (n, m) and its derivative wrt each z (3, n, m) of monomials z^e."""
    n = z.shape[0]
    A = np.ones((n, len(exponents)))
    dA = np.zeros((3, n, len(exponents)))
    for j, e in enumerate(exponents):
        for i in range(3):
            A[:, j] *= z[:, i] ** e[i]
        for d in range(3):
            if e[d] == 0:
                continue
            col = e[d] * z[:, d] ** (e[d] - 1)
            for i in range(3):
                if i != d:
                    col = col * z[:, i] ** e[i]
            dA[d, :, j] = col
    return A, dA


@dataclasses.dataclass
class CorrectionModel:
    """r(AR, k, Re) = sum_j c_j a^e1 kk^e2 l^e3, with a, kk, l the AR, k and ln Re mapped to [-1, 1] over
    the fitted box (the bounding box of the points it was fitted to)."""

    quantity: str
    basis: str
    exponents: tuple
    coefficients: tuple
    box: dict                    #: variable -> (low, high) of the fitted points
    weighted: bool = True

    def _z(self, AR, k, Re):
        (a0, a1), (k0, k1), (r0, r1) = (self.box[v] for v in VARIABLES)
        za, sa = _unit(AR, a0, a1)
        zk, sk = _unit(k, k0, k1)
        zl, sl = _unit(np.log(Re), math.log(r0), math.log(r1))
        return np.column_stack([za, zk, zl]), (sa, sk, sl)

    def check(self, aspect_ratio, k, Re):
        """Raise ValueError naming the variable, its value and the allowed range if a point lies
        outside the fitted box."""
        for name, x in zip(VARIABLES, (aspect_ratio, k, Re)):
            lo, hi = self.box[name]
            tol = 1e-9 * max(abs(lo), abs(hi), 1.0)
            bad = (x < lo - tol) | (x > hi + tol) | ~np.isfinite(x)
            if np.any(bad):
                v = np.asarray(x)[bad].ravel()[0]
                raise ValueError(f"{name} = {v:g} is outside the range [{lo:g}, {hi:g}] the {self.quantity} "
                                 f"mesh correction was fitted over")

    def evaluate(self, aspect_ratio, k, Re, check=True):
        """(r, partials) at the points (scalars or arrays, broadcast): r and {'aspect_ratio': dr/dAR,
        'k': dr/dk, 'Re': dr/dRe (per unit Re)}, exact derivatives of the fitted polynomial."""
        AR, kk, Re_ = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (aspect_ratio, k, Re)))
        shape = AR.shape
        AR, kk, Re_ = AR.ravel(), kk.ravel(), Re_.ravel()
        if check:
            self.check(AR, kk, Re_)
        if np.any(Re_ <= 0):
            raise ValueError(f"Re = {Re_[Re_ <= 0][0]:g} is outside the allowed range (0, inf)")
        z, (sa, sk, sl) = self._z(AR, kk, Re_)
        A, dA = _design(z, self.exponents)
        c = np.asarray(self.coefficients)
        r = A @ c
        parts = {"aspect_ratio": (dA[0] @ c) * sa, "k": (dA[1] @ c) * sk, "Re": (dA[2] @ c) * sl / Re_}
        return r.reshape(shape), {n: v.reshape(shape) for n, v in parts.items()}

    def to_dict(self):
        return {"quantity": self.quantity, "basis": self.basis, "exponents": [list(e) for e in self.exponents],
                "coefficients": list(self.coefficients), "box": {n: list(v) for n, v in self.box.items()},
                "weighted": self.weighted,
                "variables": "a, kk, l = AR, k, ln Re mapped linearly from the box to [-1, 1]; "
                             "r = sum_j c_j a^e1 kk^e2 l^e3"}

    @classmethod
    def from_dict(cls, d):
        return cls(d["quantity"], d["basis"], tuple(tuple(e) for e in d["exponents"]),
                   tuple(d["coefficients"]), {n: tuple(v) for n, v in d["box"].items()}, d["weighted"])


def _arrays(points):
    X = np.array([[p["aspect_ratio"], p["k"], p["Re"]] for p in points], dtype=float)
    r = np.array([p["r"] for p in points], dtype=float)
    u = np.array([p["u_r"] for p in points], dtype=float)
    return X, r, u


def _box(X):
    return {n: (float(X[:, i].min()), float(X[:, i].max())) for i, n in enumerate(VARIABLES)}


def _solve(A, r, w):
    """Weighted least-squares coefficients, or None when A is rank-deficient."""
    sw = np.sqrt(w)
    As = A * sw[:, None]
    if np.linalg.matrix_rank(As) < A.shape[1]:
        return None
    return np.linalg.lstsq(As, r * sw, rcond=None)[0]


def _weights(u, weighted, points):
    if not weighted:
        return np.ones_like(u)
    bad = [p["study"] for p, ui in zip(points, u) if not (ui > 0 and math.isfinite(ui))]
    if bad:
        raise ValueError(f"a weighted fit needs a positive finite ratio uncertainty u_r at every point; "
                         f"not at {bad} (fit with weighted=False)")
    return 1.0 / u ** 2


def _fit(points, quantity, basis, weighted, box=None):
    X, r, u = _arrays(points)
    box = box or _box(X)
    model = CorrectionModel(quantity, basis, CANDIDATE_BASES[basis], (), box, weighted)
    z, _ = model._z(X[:, 0], X[:, 1], X[:, 2])
    A, _ = _design(z, model.exponents)
    c = _solve(A, r, _weights(u, weighted, points))
    if c is None:
        return None
    model.coefficients = tuple(float(x) for x in c)
    return model


def max_terms(n_points):
    """Most basis terms a fit of ``n_points`` may have: n - 2, so that every leave-one-out fit keeps
    at least one residual degree of freedom."""
    return n_points - 2


def leave_one_out(points, quantity, basis, weighted=True):
    """Leave-one-out errors of the corrected reference value: per point i, the model fitted to the
    others (same normalisation box) predicts r_i; the corrected value reference_i * r_hat_i is compared
    with target_i.  Returns {'errors': [(r_hat_i / r_i) - 1 per point], 'r_hat': [...], 'rms': rms of the
    errors} or None when some fold is rank-deficient or the basis has more terms than
    :func:`max_terms` allows.  A left-out corner is extrapolated from the others: the LOO error at
    the box's corners is a pessimistic estimate for interior points."""
    n = len(points)
    if len(CANDIDATE_BASES[basis]) > max_terms(n):
        return None
    X, r, _ = _arrays(points)
    box = _box(X)
    r_hat = []
    for i in range(n):
        rest = [p for j, p in enumerate(points) if j != i]
        m = _fit(rest, quantity, basis, weighted, box=box)
        if m is None:
            return None
        r_hat.append(float(m.evaluate(X[i, 0], X[i, 1], X[i, 2], check=False)[0]))
    r_hat = np.array(r_hat)
    err = r_hat / r - 1.0
    return {"errors": [float(e) for e in err], "r_hat": [float(x) for x in r_hat],
            "rms": float(np.sqrt(np.mean(err ** 2)))}


def select_basis(loo, rule="one-se"):
    """The basis chosen from leave-one-out results ``loo`` ({name: leave_one_out result or None}).

    ``rule`` 'min': the smallest LOO rms (ties: fewer terms).  'one-se' (default): the one-standard-error
    rule of Hastie, Tibshirani & Friedman, The Elements of Statistical Learning (2nd ed. 2009, pp. 61
    and 244; Breiman et al. 1984, p. 80): "choose the most parsimonious model whose error is no more than
    one standard error above the error of the best model" -- here on the mean squared LOO error, the
    standard error being std(e_i^2) / sqrt(n) of the best basis; among the bases within it, the fewest
    terms, then the smaller error.  With ten points the LOO minimum is noisy; the rule keeps a basis of
    up to seven terms from being picked for a difference the data do not resolve."""
    ok = [c for c, v in loo.items() if v is not None]
    if not ok:
        raise ValueError("no basis could be assessed by leave-one-out")
    if rule not in ("min", "one-se"):
        raise ValueError(f"rule = {rule!r} is unknown; allowed: min, one-se")
    best = min(ok, key=lambda c: (round(loo[c]["rms"], 12), len(CANDIDATE_BASES[c])))
    if rule == "min":
        return best
    e2 = np.square(loo[best]["errors"])
    limit = float(np.mean(e2)) + (float(np.std(e2, ddof=1)) / math.sqrt(len(e2)) if len(e2) > 1 else 0.0)
    within = [c for c in ok if loo[c]["rms"] ** 2 <= limit * (1 + 1e-12)]
    return min(within, key=lambda c: (len(CANDIDATE_BASES[c]), loo[c]["rms"]))


def fit_correction(points, quantity, candidates=None, weighted=True, rule="one-se"):
    """Fit r(AR, k, Re) to the correction points of one quantity, the basis chosen by
    :func:`select_basis` (``rule``) among ``candidates`` (names of :data:`CANDIDATE_BASES`; default all)
    that :func:`leave_one_out` can assess.  Weighted least squares with weights 1/u_r^2 (``weighted``),
    else ordinary.  Returns (model, loo): ``loo`` maps each candidate to its :func:`leave_one_out`
    result (None: not assessable)."""
    if not points:
        raise ValueError(f"no correction points of {quantity}: nothing to fit")
    names = list(candidates or CANDIDATE_BASES)
    unknown = [c for c in names if c not in CANDIDATE_BASES]
    if unknown:
        raise ValueError(f"unknown bases {unknown}; allowed: {', '.join(CANDIDATE_BASES)}")
    loo = {c: leave_one_out(points, quantity, c, weighted) for c in names}
    if all(v is None for v in loo.values()):
        raise ValueError(f"{len(points)} correction points of {quantity}: too few for a leave-one-out choice "
                         f"among {names} (a basis of m terms needs m + 2 points)")
    return _fit(points, quantity, select_basis(loo, rule), weighted), loo


def combined_error(loo_rms, points):
    """Relative error of the corrected data: sqrt(LOO rms^2 + rms(u_target / target)^2), the model's
    out-of-sample error and the targets' own mesh uncertainty added in quadrature (taken as
    independent).  Returns (combined, rms of u_target/target)."""
    u_rel = np.array([p["u_target"] / abs(p["target"]) for p in points])
    u_rms = float(np.sqrt(np.mean(u_rel ** 2)))
    return float(math.hypot(loo_rms, u_rms)), u_rms


def build_correction(root, quantities=tuple(QUANTITIES), candidates=None, weighted=True, rule="one-se",
                     fs_non_asymptotic=FS_NON_ASYMPTOTIC):
    """The whole correction from a results root: {'ladders': [...], 'quantities': {q: {points,
    excluded, model, loo, chosen, loo_rms, uncorrected_rms, u_target_rms, combined_error}}}.
    ``uncorrected_rms``: rms of reference/target - 1 (the medium level's own error at the points)."""
    ladders = read_ladders(root)
    out = {"ladders": ladders, "quantities": {}}
    for q in quantities:
        points, excluded = correction_points(ladders, q, fs_non_asymptotic=fs_non_asymptotic)
        model, loo = fit_correction(points, q, candidates, weighted, rule)
        loo_rms = loo[model.basis]["rms"]
        comb, u_rms = combined_error(loo_rms, points)
        unc = float(np.sqrt(np.mean([(p["reference"] / p["target"] - 1) ** 2 for p in points])))
        out["quantities"][q] = {"points": points, "excluded": excluded, "model": model, "loo": loo,
                                "chosen": model.basis, "loo_rms": loo_rms, "uncorrected_rms": unc,
                                "u_target_rms": u_rms, "combined_error": comb}
    return out


#: the phase-resolved quantity each history is scaled with (the mean it is corrected like): C_L(tau) by
#: r of <CL>, the moment histories by r of their axis' positive power coefficient (C_P,i = <Xi(-i_dot
#: C_M,i)> is linear in a uniformly scaled C_M,i)
HISTORY_QUANTITY = {"CL": "CL", "CM_flap": "CP_aero_flap", "CM_pitch": "CP_aero_pitch"}


def load_correction(path):
    """({quantity: CorrectionModel}, {quantity: combined error}) from a ``correction.json`` written by
    ``runs/mesh_correction.py``; a clear error naming the file when it is missing or lacks a model."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"mesh correction file {path} is missing (write it with runs/mesh_correction.py)") from None
    except (OSError, ValueError) as err:
        raise ValueError(f"mesh correction file {path} is not readable JSON ({err})") from None
    try:
        models = {q: CorrectionModel.from_dict(v["model"]) for q, v in data["quantities"].items()}
        errors = {q: float(v["combined_error"]) for q, v in data["quantities"].items()}
    except (KeyError, TypeError) as err:
        raise ValueError(f"mesh correction file {path} has no fitted model per quantity ({err!r})") from None
    return models, errors


def corrected_dataset(dataset, correction_path, histories=False):
    """The medium-level data set times the mesh correction r(AR, k, Re) of each output (the
    multi-fidelity data of issue 13).  ``dataset``: a :class:`marsflap.surrogate.dataset.Dataset` of
    the NS grid (inputs aspect_ratio, reduced_frequency, Re; scalar outputs CL, CP_aero_flap,
    CP_aero_pitch) or, with ``histories=True``, a phase data set (:mod:`marsflap.surrogate.phase_model`:
    every Fourier coefficient of a history is scaled by the r of :data:`HISTORY_QUANTITY`, i.e. the
    correction changes the level of each history, not its shape -- an assumption: the studies measured
    the means only).  Points outside the box the correction was fitted over are an error.  The source
    records the correction file, r's range and the combined error per output."""
    from marsflap.surrogate.dataset import Dataset

    models, errors = load_correction(correction_path)
    ladders = [lad["study"] for lad in json.loads(Path(correction_path).read_text()).get("ladders", [])
               if lad.get("family", "uniform") == "uniform"]
    x = {n: dataset.inputs[n] for n in ("aspect_ratio", "reduced_frequency", "Re")}
    ratio = {q: m.evaluate(x["aspect_ratio"], x["reduced_frequency"], x["Re"])[0] for q, m in models.items()}
    outputs = {}
    for name, values in dataset.outputs.items():
        coefficient = re.match(r"^(CL|CM_flap|CM_pitch)_[ab]\d+$", name) if histories else None
        q = HISTORY_QUANTITY[coefficient.group(1)] if coefficient else name
        if q not in ratio:
            outputs[name] = values
            continue
        outputs[name] = values * ratio[q]
    src = dict(dataset.source)
    src["mesh_correction"] = {
        "file": str(correction_path), "method": "medium-level values x r(AR, k, Re) learned from resolution "
        "studies (marsflap.campaign.mesh_correction)" + ("; histories scaled uniformly" if histories else ""),
        "ratio_range": {q: [float(r.min()), float(r.max())] for q, r in ratio.items()},
        "combined_error": errors, "ladders": ladders}
    src["label"] = (src.get("label", dataset.name).replace("; high fidelity)", "")
                    + f" + mesh correction from {len(ladders)} ladder{'' if len(ladders) == 1 else 's'}; high fidelity, "
                    "multi-fidelity corrected)")
    src["fidelity"] = "high (multi-fidelity corrected)"
    return Dataset(dataset.name + "_corrected", dict(dataset.inputs), outputs, list(dataset.case_ids), src,
                   dict(dataset.provenance), dict(dataset.split), dict(dataset.variables))

"""Multi-fidelity mesh correction of the NS database (issue 13): the medium-level means times a ratio
r(AR, k, Re) learned from resolution studies run at finer levels.

The NS training database is run at the cheap 'medium' level (8 cells per mean chord); resolution
studies at a few (AR, k, Re) points add coarser and finer levels of the same mesh family.  At each such
point and for each quantity (<CL>, C_P,flap, C_P,pitch; cycle means over periods 2..n, the
'periods-2-n' window of :mod:`marsflap.campaign.records`) this module

1. estimates the converged value ("target") from the finest three levels of the point's ladder
   (:func:`best_estimate`), with an uncertainty;
2. forms the correction ratio r = target / medium and its uncertainty u_r = u_target / medium (the
   medium value is taken as exact: its own cycle-to-cycle noise is not part of the mesh error);
3. fits r(AR, k, Re) by weighted least squares on a low-order polynomial basis in the normalised
   variables (AR, k, ln Re) (:func:`fit_correction`), the basis chosen by leave-one-out
   cross-validation among :data:`CANDIDATE_BASES` (one-standard-error rule, :func:`select_basis`);
4. reports the leave-one-out errors of the corrected medium value against the target and the
   combined error of the corrected data (:func:`combined_error`).

The rule for the target (:func:`best_estimate`), after Celik, Ghia, Roache, Freitas, Coleman & Raad,
"Procedure for estimation and reporting of uncertainty due to discretization in CFD applications",
J. Fluids Eng. 130 (2008) 078001, and Roache, "Verification and Validation in Computational Science
and Engineering", Hermosa (1998):

* Take the finest three levels h1 < h2 < h3 (h = 1 / cells per chord, as
  ``runs/resolution_study.py``) and compute the observed order p and the Richardson-extrapolated value
  with :func:`marsflap.campaign.grid_convergence.observed_order` (Celik eq. 3-7; the ratios of the
  levels, 1.25-1.33, are not constant, which Celik's q(p) term handles; p is bounded to [0.5, 2]).
* **Monotone convergence** (e21 and e32 of one sign and |e21| < |e32|): target = phi_ext, uncertainty
  U = GCI_fine |phi1| (Celik eq. 7, Fs = 1.25).  The band is centred on the finest value phi1 and holds
  phi_ext (|phi_ext - phi1| = U / 1.25), so keeping the whole band, not the 25 % margin, does not claim
  more than the three meshes show.
* **Oscillatory** (e21, e32 of opposite sign), **diverging** (|e21| >= |e32|) or **no change** (e21 or
  e32 = 0): no extrapolation (the triple is not in the asymptotic range, and Richardson's error model
  does not hold).  Target = phi1 (the finest value); uncertainty U = Fs * (max - min) / 2 over the
  three levels, with Fs = :data:`FS_NON_ASYMPTOTIC` = 3.  Half the range bounds an oscillating
  sequence (its limit lies between the extremes); the factor 3 is Roache's safety factor for a study
  whose observed order is not confirmed (Fs = 1.25 is meant only for a three-grid study in the
  asymptotic range).  Source read for the factor: P. J. Roache, "Discussion: Factors of Safety for
  Richardson Extrapolation", J. Fluids Eng. 133 (2011) 115501: "if pRE is unreasonable one at least
  reverts to using pth and FS = 3 rather than blindly applying FS = 1.25".  The half-range form for
  oscillatory convergence is the usual reading of Roache (1998) and Celik et al. (2008); their exact
  wording was NOT verified here.  For a diverging triple the finest value is biased (the sequence has
  not turned), and the band is an estimate, not a bound.

Only uniformly refined ladders (``refinement`` 'uniform') of Courant 1, 2-period mesh-part records
(``mesh_<level>_Co1_P2``) enter the correction; edge-refined studies (``<study>_edges``, refinement
'edges'/'edges2') are another ladder family: :func:`read_ladders` reads them, the correction leaves
them out.  The correction ratio is measured on 2-period runs (period 2) and applied to the database's
periods 2..n means: the assumption is that the mesh error is a property of the mesh, not of the
averaging window (checked where a study point coincides with a database point, see
``runs/mesh_correction.py``).

Everything here is plain numpy on recorded numbers; no NS run, no git.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np

from marsflap.cfd.settings import LEVELS

from . import records as rec_mod
from .grid_convergence import observed_order

#: quantities corrected: key in a record's means -> label
QUANTITIES = {"CL": "<CL>", "CP_aero_flap": "C_P,flap", "CP_aero_pitch": "C_P,pitch"}
#: averaging window of the means (:data:`marsflap.campaign.records.WINDOWS`)
WINDOW = "periods-2-n"
#: the level the database is run at, and the denominator of the ratio
REFERENCE_LEVEL = "medium"
#: the record settings of the ladders: maxCo and periods per case
LADDER_COURANT = 1.0
LADDER_PERIODS = 2
#: safety factor on the half range of a triple outside the asymptotic range (see the module docstring)
FS_NON_ASYMPTOTIC = 3.0
#: the family used by the correction
CORRECTION_FAMILY = "uniform"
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

_CASE_RE = re.compile(r"^mesh_(?P<level>[A-Za-z-]+)_Co(?P<co>[0-9.]+)_P(?P<n>[0-9]+)$")
_NAME_AR = re.compile(r"(?:^|_)AR([0-9.]+)(?:_|$)")
_NAME_K = re.compile(r"(?:^|_)k([0-9.]+)(?:_|$)")


# --------------------------------------------------------------------------------------- reading

@dataclasses.dataclass(frozen=True)
class Ladder:
    """The recorded means of one resolution study at one (AR, k, Re) point, coarse to fine."""

    study: str                  #: folder name under the results root
    family: str                 #: 'uniform', 'edges' or 'edges2' (marsflap.cfd.settings.REFINEMENTS)
    aspect_ratio: float
    k: float                    #: nominal reduced frequency (the grid's coordinate, paper eq. 13)
    Re: float
    levels: tuple               #: level names, coarse to fine
    cells_per_chord: tuple      #: of each level
    values: dict                #: quantity -> tuple of the means per level (None where not recorded)
    files: tuple                #: record file of each level (relative to the results root)

    def series(self, quantity):
        """(cells per chord, values) of the levels that recorded ``quantity``, coarse to fine."""
        pairs = [(c, v) for c, v in zip(self.cells_per_chord, self.values[quantity]) if v is not None]
        return [c for c, _ in pairs], [v for _, v in pairs]

    def value(self, level, quantity):
        if level not in self.levels:
            raise ValueError(f"study {self.study!r} has no {level!r} level; it has {', '.join(self.levels)}")
        return self.values[quantity][self.levels.index(level)]


def _family_from_name(study):
    m = re.search(r"_(edges2?)$", study)
    return m.group(1) if m else "uniform"


def _study_k(folder):
    """The nominal k of a study: its summary.json design (written by runs/resolution_study.py), else
    the folder name; both, when present, must agree."""
    from_name = None
    m = _NAME_K.search(folder.name)
    if m:
        from_name = float(m.group(1).rstrip("."))
    from_summary = None
    s = folder / "summary.json"
    if s.exists():
        from_summary = (json.loads(s.read_text()).get("design") or {}).get("k")
    if from_summary is not None and from_name is not None and abs(from_summary - from_name) > 1e-9:
        raise ValueError(f"{folder}: k = {from_summary} in summary.json but {from_name} in the folder name")
    k = from_summary if from_summary is not None else from_name
    if k is None:
        raise ValueError(f"{folder}: no reduced frequency k (no summary.json design and no _k<value> in "
                         "the folder name)")
    return float(k)


def read_ladders(root, families=None, courant=LADDER_COURANT, n_periods=LADDER_PERIODS,
                 window=WINDOW, quantities=tuple(QUANTITIES)):
    """Every resolution-study ladder under ``root`` (``<root>/<study>/cases/mesh_<level>_Co<c>_P<n>.json``,
    schema-2 or legacy records, :func:`marsflap.campaign.records.read_record`).

    Only finished ('done') mesh-part records with maxCo = ``courant`` and ``n_periods`` periods are
    used; the level, Courant number and periods come from the record name and, where the record keeps
    them, its ``settings`` (a disagreement raises).  The family is the settings' ``refinement``, or the
    folder's ``_edges``/``_edges2`` suffix for records that do not keep it.  ``families``: keep only
    these (None: all).  Studies with no such record (e.g. the legacy CSV-only studies) are not listed.
    Raises ValueError when ``root`` holds no record at all.
    """
    root = Path(root)
    ladders = []
    n_files = 0
    for cases in sorted(root.glob("*/cases")):
        folder = cases.parent
        rows = {}
        name_family = _family_from_name(folder.name)
        for path in sorted(cases.glob("mesh_*.json")):
            m = _CASE_RE.match(path.stem)
            if not m:
                continue
            n_files += 1
            rec = rec_mod.read_record(path)
            level, co, n = m.group("level"), float(m.group("co")), int(m.group("n"))
            st = rec.get("settings") or {}
            for key, want in (("level", level), ("max_courant", co), ("n_periods", n)):
                if st.get(key) is not None and st[key] != want:
                    raise ValueError(f"{path}: settings {key} = {st[key]!r} but the record name says {want!r}")
            family = st.get("refinement") or name_family
            if family != name_family:
                raise ValueError(f"{path}: settings refinement = {family!r} but the study folder "
                                 f"{folder.name!r} is a {name_family!r} study")
            if rec["status"] != "done" or co != courant or n != n_periods:
                continue
            if level not in LEVELS:
                raise ValueError(f"{path}: level {level!r} is unknown; allowed: {', '.join(LEVELS)}")
            means = rec["means"].get(window, {})
            rows[level] = (rec, means, path.relative_to(root).as_posix())
        if not rows or (families is not None and name_family not in families):
            continue
        levels = sorted(rows, key=lambda lv: LEVELS[lv].cells_per_chord)
        ar = {float(rows[lv][0]["flow"]["aspect_ratio"]) for lv in levels}
        re_ = [float(rows[lv][0]["flow"]["Re"]) for lv in levels]
        if max(ar) - min(ar) > 1e-9 * max(ar) or max(re_) - min(re_) > 1e-9 * max(re_):
            raise ValueError(f"{folder}: the records do not share one design (AR {sorted(ar)}, Re {re_})")
        m = _NAME_AR.search(folder.name)
        if m and abs(float(m.group(1).rstrip(".")) - min(ar)) > 1e-9:
            raise ValueError(f"{folder}: records have AR = {min(ar)} but the folder name says {m.group(1)}")
        values = {}
        for q in quantities:
            vals = []
            for lv in levels:
                v = rows[lv][1].get(q)
                vals.append(float(v) if isinstance(v, (int, float)) else None)
            values[q] = tuple(vals)
        ladders.append(Ladder(folder.name, name_family, min(ar), _study_k(folder), float(np.mean(re_)),
                              tuple(levels), tuple(LEVELS[lv].cells_per_chord for lv in levels), values,
                              tuple(rows[lv][2] for lv in levels)))
    if n_files == 0:
        raise ValueError(f"no resolution-study records (<study>/cases/mesh_<level>_Co<c>_P<n>.json) "
                         f"under {root}")
    return ladders


# ------------------------------------------------------------------------------ converged value

def best_estimate(cells_per_chord, values, fs_non_asymptotic=FS_NON_ASYMPTOTIC):
    """Best estimate of the converged value of a level ladder, from its finest three levels.

    ``cells_per_chord`` and ``values``: the levels, coarse to fine (at least three; h = 1/cells per
    chord).  The rule (module docstring; Celik et al. 2008, Roache 1998): a monotone triple gives the
    Richardson-extrapolated value with U = GCI_fine |phi1| ('richardson'); an oscillatory, diverging or
    unchanged triple gives the finest value with U = fs_non_asymptotic (max - min)/2 of the three
    ('finest').  Returns a dict: value, uncertainty (absolute), method, converges, finest (phi1),
    p_observed, p_used, GCI_fine (fraction), cells_per_chord and phi of the triple (fine first).
    """
    cpc = [float(c) for c in cells_per_chord]
    phi = [float(v) for v in values]
    if len(cpc) != len(phi):
        raise ValueError(f"cells_per_chord ({len(cpc)}) and values ({len(phi)}) differ in length")
    if len(phi) < 3:
        raise ValueError(f"a converged estimate needs at least three levels; got {len(phi)}")
    if not all(c > 0 and math.isfinite(c) for c in cpc) or any(b <= a for a, b in zip(cpc, cpc[1:])):
        raise ValueError(f"cells_per_chord must be positive and increasing (coarse to fine); got {cpc}")
    if not fs_non_asymptotic >= 1.0:
        raise ValueError(f"fs_non_asymptotic = {fs_non_asymptotic} is outside the allowed range [1, inf)")
    c3 = cpc[-3:][::-1]                    # fine, medium, coarse
    p3 = phi[-3:][::-1]
    g = observed_order([1.0 / c for c in c3], p3)
    out = {"finest": p3[0], "converges": g["converges"], "p_observed": g["p_observed"],
           "p_used": g["p_used"], "GCI_fine": g["GCI_fine"], "cells_per_chord": c3, "phi": p3}
    if g["converges"] == "monotone":
        out.update(value=g["phi_ext"], uncertainty=g["GCI_fine"] * abs(p3[0]), method="richardson")
    else:
        out.update(value=p3[0], uncertainty=fs_non_asymptotic * (max(p3) - min(p3)) / 2, method="finest")
    return out


def correction_points(ladders, quantity, reference=REFERENCE_LEVEL, family=CORRECTION_FAMILY,
                      fs_non_asymptotic=FS_NON_ASYMPTOTIC):
    """(points, excluded) of one quantity: per ladder of ``family`` with three or more levels, a dict
    with study, aspect_ratio, k, Re, levels, values, reference (the medium value), target,
    u_target, method, converges, p_observed, GCI_fine, r = target/reference, u_r = u_target/reference;
    ``excluded``: [(study, reason)] of the ladders left out (other family, fewer than three levels).
    A ladder that could be used but has no ``reference`` level raises ValueError."""
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity {quantity!r} is unknown; allowed: {', '.join(QUANTITIES)}")
    points, excluded = [], []
    for lad in ladders:
        if lad.family != family:
            excluded.append((lad.study, f"{lad.family} refinement: another ladder family"))
            continue
        cpc, vals = lad.series(quantity)
        levels = [lv for lv, v in zip(lad.levels, lad.values[quantity]) if v is not None]
        if len(vals) < 3:
            excluded.append((lad.study, f"{len(vals)} level(s) of {quantity}: three are needed"))
            continue
        if reference not in levels:
            raise ValueError(f"study {lad.study!r} (AR {lad.aspect_ratio:g}, k {lad.k:g}, Re {lad.Re:.0f}) "
                             f"has no {reference!r} level of {quantity}; it has {', '.join(levels)}")
        ref = vals[levels.index(reference)]
        if ref == 0:
            raise ValueError(f"study {lad.study!r}: {quantity} = 0 at the {reference} level; a ratio is undefined")
        est = best_estimate(cpc, vals, fs_non_asymptotic)
        points.append({"study": lad.study, "aspect_ratio": lad.aspect_ratio, "k": lad.k, "Re": lad.Re,
                       "levels": levels, "values": vals, "reference": ref, "target": est["value"],
                       "u_target": est["uncertainty"], "method": est["method"],
                       "converges": est["converges"], "p_observed": est["p_observed"],
                       "GCI_fine": est["GCI_fine"], "finest": est["finest"],
                       "r": est["value"] / ref, "u_r": est["uncertainty"] / abs(ref)})
    return points, excluded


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
        "combined_error": errors}
    src["label"] = (src.get("label", dataset.name).replace("; high fidelity)", "")
                    + " + mesh correction; high fidelity, multi-fidelity corrected)")
    src["fidelity"] = "high (multi-fidelity corrected)"
    return Dataset(dataset.name + "_corrected", dict(dataset.inputs), outputs, list(dataset.case_ids), src,
                   dict(dataset.provenance), dict(dataset.split), dict(dataset.variables))
